"""Parametric reduction of a foreign squeal model: the POD of eigenvector snapshots against the
classical modal basis, and a sweep on the reduced model against the full one (issue 25).

Run:  python benchmarks/foreign_reduction.py [--n 300] [--points 21] [--band 0:160]

The example chain (``examples/foreign_chain/chain.py``: n unit masses, a circulatory coupling
mu B) read back as a foreign model; mu over 0-1. Prints, and writes to
``benchmarks/results/foreign_reduction_N_BAND.json``: the eigenvalue error (max_i min_j |lambda_i -
lambda^r_j| / max_i |lambda_i|, at the checks of each reduction) against the basis dimension for
the POD with 2, 3, 5, 9 snapshots and the modal basis with 20, 40, 80, 160 modes; the time of
one solve at a new mu, full against POD-reduced; the onsets of the sweep on both and its time.
"""

from __future__ import annotations

import argparse
import sys
import os
import platform
import tempfile
import time
from pathlib import Path

import numpy as np

from brakefe.analysis.quadratic import quadratic_roots
from brakefe.analysis.quadratic_sweep import eigenvalue_error, reduce_foreign, sweep_quadratic
from brakefe.fom.foreign import load_foreign_model
from result_file import write_result

sys.path.insert(0, str(Path(__file__).parents[1] / "examples" / "foreign_chain"))
from chain import write_chain  # noqa: E402  (the example's model)



def _timed(fn, *args, **kwargs):
    t0 = time.perf_counter()
    out = fn(*args, **kwargs)
    return out, time.perf_counter() - t0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=300, help="DOFs of the chain")
    parser.add_argument("--points", type=int, default=21, help="values of mu in the sweep")
    parser.add_argument("--band", default="0:160", help="frequency band LOW:HIGH [Hz]")
    args = parser.parse_args()
    band = tuple(float(v) for v in args.band.split(":"))
    with tempfile.TemporaryDirectory() as tmp:
        model = load_foreign_model(write_chain(Path(tmp), args.n))
    machine = f"{platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}"
    print(f"{machine}; chain of {model.n} DOFs, band {band[0]:g}-{band[1]:g} Hz, mu 0-1")
    pods, modals = [], []
    for k in (2, 3, 5, 9):
        red, seconds = _timed(reduce_foreign, model, "pod", band, "mu", (0.0, 1.0), snapshots=k)
        pods.append({"snapshots": k, "dimension": int(red.basis.shape[1]), "error": red.error,
                     "largest_subspace_angle_rad": max(c.subspace_angle for c in red.checks), "seconds": seconds})
        print(f"POD, {k} snapshots: dimension {red.basis.shape[1]:4d}, error {red.error:.2e}, "
              f"subspace angle {pods[-1]['largest_subspace_angle_rad']:.1e} rad ({seconds:.1f} s with its checks)")
    for r in (20, 40, 80, 160):
        red = reduce_foreign(model, "modal", band, "mu", (0.0, 1.0), modes=r)
        modals.append({"modes": r, "error": red.error})
        print(f"modal, {r} modes: error {red.error:.2e}")
    pod = reduce_foreign(model, "pod", band, "mu", (0.0, 1.0), snapshots=5)
    at = model.values(mu=0.37)
    full_roots, t_full = _timed(quadratic_roots, model, at, band)
    red_roots, t_red = _timed(quadratic_roots, pod.model, at)
    err = eigenvalue_error(full_roots.eigenvalues, red_roots.eigenvalues)
    print(f"one solve at mu = 0.37: full {t_full:.3f} s, POD-reduced ({pod.basis.shape[1]} DOFs) {t_red:.4f} s "
          f"({t_full / t_red:.0f} x), eigenvalue error {err:.1e}")
    values = np.linspace(0.0, 1.0, args.points)
    full, t_sweep_full = _timed(sweep_quadratic, model, "mu", values, band)
    reduced, t_sweep_red = _timed(sweep_quadratic, pod.model, "mu", values, band)
    diff = max((abs(a.value - b.value) for a, b in zip(full.crossings, reduced.crossings)), default=0.0)
    same = [a.kind for a in full.crossings] == [b.kind for b in reduced.crossings]
    print(f"sweep of {args.points} values: full {t_sweep_full:.1f} s, reduced {t_sweep_red:.1f} s; "
          f"{len(full.crossings)} crossings, the same kinds: {same}, largest difference in mu {diff:.1e}")
    for c in full.crossings:
        print(f"    {c.kind} at mu = {c.value:.8f}, {c.frequency_hz:.2f} Hz")
    path = Path(__file__).resolve().parent / "results" / f"foreign_reduction_{args.n}_{args.band.replace(':', '-')}.json"
    write_result(path, {
        "dofs": model.n, "band_hz": list(band), "pod": pods, "modal": modals,
        "solve_at_new_value": {"mu": 0.37, "full_s": t_full, "reduced_s": t_red, "eigenvalue_error": err,
                               "dimension": int(pod.basis.shape[1])},
        "sweep": {"points": args.points, "full_s": t_sweep_full, "reduced_s": t_sweep_red, "same_kinds": same,
                  "largest_difference": diff,
                  "crossings": [{"kind": c.kind, "mu": c.value, "frequency_hz": c.frequency_hz} for c in full.crossings]},
    })
    print(f"wrote {path}")


if __name__ == "__main__":
    main()

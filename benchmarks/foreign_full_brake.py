"""brakefe's own nominal whole brake as a foreign model: every eigenvalue in 0-5 kHz by the sparse
solver, and a POD-reduced model at a new friction value against the full solve (issue 25).

Run:  python benchmarks/foreign_full_brake.py [--model DIR/model.toml] [--mu 0.3] [--band 0:5000]
                                              [--pod-band 2000:3500] [--snapshots 4] [--new-mu 0.3]

Without ``--model`` it first writes the nominal case's matrices with ``brakefe assemble``
(``geometry/huang2006.toml``, 343,752 free DOFs; the cache serves the meshes) to
``benchmarks/results/assembled_nominal``. Then:

1. the full model's eigenvalues in ``--band`` at ``--mu`` (the shift-invert walk, each shift's
   complex LU by PARDISO): their number, the growing ones, the largest residual, the coverage
   and the time;
2. a POD basis of the eigenvectors in ``--pod-band`` at ``--snapshots`` values of mu evenly over
   0-0.5, and at ``--new-mu`` (not a snapshot) the full solve of that band against the reduced
   model's: times, their ratio, the eigenvalue error (max_i min_j |lambda_i - lambda^r_j| /
   max_i |lambda_i|) and the largest subspace angle.

``--skip-pod`` stops after the first (e.g. ``--band 0:2100 --skip-pod``: another walk of the low band,
whose shifts differ from the 0-5 kHz walk's, to compare the neutral roots' real parts). Prints,
and writes ``benchmarks/results/foreign_full_brake.json``. Peak memory is the largest
shift's LU (7.8 GB at 2500 Hz).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import time
from pathlib import Path

import numpy as np

from brakefe.analysis.quadratic import quadratic_roots
from brakefe.analysis.quadratic_sweep import check_reduction, reduce_foreign
from brakefe.fom.foreign import load_foreign_model
from result_file import write_result

RESULTS = Path(__file__).parent / "results"


def _band(text: str) -> tuple[float, float]:
    low, high = (float(v) for v in text.split(":"))
    return low, high


def _summary(roots, seconds: float) -> dict:
    grow = roots.unstable  # beyond round-off of a neutral root
    return {"eigenvalues": int(roots.eigenvalues.size), "growing": int(grow.sum()),
            "largest_neutral_real_part": float(np.abs(roots.eigenvalues.real[~grow] / np.abs(roots.eigenvalues[~grow]))
                                               .max(initial=0.0)),
            "growing_hz": [round(float(f), 2) for f in roots.frequencies_hz[grow]],
            "growth_rates": [float(v) for v in roots.eigenvalues.real[grow]],
            "largest_residual": float(roots.residuals.max(initial=0.0)), "coverage_per_s": roots.coverage,
            "seconds": seconds}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--model", type=Path, default=None, help="model.toml written by brakefe assemble")
    parser.add_argument("--mu", type=float, default=0.3, help="friction of the full solve")
    parser.add_argument("--band", type=_band, default=(0.0, 5000.0), help="band of the full solve [Hz]")
    parser.add_argument("--pod-band", type=_band, default=(2000.0, 3500.0), help="band of the POD [Hz]")
    parser.add_argument("--snapshots", type=int, default=4, help="POD snapshots over mu = 0-0.5")
    parser.add_argument("--new-mu", type=float, default=0.3, help="friction of the POD check (not a snapshot)")
    parser.add_argument("--skip-full", action="store_true", help="only the POD part")
    parser.add_argument("--skip-pod", action="store_true", help="only the full solve")
    args = parser.parse_args()
    if args.model is None:
        from brakefe.cli import main as cli

        folder = RESULTS / "assembled_nominal"
        if not (folder / "model.toml").is_file():
            assert cli(["assemble", str(Path(__file__).parents[1] / "geometry" / "huang2006.toml"),
                        "--out", str(folder)]) == 0
        args.model = folder / "model.toml"
    model = load_foreign_model(args.model)
    machine = f"{platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}"
    print(f"{machine}; {args.model}: {model.n} DOFs", flush=True)
    record = {"model": str(args.model), "dofs": model.n}
    if not args.skip_full:
        t0 = time.perf_counter()
        full = quadratic_roots(model, model.values(mu=args.mu), args.band)
        record["full"] = {"mu": args.mu, "band_hz": list(args.band), **_summary(full, time.perf_counter() - t0)}
        print(f"full, mu = {args.mu:g}, {args.band[0]:g}-{args.band[1]:g} Hz: {json.dumps(record['full'])}", flush=True)
    if args.skip_pod:
        write_result(RESULTS / "foreign_full_brake.json", record)
        return
    t0 = time.perf_counter()
    new = model.values(mu=args.new_mu)
    red = reduce_foreign(model, "pod", args.pod_band, "mu", (0.0, 0.5), snapshots=args.snapshots, checks=[])
    built = time.perf_counter() - t0
    t0 = time.perf_counter()
    full_new = quadratic_roots(model, new, args.pod_band)
    full_seconds = time.perf_counter() - t0
    t0 = time.perf_counter()
    reduced_new = quadratic_roots(red.model, new, args.pod_band)
    reduced_seconds = time.perf_counter() - t0
    check = check_reduction(model, red.basis, red.model, new, args.pod_band, full=full_new)
    record["pod"] = {"band_hz": list(args.pod_band), "snapshots": list(red.snapshot_values),
                     "dimension": int(red.basis.shape[1]), "build_seconds": built, "new_mu": args.new_mu,
                     "full": _summary(full_new, full_seconds), "reduced": _summary(reduced_new, reduced_seconds),
                     "speedup": full_seconds / reduced_seconds, "eigenvalue_error": check.eigenvalue_error,
                     "subspace_angle_rad": check.subspace_angle}
    print(f"POD: {json.dumps(record['pod'])}", flush=True)
    write_result(RESULTS / "foreign_full_brake.json", record)


if __name__ == "__main__":
    main()

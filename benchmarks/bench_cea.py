"""Speed of the complex eigenvalue analysis and the stiffness sweeps on the nominal model.

Run:  python benchmarks/bench_cea.py [--mu-points 1000] [--k-points 200]

Targets (issue "parameter studies", 2-core machine): a 1000-point mu sweep with tracking under
5 s; a 200-point lining-stiffness sweep with mu_cr,min at every point under 60 s. Prints the
time of each and the split of one tracked friction step (eigen-solve versus tracking).
"""

from __future__ import annotations

import argparse
import os
import platform
import time

import numpy as np
from threadpoolctl import threadpool_limits

from brakefe.analysis.stability import _track, eigen, stability_analysis, static_order
from brakefe.analysis.sweeps import stiffness_sweep
from brakefe.params import Case
from brakefe.rom.reductors.component_modes import component_reduction
from brakefe.rom.symmetry import half_turn_blocks


def _per_step(model, repeats: int = 200) -> tuple[float, float]:
    s0, v0 = static_order(model)
    k = model.stiffness(0.3)
    with threadpool_limits(limits=1, user_api="blas"):
        t = time.perf_counter()
        for _ in range(repeats):
            s, v = eigen(k)
        t_eig = (time.perf_counter() - t) / repeats
        t = time.perf_counter()
        for _ in range(repeats):
            _track(s0, v0, s, v, np.abs(s0).max())
        t_track = (time.perf_counter() - t) / repeats
    return t_eig, t_track


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--mu-points", type=int, default=1000)
    parser.add_argument("--k-points", type=int, default=200)
    args = parser.parse_args()
    case = Case()
    model = component_reduction(case).model
    print(f"machine: {platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}")
    blocks = half_turn_blocks(model)
    print(f"model: N = {model.n}; half-turn blocks: "
          + (", ".join(f"{b.name} {b.model.n}" for b in blocks) if blocks else "none"))
    for name, m in [("whole", model)] + [(b.name, b.model) for b in blocks or ()]:
        t_eig, t_track = _per_step(m)
        print(f"  one friction step, {name} ({m.n} x {m.n}): eig {t_eig * 1e3:.2f} ms, "
              f"tracking {t_track * 1e3:.2f} ms")
    mu = np.linspace(case.analysis.mu_min, case.analysis.mu_max, args.mu_points)
    for workers in (1, None):
        t = time.perf_counter()
        res = stability_analysis(model, mu, workers=workers)
        print(f"mu sweep, {args.mu_points} points, workers={workers or os.cpu_count()}: "
              f"{time.perf_counter() - t:.2f} s (target 5 s), {len(res.instabilities)} pairs")
    ks = np.linspace(case.analysis.k_sweep_min, case.analysis.k_sweep_max, args.k_points)
    mu_k = np.linspace(case.analysis.mu_min, case.analysis.mu_max, case.analysis.sweep_mu_steps)
    t = time.perf_counter()
    sweep = stiffness_sweep(model, "lining_stiffness", ks, mu_k)
    print(f"k sweep, {args.k_points} points x {mu_k.size} mu, mu_cr,min at each: "
          f"{time.perf_counter() - t:.1f} s (target 60 s); mu_cr,min over k "
          f"{np.nanmin(sweep.mu_cr_min):.4f} .. {np.nanmax(sweep.mu_cr_min):.4f}")


if __name__ == "__main__":
    main()

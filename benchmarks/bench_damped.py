"""Speed of the damped complex eigenvalue analysis against the undamped one on the same model.

Run:  python benchmarks/bench_damped.py [--mu-points 1000]
                                        [--basis whole_brake|paper]

The model is the nominal brake on the whole brake's 200 coupled modes (the default) or on the
paper's component basis (50 + 2 x 50 modes), from the cache, with 1 % modal damping on drum and
shoes, a falling friction law and the steady lining pressure of 0.5 MPa at 10 m/s sliding speed. Issue "damping" asks the 1000-point damped
sweep to take at most 4 x the undamped sweep of the same model. Prints both times, their ratio,
the cost of one companion eigen-solve (2N) against one undamped solve (N), and mu_cr,min of both.
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import platform
import time

import numpy as np
import scipy.linalg as sla
from threadpoolctl import threadpool_limits

from brakefe.analysis.damped import damped_roots, damped_stability
from brakefe.analysis.stability import stability_analysis
from brakefe.params import Case, with_overrides
from brakefe.study.stage import model_stage


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--mu-points", type=int, default=1000)
    parser.add_argument("--basis", choices=("whole_brake", "paper"), default="whole_brake")
    args = parser.parse_args()
    basis = {"whole_brake": ["analysis.basis=whole_brake"],
             "paper": ["analysis.basis=paper", "analysis.full_order_modes=0"]}[args.basis]
    case = with_overrides(Case(), [*basis, "damping.drum_modal_ratio=0.01", "damping.shoe_modal_ratio=0.01",
                                   "damping.friction_slope_per_mu=-0.005", "damping.lining_pressure=5e5",
                                   "damping.sliding_speed=10"])
    model = model_stage(case).model
    undamped = dataclasses.replace(model, damping=None)
    mu = np.linspace(0, 0.5, args.mu_points)
    print(f"{platform.machine()}, {os.cpu_count()} cores; {args.basis}, N = {model.n}; {mu.size} friction values")
    with threadpool_limits(limits=1, user_api="blas"):
        k = model.stiffness(0.3)
        t = time.perf_counter()
        for _ in range(20):
            sla.eigvals(k)
        t_n = (time.perf_counter() - t) / 20
        t = time.perf_counter()
        for _ in range(20):
            damped_roots(model, 0.3)
        t_2n = (time.perf_counter() - t) / 20
    print(f"one eigen-solve: undamped (N) {t_n * 1e3:.1f} ms, damped companion (2N) {t_2n * 1e3:.1f} ms")
    t = time.perf_counter()
    ref = stability_analysis(undamped, mu)
    t_u = time.perf_counter() - t
    t = time.perf_counter()
    res = damped_stability(model, mu)
    t_d = time.perf_counter() - t
    print(f"undamped sweep {t_u:.1f} s (mu_cr,min {ref.mu_cr_min:.4f}, {len(ref.instabilities)} intervals); "
          f"damped sweep {t_d:.1f} s (mu_cr,min {res.mu_cr_min:.4f}, {len(res.instabilities)} intervals); "
          f"ratio {t_d / t_u:.1f} (target <= 4)")


if __name__ == "__main__":
    main()

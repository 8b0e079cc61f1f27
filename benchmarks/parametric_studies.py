"""Speed and accuracy of the parametric basis (:mod:`brakefe.analysis.verified`) on the default
model, against an exact re-solve at every point (not only the checked ones).

Run:  python benchmarks/parametric_studies.py sweep [--coarse]     # the paper's Fig. 9: k 0.8-1.3, 26 points
      python benchmarks/parametric_studies.py map [--coarse] [--k 11] [--kh 13]  # k x k_h map

For every point: mu_cr,min on the nominal coupled modes (what the studies used before), on the
parametric basis, and on the point's own coupled modes (exact); the relative differences; the
cost per point of each. The nominal case by default (the whole-brake reference from the cache, built
once in ~110-210 s); ``--coarse``: drum 0.03 m, shoe 0.02 m, 40 x 8 contact grid, 120 modes.
Results as JSON in ``benchmarks/results/``.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import time
from pathlib import Path

import numpy as np

from brakefe.analysis.sweeps import map_points, stability_map, stiffness_sweep
from brakefe.analysis.verified import study_models
from brakefe.model_stage import model_stage
from brakefe.params import Case, with_overrides
from brakefe.trust import GAP_RULE

COARSE = ["mesh.drum_size=0.03", "mesh.shoe_size=0.02", "contact.n_theta=40", "contact.n_z=8",
          "analysis.full_order_modes=120"]


def _rel(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """|a / b - 1|, 0 where both are stable (NaN), inf where one only is."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    out = np.where(np.isnan(a) & np.isnan(b), 0.0, np.abs(a / b - 1))
    return np.where(np.isnan(a) ^ np.isnan(b), np.inf, out)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("study", choices=("sweep", "map"))
    parser.add_argument("--coarse", action="store_true")
    parser.add_argument("--k", type=int, default=11, help="map: k values (0.8-1.3)")
    parser.add_argument("--kh", type=int, default=13, help="map: k_h values (0-3e6 N/m)")
    args = parser.parse_args()
    case = with_overrides(Case(), COARSE) if args.coarse else Case()
    a = case.analysis
    st = model_stage(case)
    mu = np.linspace(a.mu_min, a.mu_max, a.sweep_mu_steps)
    rule = {"f_max": st.band_hz[1], "min_gap": GAP_RULE}
    if args.study == "sweep":
        values = np.linspace(0.8, 1.3, 26)
        points = [{"k": float(v)} for v in values]

        def analyse(models=None):
            s = stiffness_sweep(None if models else st.model, "lining_stiffness", values, mu, models=models, **rule)
            return s.mu_cr_min
    else:
        k, k_h = np.linspace(0.8, 1.3, args.k), np.linspace(0.0, 3e6, args.kh)
        points = map_points(k, k_h)
        values = np.array([[p["k"], p["k_h"]] for p in points])

        def analyse(models=None):
            m = stability_map(None if models else st.model, k, k_h, mu, models=models, **rule)
            return m.mu_cr_min.ravel()
    t0 = time.perf_counter()
    nominal = analyse()
    t_nominal = time.perf_counter() - t0
    t0 = time.perf_counter()
    par_study = study_models(case, points, mu=mu, st=st, **rule)
    t_basis = time.perf_counter() - t0
    t0 = time.perf_counter()
    parametric = analyse(par_study.models)
    t_par = time.perf_counter() - t0
    t0 = time.perf_counter()
    ex_study = study_models(case, points, mu=mu, st=st, exact=True, **rule)
    t_exact_models = time.perf_counter() - t0
    exact = analyse(ex_study.models)
    t_exact = time.perf_counter() - t0
    e_par, e_nom = _rel(parametric, exact), _rel(nominal, exact)
    n = len(points)
    out = {
        "machine": f"{platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}",
        "case": "coarse" if args.coarse else "nominal", "study": args.study, "points": n,
        "basis": {k: v for k, v in par_study.basis.items() if k not in ("checks", "final_checks")},
        "checks": [{"point": c["point"], "round": c["round"], "difference": c["max_mu_cr_relative_difference"]}
                   for c in par_study.basis["checks"]],
        "max_relative_difference": {"parametric": float(e_par.max()), "nominal_basis": float(e_nom.max())},
        "points_within_1e-3": int((e_par <= 1e-3).sum()),
        "seconds": {"nominal_basis": t_nominal, "parametric_basis_and_checks": t_basis,
                    "parametric_points": t_par, "exact_all": t_exact, "exact_models": t_exact_models},
        "seconds_per_point": {"parametric": (t_basis + t_par) / n, "exact": t_exact / n},
        "rows": [{"point": p, "mu_cr_min": {"nominal_basis": None if np.isnan(x) else float(x),
                                             "parametric": None if np.isnan(y) else float(y),
                                             "exact": None if np.isnan(z) else float(z)},
                  "difference": {"parametric": float(dp), "nominal_basis": float(dn)}}
                 for p, x, y, z, dp, dn in zip(points, nominal, parametric, exact, e_par, e_nom)],
    }
    folder = Path(__file__).parent / "results"
    folder.mkdir(exist_ok=True)
    path = folder / f"parametric_{args.study}_{out['case']}.json"
    path.write_text(json.dumps(out, indent=2) + "\n")
    for r in out["rows"]:
        m = r["mu_cr_min"]
        print(r["point"], m, f"par {r['difference']['parametric']:.2e} nominal {r['difference']['nominal_basis']:.2e}")
    print(json.dumps({k: out[k] for k in ("max_relative_difference", "points_within_1e-3", "seconds",
                                          "seconds_per_point")}, indent=2))
    print(f"basis: {par_study.basis['statement']}")
    print(f"wrote {path}")


if __name__ == "__main__":
    main()

"""``brakefe map``: mu_cr,min over the lining stiffness x the hydraulic stiffness."""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from brakefe.cli.arguments import (
    basis_argument,
    basis_line,
    case_arguments,
    exact_argument,
    folder,
    resolve_case,
    study_stage,
    value_range,
)
from brakefe.params import CaseError


def main(args: argparse.Namespace) -> int:
    from brakefe.analysis.sweeps import map_points, stability_map
    from brakefe.atomic import atomic_write_text
    from brakefe.output.plot import plot_stability_map
    from brakefe.output.tables import map_record, write_map_csv
    from brakefe.study.evaluation import study_grid
    from brakefe.study.trust import study_rule
    from brakefe.study.verified import study_models

    case = resolve_case(args)
    if args.k.min() <= 0:
        raise CaseError("--k: lining stiffness scale k must be > 0")
    case, st = study_stage(case, args.basis)
    model, rule, grid, a = st.model, study_rule(st), study_grid(case), case.analysis
    start = time.perf_counter()
    study = study_models(case, map_points(args.k, args.k_h), mu=grid, exact=args.exact, verify=args.verify, st=st,
                         **rule)
    smap = stability_map(None, args.k, args.k_h, grid, models=study.models, **rule)
    elapsed = time.perf_counter() - start
    with folder(args) as out:
        write_map_csv(smap, out / "stability_map.csv")
        data = map_record(smap, study.basis, (a.mu_min, a.mu_max))
        atomic_write_text(out / "stability_map.json", json.dumps(data, indent=2) + "\n")
        plot_stability_map(smap, out / "stability_map.png", nominal=(model.k_h, model.k))
        ms = data["most_stable"]
        print(f"{smap.mu_cr_min.size} points in {elapsed:.1f} s; mu_cr,min from "
              f"{np.nanmin(smap.mu_cr_min) if np.isfinite(smap.mu_cr_min).any() else float('nan'):.4f}; most stable: "
              f"k = {ms['k']:g}, k_h = {ms['k_h']:g} N/m "
              + ("(stable over the mu range)" if ms["mu_cr_min"] is None else f"(mu_cr,min = {ms['mu_cr_min']:.4f})"))
        print(basis_line(study.basis))
    print(f"wrote {args.out}/stability_map.csv, .json, .png")
    return 0


def add_parser(sub) -> None:
    """Add the command to the subparsers ``sub``."""
    smap = sub.add_parser("map", help="two-parameter stability map: mu_cr,min over k x k_h")
    case_arguments(smap)
    smap.add_argument("--k", type=value_range("0.8:1.3:11", 0.0), required=True,
                      help="lining stiffness scales START:STOP:N (k of Eq. 12)")
    smap.add_argument("--k-h", type=value_range("0:3e6:13", 0.0), required=True,
                      help="hydraulic stiffnesses START:STOP:N [N/m]")
    smap.add_argument("--out", type=Path, default=Path("map"), help="output folder (default: map)")
    basis_argument(smap)
    exact_argument(smap)
    smap.set_defaults(run=main)

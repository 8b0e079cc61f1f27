"""``brakefe run``: the whole pipeline, and its verdict on the console."""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from brakefe.cli.arguments import case_arguments, resolve_case
from brakefe.wording import stators


def main(args: argparse.Namespace) -> int:
    from brakefe.output.tables import end_text, modes_text, onset_text
    from brakefe.study.pipeline import run

    case = resolve_case(args)
    start = time.perf_counter()
    summary = run(case, args.out, full_output=args.full_output, verify_map=args.verify_map)
    rows, top = summary["instabilities"], summary["headline"]
    lo, hi = summary["trust"]["band_hz"]
    print(f"model: {summary['trust']['model']}; trusted band {lo:.0f}-{hi:.0f} Hz")
    print(f"{len(rows)} interval(s) of flutter for mu <= {case.analysis.mu_max:g}; " + (
        "no converged instability in the trusted band" if top is None else
        f"mu_cr,min = {onset_text(top, 4)} ({modes_text(top['modes'])}, "
        f"{top['frequency_hz']:.0f} Hz, {stators(case.brake.kind)} {top['phases'][0]}, converged)"))
    plain = summary["without_damping"]
    if plain is not None:
        base = plain["headline"]
        print("without damping (checked alike): " + ("no converged instability" if base is None else
              f"mu_cr,min = {onset_text(base, 4)} ({modes_text(base['modes'])}, "
              f"{base['frequency_hz']:.0f} Hz)"))
    for r in rows:
        flag = "" if r["converged"] else (
            "  (outside the trusted band)" if not r["checks"]["in_trust_band"] else "  (not converged)")
        print(f"  {modes_text(r['modes']):<11} mu_cr = {onset_text(r, 4):>7} "
              f"to {end_text(r, 4):>7}  "
              f"{r['frequency_hz']:7.1f} Hz  {'compatible' if r['compatible'] else 'incompatible'}{flag}")
    print(f"wrote {args.out}/ (summary.json, report.html, ...) in {time.perf_counter() - start:.1f} s")
    return 0


def add_parser(sub) -> None:
    """Add the command to the subparsers ``sub``."""
    run = sub.add_parser("run", help="the whole pipeline: meshes, modes, reduced model, CEA, report")
    case_arguments(run)
    run.add_argument("--out", type=Path, default=Path("results"),
                     help="results folder (default: results), replaced as a whole when the run ends")
    run.add_argument("--full-output", action="store_true",
                     help="also write the component modes (paper basis) and the squeal modes of every "
                          "instability in the trust band, in float64 (default: the converged ones, float32)")
    run.add_argument("--verify-map", action="store_true",
                     help="check the lining-stiffness map's estimated error against exact re-solves of the "
                          "whole brake at the ends and the middle of its range (each a whole-brake eigen-solve)")
    run.set_defaults(run=main)

"""``brakefe uq``: a robustness study on Dask."""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from brakefe.cli.arguments import (basis_line, case_arguments, exact_argument, interval, positive_float, positive_int,
                                   resolve_case)
from brakefe.params import CaseError, check_read


def _foreign(args: argparse.Namespace) -> int:
    """``brakefe uq MODEL.toml``: a robustness study of a model from another FE code."""
    from brakefe.uq.distributions import parse_parameter_vary
    from brakefe.uq.foreign import ForeignStudy, run_foreign_study

    if args.overrides or args.exact or args.verify:
        raise CaseError("--set, --exact and --verify are for a case file; a model file's study varies its parameters "
                        "(--vary)")
    if args.band is None:
        raise CaseError("--band F0:F1: a model file's study judges the eigenvalues in a frequency band [Hz]")
    study = ForeignStudy(args.case, tuple(parse_parameter_vary(v) for v in args.vary), args.samples, args.seed,
                         args.band, args.method, args.reduce, args.snapshots, args.pod_tol)
    return _run(args, lambda: run_foreign_study(study, args.out, workers=args.workers, scheduler=args.scheduler,
                                                resume=args.resume),
                lambda s: f"model of the samples: {s['study_basis']['statement']}")


def _run(args: argparse.Namespace, study, basis) -> int:
    """Run ``study()`` and print what it found (``basis(summary)``: the line on the samples'
    model); exit 1 if it stopped (not the input's fault: the reason in one line) or, with
    --strict, if a sample failed or was invalid."""
    from brakefe.uq.study import StudyStopped

    start = time.perf_counter()
    try:
        s = study()
    except StudyStopped as exc:
        print(f"brakefe: error: {exc}", file=sys.stderr)
        return 1
    p, (lo, hi) = s["probability_unstable"], s["probability_unstable_95ci"]
    reused = f"{s['reused']} reused, " if "reused" in s else ""
    print(f"{s['n_samples']} samples ({reused}{s['n_invalid']} invalid, {s['n_failed']} failed): " + (
        "none evaluated" if p is None else f"P(unstable) = {p:.3f} (95 % interval {lo:.3f}-{hi:.3f})")
        + (f"; most influential {s['most_influential_field']}" if s["most_influential_field"] else ""))
    print(basis(s))
    print(f"wrote {args.out}/ (samples.csv, uq.json, uq.html, figures) in {time.perf_counter() - start:.1f} s")
    return 1 if args.strict and s["n_failed"] + s["n_invalid"] else 0


def main(args: argparse.Namespace) -> int:
    from brakefe.fom.foreign import is_model_file
    from brakefe.uq.distributions import parse_vary
    from brakefe.uq.study import Study, run_study

    if args.case is not None and is_model_file(args.case):
        return _foreign(args)
    if args.band is not None or args.reduce != "full":
        raise CaseError("--band and --reduce are for a model file (brakefe uq MODEL.toml); a case's study judges "
                        "its converged instabilities as brakefe run does")
    args.vary = [parse_vary(v) for v in args.vary]
    case = resolve_case(args)
    fields = [d.field for d in args.vary]
    if len(set(fields)) != len(fields):
        raise CaseError(f"--vary: each field once, got {fields}")
    for field in fields:
        check_read(case, field, "--vary")
    study = Study(case, tuple(args.vary), args.samples, args.seed, args.method, args.exact, args.verify)
    return _run(args, lambda: run_study(study, args.out, workers=args.workers, scheduler=args.scheduler,
                                        resume=args.resume), lambda s: basis_line(s["study_basis"]))


def add_parser(sub) -> None:
    """Add the command to the subparsers ``sub``."""
    uq = sub.add_parser("uq", help="robustness study: probability of squeal under scatter, on Dask (of a case, "
                                   "or of a model file from another FE code)")
    case_arguments(uq)
    uq.add_argument("--vary", dest="vary", action="append", required=True, metavar="SECTION.KEY=DIST | NAME=DIST",
                    help="a varied real-valued case field (a model file: one of its parameters): DIST = "
                         "uniform:LOW:HIGH, normal:MEAN:SD or lognormal:MEDIAN:SIGMA_LN (repeat for several)")
    uq.add_argument("--samples", type=positive_int, required=True, help="number of samples N")
    uq.add_argument("--seed", type=int, default=0, help="seed of the sample sequence (default 0)")
    uq.add_argument("--method", choices=("mc", "lhs"), default="mc",
                    help="mc (extends with --resume) or lhs (Latin hypercube of all N)")
    where = uq.add_mutually_exclusive_group()
    where.add_argument("--workers", type=positive_int, default=None,
                       help="processes of the local Dask cluster (default: one per core)")
    where.add_argument("--scheduler", default=None, metavar="ADDRESS",
                       help="an existing Dask cluster, e.g. tcp://HOST:8786")
    uq.add_argument("--resume", action="store_true",
                    help="reuse the finished and the invalid samples in --out; retry the failed ones")
    uq.add_argument("--strict", action="store_true",
                    help="exit code 1 if any sample failed or was invalid")
    uq.add_argument("--band", type=interval, default=None, metavar="F0:F1",
                    help="a model file: the frequency band [Hz] whose eigenvalues judge a sample (required)")
    uq.add_argument("--reduce", choices=("full", "pod"), default="full",
                    help="a model file: every sample on the full model, or on a POD of its eigenvectors at "
                         "--snapshots points (two samples also solved in full: the error is stated)")
    uq.add_argument("--snapshots", type=positive_int, default=6, help="pod: full solves of the basis (default 6)")
    uq.add_argument("--pod-tol", type=positive_float, default=1e-10,
                    help="pod: relative singular value kept (default 1e-10)")
    uq.add_argument("--out", type=Path, default=Path("uq"), help="study folder (default: uq)")
    exact_argument(uq)
    uq.set_defaults(run=main)

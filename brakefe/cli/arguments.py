"""What every command parses: the case and its overrides, ranges and lists of values, the
results folder, the basis of a study. Parsing only: each value's physical bounds are checked
where it is used."""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from brakefe import __version__
from brakefe.fe.components import case_components, check_mesh_sizes
from brakefe.atomic import check_results_folder, results_folder
from brakefe.params import Case, CaseError, load_case, with_overrides

#: --basis spellings -> analysis.basis
BASES = {"whole-brake": "whole_brake", "component": "paper", "paper": "paper"}


def case_arguments(parser: argparse.ArgumentParser) -> None:
    """The case file (TOML, optional) and its ``--set SECTION.KEY=VALUE`` overrides."""
    parser.add_argument(
        "case", nargs="?", type=Path, default=None,
        help="case file (TOML); default: the paper's nominal case",
    )
    parser.add_argument(
        "--set", dest="overrides", action="append", default=[], metavar="SECTION.KEY=VALUE",
        help="override a case field, e.g. --set mesh.drum_size=0.012 (repeatable)",
    )


def basis_argument(parser: argparse.ArgumentParser) -> None:
    """``--basis``: the model a study runs on."""
    parser.add_argument(
        "--basis", choices=tuple(BASES), default=None,
        help="model to study (shorthand for --set analysis.basis=...): the whole FE brake on its "
             "coupled modes (the default, cached) or the paper's component-mode model",
    )


def exact_argument(parser: argparse.ArgumentParser) -> None:
    """``--exact``: every point of a study re-solved; ``--verify``: the parametric basis' estimate
    checked against exact re-solves."""
    parser.add_argument(
        "--exact", action="store_true",
        help="re-solve the coupled modes of the whole brake at every point (default: the parametric "
             "basis, its error at every point estimated from residuals and controlled)",
    )
    parser.add_argument(
        "--verify", action="store_true",
        help="on the parametric basis, also re-solve the ends and the middle of the ranges exactly "
             "and state the measured error beside the estimate (each re-solve costs a whole-brake "
             "eigen-solve)",
    )


def value_range(example: str, minimum: float | None = None):
    """A parser of START:STOP:N into an array (N >= 2, START < STOP, finite, >= ``minimum`` if
    given); ``example`` is shown in its error message."""
    bound = "" if minimum is None else f"{minimum:g} <= "

    def parse(text: str) -> np.ndarray:
        try:
            start, stop, count = text.split(":")
            values = np.linspace(float(start), float(stop), int(count))
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r}: expected START:STOP:N, e.g. {example}") from None
        if (values.size < 2 or not np.all(np.isfinite(values)) or values[0] >= values[-1]
                or (minimum is not None and values.min() < minimum)):
            raise argparse.ArgumentTypeError(f"{text!r}: need N >= 2 and {bound}START < STOP")
        return values

    return parse


def interval(text: str) -> tuple[float, float]:
    """``LOW:HIGH`` with 0 <= LOW < HIGH, finite."""
    try:
        low, high = (float(v) for v in text.split(":"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: expected LOW:HIGH, e.g. 0:3000") from None
    if not (np.isfinite(low) and np.isfinite(high) and 0 <= low < high):
        raise argparse.ArgumentTypeError(f"{text!r}: need finite 0 <= LOW < HIGH")
    return low, high


def mu_list(text: str) -> np.ndarray:
    """MU[,MU...] as an array of non-negative values."""
    try:
        values = np.array([float(v) for v in text.split(",")])
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: expected friction values MU[,MU...], e.g. 0.2,0.3") from None
    if values.size == 0 or not np.all(np.isfinite(values)) or values.min() < 0:
        raise argparse.ArgumentTypeError(f"{text!r}: friction values must be finite and >= 0")
    return values


def sizes(text: str) -> list[float]:
    """Comma-separated sizes [m] (or factors)."""
    try:
        return [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: expected comma-separated sizes in m") from None


def positive_float(text: str) -> float:
    """A finite number > 0."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: expected a number > 0") from None
    if not (np.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(f"{text!r}: expected a number > 0")
    return value


def positive_int(text: str) -> int:
    """A whole number >= 1."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: expected a whole number >= 1") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"{text!r}: expected a whole number >= 1")
    return value


def resolve_case(args: argparse.Namespace) -> Case:
    """The case of the command line, every field checked (mesh sizes included; imported meshes
    read and their friction surfaces fitted), and its ``--out`` checked, before any FE work."""
    from brakefe.fom.brake import interface_record

    case = Case() if args.case is None else load_case(args.case)
    case = with_overrides(case, args.overrides)
    chosen, present = getattr(args, "component", None), case_components(case)
    if chosen is not None and chosen not in present:
        raise CaseError(f"--component {chosen!r}: not a component of this {case.brake.kind} brake (brake.kind); "
                        f"its components: {', '.join(present)}")
    check_mesh_sizes(case)
    interface_record(case)  # imported meshes' friction faces read and checked
    if args.command != "mesh":
        check_results_folder(args.out, args.command)
    return case


def folder(args: argparse.Namespace):
    """The command's results folder, written all-or-nothing (:func:`brakefe.atomic.results_folder`)."""
    return results_folder(args.out, args.command, __version__)


def study_stage(case: Case, basis: str | None):
    """The case a study runs on (its ``--basis``) and its nominal model stage."""
    from brakefe.study.stage import model_stage

    if basis is not None:
        case = with_overrides(case, [f"analysis.basis={BASES[basis]}"])
    if case.analysis.basis == "paper":
        case = with_overrides(case, ["analysis.full_order_modes=0"])  # a study needs no reference
    return case, model_stage(case)


def basis_line(basis: dict) -> str:
    """One line on the basis of a study's models (:class:`brakefe.study.verified.StudyModels`)."""
    return f"basis ({basis['kind']}): {basis['statement']}"

"""``brakefe cea``: the complex eigenvalue analysis of a saved reduced model, or of a model from another FE code."""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np

from brakefe.cli.arguments import folder, interval, mu_list, positive_float, positive_int, value_range
from brakefe.atomic import check_results_folder
from brakefe.errors import BrakefeError


def _mu_list(text: str) -> np.ndarray:
    try:
        return mu_list(text)
    except argparse.ArgumentTypeError as exc:
        raise BrakefeError(f"--at {exc}") from None


def _assignments(text: str) -> dict[str, float]:
    """``NAME=VALUE[,NAME=VALUE...]`` as a dict (a foreign model's parameter values)."""
    out = {}
    for part in filter(None, (p.strip() for p in text.split(","))):
        name, eq, value = part.partition("=")
        try:
            out[name.strip()] = float(value)
        except ValueError:
            eq = ""
        if not eq or not name.strip() or not np.isfinite(out[name.strip()]):
            raise BrakefeError(f"--at {text!r}: expected NAME=VALUE[,NAME=VALUE...] with finite values, e.g. "
                               "omega=12.566")
    return out


def _sweep_range(text: str) -> tuple[str, np.ndarray]:
    """``NAME=START:STOP:N`` as the parameter's name and its values."""
    name, eq, spec = text.partition("=")
    try:
        values = value_range("0:1:2", None)(spec)
    except argparse.ArgumentTypeError:
        eq = ""
    if not eq or not name.strip():
        raise BrakefeError(f"--sweep {text!r}: expected NAME=START:STOP:N (N >= 2), e.g. omega=6.283:25.13:31")
    return name.strip(), values


def _foreign(args: argparse.Namespace) -> int:
    """``brakefe cea MODEL.toml``: the eigenvalues of a model from another FE code in a band, and
    with ``--sweep`` along one parameter (on the full model or a reduced one)."""
    from brakefe.analysis.quadratic import quadratic_roots
    from brakefe.fom.foreign import load_foreign_model
    from brakefe.output.tables import write_quadratic_roots_csv

    check_results_folder(args.out, args.command)
    model = load_foreign_model(args.model)
    sweep = _sweep_range(args.sweep) if args.sweep else None
    if sweep is None and args.reduce:
        raise BrakefeError("--reduce reduces the model for a sweep: give --sweep NAME=START:STOP:N")
    if sweep is not None:
        model.values(**{sweep[0]: 0.0})  # an unknown parameter is refused before any solve
    points = [model.values(**_assignments(a)) for a in (args.at or [""])]
    band = (0.0, math.inf) if args.band is None else args.band
    found = [quadratic_roots(model, v, band) for v in points]
    names = sorted(model.parameters)
    with folder(args) as tmp:
        write_quadratic_roots_csv(found, tmp / "complex_modes.csv")
        if sweep is not None:
            _write_sweep(model, sweep, band, args, tmp)
    for roots in found:
        unstable = roots.unstable
        at = ", ".join(f"{p} = {roots.values[p]:g}" for p in names)
        print(f"{at}: {roots.eigenvalues.size} eigenvalues in {band[0]:g}-{band[1]:g} Hz, {int(unstable.sum())} "
              f"unstable, largest residual {roots.residuals.max(initial=0.0):.1e}")
        for lam, f in zip(roots.eigenvalues[unstable], roots.frequencies_hz[unstable]):
            print(f"  unstable: {f:.2f} Hz, real part {lam.real:.4g} 1/s")
    print(f"wrote {args.out}/complex_modes.csv" + (", stability.json, stability.png, report.html" if sweep is not None else ""))
    return 0


def _write_sweep(model, sweep: tuple[str, np.ndarray], band: tuple[float, float], args: argparse.Namespace,
                 out: Path) -> None:
    """The sweep along the parameter, on the model reduced as ``--reduce`` asks: stability.json
    and stability.png in ``out``, and what it found printed."""
    from brakefe.analysis.quadratic_sweep import reduce_foreign, sweep_quadratic
    from brakefe.output.plot import plot_quadratic_sweep
    from brakefe.output.report import write_sweep_report
    from brakefe.output.tables import write_quadratic_sweep_json

    name, values = sweep
    reduced = None
    if args.reduce:
        reduced = reduce_foreign(model, args.reduce, band, name, (float(values[0]), float(values[-1])),
                                 snapshots=args.snapshots, modes=args.modes, tol=args.pod_tol)
        print(f"{args.reduce} basis: {reduced.basis.shape[1]} of {model.n} DOFs, eigenvalue error "
              f"{reduced.error:.2e} at {len(reduced.checks)} check values of {name} (against the full model)")
    result = sweep_quadratic(model if reduced is None else reduced.model, name, values, band)
    record = {"file": str(model.path), "dofs": model.n, "parameters": dict(model.parameters)}
    data = write_quadratic_sweep_json(result, reduced, record, out / "stability.json")
    plot_quadratic_sweep(result, out / "stability.png")
    write_sweep_report(data, out)
    for c in result.crossings:
        print(f"  {c.kind} of instability at {name} = {c.value:.10g}, {c.frequency_hz:.2f} Hz")
    if not result.crossings:
        print(f"  no onset or end of instability in {name} = {values[0]:g}..{values[-1]:g}")


def main(args: argparse.Namespace) -> int:
    if args.model.suffix.lower() == ".toml":
        return _foreign(args)
    from brakefe.analysis.damped import complex_modes
    from brakefe.analysis.stability import stability_analysis
    from brakefe.output.tables import (
        complex_modes_text,
        stability_text,
        write_complex_modes_csv,
        write_stability_csv,
        write_stability_json,
    )
    from brakefe.rom.model import load_model

    check_results_folder(args.out, args.command)
    at = None if args.at is None else np.concatenate([_mu_list(a) for a in args.at])
    model = load_model(args.model)  # with the shoe phases of its modes, and D, D1 if saved
    result = stability_analysis(model, args.mu, workers=None)  # the damped analysis for a damped model
    table = complex_modes(model, at) if at is not None else None
    with folder(args) as tmp:
        write_stability_json(result, tmp / "stability.json", model.phases)
        write_stability_csv(result, tmp / "stability.csv")
        if table is not None:
            write_complex_modes_csv(table, tmp / "complex_modes.csv")
    print(("damped model (D + mu D1): " if model.damped else "") + stability_text(result, model.phases), end="")
    if table is not None:
        print(complex_modes_text(table), end="")
    print(f"wrote {args.out}/stability.json, stability.csv" + (", complex_modes.csv" if table is not None else ""))
    return 0


def add_parser(sub) -> None:
    """Add the command to the subparsers ``sub``."""
    cea = sub.add_parser("cea", help="complex eigenvalue analysis of a reduced model .npz, or of a model from "
                                     "another FE code (a model file .toml)")
    cea.add_argument("model", type=Path, help="reduced model .npz (omega2, A, B, C[, labels, D, D1]), or a model "
                                              "file .toml naming mass, damping and stiffness matrices "
                                              "(brakefe.fom.foreign)")
    cea.add_argument("--mu", type=value_range("0:0.5:501", 0.0), default=value_range("0:0.5:501", 0.0)("0:0.5:501"),
                     help="friction range START:STOP:N (default 0:0.5:501)")
    cea.add_argument("--at", action="append", default=None, metavar="MU[,MU...] | NAME=VALUE[,...]",
                     help="a reduced model: also tabulate its unstable complex modes at these friction values "
                          "(frequency, real part, damping ratio: complex_modes.csv); a model file: the "
                          "parameter values to solve at (repeatable; default: its nominal values)")
    cea.add_argument("--band", type=interval, default=None, metavar="F0:F1",
                     help="a model file: the frequency band [Hz] of the eigenvalues tabulated (default: all)")
    cea.add_argument("--sweep", default=None, metavar="NAME=START:STOP:N",
                     help="a model file: track the eigenvalues in the band along this parameter, refine every "
                          "onset and end of instability (stability.json, stability.png)")
    cea.add_argument("--reduce", choices=("modal", "pod"), default=None,
                     help="with --sweep: on a reduced model, its error measured against full solves: modal "
                          "(real modes of M and the symmetric part of K) or pod (eigenvectors at --snapshots "
                          "values of the swept parameter)")
    cea.add_argument("--snapshots", type=positive_int, default=5, help="pod: snapshot values (default 5)")
    cea.add_argument("--modes", type=positive_int, default=50, help="modal: real modes (default 50)")
    cea.add_argument("--pod-tol", type=positive_float, default=1e-10,
                     help="pod: relative singular value kept (default 1e-10)")
    cea.add_argument("--out", type=Path, default=Path("cea"), help="output folder (default: cea)")
    cea.set_defaults(run=main)

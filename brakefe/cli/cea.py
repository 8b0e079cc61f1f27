"""``brakefe cea``: the complex eigenvalue analysis of a saved reduced model."""

from __future__ import annotations

import argparse
from pathlib import Path

from brakefe.cli.arguments import folder, mu_list, value_range
from brakefe.atomic import check_results_folder


def main(args: argparse.Namespace) -> int:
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
    model = load_model(args.model)  # with the shoe phases of its modes, and D, D1 if saved
    result = stability_analysis(model, args.mu, workers=None)  # the damped analysis for a damped model
    table = complex_modes(model, args.at) if args.at is not None else None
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
    cea = sub.add_parser("cea", help="complex eigenvalue analysis of a reduced model .npz")
    cea.add_argument("model", type=Path, help="reduced model .npz (omega2, A, B, C[, labels, D, D1])")
    cea.add_argument("--mu", type=value_range("0:0.5:501", 0.0), default=value_range("0:0.5:501", 0.0)("0:0.5:501"),
                     help="friction range START:STOP:N (default 0:0.5:501)")
    cea.add_argument("--at", type=mu_list, default=None, metavar="MU[,MU...]",
                     help="also tabulate the unstable complex modes at these friction values "
                          "(frequency, real part, damping ratio: complex_modes.csv)")
    cea.add_argument("--out", type=Path, default=Path("cea"), help="output folder (default: cea)")
    cea.set_defaults(run=main)

"""``brakefe convergence``: mesh convergence of a component's frequencies, or (``--coupled``) of the whole brake's instabilities."""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from brakefe.cli.arguments import case_arguments, folder, resolve_case, sizes
from brakefe.fe.components import COMPONENTS, check_mesh_sizes
from brakefe.fe.components import component as describe
from brakefe.params import Case, CaseError


def _coupled_convergence(args: argparse.Namespace, case: Case) -> int:
    import json

    from brakefe.atomic import atomic_write_text
    from brakefe.study.mesh_convergence import coupled_convergence

    study = coupled_convergence(case, args.sizes)
    out = args.out
    data = {"scales": study.scales.tolist(), "mesh_sizes": study.mesh_sizes, "n_dofs": study.n_dofs,
            "followed": study.followed, "levels": study.levels}
    with folder(args) as tmp:
        atomic_write_text(tmp / "coupled_convergence.csv", study.table())
        atomic_write_text(tmp / "coupled_convergence.json", json.dumps(data, indent=2) + "\n")
    print("levels: " + ", ".join(f"x {s:g} ({n} DOFs)" for s, n in zip(study.scales, study.n_dofs)))
    for row, (dmu, df) in zip(study.followed, study.largest_changes()):
        where = ("missing at some level" if dmu is None else
                 f"largest change mu_cr {dmu:.1%}, frequency {df:.2%}")
        values = ", ".join("-" if m is None else f"{m['mu_cr']:.4f} @ {m['frequency_hz']:.0f} Hz"
                           for m in row["levels"])
        print(f"  {row['modes'][0]}/{row['modes'][1]} ({row['phase']}): {values}; {where}")
    print(f"wrote {out / 'coupled_convergence.csv'}, {out / 'coupled_convergence.json'}")
    return 0


def main(args: argparse.Namespace) -> int:
    from brakefe.fe.modal_convergence import convergence_study
    from brakefe.atomic import atomic_write_text
    from brakefe.output.plot import plot_convergence

    case = resolve_case(args)
    if args.coupled == (args.component is not None):
        raise CaseError("convergence: give either --component drum|shoe or --coupled")
    if args.coupled:
        return _coupled_convergence(args, case)
    for size in args.sizes:  # every level refused before any work
        check_mesh_sizes(describe(args.component).sized(case, size))
    study = convergence_study(case, args.component, args.sizes)
    out = args.out
    with folder(args) as tmp:
        atomic_write_text(tmp / "convergence.csv", study.table())
        plot_convergence(study, tmp / "convergence.png")
    worst = np.nanmax(study.relative_change, axis=1)
    for h0, h1, w, n in zip(study.sizes[:-1], study.sizes[1:], worst, study.n_dofs[1:]):
        print(f"{h0 * 1e3:g} -> {h1 * 1e3:g} mm ({n} DOFs): largest relative change {w:.3e}")
    rate = study.observed_rate
    if np.any(np.isfinite(rate)):
        print(f"observed rate (median over modes): {np.nanmedian(rate):.2f}")
    print(f"wrote {out / 'convergence.csv'}, {out / 'convergence.png'}")
    return 0


def add_parser(sub) -> None:
    """Add the command to the subparsers ``sub``."""
    conv = sub.add_parser("convergence", help="mesh convergence of component frequencies, or "
                                              "(--coupled) of the whole brake's instabilities")
    case_arguments(conv)
    conv.add_argument("--component", choices=tuple(COMPONENTS), default=None)
    conv.add_argument("--coupled", action="store_true",
                      help="refine drum and shoe meshes together and follow every converged pair")
    conv.add_argument("--sizes", type=sizes, required=True,
                      help="comma-separated element sizes [m], coarse to fine, e.g. 0.02,0.014,0.01; "
                           "with --coupled: factors of the case's mesh sizes, e.g. 1,0.8")
    conv.add_argument("--out", type=Path, default=Path("convergence"),
                      help="output folder (default: convergence)")
    conv.set_defaults(run=main)

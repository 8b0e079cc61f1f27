"""``brakefe modes``: a component's modes (cached), written as modes.npz, mesh.msh, modes.vtu."""

from __future__ import annotations

import argparse
from pathlib import Path

from brakefe.cli.arguments import case_arguments, folder, resolve_case
from brakefe.fe.components import COMPONENTS


def main(args: argparse.Namespace) -> int:
    from brakefe.fe.gmsh_io import write_mesh
    from brakefe.fe.store import get_modes
    from brakefe.output.vtu import write_modes_npz, write_modes_vtu

    case = resolve_case(args)
    modes = get_modes(case, args.component)
    with folder(args) as tmp:
        write_modes_npz(modes, tmp / "modes.npz")
        write_mesh(modes.mesh, tmp / "mesh.msh")
        write_modes_vtu(modes, tmp / "modes.vtu")
    out = args.out
    f = modes.frequencies_hz
    print(f"{args.component}: {modes.n_modes} modes ({modes.n_rigid} rigid-body), "
          f"{f[modes.n_rigid]:.1f} - {f[-1]:.1f} Hz, mass {modes.mass:.4f} kg; wrote "
          f"{out / 'modes.npz'}, {out / 'mesh.msh'}, {out / 'modes.vtu'}")
    return 0


def add_parser(sub) -> None:
    """Add the command to the subparsers ``sub``."""
    modes = sub.add_parser("modes", help="component modes: modes.npz, mesh.msh, modes.vtu")
    case_arguments(modes)
    modes.add_argument("--component", choices=tuple(COMPONENTS), required=True)
    modes.add_argument("--out", type=Path, default=Path("modes"), help="output folder (default: modes)")
    modes.set_defaults(run=main)

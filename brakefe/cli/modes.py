"""``brakefe modes``: a component's modes (cached), written as modes.npz, mesh.msh, modes.vtu and
modes.csv (frequency of each; a rotor's with its nodal diameters and their share of the motion)."""

from __future__ import annotations

import argparse
from pathlib import Path

from brakefe.cli.arguments import case_arguments, folder, resolve_case
from brakefe.fe.components import COMPONENTS


def main(args: argparse.Namespace) -> int:
    from brakefe.atomic import atomic_write_text
    from brakefe.fe.gmsh_io import write_mesh
    from brakefe.fe.nodal_diameters import nodal_diameters
    from brakefe.fe.store import get_modes
    from brakefe.fom.brake import brake_assembly
    from brakefe.output.vtu import write_modes_npz, write_modes_vtu

    case = resolve_case(args)
    modes = get_modes(case, args.component)
    f = modes.frequencies_hz
    assembly = brake_assembly(case)
    rotor = any(p.component == args.component and p.name in assembly.rotors for p in assembly.parts)
    rows = ["mode,frequency_hz" + (",nodal_diameters,share" if rotor else "")]
    orders = []
    for i in range(modes.n_modes):
        row = f"{i + 1},{f[i]:.6f}"
        if rotor:
            k, share = nodal_diameters(modes.mesh.nodes, modes.displacement(i)) if i >= modes.n_rigid else (0, 1.0)
            orders.append(k)
            row += f",{k},{share:.4f}"
        rows.append(row)
    with folder(args) as tmp:
        write_modes_npz(modes, tmp / "modes.npz")
        write_mesh(modes.mesh, tmp / "mesh.msh")
        write_modes_vtu(modes, tmp / "modes.vtu")
        atomic_write_text(tmp / "modes.csv", "\n".join(rows) + "\n")
    out = args.out
    diameters = (f"; nodal diameters of modes {modes.n_rigid + 1}..: "
                 + " ".join(map(str, orders[modes.n_rigid:modes.n_rigid + 12])) + (" ..." if len(orders) > 12 else "")
                 if rotor else "")
    print(f"{args.component}: {modes.n_modes} modes ({modes.n_rigid} rigid-body), "
          f"{f[modes.n_rigid]:.1f} - {f[-1]:.1f} Hz, mass {modes.mass:.4f} kg{diameters}; wrote "
          f"{out / 'modes.npz'}, {out / 'mesh.msh'}, {out / 'modes.vtu'}, {out / 'modes.csv'}")
    return 0


def add_parser(sub) -> None:
    """Add the command to the subparsers ``sub``."""
    modes = sub.add_parser("modes", help="component modes: modes.npz, mesh.msh, modes.vtu, modes.csv (a rotor's "
                                         "with its nodal diameters)")
    case_arguments(modes)
    modes.add_argument("--component", choices=tuple(COMPONENTS), required=True)
    modes.add_argument("--out", type=Path, default=Path("modes"), help="output folder (default: modes)")
    modes.set_defaults(run=main)

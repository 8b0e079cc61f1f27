"""``brakefe mesh``: mesh one component and write it (.msh with its physical groups, or .vtu)."""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from brakefe.cli.arguments import case_arguments, resolve_case
from brakefe.fe.components import COMPONENTS
from brakefe.atomic import OutputError, unwritable_parent


def main(args: argparse.Namespace) -> int:
    from brakefe.fe.gmsh_io import write_mesh
    from brakefe.fe.mesh import mesh_component

    case = resolve_case(args)
    out = args.out or Path(f"{args.component}.msh")
    if out.suffix.lower() not in (".msh", ".vtu"):
        raise OutputError(f"--out {str(out)!r}: extension must be .msh or .vtu")
    if out.is_dir():
        raise OutputError(f"--out {str(out)!r}: is a folder; give a .msh or .vtu file")
    parent = unwritable_parent(out)
    if parent is not None:
        raise OutputError(f"--out {str(out)!r}: cannot write in {str(parent)!r} (permission denied)")
    start = time.perf_counter()
    mesh = mesh_component(case, args.component)
    write_mesh(mesh, out)
    groups = ", ".join(
        [f"{k} ({len(v)} tets)" for k, v in mesh.regions.items()]
        + [f"{k} ({len(v)} faces)" for k, v in mesh.surfaces.items()]
    )
    print(
        f"{args.component}: {mesh.n_nodes} nodes, {mesh.n_elements} tetra10 elements; "
        f"groups: {groups}; wrote {out} in {time.perf_counter() - start:.1f} s"
    )
    return 0


def add_parser(sub) -> None:
    """Add the command to the subparsers ``sub``."""
    mesh = sub.add_parser("mesh", help="mesh the drum or the shoe and write .msh or .vtu")
    case_arguments(mesh)
    mesh.add_argument("--component", choices=tuple(COMPONENTS), required=True)
    mesh.add_argument(
        "--out", type=Path, default=None,
        help="output file, .msh (gmsh 4.1 with physical groups) or .vtu; default COMPONENT.msh",
    )
    mesh.set_defaults(run=main)

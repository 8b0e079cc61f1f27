"""``brakefe assemble``: the whole brake's matrices K, B, M and its DOF map."""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from brakefe.cli.arguments import case_arguments, folder, resolve_case


def main(args: argparse.Namespace) -> int:
    from brakefe.fe.mesh import mesh_component
    from brakefe.fom.brake import brake_assembly
    from brakefe.fom.system import full_order_system
    from brakefe.output.matrices import write_assembly

    case = resolve_case(args)
    start = time.perf_counter()
    system = full_order_system(case, {c: mesh_component(case, c) for c in brake_assembly(case).components})
    with folder(args) as tmp:
        write_assembly(system, tmp)
    meshes = ", ".join(f"{c}.msh" for c in system.meshes)
    print(f"whole brake: {system.n_dofs} free DOFs; wrote {args.out}/K.npz, B.npz, M.npz, dofs.csv, "
          f"{meshes}, system.json in {time.perf_counter() - start:.1f} s")
    return 0


def add_parser(sub) -> None:
    """Add the command to the subparsers ``sub``."""
    assemble = sub.add_parser("assemble", help="the whole-brake matrices K, B, M (scipy .npz) and the DOF map")
    case_arguments(assemble)
    assemble.add_argument("--out", type=Path, default=Path("whole_brake"), help="output folder")
    assemble.set_defaults(run=main)

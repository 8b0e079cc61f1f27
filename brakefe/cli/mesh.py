"""``brakefe mesh``: mesh one component and write it (.msh with its physical groups, .vtu, or another
FE code's format -- Abaqus .inp, Nastran .bdf -- with its groups, as brakefe reads it back), or
write its built geometry as CAD (.step, .brep)."""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from brakefe.cli.arguments import case_arguments, resolve_case
from brakefe.fe.components import COMPONENTS
from brakefe.atomic import OutputError, unwritable_parent
from brakefe.params import UNITS, CaseError

#: The files it writes: meshes, and the built geometry as CAD.
SUFFIXES = (".msh", ".vtu", ".inp", ".bdf", ".step", ".brep")


def main(args: argparse.Namespace) -> int:
    from brakefe.fe.gmsh_io import write_mesh
    from brakefe.fe.mesh import mesh_component

    from brakefe.fe.imported import write_component_mesh

    case = resolve_case(args)
    out = args.out or Path(f"{args.component}.msh")
    if out.suffix.lower() not in SUFFIXES:
        raise OutputError(f"--out {str(out)!r}: extension must be one of {', '.join(SUFFIXES)}")
    if out.is_dir():
        raise OutputError(f"--out {str(out)!r}: is a folder; give a file ({', '.join(SUFFIXES)})")
    parent = unwritable_parent(out)
    if parent is not None:
        raise OutputError(f"--out {str(out)!r}: cannot write in {str(parent)!r} (permission denied)")
    start = time.perf_counter()
    if out.suffix.lower() in (".step", ".brep") and args.part:
        raise OutputError(f"--out {str(out)!r} with --part: a part in place is written as a mesh "
                          f"({', '.join(s for s in SUFFIXES if s not in ('.step', '.brep'))})")
    if out.suffix.lower() in (".step", ".brep"):  # the built geometry, to edit in a CAD program
        from brakefe.fe.builders import write_cad

        write_cad(case, args.component, out)
        unit = "a STEP states its unit" if out.suffix.lower() == ".step" else "in metres"
        print(f"{args.component}: wrote the built geometry to {out} ({unit}) in {time.perf_counter() - start:.1f} s")
        return 0
    if args.part:  # where the part sits in the brake (a shoe's file in place)
        from brakefe.fom.brake import brake_assembly, placed_mesh

        of = {p.name: p.component for p in brake_assembly(case).parts}.get(args.part)
        if of is not None and of != args.component:
            raise CaseError(f"--part {args.part!r}: a part of component {of!r}, not of --component {args.component!r}")
        mesh = placed_mesh(case, args.part)
    else:
        mesh = mesh_component(case, args.component)
    if args.element != "tetra10":  # the tetrahedra subdivided: bricks to try an imported-hexahedra workflow on
        from brakefe.fe.hexahedra import subdivide

        mesh = subdivide(mesh, args.element)
    if out.suffix.lower() in (".msh", ".vtu") and args.element == "tetra10":
        write_mesh(mesh, out)
    else:  # other codes' formats: the groups as sets (Abaqus) or property IDs (Nastran), in --units
        write_component_mesh(mesh, out, units=args.units)
    groups = ", ".join(
        [f"{k} ({len(v)} elements)" for k, v in mesh.regions.items()]
        + [f"{k} ({len(v)} faces)" for k, v in mesh.surfaces.items()]
    )
    print(
        f"{args.component}: {mesh.n_nodes} nodes, {mesh.n_elements} {mesh.element.name} elements; "
        f"groups: {groups}; wrote {out} in {time.perf_counter() - start:.1f} s"
    )
    return 0


def add_parser(sub) -> None:
    """Add the command to the subparsers ``sub``."""
    mesh = sub.add_parser("mesh", help="mesh the drum or the shoe and write .msh, .vtu, .inp or .bdf (or its "
                                       "geometry as .step, .brep)")
    case_arguments(mesh)
    mesh.add_argument("--component", choices=tuple(COMPONENTS), required=True)
    mesh.add_argument(
        "--out", type=Path, default=None,
        help="output file: .msh (gmsh 4.1 with physical groups), .vtu, .inp (Abaqus: groups as *NSET/*ELSET) or "
             ".bdf (Nastran: volume groups as property IDs 1.., surface groups after them), or the built geometry "
             "as CAD: .step, .brep; default COMPONENT.msh",
    )
    mesh.add_argument("--part", default=None,
                      help="write the mesh where this part sits in the brake (brake frame), e.g. shoe2: the file of "
                           "a shoe in place ([shoe1], [shoe2]); default: the component in its own frame")
    mesh.add_argument("--units", choices=tuple(UNITS), default="m", help=".inp, .bdf: length unit (default m)")
    mesh.add_argument("--element", choices=("tetra10", "hexahedron", "hexahedron20", "hexahedron27"),
                      default="tetra10",
                      help="element type written: the built tetra10 mesh (default), or its tetrahedra subdivided "
                           "into hexahedra, four each (hexahedron27: .msh or .vtu only)")
    mesh.set_defaults(run=main)

"""Command-line interface: ``brakefe SUBCOMMAND ...``; :func:`main` is testable in-process."""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import Sequence

from brakefe import __version__
from brakefe.params import Case, CaseError, load_case, with_overrides

__all__ = ["main"]


def _case_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "case", nargs="?", type=Path, default=None,
        help="case file (TOML); default: the paper's nominal case",
    )
    parser.add_argument(
        "--set", dest="overrides", action="append", default=[], metavar="SECTION.KEY=VALUE",
        help="override a case field, e.g. --set mesh.drum_size=0.012 (repeatable)",
    )


def _resolve_case(args: argparse.Namespace) -> Case:
    case = Case() if args.case is None else load_case(args.case)
    return with_overrides(case, args.overrides)


def _cmd_mesh(args: argparse.Namespace) -> int:
    from brakefe.fe.mesh import mesh_component, write_mesh

    case = _resolve_case(args)
    out = args.out or Path(f"{args.component}.msh")
    if out.suffix.lower() not in (".msh", ".vtu"):
        raise CaseError(f"--out {str(out)!r}: extension must be .msh or .vtu")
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


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="brakefe",
        description="Drum brake squeal prediction (Huang, Krousgrill & Bajaj 2006).",
    )
    parser.add_argument("--version", action="version", version=f"brakefe {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    mesh = sub.add_parser("mesh", help="mesh the drum or the shoe and write .msh or .vtu")
    _case_arguments(mesh)
    mesh.add_argument("--component", choices=("drum", "shoe"), required=True)
    mesh.add_argument(
        "--out", type=Path, default=None,
        help="output file, .msh (gmsh 4.1 with physical groups) or .vtu; default COMPONENT.msh",
    )
    mesh.set_defaults(run=_cmd_mesh)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the CLI with ``argv`` (default ``sys.argv[1:]``); returns the exit code."""
    parser = _parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # argparse exits on --help/--version/usage errors
        return int(exc.code or 0)
    try:
        return int(args.run(args))
    except CaseError as exc:
        print(f"brakefe: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("brakefe: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())

"""Command-line interface: ``brakefe COMMAND ...``; :func:`main` is testable in-process.

One module per command (its parser and what it prints); what the commands share in
:mod:`brakefe.cli.arguments`. The work is done by the layers below.
"""

from __future__ import annotations

import argparse
import sys
from typing import Sequence

from brakefe import __version__
from brakefe.cli import assemble, cache, cea, convergence, mesh, modes, run, stability_map, sweep, transient, uq
from brakefe.errors import BrakefeError
from brakefe.progress import to_console

__all__ = ["main"]


class _Parser(argparse.ArgumentParser):
    """Usage errors in the same form as every other input error: ``brakefe: error: ...``."""

    def error(self, message: str):  # noqa: D102 (argparse's hook)
        self.print_usage(sys.stderr)
        self.exit(2, f"brakefe: error: {message}\n")


def _parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="brakefe",
        description="Drum and disc brake squeal prediction (the method of Huang, Krousgrill & Bajaj 2006).",
    )
    parser.add_argument("--version", action="version", version=f"brakefe {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for command in (mesh, modes, convergence, run, assemble, sweep, uq, stability_map, cache, cea, transient):
        command.add_parser(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the CLI with ``argv`` (default ``sys.argv[1:]``); returns the exit code."""
    parser = _parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # argparse exits on --help/--version/usage errors
        return int(exc.code or 0)
    try:
        with to_console():  # stage messages and progress bars on stderr
            return int(args.run(args))
    except BrakefeError as exc:  # an input we cannot use: the message names it
        return _error(str(exc))
    except OSError as exc:  # a file or folder the user named, or a full disk
        where = f"{exc.filename}: " if exc.filename else ""
        return _error(f"{where}{exc.strerror or exc}")
    except MemoryError:
        return _error("out of memory; use coarser meshes (mesh.drum_size, mesh.shoe_size) or fewer "
                      "modes (analysis.full_order_modes)")
    except KeyboardInterrupt:
        print("brakefe: interrupted", file=sys.stderr)
        return 130


def _error(message: str) -> int:
    print(f"brakefe: error: {message}", file=sys.stderr)
    return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())

"""The one way a benchmark writes its result file (``benchmarks/results/*.json``, tracked by git):
its figures with when, where and from what they were made, so that a figure of the README can be
checked against the file and the commit it came from.

    from result_file import write_result
    write_result(RESULTS / "name.json", {"rows": rows})

adds ``date`` (UTC, ISO 8601), ``machine`` (CPU model, cores, architecture, Python, numpy and
scipy versions) and ``commit`` (the git commit of the checkout, and whether it had uncommitted
changes to tracked files) to the record and writes it atomically.
"""

from __future__ import annotations

import datetime
import json
import os
import platform
import subprocess
from importlib import metadata
from pathlib import Path

from brakefe.atomic import atomic_write_text

__all__ = ["provenance", "write_result"]

ROOT = Path(__file__).resolve().parents[1]


def _cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def _git(*args: str) -> str | None:
    try:
        return subprocess.run(["git", *args], cwd=ROOT, capture_output=True, text=True, check=True,
                              timeout=30).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return None


def provenance() -> dict:
    """When, on what machine and from which commit: the keys :func:`write_result` adds."""
    status = _git("status", "--porcelain", "--untracked-files=no")
    return {
        "date": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
        "machine": {"cpu": _cpu_model(), "cores": os.cpu_count(), "arch": platform.machine(),
                    "python": platform.python_version(), "numpy": metadata.version("numpy"),
                    "scipy": metadata.version("scipy")},
        "commit": {"sha": _git("rev-parse", "HEAD"), "uncommitted_changes": None if status is None else bool(status)},
    }


def write_result(path: str | os.PathLike[str], record: dict) -> Path:
    """``record`` with its :func:`provenance` (which replaces any ``machine`` it has) written
    atomically as JSON to ``path`` (its folder made)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    atomic_write_text(path, json.dumps({**record, **provenance()}, indent=2) + "\n")
    return path

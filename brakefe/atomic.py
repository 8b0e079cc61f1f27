"""Atomic writing: a result file is either complete or absent, never half-written; a results
folder holds the complete results of one command, old or new, never a mix."""

from __future__ import annotations

import contextlib
import ctypes
import ctypes.util
import errno
import json
import os
import shutil
import tempfile
from pathlib import Path
from typing import Iterator

from brakefe.errors import BrakefeError

__all__ = ["atomic_path", "atomic_write_text", "atomic_savez", "atomic_write_vtu", "results_folder",
           "check_results_folder", "unwritable_parent", "OutputError", "MARKER"]

#: The file that marks a folder as written by a brakefe command (JSON: command, version).
MARKER = ".brakefe-results.json"


class OutputError(BrakefeError, ValueError):
    """An output path that cannot be used; the message names it and says why."""


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike[str], suffix: str | None = None) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; on success it replaces ``path`` atomically.

    The temporary file keeps ``path``'s suffix (or ``suffix``) so writers that choose the format
    by extension (gmsh, meshio, numpy) still do. On any exception the temporary file is removed and
    ``path`` is left as it was.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(
        prefix=f".{path.stem}.", suffix=suffix if suffix is not None else path.suffix,
        dir=path.parent,
    )
    os.close(fd)
    tmp_path = Path(tmp)
    try:
        yield tmp_path
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp_path, 0o666 & ~umask)  # mkstemp creates 0600; results are for sharing
        os.replace(tmp_path, path)
    finally:
        if tmp_path.exists():
            tmp_path.unlink()


def atomic_write_text(path: str | os.PathLike[str], text: str) -> None:
    """Write ``text`` (UTF-8) to ``path`` atomically."""
    with atomic_path(path) as tmp:
        tmp.write_text(text, encoding="utf-8")


def atomic_write_vtu(path: str | os.PathLike[str], mesh: object) -> Path:
    """A ``meshio.Mesh`` as binary VTU, atomically, uncompressed.

    zlib took 5.7 s of a 27 s warm ``brakefe run`` (mode shapes are noise-like floats that
    compress by a few per cent only), so the files are written raw.
    """
    path = Path(path)
    with atomic_path(path) as tmp:
        mesh.write(str(tmp), file_format="vtu", binary=True, compression=None)
    return path


def atomic_savez(path: str | os.PathLike[str], **arrays: object) -> Path:
    """``numpy.savez`` (uncompressed) to ``path`` atomically."""
    import numpy as np

    path = Path(path)
    with atomic_path(path) as tmp:
        with open(tmp, "wb") as fh:
            np.savez(fh, **arrays)
    return path


def check_results_folder(path: str | os.PathLike[str], command: str) -> Path:
    """Refuse, before any work, a results folder that :func:`results_folder` could not replace.

    Allowed: a path that does not exist (its first existing parent writable), an empty folder,
    or a folder written by the same brakefe ``command`` before (it is replaced as a whole).

    Raises
    ------
    OutputError
        ``--out PATH: ...`` with the reason: a file, a folder of other files or of another
        command, or a place that cannot be written.
    """
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise OutputError(f"--out {str(path)!r}: is a file; give a folder")
    if path.is_dir() and any(path.iterdir()):
        owner = _owner(path)
        if owner is None:
            raise OutputError(f"--out {str(path)!r}: exists and holds files brakefe did not write "
                              f"(no {MARKER}); give a new or empty folder")
        if owner != command:
            raise OutputError(f"--out {str(path)!r}: holds the results of 'brakefe {owner}', which "
                              f"'brakefe {command}' would replace; give another folder")
    parent = unwritable_parent(path)
    if parent is not None:
        raise OutputError(f"--out {str(path)!r}: cannot write in {str(parent)!r} (permission denied)")
    return path


def unwritable_parent(path: str | os.PathLike[str]) -> Path | None:
    """The first existing folder above ``path`` if ``path`` could not be created there (not a
    folder, or not writable), else None."""
    parent = Path(path).absolute().parent
    while not parent.exists():
        parent = parent.parent
    return None if parent.is_dir() and os.access(parent, os.W_OK | os.X_OK) else parent


def _owner(path: Path) -> str | None:
    try:
        return str(json.loads((path / MARKER).read_text(encoding="utf-8"))["command"])
    except (OSError, ValueError, KeyError, TypeError):
        # a run folder of brakefe before the marker
        return "run" if (path / "summary.json").is_file() and (path / "report.html").is_file() else None


@contextlib.contextmanager
def results_folder(path: str | os.PathLike[str], command: str, version: str = "") -> Iterator[Path]:
    """Yield a new temporary folder beside ``path`` to write results into; on success it
    replaces ``path`` as a whole (an earlier run's files, stale ones included, go with it), on
    any exception or interrupt it is removed and ``path`` is left as it was. A disk that fills
    (or a quota reached) while the block writes is an :class:`OutputError` naming the path and
    the space the results need.

    The swap is one ``renameat2(RENAME_EXCHANGE)`` on Linux (atomic), else two renames.
    Leftovers of a killed process (``.NAME.new-PID-*``, ``.NAME.old-PID-*``) are removed.
    """
    path = check_results_folder(path, command)
    parent = path.absolute().parent
    parent.mkdir(parents=True, exist_ok=True)
    _remove_leftovers(parent, path.name)
    tmp = Path(tempfile.mkdtemp(prefix=f".{path.name}.new-{os.getpid()}-", dir=parent))
    try:
        try:
            yield tmp
        except OSError as exc:
            if exc.errno in (errno.ENOSPC, errno.EDQUOT):
                raise OutputError(f"--out {str(path)!r}: {(exc.strerror or 'no space left on device').lower()} in {str(parent)!r}: the "
                                  f"results need more than the {_tree_size(tmp) / 1e6:.1f} MB written before "
                                  f"the disk filled ({shutil.disk_usage(parent).free / 1e6:.1f} MB free); "
                                  "nothing was replaced") from None
            raise
        (tmp / MARKER).write_text(json.dumps({"command": command, "version": version}) + "\n",
                                  encoding="utf-8")
        os.chmod(tmp, 0o777 & ~_umask())  # mkdtemp creates 0700; results are for sharing
        if path.exists() and _exchange(tmp, path):
            shutil.rmtree(tmp)  # now the old results
        elif path.exists():
            old = Path(tempfile.mkdtemp(prefix=f".{path.name}.old-{os.getpid()}-", dir=parent))
            os.rename(path, old / "results")
            os.rename(tmp, path)
            shutil.rmtree(old)
        else:
            os.rename(tmp, path)
    finally:
        if tmp.exists():
            shutil.rmtree(tmp, ignore_errors=True)


def _tree_size(folder: Path) -> int:
    """Bytes of the files under ``folder``."""
    return sum(f.stat().st_size for f in folder.rglob("*") if f.is_file())


def _umask() -> int:
    umask = os.umask(0)
    os.umask(umask)
    return umask


def _remove_leftovers(parent: Path, name: str) -> None:
    for kind in ("new", "old"):
        for left in parent.glob(f".{name}.{kind}-*-*"):
            try:
                pid = int(left.name.split("-")[1])
            except (IndexError, ValueError):
                continue
            if not _alive(pid):
                shutil.rmtree(left, ignore_errors=True)


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def _exchange(a: Path, b: Path) -> bool:
    """Swap two paths atomically (Linux renameat2 RENAME_EXCHANGE); False where unsupported."""
    name = ctypes.util.find_library("c")
    try:
        libc = ctypes.CDLL(name, use_errno=True)
        renameat2 = libc.renameat2
    except (OSError, AttributeError, TypeError):
        return False
    at_fdcwd, rename_exchange = -100, 2
    done = renameat2(at_fdcwd, os.fsencode(a), at_fdcwd, os.fsencode(b), rename_exchange)
    return done == 0

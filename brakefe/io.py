"""Atomic file writing: a result file is either complete or absent, never half-written."""

from __future__ import annotations

import contextlib
import os
import tempfile
from pathlib import Path
from typing import Iterator

__all__ = ["atomic_path", "atomic_write_text", "atomic_savez", "atomic_write_vtu"]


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

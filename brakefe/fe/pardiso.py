"""Intel MKL PARDISO for sparse systems (symmetric positive definite, or non-symmetric, real or
complex), called directly through ctypes.

Why PARDISO and why our own binding: on the nominal whole brake (343,752 DOFs, 25.5 M non-zeros,
2-core x86_64; ``benchmarks/bench_eigen.py``) PARDISO's parallel supernodal Cholesky factorises in
~10 s (SuperLU on a METIS ordering: 81 s; CHOLMOD through ``cholespy``: 208 s) with a 1.7 GB
factor, and solves a block of 32 right-hand sides in ~1 s (SuperLU: ~1 s for *one*). The MKL
runtime comes from the ``mkl`` wheel on PyPI. ``pypardiso`` wraps the same library but copies and
re-indexes the matrix on every solve and compares it with the factorised one, which costs more
than the solve itself for a single right-hand side; this module keeps the factor and its index
arrays and passes blocks straight through.

Only the phases a shift-invert eigen-solver needs are exposed: analysis + numerical
factorisation (12), solve (33) and release (-1). The non-symmetric type serves the direct complex
eigenvalues of the whole brake with friction (:func:`brakefe.fom.system.full_order_eigenvalues`).
"""

from __future__ import annotations

import ctypes
import glob
import os
import sys
import threading
from functools import lru_cache

import numpy as np
import scipy.sparse as sp

__all__ = ["PardisoError", "Pardiso", "available"]

_SPD, _NONSYMMETRIC, _COMPLEX_NONSYMMETRIC = 2, 11, 13  # PARDISO's matrix types

_ERRORS = {
    -1: "input inconsistent", -2: "not enough memory", -3: "reordering problem",
    -4: "zero pivot (the matrix is not positive definite)", -5: "unclassified internal error",
    -7: "diagonal matrix is singular", -8: "32-bit integer overflow", -9: "not enough memory for OOC",
    -10: "error opening OOC files", -11: "read/write error with OOC files",
}


class PardisoError(RuntimeError):
    """PARDISO reported an error (message names PARDISO's code)."""


@lru_cache(maxsize=1)
def _library() -> ctypes.CDLL | None:
    """The MKL runtime (``libmkl_rt``) of this Python environment, or None."""
    env = os.environ.get("BRAKEFE_MKL_RT")
    candidates = [env] if env else []
    for prefix in dict.fromkeys([sys.prefix, sys.base_prefix]):
        candidates += sorted(glob.glob(os.path.join(prefix, "lib", "libmkl_rt.so*")), key=len)
    for path in candidates:
        try:
            lib = ctypes.CDLL(path)
            lib.pardiso  # noqa: B018 -- the symbol must exist
            return lib
        except (OSError, AttributeError):
            continue
    return None


def available() -> bool:
    """True if MKL PARDISO can be loaded in this environment."""
    return _library() is not None


_INT = ctypes.c_int32
_P = ctypes.POINTER


class Pardiso:
    """Cholesky factorisation of a sparse SPD matrix (or LU of a non-symmetric one); solves
    vectors and blocks.

    Parameters
    ----------
    a
        Sparse matrix: symmetric positive definite (only its upper triangle is read), or any
        non-singular matrix with ``symmetric=False``, real or complex (complex: PARDISO's complex
        non-symmetric LU, the shifted quadratic of :mod:`brakefe.analysis.quadratic`).
    symmetric
        Whether ``a`` is symmetric positive definite.

    Attributes
    ----------
    factor_nonzeros
        Non-zeros of the Cholesky factor.
    peak_memory_bytes
        PARDISO's own peak memory for analysis and factorisation [bytes].
    """

    def __init__(self, a: sp.spmatrix, symmetric: bool = True):
        lib = _library()
        if lib is None:
            raise PardisoError("MKL PARDISO is not available (no libmkl_rt in this environment)")
        self._lib = lib
        self._lock = threading.Lock()
        self._dtype = np.complex128 if np.iscomplexobj(a.data if sp.issparse(a) else a) else np.float64
        if symmetric and self._dtype is np.complex128:
            raise ValueError("a complex matrix is factorised as non-symmetric (symmetric=False)")
        self._mtype = _SPD if symmetric else _COMPLEX_NONSYMMETRIC if self._dtype is np.complex128 else _NONSYMMETRIC
        stored = sp.triu(sp.csr_matrix(a), format="csr") if symmetric else sp.csr_matrix(a, copy=True)
        stored.sort_indices()
        self.n = int(stored.shape[0])
        self._data = np.ascontiguousarray(stored.data, dtype=self._dtype)
        self._ia = (stored.indptr + 1).astype(np.int32)
        self._ja = (stored.indices + 1).astype(np.int32)
        self._pt = np.zeros(64, dtype=np.int64)
        self._iparm = np.zeros(64, dtype=np.int32)
        self._iparm[0] = 1   # no solver defaults: the values below count
        self._iparm[1] = 3   # parallel (OpenMP) METIS nested dissection
        self._iparm[9] = 8 if symmetric else 13  # pivot perturbation 1e-8 / 1e-13
        if not symmetric:
            self._iparm[10] = self._iparm[12] = 1  # scaling and weighted matching
        self._iparm[24] = 2  # parallel forward/backward substitution
        self._iparm[34] = 0  # one-based indices
        self._perm = np.zeros(self.n, dtype=np.int32)
        self._call(12, np.zeros((1, self.n), dtype=self._dtype))
        self.factor_nonzeros = int(self._iparm[17])
        self.peak_memory_bytes = 1024 * int(max(self._iparm[14], self._iparm[15] + self._iparm[16]))

    def _call(self, phase: int, b: np.ndarray) -> np.ndarray:
        """One PARDISO call; ``b`` holds the right-hand sides as rows (nrhs, n), C order."""
        x = np.zeros_like(b)
        err = _INT(0)
        with self._lock:
            self._lib.pardiso(
                self._pt.ctypes.data_as(_P(ctypes.c_int64)), ctypes.byref(_INT(1)), ctypes.byref(_INT(1)),
                ctypes.byref(_INT(self._mtype)), ctypes.byref(_INT(phase)), ctypes.byref(_INT(self.n)),
                self._data.ctypes.data_as(_P(ctypes.c_double)), self._ia.ctypes.data_as(_P(_INT)),
                self._ja.ctypes.data_as(_P(_INT)), self._perm.ctypes.data_as(_P(_INT)),
                ctypes.byref(_INT(b.shape[0])), self._iparm.ctypes.data_as(_P(_INT)),
                ctypes.byref(_INT(0)), b.ctypes.data_as(_P(ctypes.c_double)),
                x.ctypes.data_as(_P(ctypes.c_double)), ctypes.byref(err),
            )
        if err.value != 0:
            raise PardisoError(f"PARDISO phase {phase}: error {err.value} "
                               f"({_ERRORS.get(err.value, 'unknown')})")
        return x

    def solve(self, b: np.ndarray) -> np.ndarray:
        """x = A^{-1} b for b of shape (n,) or (n, nrhs)."""
        b = np.asarray(b, dtype=self._dtype)
        if b.shape[0] != self.n:
            raise ValueError(f"right-hand side has {b.shape[0]} rows, the matrix {self.n}")
        if b.ndim == 1:
            return self._call(33, np.ascontiguousarray(b[None, :]))[0]
        return self._call(33, np.ascontiguousarray(b.T)).T

    def release(self) -> None:
        """Free PARDISO's memory (also done when the object is collected)."""
        if getattr(self, "_pt", None) is not None and self._pt.any():
            self._call(-1, np.zeros((1, self.n), dtype=self._dtype))
            self._pt[:] = 0

    def __del__(self):
        try:
            self.release()
        except Exception:  # interpreter shutdown: the library may be gone
            pass

"""Sparse factorisation for shift-invert: MKL PARDISO where the ``mkl`` wheel provides it, else
SuperLU on a METIS nested-dissection ordering.

PARDISO (:mod:`brakefe.fe.pardiso`) is the default on x86_64: a parallel supernodal Cholesky that
factorises the nominal whole brake 8x faster than SuperLU and solves blocks of right-hand sides
at ~0.03 s per vector (``benchmarks/bench_eigen.py``). ``BRAKEFE_SOLVER=superlu`` forces the
pure-scipy path (also taken where MKL cannot be loaded).

SuperLU, measured on the nominal meshes (2 cores; ``benchmarks/bench_modal.py``): ordering the node graph
by METIS nested dissection (pymetis) before SuperLU cut the fill by 25-40 % and the factorisation
time 2.3x (drum, 131k DOFs: 17.3 -> 7.6 s) to 5x (shoe, 106k DOFs: 64 -> 12 s) against SuperLU's own
MMD ordering. Without pymetis the pure-scipy MMD path is used.
"""

from __future__ import annotations

import os

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from brakefe.fe import pardiso

__all__ = ["factorise", "fill_reducing_order"]


def fill_reducing_order(a: sp.spmatrix, block: int = 3) -> np.ndarray | None:
    """METIS nested-dissection permutation of the DOFs of ``a`` (node blocks of ``block`` DOFs).

    Returns None when pymetis is not installed.
    """
    try:
        import pymetis
    except ImportError:
        return None
    g = sp.csr_matrix(a[0::block][:, 0::block])
    g = (abs(g) + abs(g).T).tocsr()
    g.setdiag(0)
    g.eliminate_zeros()
    perm, _ = pymetis.nested_dissection(pymetis.CSRAdjacency(g.indptr, g.indices))
    perm = np.asarray(perm, dtype=np.int64)
    return (block * perm[:, None] + np.arange(block)).ravel()


def factorise(a: sp.spmatrix, block: int = 3) -> tuple[spla.LinearOperator, str]:
    """A LinearOperator applying ``a^{-1}`` (``a`` symmetric positive definite), and the method name.

    The operator accepts single vectors and blocks of right-hand sides.
    """
    choice = os.environ.get("BRAKEFE_SOLVER", "auto")
    if choice not in ("auto", "pardiso", "superlu"):
        raise ValueError(f"BRAKEFE_SOLVER = {choice!r}: allowed are 'auto', 'pardiso', 'superlu'")
    if choice == "pardiso" or (choice == "auto" and pardiso.available()):
        return _Solve(pardiso.Pardiso(a).solve, a.shape[0]), "pardiso"
    perm = fill_reducing_order(a, block) if a.shape[0] % block == 0 else None
    options = {"SymmetricMode": True}
    if perm is None:
        lu = spla.splu(sp.csc_matrix(a), permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0,
                       options=options)
        return _Solve(lu.solve, a.shape[0]), "superlu-mmd"
    inv = np.empty_like(perm)
    inv[perm] = np.arange(perm.size)
    lu = spla.splu(sp.csc_matrix(a[perm][:, perm]), permc_spec="NATURAL", diag_pivot_thresh=0.0,
                   options=options)

    def solve(b: np.ndarray) -> np.ndarray:
        return lu.solve(b[perm])[inv]

    return _Solve(solve, a.shape[0]), "superlu-metis"


class _Solve(spla.LinearOperator):
    """x -> solve(x) for vectors and blocks."""

    def __init__(self, solve, n: int):
        self._solve = solve
        super().__init__(dtype=np.float64, shape=(n, n))

    def _matvec(self, x):
        return self._solve(np.asarray(x, dtype=np.float64))

    def _matmat(self, x):
        return self._solve(np.asarray(x, dtype=np.float64))

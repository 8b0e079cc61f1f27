"""Lowest eigenpairs of K x = lambda M x by block shift-invert Lanczos.

Why a block method: a sparse direct solve costs about the same for one right-hand side as for
several dozen (PARDISO on the nominal whole brake: 0.14 s for one vector, 1.0 s for 32), so
ARPACK's one-vector-at-a-time Lanczos (``scipy.sparse.linalg.eigsh``) spends its time in
solves that a block method does 30 at a time. ``benchmarks/bench_eigen.py`` has the numbers.

The iteration (Grimes, Lewis & Simon, SIAM J. Matrix Anal. Appl. 15, 1994) works with the
operator T = (K - sigma M)^{-1} M, self-adjoint in the M inner product, whose largest
eigenvalues theta = 1 / (lambda - sigma) are the wanted lowest lambda:

    W_j = T Q_j,   W_j -= Q (Q^T M W_j)   (against the last two blocks, then against all:
                                          full M-reorthogonalisation, twice is enough),
    Q_{j+1} R_j = W_j                     (M-orthonormal block, Cholesky QR),

so that Q^T M T Q is block tridiagonal and is built from the coefficients without extra
products. Ritz pairs (theta_i, Q s_i) have the residual norm || R_m s_i[last block] ||_M, which is
the convergence test: relative residual <= ``tol`` for every wanted pair. Full
reorthogonalisation keeps the basis M-orthonormal to round-off, which makes the method robust for
the clustered and repeated eigenvalues of a brake (rigid-body modes, the near-degenerate pairs of
a cyclic drum).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp

from brakefe.errors import BrakefeError

__all__ = ["LanczosResult", "EigenError", "block_lanczos", "m_orthonormalise"]


class EigenError(BrakefeError, RuntimeError):
    """The eigen-iteration did not converge or broke down."""


@dataclass(frozen=True, eq=False)
class LanczosResult:
    """Outcome of :func:`block_lanczos`.

    Attributes
    ----------
    eigenvalues
        lambda_i, ascending, shape (n,) [the units of K / M, e.g. rad^2/s^2].
    vectors
        M-orthonormal eigenvectors, shape (n_dofs, n).
    residuals
        Relative residual || T x - theta x ||_M / |theta| of each pair, shape (n,).
    n_solves
        Right-hand sides solved.
    n_blocks
        Krylov blocks built.
    """

    eigenvalues: np.ndarray
    vectors: np.ndarray
    residuals: np.ndarray
    n_solves: int
    n_blocks: int


def m_orthonormalise(w: np.ndarray, mw: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """W = Q R with Q^T M Q = I (Cholesky QR, with a rank-revealing fallback that drops the
    directions of a (nearly) dependent block). Returns Q, M Q (both (n, rank)) and R (b, b)."""
    g = w.T @ mw
    g = 0.5 * (g + g.T)
    try:
        r = sla.cholesky(g, lower=False)
        if np.min(np.abs(np.diag(r))) < 1e-7 * np.max(np.abs(np.diag(r))):
            raise sla.LinAlgError("ill-conditioned block")
        rinv = sla.solve_triangular(r, np.eye(r.shape[0]), lower=False)
        return w @ rinv, mw @ rinv, r
    except sla.LinAlgError:
        # (nearly) rank-deficient block: an M-orthonormal basis of its range, padded with fresh
        # random directions by the caller through the zero rows of R
        vals, vecs = np.linalg.eigh(g)
        keep = vals > 1e-14 * max(vals.max(), 1e-300)
        scale = vecs[:, keep] / np.sqrt(vals[keep])
        q, mq = w @ scale, mw @ scale
        r = np.zeros((w.shape[1], w.shape[1]))
        r[: keep.sum()] = (vecs[:, keep] * np.sqrt(vals[keep])).T
        return q, mq, r


def block_lanczos(
    k: sp.spmatrix,
    m: sp.spmatrix,
    solve: Callable[[np.ndarray], np.ndarray],
    sigma: float,
    n_wanted: int,
    *,
    tol: float = 1e-10,
    block: int | None = None,
    max_dim: int | None = None,
    seed: int = 0,
    on_solve: Callable[[int], None] | None = None,
) -> LanczosResult:
    """The ``n_wanted`` eigenvalues of K x = lambda M x nearest above ``sigma``.

    Parameters
    ----------
    k, m
        Symmetric stiffness and positive definite mass (sparse, same shape).
    solve
        x = (K - sigma M)^{-1} b for a block b (n_dofs, j) (the factorisation).
    sigma
        Shift below the wanted eigenvalues, so that K - sigma M is positive definite.
    n_wanted
        Number of eigenpairs.
    tol
        Relative residual of every returned pair.
    block
        Vectors per Krylov block (one multi-right-hand-side solve each). Default
        min(32, max(4, n_wanted // 4)): a smaller block means a higher polynomial degree per
        solved vector, a larger one cheaper solves per vector (PARDISO solves 32 at once for
        the price of ~7 single ones).
    max_dim
        Largest basis (default: max(10 n_wanted, n_wanted + 16 block)); :class:`EigenError` if
        the wanted pairs have not converged by then.
    seed
        Seed of the random start block (the result is deterministic).
    on_solve
        Called with the running number of solved right-hand sides (progress display).

    Returns
    -------
    LanczosResult
    """
    n = k.shape[0]
    if not 0 < n_wanted < n:
        raise ValueError(f"n_wanted = {n_wanted}: must be in [1, {n - 1}]")
    block = int(min(32, max(4, n_wanted // 4)) if block is None else block)
    block = min(block, n_wanted)
    max_dim = int(min(n, max_dim or max(10 * n_wanted, n_wanted + 16 * block)))
    rng = np.random.default_rng(seed)
    m = sp.csr_matrix(m)
    q_all = np.empty((n, max_dim), order="F")  # column blocks contiguous
    coeff = np.zeros((max_dim, max_dim))  # the projected operator Q^T M T Q
    # start block in the range of T: a random block carries every high-frequency component, which
    # K amplifies in the residuals of the Ritz vectors; one solve removes them
    w = solve(m @ rng.standard_normal((n, block)))
    q, mq, _ = m_orthonormalise(w, m @ w)
    mq_prev = np.empty((n, 0))
    dim, n_solves, j0 = 0, block, 0
    theta = s = r_last = None
    while True:
        b = q.shape[1]
        if dim + b > max_dim:
            raise EigenError(f"block Lanczos: {n_wanted} eigenpairs not converged to {tol:g} in a "
                             f"basis of {dim} vectors")
        q_all[:, dim:dim + b] = q
        j0, dim = dim, dim + b
        w = solve(mq)
        n_solves += b
        if on_solve is not None:
            on_solve(n_solves)
        # first against the previous and the current block (the Lanczos recurrence, with their
        # M-images at hand), then once against the whole basis: twice is enough
        near = slice(j0 - mq_prev.shape[1], dim)
        mw = m @ w
        c_near = q_all[:, near].T @ mw
        w -= q_all[:, near] @ c_near
        basis = q_all[:, :dim]
        total = basis.T @ (mw - np.column_stack([mq_prev, mq]) @ c_near)
        w -= basis @ total
        total[near] += c_near
        coeff[:dim, j0:dim] = total
        mq_prev = mq
        q, mq, r = m_orthonormalise(w, m @ w)
        if q.shape[1] < b:  # an invariant subspace was found: continue with fresh directions
            fresh = rng.standard_normal((n, b - q.shape[1]))
            fresh -= basis @ (basis.T @ (m @ fresh))
            qf, mqf, _ = m_orthonormalise(fresh, m @ fresh)
            q, mq = np.column_stack([q, qf]), np.column_stack([mq, mqf])
        if dim >= n_wanted:
            h = coeff[:dim, :dim]
            theta, s = np.linalg.eigh(0.5 * (h + h.T))
            theta, s = theta[::-1], s[:, ::-1]
            # residual of Ritz pair i: || Q_{j+1} R_j s_i[last block] ||_M = || R_j s_i[last] ||
            r_last = np.linalg.norm(r @ s[j0:dim, :n_wanted], axis=0) / np.abs(theta[:n_wanted])
            if r_last.max() <= tol:
                break
        if dim + q.shape[1] <= max_dim:
            coeff[dim:dim + q.shape[1], j0:dim] = r[: q.shape[1]]
            coeff[j0:dim, dim:dim + q.shape[1]] = r[: q.shape[1]].T
    vectors = q_all[:, :dim] @ s[:, :n_wanted]
    eigenvalues = sigma + 1.0 / theta[:n_wanted]
    order = np.argsort(eigenvalues)
    return LanczosResult(eigenvalues[order], vectors[:, order], r_last[order], n_solves, dim // block)

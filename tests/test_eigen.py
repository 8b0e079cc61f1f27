"""The sparse solvers and the block Lanczos eigen-solver against scipy's (SuperLU, ARPACK)."""

from __future__ import annotations

import functools
import sys
from pathlib import Path

import numpy as np
import pytest
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from brakefe.fe import pardiso
from brakefe.fe.eigen import EigenError, block_lanczos
from brakefe.fe.elasticity import assemble
from brakefe.fe.modal import component_materials, solve_modes
from brakefe.fe.solver import factorise

sys.path.insert(0, str(Path(__file__).parent))
from conftest import COARSE, whole_brake_mesh  # noqa: E402

needs_mkl = pytest.mark.skipif(not pardiso.available(), reason="MKL PARDISO is not installed here")


@functools.lru_cache(maxsize=None)
def _drum():
    """The clamped drum of the coarse whole brake (26k DOFs: the solvers, not the mesh, under test)."""
    mesh = whole_brake_mesh("drum")
    k, m = assemble(mesh, component_materials(COARSE, "drum"))
    free = mesh.free_dofs("clamp")
    return sp.csc_matrix(k[free][:, free]), sp.csc_matrix(m[free][:, free])


@needs_mkl
def test_pardiso_solves_like_superlu(monkeypatch):
    """Both solvers solve K x = b to round-off: compared normwise and by their residuals (two
    factorisations sum in different orders, so single entries may differ at round-off on
    another CPU)."""
    k, m = _drum()
    b = np.random.default_rng(1).standard_normal((k.shape[0], 5))
    x = pardiso.Pardiso(k).solve(b)
    monkeypatch.setenv("BRAKEFE_SOLVER", "superlu")
    op, name = factorise(k)
    assert name == "superlu-metis"
    y = op.matmat(b)
    # both backward stable: residuals and the difference at round-off (measured 1.0e-12 relative
    # difference, residuals <= 1.0e-12 of |b|)
    assert np.linalg.norm(x - y) <= 1e-10 * np.linalg.norm(y)
    for sol in (x, y):
        assert np.linalg.norm(k @ sol - b, axis=0).max() <= 1e-10 * np.linalg.norm(b, axis=0).min()
    # one vector and a block give the same answer (measured 1.4e-15)
    one = pardiso.Pardiso(k).solve(b[:, 2])
    assert np.linalg.norm(one - x[:, 2]) <= 1e-12 * np.linalg.norm(x[:, 2])
    # non-symmetric LU
    a = sp.csr_matrix(k + 0.3 * sp.triu(k, 1) - 0.2 * sp.tril(k, -1))
    z = pardiso.Pardiso(a, symmetric=False).solve(b[:, 0])
    assert np.linalg.norm(a @ z - b[:, 0]) < 1e-9 * np.linalg.norm(b[:, 0])


@needs_mkl
def test_pardiso_refuses_an_indefinite_matrix():
    k, m = _drum()
    sigma = 4.0 * (2 * np.pi * 1500.0) ** 2  # well inside the spectrum
    with pytest.raises(pardiso.PardisoError, match="not positive definite"):
        pardiso.Pardiso(k - sigma * m)
    with pytest.raises(ValueError, match="rows"):
        pardiso.Pardiso(k).solve(np.ones(3))


def test_block_lanczos_matches_arpack():
    k, m = _drum()
    op, _ = factorise(k)
    res = block_lanczos(k, m, op.matmat, 0.0, 20, tol=1e-10)
    # ARPACK's shift-invert on the same factorisation (scipy's own splu, COLAMD-ordered, costs 3x)
    inverse = spla.LinearOperator(k.shape, matvec=lambda v: op.matmat(v.reshape(-1, 1)).ravel(), dtype=float)
    ref = np.sort(spla.eigsh(k, k=20, M=m, sigma=0.0, which="LM", tol=1e-14, OPinv=inverse,
                             return_eigenvectors=False))
    np.testing.assert_allclose(res.eigenvalues, ref, rtol=1e-11)
    x = res.vectors
    np.testing.assert_allclose(x.T @ (m @ x), np.eye(20), atol=1e-12)
    assert res.residuals.max() <= 1e-10 and res.n_solves == res.n_blocks * 5 + 5
    # the estimate is honest: the true residual of (K^-1 M) x = theta x in the M norm
    theta = 1.0 / res.eigenvalues
    r = op.matmat(m @ x) - x * theta
    true = np.sqrt(np.einsum("ij,ij->j", r, m @ r)) / theta
    assert np.all(true <= 10 * np.maximum(res.residuals, 1e-14))
    with pytest.raises(EigenError, match="not converged"):
        block_lanczos(k, m, op.matmat, 0.0, 20, tol=1e-10, max_dim=40)


def test_modes_do_not_depend_on_the_factorisation(monkeypatch):
    k, m = _drum()
    w1, x1, info1 = solve_modes(k, m, 12)
    monkeypatch.setenv("BRAKEFE_SOLVER", "superlu")
    w2, x2, info2 = solve_modes(k, m, 12)
    assert info2["solver"] == "superlu-metis"
    np.testing.assert_allclose(w1, w2, rtol=1e-11)
    # the same subspaces: |x1^T M x2| is a permutation of signs
    np.testing.assert_allclose(np.abs(np.diag(x1.T @ (m @ x2))), 1.0, atol=1e-7)

"""Eigenvalues of a quadratic squeal model (lambda^2 M + lambda C(p) + K(p)) x = 0 in a box.

For a model read from another FE code (:mod:`brakefe.fom.foreign`) at given parameter values:
every eigenvalue whose frequency Im(lambda) / 2 pi lies in a band and whose real part lies in a
range, each with its eigenvector and its relative residual

    ||(lambda^2 M + lambda C + K) x|| / ((|lambda|^2 ||M|| + |lambda| ||C|| + ||K||) ||x||)

(Frobenius norms of the matrices, 2-norm of x), on the first-order linearisation
[[0, I], [-K, -C]] z = lambda [[I, 0], [0, M]] z:

- up to :data:`DENSE_LIMIT` DOFs densely (LAPACK's QZ, after the scaling of Fan, Lin & Van
  Dooren 2004, SIAM J. Matrix Anal. Appl. 26): every eigenvalue;
- above, by shift-invert Arnoldi (ARPACK) with complex shifts sigma_j = i omega_j walked up the
  band: (A - sigma B)^-1 B costs one sparse complex LU of Q(sigma) = sigma^2 M + sigma C + K
  (n x n, the sparsity of K; MKL PARDISO where present, SuperLU otherwise) per shift; each shift's :data:`PER_SHIFT` nearest
  eigenvalues are trusted inside the disk they fill (radius: the farthest of them), the next
  shift is placed at 0.8 of that radius above, until the band's top is inside a disk; each
  eigenvalue is taken from the shift nearest it. The box's
  real parts must lie within the disks (a root outside every disk is not found; the disks'
  smallest radius is reported as ``coverage``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from brakefe.errors import BrakefeError
from brakefe.fe import pardiso
from brakefe.fom.foreign import ForeignModel

__all__ = ["DENSE_LIMIT", "QuadraticRoots", "quadratic_roots"]

#: Largest model the dense solver takes [DOFs] (a 2n x 2n QZ: ~1 min at 2000 on two cores).
DENSE_LIMIT = 2000
#: Eigenvalues sought per shift of the sparse solver.
PER_SHIFT = 24


@dataclass(frozen=True, eq=False)
class QuadraticRoots:
    """The eigenvalues of a quadratic model in a box at one set of parameter values.

    Attributes
    ----------
    values
        The parameter values.
    eigenvalues
        lambda (k,) [1/s], Im(lambda) >= 0 (the conjugates are implied), ascending frequency.
    vectors
        Their eigenvectors x (n, k), unit 2-norm.
    residuals
        Relative residual of each pair (module docstring).
    coverage
        The sparse solver: the radius [1/s] of the smallest disk its shifts resolved (roots with
        |Re lambda| beyond it may be missed); inf for the dense solver.
    """

    values: dict
    eigenvalues: np.ndarray
    vectors: np.ndarray
    residuals: np.ndarray
    coverage: float = math.inf

    @property
    def frequencies_hz(self) -> np.ndarray:
        """Im(lambda) / 2 pi [Hz]."""
        return self.eigenvalues.imag / (2 * math.pi)

    @property
    def damping_ratios(self) -> np.ndarray:
        """-Re(lambda) / |lambda| (< 0: growing)."""
        return -self.eigenvalues.real / np.maximum(np.abs(self.eigenvalues), 1e-300)


def _dense(m, c, k) -> tuple[np.ndarray, np.ndarray]:
    """Every eigenpair (lambda, x) of the quadratic by QZ on the scaled linearisation."""
    n = m.shape[0]
    m, c, k = (a.toarray() for a in (m, c, k))
    norms = [np.linalg.norm(a) for a in (m, c, k)]
    # Fan, Lin & Van Dooren's scaling (lambda = gamma mu): the linearisation's backward error
    # becomes the quadratic's when the three norms differ by orders (here omega^2 ~ 1e8)
    gamma = math.sqrt(norms[2] / norms[0]) if norms[0] > 0 and norms[2] > 0 else 1.0
    delta = 2.0 / max(norms[2] + norms[1] * gamma, 1e-300)
    ms, cs, ks = (gamma ** 2 * delta) * m, (gamma * delta) * c, delta * k
    eye, zero = np.eye(n), np.zeros((n, n))
    mu, z = sla.eig(np.block([[zero, eye], [-ks, -cs]]), np.block([[eye, zero], [zero, ms]]))
    finite = np.isfinite(mu)
    return gamma * mu[finite], z[:n, finite]


def _factor(q: sp.csr_matrix):
    """The solve of a complex sparse LU of ``q``: MKL PARDISO's (complex non-symmetric, METIS
    nested dissection) where MKL is present, else SuperLU's. On the nominal whole brake's shifted
    quadratic (343,752 DOFs) SuperLU's COLAMD ordering had filled 21.6 GB after 15 min, unfinished."""
    if pardiso.available():
        return pardiso.Pardiso(q, symmetric=False).solve
    return spla.splu(sp.csc_matrix(q)).solve


def _near(m, c, k, sigma: complex, count: int) -> tuple[np.ndarray, np.ndarray]:
    """The ``count`` eigenpairs nearest ``sigma``: shift-invert Arnoldi on the linearisation,
    (A - sigma B)^-1 B [z1; z2] = [x1; z1 + sigma x1], x1 = -Q(sigma)^-1 (M z2 + (C + sigma M) z1)."""
    n = m.shape[0]
    solve = _factor(sp.csr_matrix(sigma * sigma * m + sigma * c + k, dtype=complex))
    csm = sp.csr_matrix(c + sigma * m, dtype=complex)

    def op(z: np.ndarray) -> np.ndarray:
        z1, z2 = z[:n], z[n:]
        x1 = -solve(m @ z2 + csm @ z1)
        return np.concatenate([x1, z1 + sigma * x1])

    nu, v = spla.eigs(spla.LinearOperator((2 * n, 2 * n), matvec=op, dtype=complex), k=count, which="LM",
                      tol=1e-12)
    return sigma + 1.0 / nu, v[:n]


def _sparse(m, c, k, band: tuple[float, float]) -> tuple[np.ndarray, np.ndarray, float]:
    """The eigenpairs in the band (upper half plane) by shifts walked up the imaginary axis; an
    eigenvalue is taken from the shift nearest it (a root two disks hold is kept once)."""
    top = 2 * math.pi * band[1]
    omega, shifts, found, radii = 2 * math.pi * band[0], [], [], []
    count = min(PER_SHIFT, 2 * m.shape[0] - 2)
    while True:
        lam, x = _near(m, c, k, 1j * omega, count)
        radius = float(np.abs(lam - 1j * omega).max())
        inside = np.abs(lam - 1j * omega) < radius * (1 - 1e-9)
        shifts.append(1j * omega)
        found.append((lam[inside], x[:, inside]))
        radii.append(radius)
        if omega + radius >= top or not math.isfinite(radius):
            break
        omega += 0.8 * radius
    centres = np.array(shifts)
    lams, vecs = [], []
    for j, (lam, x) in enumerate(found):
        own = np.argmin(np.abs(lam[:, None] - centres[None, :]), axis=1) == j
        lams.append(lam[own])
        vecs.append(x[:, own])
    return np.concatenate(lams), np.hstack(vecs), float(min(radii))


def quadratic_roots(model: ForeignModel, values: dict[str, float] | None = None,
                    band_hz: tuple[float, float] = (0.0, math.inf),
                    real_range: tuple[float, float] = (-math.inf, math.inf)) -> QuadraticRoots:
    """Every eigenvalue of ``model`` at ``values`` (default: nominal) with frequency in
    ``band_hz`` [Hz] and real part in ``real_range`` [1/s] (module docstring for the solvers).

    Raises
    ------
    BrakefeError
        A model above :data:`DENSE_LIMIT` DOFs without a finite band.
    """
    n = model.n
    at = model.parameters if values is None else values
    m, c, k = (model.matrix(s, at) for s in ("mass", "damping", "stiffness"))
    coverage = math.inf
    if n <= DENSE_LIMIT:
        lam, x = _dense(m, c, k)
    elif not math.isfinite(band_hz[1]):
        raise BrakefeError(f"{model.path}: {n} DOFs: give the frequency band (--band F0:F1) whose eigenvalues "
                           f"to find (above {DENSE_LIMIT} DOFs the solver walks shifts up the band)")
    else:
        lam, x, coverage = _sparse(m, c, k, band_hz)
    f = lam.imag / (2 * math.pi)
    keep = ((lam.imag >= 0) & (f >= band_hz[0]) & (f <= band_hz[1])
            & (lam.real >= real_range[0]) & (lam.real <= real_range[1]))
    lam, x = lam[keep], x[:, keep]
    order = np.argsort(lam.imag, kind="stable")
    lam, x = lam[order], x[:, order]
    x = x / np.maximum(np.linalg.norm(x, axis=0), 1e-300)
    norms = [spla.norm(a) for a in (m, c, k)]
    r = np.array([np.linalg.norm((l * l) * (m @ v) + l * (c @ v) + k @ v)
                  / (abs(l) ** 2 * norms[0] + abs(l) * norms[1] + norms[2]) for l, v in zip(lam, x.T)])
    return QuadraticRoots(dict(at), lam, x, r, coverage)

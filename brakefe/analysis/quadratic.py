"""Eigenvalues of a quadratic squeal model (lambda^2 M + lambda C(p) + K(p)) x = 0 in a box.

For a model read from another FE code (:mod:`brakefe.fom.foreign`) at given parameter values:
every eigenvalue whose frequency Im(lambda) / 2 pi lies in a band and whose real part lies in a
range, each with its eigenvector and its relative residual

    ||(lambda^2 M + lambda C + K) x|| / ((|lambda|^2 ||M|| + |lambda| ||C|| + ||K||) ||x||)

(Frobenius norms of the matrices, 2-norm of x). This module solves the first-order
linearisation [[0, I], [-K, -C]] z = lambda [[I, 0], [0, M]] z densely (LAPACK's QZ, after the
scaling of Fan, Lin & Van Dooren 2004, SIAM J. Matrix Anal. Appl. 26), for models up to
:data:`DENSE_LIMIT` DOFs; the sparse shift-invert solver for
full FE models (10^5-10^6 DOFs) is not part of brakefe yet, and a larger model is refused with
that said.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla

from brakefe.errors import BrakefeError
from brakefe.fom.foreign import ForeignModel

__all__ = ["DENSE_LIMIT", "QuadraticRoots", "quadratic_roots"]

#: Largest model the dense solver takes [DOFs] (a 2n x 2n QZ: ~1 min at 2000 on two cores).
DENSE_LIMIT = 2000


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
    """

    values: dict
    eigenvalues: np.ndarray
    vectors: np.ndarray
    residuals: np.ndarray

    @property
    def frequencies_hz(self) -> np.ndarray:
        """Im(lambda) / 2 pi [Hz]."""
        return self.eigenvalues.imag / (2 * math.pi)

    @property
    def damping_ratios(self) -> np.ndarray:
        """-Re(lambda) / |lambda| (< 0: growing)."""
        return -self.eigenvalues.real / np.maximum(np.abs(self.eigenvalues), 1e-300)


def quadratic_roots(model: ForeignModel, values: dict[str, float] | None = None,
                    band_hz: tuple[float, float] = (0.0, math.inf),
                    real_range: tuple[float, float] = (-math.inf, math.inf)) -> QuadraticRoots:
    """Every eigenvalue of ``model`` at ``values`` (default: nominal) with frequency in
    ``band_hz`` [Hz] and real part in ``real_range`` [1/s].

    Raises
    ------
    BrakefeError
        A model larger than :data:`DENSE_LIMIT` DOFs.
    """
    n = model.n
    if n > DENSE_LIMIT:
        raise BrakefeError(f"{model.path}: {n} DOFs; this solver takes at most {DENSE_LIMIT} (dense QZ). The "
                           "sparse shift-invert solver for full FE models is not part of brakefe yet: reduce the "
                           "model in its FE code (e.g. to modal coordinates) first")
    at = model.parameters if values is None else values
    m, c, k = (model.matrix(s, at).toarray() for s in ("mass", "damping", "stiffness"))
    norms = [np.linalg.norm(a) for a in (m, c, k)]
    # Fan, Lin & Van Dooren's scaling (lambda = gamma mu): the linearisation's backward error
    # becomes the quadratic's when the three norms differ by orders (here omega^2 ~ 1e8)
    gamma = math.sqrt(norms[2] / norms[0]) if norms[0] > 0 and norms[2] > 0 else 1.0
    delta = 2.0 / max(norms[2] + norms[1] * gamma, 1e-300)
    ms, cs, ks = (gamma ** 2 * delta) * m, (gamma * delta) * c, delta * k
    eye, zero = np.eye(n), np.zeros((n, n))
    mu, z = sla.eig(np.block([[zero, eye], [-ks, -cs]]), np.block([[eye, zero], [zero, ms]]))
    finite = np.isfinite(mu)
    lam, z = gamma * mu[finite], z[:, finite]
    f = lam.imag / (2 * math.pi)
    keep = ((lam.imag >= 0) & (f >= band_hz[0]) & (f <= band_hz[1])
            & (lam.real >= real_range[0]) & (lam.real <= real_range[1]))
    lam, x = lam[keep], z[:n, keep]
    order = np.argsort(lam.imag, kind="stable")
    lam, x = lam[order], x[:, order]
    x = x / np.maximum(np.linalg.norm(x, axis=0), 1e-300)
    r = np.array([np.linalg.norm((l * l) * (m @ v) + l * (c @ v) + k @ v)
                  / (abs(l) ** 2 * norms[0] + abs(l) * norms[1] + norms[2]) for l, v in zip(lam, x.T)])
    return QuadraticRoots(dict(at), lam, x, r)

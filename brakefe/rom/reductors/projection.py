"""Galerkin projection of a foreign squeal model onto a basis, and the two bases it is offered.

M q'' + C(p) q' + K(p) q = 0 (:class:`brakefe.fom.foreign.ForeignModel`) with q = V a, V (n, r)
real with orthonormal columns, becomes V^T M V a'' + V^T C(p) V a' + V^T K(p) V a = 0: every term
projected on its own, its coefficient function of the parameters kept, so the reduced model is a
:class:`~brakefe.fom.foreign.ForeignModel` of r DOFs and every analysis of one (the eigenvalues in
a box, the sweep along a parameter with its onsets refined) runs on it unchanged. Bases:

- :func:`modal_basis`, the classical one: the r lowest real modes of M and the symmetric part of
  K at the nominal parameters (what commercial codes reduce squeal models on);
- :func:`pod_basis`: a proper orthogonal decomposition of eigenvector snapshots of the full
  non-symmetric problem at a few parameter values (their real and imaginary parts, which span the
  real invariant subspaces of conjugate pairs), compressed by the SVD to a relative singular value
  tolerance.

The error a reduced model makes is measured, not assumed
(:func:`brakefe.analysis.quadratic_sweep.reduce_foreign`).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from brakefe.fom.foreign import ForeignModel, ForeignModelError, MatrixTerm

__all__ = ["project", "modal_basis", "pod_basis", "MODAL_DENSE_LIMIT"]

#: Largest model whose real modes are found densely [DOFs] (above: shift-invert Lanczos).
MODAL_DENSE_LIMIT = 2000


def project(model: ForeignModel, basis: np.ndarray) -> ForeignModel:
    """The Galerkin projection of ``model`` on the real orthonormal columns of ``basis`` (n, r):
    each term's matrix V^T A V with the same name, coefficient and source."""
    v = np.asarray(basis, dtype=float)
    if v.ndim != 2 or v.shape[0] != model.n:
        raise ValueError(f"basis of shape {v.shape}: must be ({model.n}, r)")

    def terms(section):
        return tuple(MatrixTerm(t.name, sp.csr_matrix(v.T @ (t.matrix @ v)), t.coefficient, t.source)
                     for t in getattr(model, section))

    return ForeignModel(dict(model.parameters), terms("mass"), terms("damping"), terms("stiffness"), model.path)


def modal_basis(model: ForeignModel, count: int) -> np.ndarray:
    """The ``count`` lowest real modes (n, count) of M and the symmetric part of K at the nominal
    parameters, orthonormalised (2-norm).

    Raises
    ------
    ForeignModelError
        ``count`` not in 1..n-1.
    """
    n = model.n
    if not 0 < count < n:
        raise ForeignModelError(f"{model.path}: {count} modes asked of a model of {n} DOFs (1 to {n - 1})")
    m = model.matrix("mass")
    k = model.matrix("stiffness")
    k = 0.5 * (k + k.T)
    if n <= MODAL_DENSE_LIMIT:
        _, phi = sla.eigh(k.toarray(), m.toarray(), subset_by_index=(0, count - 1))
    else:
        # shift below zero: a free structure's rigid modes sit at 0
        shift = -1e-6 * float(abs(k.diagonal()).max() / max(abs(m.diagonal()).max(), 1e-300))
        _, phi = spla.eigsh(sp.csc_matrix(k), k=count, M=sp.csc_matrix(m), sigma=shift, which="LM")
    q, _ = np.linalg.qr(phi)
    return q


def pod_basis(snapshots: Sequence[np.ndarray], tol: float = 1e-10) -> tuple[np.ndarray, np.ndarray]:
    """The POD basis of complex eigenvector snapshots: the left singular vectors of
    [Re X_1, Im X_1, Re X_2, ...] (each column scaled to unit norm) whose singular values exceed
    ``tol`` of the largest.

    Returns
    -------
    basis, singular_values
        (n, r) orthonormal, and every singular value (descending, relative to the largest).
    """
    if not snapshots or not any(x.shape[1] for x in snapshots):
        raise ForeignModelError("no eigenvector snapshots to build a POD basis from (no eigenvalue in the band at "
                                "the snapshot parameters)")
    cols = np.hstack([np.hstack([x.real, x.imag]) for x in snapshots])
    norms = np.linalg.norm(cols, axis=0)
    cols = cols[:, norms > 1e-14 * norms.max()] / norms[norms > 1e-14 * norms.max()]
    u, s, _ = np.linalg.svd(cols, full_matrices=False)
    s = s / s[0]
    return u[:, s > tol], s

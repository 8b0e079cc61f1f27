"""Residuals of a reduced model in the full FE space, and what they say about its onsets.

Two questions, answered without a new eigen-solve of the whole brake:

* **How far is a study point's model from the model of a separate run?** A point of a parametric
  study (:mod:`brakefe.rom.reductors.parametric`) is analysed on its lowest N Ritz vectors
  W (in the study basis) where a separate run would use its own N coupled modes E = W + Delta.
  The Ritz vectors' residuals R = K(p) W - M W Theta at mu = 0 give Delta to first order,
  Delta ~ -P (K0 - sigma M)^-1 R (the nominal factorisation; P the M-orthogonal projector off
  W; for the onset's own vectors with the second term of the Neumann series in the pair's s,
  Delta ~ -P (S + s S M S) R, S = (K0 - sigma M)^-1: the modes beyond the basis, at lambda, then
  weigh 1 / (lambda - s) to second order in s / lambda, where S alone gives 1 / lambda), and
  the change of the model from W to W + Delta changes each eigenvalue s of the pair that
  merges at mu_cr by (left l, right r vectors of the reduced stiffness, W l, W r lifted)

      ds = [(R l + mu B^T W l)^T Delta r + (Delta l)^T (R r + mu B W r)
            + (Delta l)^T (K(mu) - s M) (Delta r)] / (l^T r)

  (B the friction operator; Delta M-orthogonal to W, so the mass changes at second order only,
  in the last term). The onset moves by d mu_cr = -(ds_i - ds_j) / (ds_i/dmu - ds_j/dmu), the
  rule of :func:`brakefe.analysis.sensitivity.onset_derivative` with the perturbation of the
  model in place of a parameter's: a dual-weighted residual estimate of the error of mu_cr
  (Becker & Rannacher 2001), :func:`onset_errors`. It vanishes where W spans the point's own
  coupled modes (an exact re-solve) and costs eight right-hand sides per onset with the
  factorisation at hand (every onset of every point in two block solves per class).
  :func:`ritz_corrections` are the first-order directions of every Ritz vector of a point: the
  snapshot that enriches a basis where the estimate's bound exceeds the tolerance.
* **Is an instability of the reduced model one of the whole FE brake?** Its squeal mode u (the
  reduced eigenvector expanded on the FE DOFs) and root s = -lambda^2 have the relative residual
  sqrt(r^H (K0 - sigma M)^-1 r / (|s| u^H M u)), r = (K(mu) - s M) u, in the full non-symmetric
  problem: the residual in the energy's dual norm, whose square is the relative change of s its
  modal components imply (:func:`relative_residual`; a mass-weighted norm of r instead was ruled
  by the contact springs' point loads, which barely move s). Small where the whole brake has
  that root, large where the reduction made one up.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp

from brakefe.rom.model import ReducedModel
from brakefe.rom.reductors.parametric import ClassSpace

__all__ = ["OFFSET", "RitzPoint", "onset_errors", "ritz_corrections", "relative_residual", "squeal_mode_residual"]

#: The onset is analysed at mu_cr (1 - OFFSET), where the merging pair is still real and distinct
#: (as :func:`brakefe.analysis.sensitivity.onset_derivative`).
OFFSET = 1e-4


@dataclass(frozen=True, eq=False)
class RitzPoint:
    """A study point's model in the full FE space: its Ritz vectors on the study basis and the
    brake's operators there.

    Attributes
    ----------
    spaces
        The half-turn classes of the brake with the basis in each (:class:`ClassSpace`), in the
        order of the basis' coordinates.
    omega2
        Ritz values at mu = 0 [rad^2/s^2], (N,).
    q
        Ritz coordinates on the basis, (r, N): the model's coordinate j is basis @ q[:, j].
    theta, ratio, values
        The point's piece coefficients, spring ratio and parameter values
        (:class:`brakefe.rom.reductors.parametric.ProjectedBrake`).
    """

    spaces: tuple
    omega2: np.ndarray
    q: np.ndarray
    theta: dict
    ratio: float
    values: dict

    def rows(self) -> list[slice]:
        """The basis rows of each class."""
        edges = np.cumsum([0] + [s.basis.shape[1] for s in self.spaces])
        return [slice(lo, hi) for lo, hi in zip(edges[:-1], edges[1:])]

    def columns(self) -> list[np.ndarray]:
        """The model coordinates (Ritz vectors) of each class."""
        return [np.flatnonzero(np.abs(self.q[rows]).sum(axis=0) > 0) for rows in self.rows()]

    def apply(self, c: int, x: np.ndarray, mu: float = 0.0) -> np.ndarray:
        """K(p, mu) x on class ``c`` [N]."""
        return self.spaces[c].apply(self.theta, self.ratio, self.values, x, mu)


def _solve_complex(space: ClassSpace, b: np.ndarray) -> np.ndarray:
    """(K0 - sigma M)^-1 b for a block b (the imaginary parts of complex columns in the same real
    block solve)."""
    if not np.iscomplexobj(b) or not np.any(b.imag):
        return space.solve.matmat(np.ascontiguousarray(b.real))
    imag = np.flatnonzero(np.abs(b.imag).max(axis=0) > 0)
    x = space.solve.matmat(np.column_stack([b.real, b.imag[:, imag]]))
    out = x[:, :b.shape[1]].astype(complex)
    out[:, imag] += 1j * x[:, b.shape[1]:]
    return out


def _linear(f, z: np.ndarray) -> np.ndarray:
    """``f(z)`` of a real linear map ``f`` (a sparse or dense real operator) for a real or complex
    block ``z``: on the real and imaginary parts apart, so that no real operator is copied to
    complex (a complex block with no imaginary part is real)."""
    if not np.iscomplexobj(z):
        return f(z)
    if not np.any(z.imag):
        return f(np.ascontiguousarray(z.real))
    return f(np.ascontiguousarray(z.real)) + 1j * f(np.ascontiguousarray(z.imag))


def _residuals(point: RitzPoint, c: int, z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """For reduced vectors ``z`` (N, m) of class ``c``: the lifted vectors W z and the residuals
    R z = K(p) W z - M W Theta z, each (n_c, m) in class coordinates."""
    space, rows = point.spaces[c], point.rows()[c]
    v, q = space.basis, point.q[rows]
    w = _linear(lambda x: v @ (q @ x), z)
    theta_w = _linear(lambda x: v @ (q @ x), point.omega2[:, None] * z)
    return w, _linear(lambda x: point.apply(c, x), w) - _linear(lambda x: space.mass @ x, theta_w)


def _off_ritz(point: RitzPoint, c: int, d: np.ndarray) -> np.ndarray:
    """``d`` made M-orthogonal to the point's Ritz vectors W = V Q of class ``c`` (not to the
    whole basis)."""
    space, rows = point.spaces[c], point.rows()[c]
    v, q = space.basis, point.q[rows]
    for _ in range(2):
        d = d - _linear(lambda x: v @ (q @ (q.T @ (v.T @ (space.mass @ x)))), d)
    return d


def _residual_corrections(point: RitzPoint, c: int, z: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """W z, R z and the first-order corrections Delta z = -P (K0 - sigma M)^-1 R z of reduced
    vectors ``z`` of class ``c`` (one block solve)."""
    w, r = _residuals(point, c, z)
    return w, r, _off_ritz(point, c, -_solve_complex(point.spaces[c], r))


def _real(z: np.ndarray) -> np.ndarray:
    """Eigenvectors (columns) turned by their phase: real where they are real up to a complex
    factor (a real eigenvalue of a real matrix), so that their corrections cost one real solve."""
    big = z[np.argmax(np.abs(z), axis=0), np.arange(z.shape[1])]
    out = z * (np.abs(big) / big)
    return np.where(np.abs(out.imag).max(axis=0) <= 1e-12 * np.abs(out).max(axis=0), out.real, out)


def _onset_pair(model: ReducedModel, point: RitzPoint, mu_cr: float, frequency_hz: float):
    """The merging pair just below the onset: mu, its class, (s_i, s_j), right and left vectors
    (N, 2) (l^T K = s l^T, real where the pair is) and ds/dmu of each."""
    mu = mu_cr * (1.0 - OFFSET)
    target = (2 * np.pi * frequency_hz) ** 2
    k, b = model.stiffness(mu), model.derivative("mu", mu)
    # the pair is in one class: the model's block of it (the model is block-diagonal by class)
    found = []
    for c, cols in enumerate(point.columns()):
        s, left, right = sla.eig(k[np.ix_(cols, cols)], left=True, right=True)
        pick = np.argsort(np.abs(s - target))[:2]
        found.append((float(np.sum(np.abs(s[pick] - target))), c, cols, s[pick], left[:, pick], right[:, pick]))
    _, c, cols, s, left, right = min(found, key=lambda f: f[0])
    r, l = (np.zeros((k.shape[0], 2), dtype=complex) for _ in range(2))
    r[cols], l[cols] = _real(right), _real(left.conj())
    ds_mu = np.array([l[:, a] @ b @ r[:, a] / (l[:, a] @ r[:, a]) for a in (0, 1)])
    return mu, c, s, r, l, ds_mu


def onset_errors(jobs: list[tuple[ReducedModel, RitzPoint, list[tuple[float, float]]]]) -> list[list[float]]:
    """The estimated change of each onset's mu_cr from a point's Ritz model to the model on the
    point's own coupled modes (see the module notes), for every ``(model, point, onsets)`` of
    ``jobs`` (``model`` on the Ritz vectors of ``point``; ``onsets``: ``(mu_cr, frequency_hz)``
    each): d mu_cr [-] per onset, signed (exact minus Ritz); 0 for an onset at mu = 0 (merged
    without friction: nothing to move). The points share the nominal factorisation: one block
    solve per class for every onset of every point."""
    pairs = [[None if m <= 0 else _onset_pair(model, point, m, f) for m, f in onsets]
             for model, point, onsets in jobs]
    # the lifted vectors and residuals of every onset, then one solve per class for all of them
    found, blocks = {}, {}
    for j, (_, point, _) in enumerate(jobs):
        for i, p in enumerate(pairs[j]):
            if p is not None:
                w, r = _residuals(point, p[1], np.column_stack([p[3], p[4]]))
                found[j, i] = (w, r)
                blocks.setdefault(p[1], []).append((j, i))
    for c, where in blocks.items():
        # (K - s M)^-1 R z ~ S R z + s S M S R z (S = (K0 - sigma M)^-1; the second term puts the
        # factor 1 / (lambda - s) of the modes beyond the basis right to first order in s / lambda)
        space = jobs[where[0][0]][1].spaces[c]
        first = _solve_complex(space, np.column_stack([found[key][1] for key in where]))
        shift = np.repeat([float(np.mean(pairs[j][i][2].real)) for j, i in where], 4)
        d = -(first + _solve_complex(space, _linear(lambda x: space.mass @ x, first) * shift))
        for n, (j, i) in enumerate(where):
            found[j, i] += (_off_ritz(jobs[j][1], c, d[:, 4 * n:4 * n + 4]),)
    out = []
    for j, (_, point, _) in enumerate(jobs):
        changes = []
        for i, p in enumerate(pairs[j]):
            if p is None:
                changes.append(0.0)
                continue
            mu, c, s, r, l, ds_mu = p
            w, res, d = found[j, i]
            space = point.spaces[c]
            scale = mu * point.ratio * point.values["k"]
            k_d = _linear(lambda x: point.apply(c, x, mu), d[:, :2])
            m_d = _linear(lambda x: space.mass @ x, d[:, :2])
            b_w = _linear(lambda x: space.b1 @ x, w[:, :2])  # friction on the right vectors
            bt_w = _linear(lambda x: space.b1.T @ x, w[:, 2:])  # and its transpose on the left ones
            ds = []
            for a in (0, 1):  # columns: right i, right j, left i, left j
                rr, rl, dr, dl = res[:, a], res[:, 2 + a], d[:, a], d[:, 2 + a]
                num = ((rl + scale * bt_w[:, a]) @ dr + dl @ (rr + scale * b_w[:, a])
                       + dl @ (k_d[:, a] - s[a] * m_d[:, a]))
                ds.append(num / (l[:, a] @ r[:, a]))
            den = ds_mu[0] - ds_mu[1]
            changes.append(float(np.real(-(ds[0] - ds[1]) / den)) if den != 0 else float("inf"))
        out.append(changes)
    return out


def ritz_corrections(point: RitzPoint) -> list[np.ndarray]:
    """The first-order corrections Delta of every Ritz vector of ``point`` (see the module notes),
    per class in class coordinates (n_c, N_c): the directions that make the basis hold the
    point's own coupled modes to second order."""
    eye = np.eye(point.q.shape[1])
    return [np.real(_residual_corrections(point, c, eye[:, cols])[2]) for c, cols in enumerate(point.columns())]


def relative_residual(apply, mass: sp.spmatrix, u: np.ndarray, s: complex, solve) -> float:
    """sqrt(r^H (K0 - sigma M)^-1 r / (|s| u^H M u)), r = (K - s M) u, of an approximate eigenpair
    (u, s) of the full system [-] (see the module notes; ``apply(x)``: K x at the pair's mu for a
    real block x, ``solve`` (K0 - sigma M)^-1 of the brake at mu = 0). The residual in the
    energy's dual norm: its square is the relative change of s that the residual's modal
    components make at second order, so the part of r in the FE modes far above the pair (the
    point loads of the contact springs) weighs as little as it moves s."""
    r = _linear(apply, u[:, None])[:, 0] - s * _linear(lambda x: mass @ x, u[:, None])[:, 0]
    x = solve.matmat(np.column_stack([r.real, r.imag]))
    energy = float(r.real @ x[:, 0] + r.imag @ x[:, 1])
    norm = float(np.real(np.vdot(u, _linear(lambda y: mass @ y, u[:, None])[:, 0])))
    return float(np.sqrt(max(energy, 0.0) / (abs(s) * norm)))


def squeal_mode_residual(model: ReducedModel, modes: np.ndarray, stiffness: sp.spmatrix, friction: sp.spmatrix,
                         mass: sp.spmatrix, solve, mu_cr: float, frequency_hz: float, offset: float = 1e-3) -> float:
    """The relative residual (:func:`relative_residual`) in the whole FE brake of the squeal mode of
    the onset at ``mu_cr`` with ``frequency_hz`` [Hz] of ``model`` (the undamped model, on the
    coupled modes ``modes`` (n_dofs, N), float32 as cached): the growing root just above the
    onset, at mu = mu_cr (1 + ``offset``) + 1e-6, its eigenvector expanded on the FE DOFs.
    ``stiffness``, ``friction``: the whole brake's K at mu = 0 and dK/dmu on the same DOFs [N/m];
    ``solve``: (K0 - sigma M)^-1 there."""
    mu = mu_cr * (1 + offset) + 1e-6
    s, v = sla.eig(model.stiffness(mu))
    target = (2 * np.pi * frequency_hz) ** 2
    growing = np.flatnonzero(s.imag < 0)  # sigma = -Im sqrt(s) > 0
    pool = growing if growing.size else np.arange(s.size)
    pick = pool[np.argmin(np.abs(s[pool] - target))]
    u = modes @ v[:, pick].real.astype(modes.dtype) + 1j * (modes @ v[:, pick].imag.astype(modes.dtype))
    return relative_residual(lambda x: stiffness @ x + mu * (friction @ x), mass, u.astype(complex),
                             complex(s[pick]), solve)

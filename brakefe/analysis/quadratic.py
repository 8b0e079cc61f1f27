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
  (n x n, the sparsity of K; MKL PARDISO where present, SuperLU otherwise) per shift; each
  shift's :data:`PER_SHIFT` nearest eigenvalues are trusted inside the disk they fill (radius:
  the farthest of them, every eigenvalue inside it is among them). The next shift is placed
  :data:`ADVANCE` radii above and kept if the two disks' union is at least :data:`OVERLAP` of the
  smaller radius wide between their centres (else a shift goes between them), until the band's
  top is near a centre. An eigenvalue two disks hold is taken from the one it lies deepest in.
  The box's real parts must lie within the disks' union: its least half-width over the band is
  reported as ``coverage`` (a root with |Re lambda| beyond it may be missed).
"""

from __future__ import annotations

import logging
import math
import time
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from brakefe.errors import BrakefeError
from brakefe.fe import pardiso
from brakefe.fom.foreign import ForeignModel

_log = logging.getLogger(__name__)

__all__ = ["DENSE_LIMIT", "NEUTRAL_TOL", "RESIDUAL_MARGIN", "SPARSE_NEUTRAL_TOL", "RIGID_TOL", "QuadraticRoots", "quadratic_roots", "sensitivities"]

#: Largest model the dense solver takes [DOFs] (a 2n x 2n QZ: ~1 min at 2000 on two cores).
DENSE_LIMIT = 2000
#: A root with |Re lambda| <= NEUTRAL_TOL |lambda| is neutral, not growing (an undamped
#: gyroscopic or conservative root, whose real part is round-off).
NEUTRAL_TOL = 1e-9
#: ... nor one whose real part is within this many times its relative residual of |lambda|.
RESIDUAL_MARGIN = 10.0
#: The sparse walk's neutral tolerance instead of NEUTRAL_TOL: on the nominal whole brake at
#: mu = 0.3 two walks with other shifts (0-5 kHz, 0-2.1 kHz) gave the same neutral roots real
#: parts of either sign up to 1.7e-7 |lambda| (close pairs amplify the Arnoldi residual, up to
#: 1e-8); a growth below 1e-6 of the frequency is also below any structural damping.
SPARSE_NEUTRAL_TOL = 1e-6
#: A root with |lambda|^2 below RIGID_TOL ||K|| / ||M|| is a zero mode (an unsupported rigid
#: motion), neither growing nor decaying: its real part is round-off (the damped analysis' rule).
RIGID_TOL = 1e-9
#: Eigenvalues sought per shift of the sparse solver.
PER_SHIFT = 24
#: The next shift is placed this many radii of the last one's disk above it ...
ADVANCE = 1.5
#: ... and accepted if the two disks' union is at least this fraction of the smaller radius wide
#: (in real part) everywhere between their centres; else a shift is placed between them.
OVERLAP = 0.5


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
        The sparse solver: the least half-width in real part [1/s] of its disks' union over the
        band (roots with |Re lambda| beyond it may be missed); inf for the dense solver.
    sensitivities
        The dense solver: parameter name -> d lambda / d p of each eigenvalue (k,) [1/s per unit
        of p] (:func:`sensitivities`); empty for the sparse solver (it finds no left vectors).
    neutral
        The relative real part below which a root is neutral (:data:`NEUTRAL_TOL`, the sparse
        walk's :data:`SPARSE_NEUTRAL_TOL`).
    rigid_below
        |lambda| [1/s] below which a root is a zero mode (:data:`RIGID_TOL`).
    """

    values: dict
    eigenvalues: np.ndarray
    vectors: np.ndarray
    residuals: np.ndarray
    coverage: float = math.inf
    sensitivities: dict = field(default_factory=dict)
    neutral: float = NEUTRAL_TOL
    rigid_below: float = 0.0

    @property
    def frequencies_hz(self) -> np.ndarray:
        """Im(lambda) / 2 pi [Hz]."""
        return self.eigenvalues.imag / (2 * math.pi)

    @property
    def unstable(self) -> np.ndarray:
        """Which roots grow: Re lambda above max(:attr:`neutral`, :data:`RESIDUAL_MARGIN` x
        residual) x |lambda| (below it, a neutral root's real part is round-off), zero modes
        (|lambda| below :attr:`rigid_below`) aside."""
        lam = self.eigenvalues
        return ((lam.real > np.maximum(self.neutral, RESIDUAL_MARGIN * self.residuals) * np.abs(lam))
                & (np.abs(lam) > self.rigid_below))

    @property
    def damping_ratios(self) -> np.ndarray:
        """-Re(lambda) / |lambda| (< 0: growing)."""
        return -self.eigenvalues.real / np.maximum(np.abs(self.eigenvalues), 1e-300)


def _dense(m, c, k) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Every eigentriple (lambda, x, y) of the quadratic by QZ on the scaled linearisation: the
    right eigenvectors x and the left ones y, y^H (lambda^2 M + lambda C + K) = 0 (the lower
    half of the linearisation's left eigenvector)."""
    n = m.shape[0]
    m, c, k = (a.toarray() for a in (m, c, k))
    norms = [np.linalg.norm(a) for a in (m, c, k)]
    # Fan, Lin & Van Dooren's scaling (lambda = gamma mu): the linearisation's backward error
    # becomes the quadratic's when the three norms differ by orders (here omega^2 ~ 1e8)
    gamma = math.sqrt(norms[2] / norms[0]) if norms[0] > 0 and norms[2] > 0 else 1.0
    delta = 2.0 / max(norms[2] + norms[1] * gamma, 1e-300)
    ms, cs, ks = (gamma ** 2 * delta) * m, (gamma * delta) * c, delta * k
    eye, zero = np.eye(n), np.zeros((n, n))
    mu, w, z = sla.eig(np.block([[zero, eye], [-ks, -cs]]), np.block([[eye, zero], [zero, ms]]), left=True)
    finite = np.isfinite(mu)
    return gamma * mu[finite], z[:n, finite], w[n:, finite]


def sensitivities(model: ForeignModel, values: dict[str, float], eigenvalues: np.ndarray, right: np.ndarray,
                  left: np.ndarray) -> dict[str, np.ndarray]:
    """d lambda / d p of simple eigenvalues, for every parameter p of ``model``:

        d lambda / d p = -y^H (lambda^2 M_p + lambda C_p + K_p) x / y^H (2 lambda M + C) x

    (M_p = dM/dp from the terms' coefficient derivatives), x, y the right and left eigenvectors
    (columns of ``right``, ``left``) [1/s per unit of p]. A defective (merging) eigenvalue, where
    y^H (2 lambda M + C) x vanishes, has none: inf there."""
    m, c = model.matrix("mass", values), model.matrix("damping", values)
    lam = np.asarray(eigenvalues)
    yh = left.conj()
    den = np.einsum("ij,ij->j", yh, (m @ right) * (2 * lam) + c @ right)
    scale = np.linalg.norm(left, axis=0) * np.linalg.norm((m @ right) * np.abs(2 * lam) + c @ right, axis=0)
    out = {}
    for p in sorted(model.parameters):
        mp, cp, kp = (model.matrix(s, values, derivative=p) for s in ("mass", "damping", "stiffness"))
        num = np.einsum("ij,ij->j", yh, (mp @ right) * lam ** 2 + (cp @ right) * lam + kp @ right)
        with np.errstate(divide="ignore", invalid="ignore"):
            out[p] = np.where(np.abs(den) > 1e-12 * scale, -num / den, np.inf)
    return out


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


@dataclass(frozen=True, eq=False)
class _Disk:
    """One shift of the walk: the roots it resolved, inside the disk of its farthest one."""

    omega: float
    radius: float
    eigenvalues: np.ndarray
    vectors: np.ndarray


def _disk(m, c, k, omega: float, count: int) -> _Disk:
    start = time.perf_counter()
    lam, x = _near(m, c, k, 1j * omega, count)
    radius = float(np.abs(lam - 1j * omega).max())
    inside = np.abs(lam - 1j * omega) < radius * (1 - 1e-9)
    _log.info(f"shift at {omega / (2 * math.pi):.1f} Hz: {int(inside.sum())} roots in a disk of "
              f"{radius / (2 * math.pi):.1f} Hz ({time.perf_counter() - start:.1f} s)")
    return _Disk(omega, radius, lam[inside], x[:, inside])


def _half_width(disks: list[_Disk], t: np.ndarray) -> np.ndarray:
    """The half-width in real part [1/s] of the disks' union at the frequencies ``t`` [rad/s]."""
    w = [np.sqrt(np.maximum(d.radius ** 2 - (t - d.omega) ** 2, 0.0)) for d in disks]
    return np.max(w, axis=0)


def _joined(a: _Disk, b: _Disk) -> bool:
    """Whether two consecutive disks overlap by :data:`OVERLAP` of the smaller radius (the
    union's half-width between their centres)."""
    t = np.linspace(a.omega, b.omega, 257)
    return float(_half_width([a, b], t).min()) >= OVERLAP * min(a.radius, b.radius)


def _sparse(m, c, k, band: tuple[float, float]) -> tuple[np.ndarray, np.ndarray, float]:
    """The eigenpairs in the band (upper half plane) by shifts walked up the imaginary axis
    (module docstring); an eigenvalue two disks hold is taken from the one it lies deepest in
    (the least distance to the centre over the radius)."""
    bottom, top = 2 * math.pi * band[0], 2 * math.pi * band[1]
    count = min(PER_SHIFT, 2 * m.shape[0] - 2)
    disks = [_disk(m, c, k, bottom, count)]
    while disks[-1].omega + (1 - OVERLAP) * disks[-1].radius < top and math.isfinite(disks[-1].radius):
        last = disks[-1]
        chain = [last, _disk(m, c, k, last.omega + ADVANCE * last.radius, count)]
        i = 0
        while i < len(chain) - 1:  # every consecutive pair joined; where the spectrum thickened,
            a, b = chain[i], chain[i + 1]  # a shift between them
            if _joined(a, b):
                i += 1
                continue
            if b.omega - a.omega < 1e-9 * top:
                raise BrakefeError(f"the shifts at {a.omega / (2 * math.pi):.6g} Hz do not resolve the "
                                   "spectrum (every shift's roots coincide)")
            chain.insert(i + 1, _disk(m, c, k, 0.5 * (a.omega + b.omega), count))
        disks.extend(chain[1:])
    disks.sort(key=lambda d: d.omega)
    centres = np.array([1j * d.omega for d in disks])
    radii = np.array([d.radius for d in disks])
    lams, vecs = [], []
    for j, d in enumerate(disks):
        own = np.argmin(np.abs(d.eigenvalues[:, None] - centres[None, :]) / radii[None, :], axis=1) == j
        lams.append(d.eigenvalues[own])
        vecs.append(d.vectors[:, own])
    coverage = float(_half_width(disks, np.linspace(bottom, top, 4097)).min())
    return np.concatenate(lams), np.hstack(vecs), coverage


def quadratic_roots(model: ForeignModel, values: dict[str, float] | None = None,
                    band_hz: tuple[float, float] = (0.0, math.inf),
                    real_range: tuple[float, float] = (-math.inf, math.inf),
                    with_sensitivities: bool = True) -> QuadraticRoots:
    """Every eigenvalue of ``model`` at ``values`` (default: nominal) with frequency in
    ``band_hz`` [Hz] and real part in ``real_range`` [1/s] (module docstring for the solvers); the
    dense solver's sensitivities unless ``with_sensitivities`` is False.

    Raises
    ------
    BrakefeError
        A model above :data:`DENSE_LIMIT` DOFs without a finite band.
    """
    n = model.n
    at = model.parameters if values is None else values
    m, c, k = (model.matrix(s, at) for s in ("mass", "damping", "stiffness"))
    coverage, y = math.inf, None
    if n <= DENSE_LIMIT:
        lam, x, y = _dense(m, c, k)
    elif not math.isfinite(band_hz[1]):
        raise BrakefeError(f"{model.path}: {n} DOFs: give the frequency band (--band F0:F1) whose eigenvalues "
                           f"to find (above {DENSE_LIMIT} DOFs the solver walks shifts up the band)")
    else:
        lam, x, coverage = _sparse(m, c, k, band_hz)
    f = lam.imag / (2 * math.pi)
    keep = ((lam.imag >= 0) & (f >= band_hz[0]) & (f <= band_hz[1])
            & (lam.real >= real_range[0]) & (lam.real <= real_range[1]))
    order = np.argsort(lam.imag[keep], kind="stable")
    lam, x = lam[keep][order], x[:, keep][:, order]
    x = x / np.maximum(np.linalg.norm(x, axis=0), 1e-300)
    norms = [spla.norm(a) for a in (m, c, k)]
    r = np.array([np.linalg.norm((l * l) * (m @ v) + l * (c @ v) + k @ v)
                  / (abs(l) ** 2 * norms[0] + abs(l) * norms[1] + norms[2]) for l, v in zip(lam, x.T)])
    slopes = {} if y is None or not with_sensitivities else sensitivities(model, at, lam, x, y[:, keep][:, order])
    rigid = math.sqrt(RIGID_TOL * norms[2] / norms[0]) if norms[0] > 0 else 0.0
    return QuadraticRoots(dict(at), lam, x, r, coverage, slopes, NEUTRAL_TOL if y is not None else SPARSE_NEUTRAL_TOL,
                          rigid)

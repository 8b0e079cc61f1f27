"""Complex eigenvalue analysis of the reduced model (Eq. 11) versus the friction coefficient.

With q = r e^{lambda t}, (lambda^2 I + K(mu)) r = 0, so lambda^2 = -s for every eigenvalue s of
K(mu). Each s gives the root lambda = i sqrt(s) (principal root, frequency omega = Re sqrt(s) >= 0,
growth rate sigma = -Im sqrt(s)); a merged pair s, conj(s) gives one stable and one unstable
root at the same frequency. Damping ratio zeta = -sigma / |lambda| (negative = unstable).

Modes are numbered 1..N in ascending order of the statically coupled (mu = 0) frequencies, zero
(rigid-body) modes included, as in the paper, and followed along mu by eigenvector correlation
(MAC) with eigenvalue proximity, solved as an assignment problem, never by sorting.

A pair (i, j) is unstable where its two eigenvalues s form a complex pair. The onset mu_cr is
refined by root finding on the pair's discriminant d(mu) = Re(((s_i - s_j) / 2)^2) (> 0 while the
two are real and distinct, < 0 once merged): for a two-mode model d is exactly the quadratic of
DESIGN.md section 5.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
import scipy.linalg as sla
from scipy.optimize import brentq, linear_sum_assignment
from threadpoolctl import threadpool_limits

from brakefe.parallel import map_jobs
from brakefe.rom.model import ReducedModel
from brakefe.rom.symmetry import half_turn_blocks

__all__ = [
    "Instability",
    "StabilityResult",
    "eigen",
    "roots",
    "stability_analysis",
    "static_order",
]

#: |Im s| / |s| above which an eigenvalue counts as complex (merged).
COMPLEX_TOL = 1e-7
#: Friction grids shorter than this are tracked in one process (forking costs ~0.1 s).
PARALLEL_MIN_POINTS = 200
#: Static eigenvalues below this fraction of the largest count as zero (rigid) modes [-].
ZERO_TOL = 1e-9


@dataclass(frozen=True)
class Instability:
    """One merging pair: 1-based static mode numbers, onset mu_cr, frequency at merging [Hz]."""

    modes: tuple[int, int]
    mu_cr: float
    frequency_hz: float

    def as_dict(self) -> dict:
        """JSON-ready: ``{"modes": [i, j], "mu_cr": ..., "frequency_hz": ...}``."""
        return {"modes": list(self.modes), "mu_cr": self.mu_cr, "frequency_hz": self.frequency_hz}


@dataclass(frozen=True, eq=False)
class StabilityResult:
    """Tracked spectrum over a friction range.

    Attributes
    ----------
    mu
        Friction coefficients, shape (n_mu,).
    eigenvalues
        Eigenvalues s of K(mu) per tracked static mode, shape (n_mu, N), complex [rad^2/s^2].
    static_frequencies_hz
        Statically coupled (mu = 0) frequencies [Hz], ascending, shape (N,).
    zero_modes
        Static modes with zero frequency (1-based), excluded from the instability search.
    instabilities
        Merging pairs with their onset, sorted by mu_cr.
    """

    mu: np.ndarray
    eigenvalues: np.ndarray
    static_frequencies_hz: np.ndarray
    zero_modes: tuple[int, ...]
    instabilities: tuple[Instability, ...]

    @property
    def frequencies_hz(self) -> np.ndarray:
        """omega / 2 pi [Hz] per mu and mode, shape (n_mu, N)."""
        return roots(self.eigenvalues).imag / (2 * np.pi)

    @property
    def growth_rates(self) -> np.ndarray:
        """sigma [1/s] per mu and mode (> 0 unstable), shape (n_mu, N)."""
        return roots(self.eigenvalues).real

    @property
    def damping_ratios(self) -> np.ndarray:
        """zeta = -sigma / |lambda| per mu and mode (negative = unstable)."""
        lam = roots(self.eigenvalues)
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.where(np.abs(lam) > 0, -lam.real / np.abs(lam), 0.0)

    @property
    def mu_cr_min(self) -> float | None:
        """Smallest critical friction coefficient, None if stable over the range."""
        return min((i.mu_cr for i in self.instabilities), default=None)


def roots(s: np.ndarray) -> np.ndarray:
    """lambda = i sqrt(s) with Re sqrt(s) >= 0 (frequency >= 0)."""
    return 1j * np.sqrt(np.asarray(s, dtype=complex))


def eigen(k: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Eigenvalues and right eigenvectors (unit 2-norm columns) of a dense real K.

    LAPACK ``geev`` directly: it already returns unit vectors, and skipping ``scipy.linalg.eig``'s
    checks and copies saves 15 % on a 75 x 75 matrix.
    """
    geev = sla.get_lapack_funcs("geev", (k,))  # 0.4 us: no need to cache
    wr, wi, _, vr, info = geev(k, compute_vl=0, compute_vr=1)
    if info != 0:
        raise np.linalg.LinAlgError(f"geev did not converge (info = {info})")
    s = wr + 1j * wi
    v = vr.astype(complex)
    j = np.flatnonzero(wi > 0)  # first column of each conjugate pair: v = vr[j] +- i vr[j + 1]
    v[:, j] += 1j * vr[:, j + 1]
    v[:, j + 1] = v[:, j].conj()
    return s, v


def static_order(model: ReducedModel, k: float | None = None, k_h: float | None = None):
    """Statically coupled eigenvalues (ascending) and eigenvectors at mu = 0 (symmetric K)."""
    k0 = model.stiffness(0.0, k, k_h)
    s, v = sla.eigh(0.5 * (k0 + k0.T))
    return s.astype(complex), v.astype(complex)


def _track(prev_s, prev_v, s, v, scale):
    """Assignment of new eigenpairs to the previous ones: MAC plus eigenvalue proximity."""
    mac = np.abs(prev_v.conj().T @ v) ** 2
    dist = np.abs(prev_s[:, None] - s[None, :]) / scale
    _, col = linear_sum_assignment((1.0 - mac) + dist)
    return s[col], v[:, col]


def _pair_discriminant(model, mu, centre, k, k_h):
    s = sla.eigvals(model.stiffness(mu, k, k_h), check_finite=False)
    near = s[np.argsort(np.abs(s - centre))[:2]]
    return float((((near[0] - near[1]) / 2) ** 2).real), complex(near.mean())


def stability_analysis(
    model: ReducedModel,
    mu: np.ndarray,
    *,
    k: float | None = None,
    k_h: float | None = None,
    workers: int | None = 1,
    first_only: bool = False,
    f_max: float | None = None,
) -> StabilityResult:
    """Track the spectrum of K(mu) over ``mu`` (ascending, starting at 0 is recommended) and find
    every merging pair with its onset refined to ~1e-10 in mu.

    Parameters
    ----------
    model
        The reduced model.
    mu
        Friction coefficients; sorted internally and prepended with 0 for the static order.
    k, k_h
        Lining stiffness scale and hydraulic stiffness (default: the model's nominal values).
    workers
        Processes for the two blocks of a half-turn symmetric model (None: one per core; 1: in
        this process, as inside the workers of a parameter sweep).
    first_only
        Refine only the pairs that can have the smallest mu_cr (onset within one grid step of the
        earliest): enough for mu_cr,min, as in the stiffness maps; the others are left out.
    f_max
        Only pairs merging at or below about 1.1 f_max [Hz] are reported (a trust band; with
        ``first_only``, the earliest of those are refined); None: all.

    Notes
    -----
    A half-turn symmetric model (:mod:`brakefe.rom.symmetry`) is tracked as its two exact blocks:
    in-phase modes never couple to anti-phase ones. Small dense eigen-solves run with one BLAS
    thread: on 2 cores a 150 x 150 ``eig`` took 16 ms single-threaded against 122 ms with
    OpenBLAS's two threads.
    """
    with threadpool_limits(limits=1, user_api="blas"):
        return _stability_analysis(model, mu, k, k_h, workers, first_only, f_max)


def _stability_analysis(model, mu, k, k_h, workers, first_only, f_max=None) -> StabilityResult:
    mu = np.unique(np.concatenate([[0.0], np.asarray(mu, dtype=float)]))
    if np.any(mu < 0):
        raise ValueError("mu must be >= 0; reverse the drum rotation for negative friction")
    blocks = half_turn_blocks(model)
    parts = [b.model for b in blocks] if blocks else [model]
    s0_all = np.concatenate([static_order(m, k, k_h)[0] for m in parts])
    scale = max(np.abs(s0_all).max(), 1e-300)
    order = np.argsort(s0_all.real, kind="stable")
    rank = np.empty(order.size, dtype=int)
    rank[order] = np.arange(order.size)  # global 0-based static number of each block column
    track = np.empty((mu.size, model.n), dtype=complex)
    found: list[Instability] = []
    start = 0
    tracked = map_jobs(_track_job, [(part, mu, k, k_h, scale, first_only, f_max) for part in parts],
                       workers if mu.size >= PARALLEL_MIN_POINTS else 1)
    for part, (block_track, pairs) in zip(parts, tracked):
        cols = rank[start:start + part.n]
        start += part.n
        track[:, cols] = block_track
        found += [replace(x, modes=tuple(sorted(int(cols[j]) + 1 for j in x.modes))) for x in pairs]
    found.sort(key=lambda x: x.mu_cr)
    s0 = s0_all[order]
    return StabilityResult(
        mu=mu,
        eigenvalues=track,
        static_frequencies_hz=np.sqrt(np.maximum(s0.real, 0.0)) / (2 * np.pi),
        zero_modes=tuple(int(z) + 1 for z in np.flatnonzero(np.abs(s0) < ZERO_TOL * scale)),
        instabilities=tuple(found),
    )


def _track_job(job: tuple) -> tuple[np.ndarray, list[Instability]]:
    return _track_block(*job)


def _track_block(model, mu, k, k_h, scale, first_only=False,
                 f_max=None) -> tuple[np.ndarray, list[Instability]]:
    """Tracked eigenvalues of one (block) model in its own static order, and its merging pairs
    with 0-based block-local mode indices (with ``first_only`` and ``f_max``: the earliest ones
    that can lie below f_max [Hz])."""
    s0, v = static_order(model, k, k_h)
    zero = np.abs(s0) < ZERO_TOL * scale
    track = np.empty((mu.size, model.n), dtype=complex)
    track[0], prev_s = s0, s0
    for i in range(1, mu.size):
        s, w = eigen(model.stiffness(mu[i], k, k_h))
        prev_s, v = _track(prev_s, v, s, w, scale)
        track[i] = prev_s
    complex_ = np.abs(track.imag) > COMPLEX_TOL * np.maximum(np.abs(track), scale * ZERO_TOL)
    complex_[:, zero] = False
    found: list[Instability] = []
    done = np.zeros(model.n, dtype=bool)
    onset = np.where(complex_.any(axis=0), np.argmax(complex_, axis=0), mu.size)
    if f_max is not None:  # a merging frequency moves little from the tracked value at onset
        at_onset = track[np.minimum(onset, mu.size - 1), np.arange(model.n)].real
        onset = np.where(np.sqrt(np.maximum(at_onset, 0.0)) / (2 * np.pi) <= 1.1 * f_max, onset, mu.size)
    for j in range(model.n):
        if done[j] or not complex_[:, j].any() or onset[j] == mu.size:
            continue
        i = int(onset[j])
        if first_only and i > onset.min() + 1:
            continue
        # partner: the other complex branch closest to conj(s_j) at the onset step
        cand = np.flatnonzero(complex_[i] & ~done)
        cand = cand[cand != j]
        if cand.size == 0:
            continue
        p = int(cand[np.argmin(np.abs(track[i, cand] - np.conj(track[i, j])))])
        done[[j, p]] = True
        mu_cr, freq = _onset(model, mu, i, 0.5 * (track[i, j] + track[i, p]).real, k, k_h)
        found.append(Instability((j, p), mu_cr, freq))
    return track, found


def _onset(model, mu, i, centre, k, k_h) -> tuple[float, float]:
    """mu_cr and the merging frequency [Hz] of the pair near ``centre`` that is complex at mu[i]."""
    hi = mu[i]
    d_hi, _ = _pair_discriminant(model, hi, centre, k, k_h)
    # lower bracket: the last grid point before the onset with a strictly real pair (a grid
    # point can sit on mu_cr itself, where d vanishes up to round-off)
    back = i - 1
    lo = mu[back]
    d_lo, _ = _pair_discriminant(model, lo, centre, k, k_h)
    while d_lo <= 0 and back > 0:
        back -= 1
        lo = mu[back]
        d_lo, _ = _pair_discriminant(model, lo, centre, k, k_h)
    if d_lo > 0 > d_hi:
        mu_cr = brentq(lambda m: _pair_discriminant(model, m, centre, k, k_h)[0], lo, hi,
                       xtol=1e-12, rtol=1e-12)
    else:  # onset not bracketed by the discriminant (a third mode nearby): grid value
        mu_cr = hi
    _, s_cr = _pair_discriminant(model, mu_cr, centre, k, k_h)
    return float(mu_cr), float(np.sqrt(max(s_cr.real, 0.0)) / (2 * np.pi))

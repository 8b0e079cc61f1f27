"""Complex eigenvalue analysis of the damped model q'' + (D + mu D1) q' + K(mu) q = 0.

The roots lambda of det(lambda^2 I + lambda C + K) = 0, C = D + mu D1, are the eigenvalues of the
companion linearisation [[0, I], [-K, -C]] (2N). Conventions (as the undamped analysis):

- growth rate sigma = Re(lambda) [1/s] (> 0: the mode grows, squeal);
- frequency Im(lambda) / (2 pi) [Hz];
- damping ratio zeta = -Re(lambda) / |lambda| (negative: unstable). Commercial tables may give
  another measure of the same root, e.g. -2 Re(lambda) / |Im(lambda)|, which is about 2 zeta for
  light damping: compare roots, or convert, never the bare numbers.

A damped mode can become unstable without merging with another (a falling friction-velocity
law, the destabilisation paradox), so the stability boundary is where a tracked root's growth
rate crosses zero, refined by root finding. Each root is tracked from mu_min (assignment of the
nearest roots between friction steps) and named by the statically coupled mode it starts from;
an instability lists that mode and, where its frequency then coincides with another tracked
root's (within ``PAIR_TOL``), the partner it merges with -- a flutter pair; else the mode twice.
Rigid-body roots (|lambda| below 1e-7 of the largest) are neutral and left out.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla
from scipy.optimize import brentq, linear_sum_assignment
from threadpoolctl import threadpool_limits

from brakefe.analysis.stability import MAX_SUBDIVISIONS, Instability, static_order
from brakefe.rom.model import ReducedModel

__all__ = ["DampedStabilityResult", "damped_roots", "damped_stability", "PAIR_TOL"]

#: Relative frequency difference below which a growing root is said to merge with a partner.
PAIR_TOL = 1e-3
#: A root grows when its growth rate exceeds this share of |lambda| (round-off of the neutral
#: roots of an undamped model lies far below it; a boundary is refined to where it is crossed).
GROWTH_TOL = 1e-9
#: Roots smaller than this share of the largest are rigid-body motion (neutral).
_ZERO = 1e-7


@dataclass(frozen=True)
class DampedStabilityResult:
    """Tracked roots of the damped model over a friction range.

    Attributes
    ----------
    mu
        Friction coefficients, shape (n_mu,).
    roots
        lambda [rad/s] of each tracked root per mu, shape (n_mu, n), complex; tracked root j starts
        from statically coupled mode ``modes[j]``.
    modes
        1-based static mode number of each tracked root.
    static_frequencies_hz
        Statically coupled (mu = 0, undamped) frequencies [Hz], ascending, shape (N,).
    zero_modes
        Static modes with zero frequency (1-based), not tracked.
    instabilities
        Every interval in which a tracked root grows, sorted by onset.
    """

    mu: np.ndarray
    roots: np.ndarray
    modes: tuple[int, ...]
    static_frequencies_hz: np.ndarray
    zero_modes: tuple[int, ...]
    instabilities: tuple[Instability, ...]

    @property
    def frequencies_hz(self) -> np.ndarray:
        """Im(lambda) / 2 pi [Hz] per mu and tracked root."""
        return self.roots.imag / (2 * np.pi)

    @property
    def growth_rates(self) -> np.ndarray:
        """sigma = Re(lambda) [1/s] per mu and tracked root (> 0 unstable)."""
        return self.roots.real

    @property
    def damping_ratios(self) -> np.ndarray:
        """zeta = -Re(lambda) / |lambda| per mu and tracked root (negative = unstable)."""
        return -self.roots.real / np.maximum(np.abs(self.roots), 1e-300)

    @property
    def mu_cr_min(self) -> float | None:
        """Smallest onset, None if stable over the range."""
        return min((i.mu_cr for i in self.instabilities), default=None)


def damped_roots(model: ReducedModel, mu: float, vectors: bool = False, **values: float):
    """All 2N roots lambda [rad/s] of the damped model at ``mu`` (and other parameter values);
    with ``vectors`` only the N of the upper half-plane (each conjugate pair once; real roots,
    if any, fill up to N, the largest first) and the unit displacement parts q of their right
    vectors, (N, N)."""
    n = model.n
    a = np.zeros((2 * n, 2 * n))
    a[:n, n:] = np.eye(n)
    a[n:, :n] = -model.stiffness(mu, **values)
    a[n:, n:] = -model.damping_matrix(mu, **values)
    if not vectors:
        return sla.eigvals(a, overwrite_a=True, check_finite=False)
    lam, v = sla.eig(a, overwrite_a=True, check_finite=False)
    tiny = 1e-12 * max(np.abs(lam).max(), 1e-300)
    upper = np.flatnonzero(lam.imag > tiny)
    real = np.flatnonzero(np.abs(lam.imag) <= tiny)
    pick = np.concatenate([upper, real[np.argsort(-lam[real].real)]])[:n]
    q = v[:n, pick]
    return lam[pick], q / np.maximum(np.linalg.norm(q, axis=0), 1e-300)


def _match(previous: tuple[np.ndarray, np.ndarray], now: tuple[np.ndarray, np.ndarray]) -> np.ndarray:
    """The order of the roots ``now`` that follows ``previous``: the assignment of least
    (1 - MAC) + |s_prev - s_now| / max |s| with s = -lambda^2 on the upper half-plane roots (with
    D = 0, the eigenvalues of K and the undamped tracker's measure), so that modes crossing in
    frequency keep their names."""
    (lp, vp), (ln, vn) = previous, now
    sp, sn = -lp ** 2, -ln ** 2
    scale = max(np.abs(sp).max(), 1e-300)
    cost = np.abs(sp[:, None] - sn[None, :]) / scale + (1.0 - np.abs(vp.conj().T @ vn) ** 2)
    _, cols = linear_sum_assignment(cost)
    return cols


def _advance(model, state, a, b, values, depth=0):
    """The roots at ``b`` in the tracked order of ``state`` (roots, vectors) at ``a``; a step in
    which one root starts to grow while another stops, or a pair leaves the imaginary axis while
    another returns to it, is halved (up to MAX_SUBDIVISIONS), as in the undamped analysis, so
    that a pair that splits and another that merges within one step keep their names."""
    now = damped_roots(model, b, vectors=True, **values)
    order = _match(state, now)
    lam, vec = now[0][order], now[1][:, order]
    both_ways = False
    for test in (_grows, _off_axis):  # growing roots, and (undamped) the members of merged pairs
        before, after = test(state[0]), test(lam)
        both_ways |= bool(np.any(after & ~before) and np.any(before & ~after))
    if depth < MAX_SUBDIVISIONS and both_ways:
        m = 0.5 * (a + b)
        return _advance(model, _advance(model, state, a, m, values, depth + 1), m, b, values, depth + 1)
    return lam, vec


def _grows(lam: np.ndarray) -> np.ndarray:
    return lam.real > GROWTH_TOL * np.abs(lam)


def _off_axis(lam: np.ndarray) -> np.ndarray:
    """Roots that grow or decay (both members of a merged undamped pair; every damped root)."""
    return np.abs(lam.real) > GROWTH_TOL * np.abs(lam)


def damped_stability(model: ReducedModel, mu: np.ndarray, **values: float) -> DampedStabilityResult:
    """Track the roots of the damped model over ``mu`` and find every interval of growth.

    Parameters
    ----------
    model
        A reduced model (undamped models are analysed as damped with D = 0).
    mu
        Friction grid, ascending (its first value is where the roots are named).
    values
        Other parameter values (default: the model's nominal values).
    """
    mu = np.asarray(mu, dtype=float)
    s0, _ = static_order(model.with_parameters(**values) if values else model)
    f0 = np.sqrt(np.maximum(s0.real, 0.0)) / (2 * np.pi)
    zero = tuple(int(i) + 1 for i in np.flatnonzero(f0 < _ZERO * max(f0.max(), 1e-300)))
    with threadpool_limits(limits=1, user_api="blas"):
        state = damped_roots(model, mu[0], vectors=True, **values)
        tracks = np.empty((mu.size, state[0].size), dtype=complex)
        tracks[0] = state[0]
        for i in range(1, mu.size):
            state = _advance(model, state, mu[i - 1], mu[i], values)
            tracks[i] = state[0]
        size = np.abs(tracks[0]).max()
        keep = np.flatnonzero(np.abs(tracks[0]) > _ZERO * size)
        tracks = tracks[:, keep]
        # name each root by the static mode it starts from (nearest frequency)
        moving = np.array([i for i in range(f0.size) if i + 1 not in zero])
        cost = np.abs(tracks[0].imag[:, None] / (2 * np.pi) - f0[moving][None, :])
        rows, cols = linear_sum_assignment(cost)
        names = np.zeros(keep.size, dtype=int)
        names[rows] = moving[cols] + 1
        order = np.argsort(names)
        tracks, names = tracks[:, order], names[order]
        events = _events(model, mu, tracks, names, values)
    return DampedStabilityResult(mu, tracks, tuple(int(n) for n in names), f0, zero, events)


def _root_near(model: ReducedModel, m: float, guess: complex, values: dict) -> complex:
    lam = damped_roots(model, m, **values)
    return lam[np.argmin(np.abs(lam - guess))]


def _boundary(model, mu, track, i, values) -> tuple[float, bool]:
    """The zero crossing of a tracked root's growth rate between mu[i - 1] and mu[i].

    Where the root decays on the stable side (a damped mode) the crossing of sigma = 0 itself is
    found; where it is neutral there (an undamped pair about to merge, sigma zero to round-off)
    the crossing of the threshold of :func:`_grows`, which lies within round-off of the merge
    (sigma grows as the square root of the distance to it).
    """
    a, b = mu[i - 1], mu[i]
    la, lb = track[i - 1], track[i]
    stable = la if not _grows(np.array([la]))[0] else lb
    offset = 0.0 if stable.real < -GROWTH_TOL * abs(stable) else GROWTH_TOL

    def sigma(m: float) -> float:
        guess = la + (lb - la) * (m - a) / (b - a)
        lam = _root_near(model, m, guess, values)
        return lam.real - offset * abs(lam)

    try:
        return float(brentq(sigma, a, b, xtol=1e-14, rtol=1e-13)), True
    except ValueError:  # no sign change of the followed root: the grid value
        return float(b), False


def _events(model, mu, tracks, names, values) -> tuple[Instability, ...]:
    out = []
    grows = _grows(tracks)
    for j in range(tracks.shape[1]):
        g = grows[:, j]
        starts = np.flatnonzero(g[1:] & ~g[:-1]) + 1
        ends = np.flatnonzero(~g[1:] & g[:-1]) + 1
        if g[0]:
            starts = np.concatenate([[0], starts])
        for s in starts:
            onset, refined = (float(mu[0]), True) if s == 0 else _boundary(model, mu, tracks[:, j], s, values)
            later = ends[ends > s]
            end, end_refined = (None, True) if later.size == 0 else _boundary(model, mu, tracks[:, j], later[0], values)
            f = _root_near(model, onset, tracks[s, j], values).imag / (2 * np.pi)
            # its partner: a decaying root of the same frequency just after the onset
            others = [k for k in range(tracks.shape[1]) if k != j and not grows[s, k]]
            partner = names[j]
            if others:
                gap = np.abs(tracks[s, others].imag - tracks[s, j].imag)
                k = int(np.argmin(gap))
                if gap[k] <= PAIR_TOL * abs(tracks[s, j].imag):
                    partner = names[others[k]]
            pair = tuple(sorted((int(names[j]), int(partner))))
            out.append(Instability(pair, onset, float(abs(f)), end, refined, end_refined))
    return tuple(sorted(out, key=lambda x: (x.mu_cr, x.modes)))

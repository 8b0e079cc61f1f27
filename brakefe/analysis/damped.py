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

import math
from dataclasses import dataclass, replace

import numpy as np
import scipy.linalg as sla
from scipy.optimize import brentq, linear_sum_assignment
from threadpoolctl import threadpool_limits

from brakefe.affine import parameter_name
from brakefe.analysis.spectrum import COMPLEX_TOL, MAX_SUBDIVISIONS, ZERO_TOL, Instability, static_order
from brakefe.parallel import map_jobs
from brakefe.rom.model import ReducedModel
from brakefe.rom.symmetry import half_turn_blocks

__all__ = ["DampedStabilityResult", "damped_roots", "damped_stability", "selected", "complex_modes",
           "root_derivatives", "damped_onset_derivative", "damped_onset_derivatives", "PAIR_TOL"]

#: Relative frequency difference below which a growing root is said to merge with a partner.
PAIR_TOL = 1e-3
#: A root grows when its growth rate exceeds this share of |lambda| (round-off of the neutral
#: roots of an undamped model lies far below it; a boundary is refined to where it is crossed).
GROWTH_TOL = 1e-9
#: Roots and static frequencies below this share of the largest are rigid-body motion: the
#: undamped analysis' rigid threshold on omega^2 (ZERO_TOL = 1e-9) in frequency, 3.2e-5 (0.29 Hz
#: on the nominal brake, whose top mode is 9.3 kHz). At 1e-7 the threshold sat at the round-off
#: of the shoes' unrestrained rigid motions (omega^2 = +-1e-5, |lambda| ~ 6e-3 1/s against 1e-7 x
#: 5.8e4): where round-off made one a complex pair of ~0.001 Hz, a falling friction law made it
#: "flutter" at mu ~ 2e-5 (the damped lining-stiffness map at 25 of 26 k on the nominal brake).
_ZERO = math.sqrt(ZERO_TOL)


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
    a = _companion(model.stiffness(mu, **values), model.damping_matrix(mu, **values))
    if not vectors:
        return sla.eigvals(a, overwrite_a=True, check_finite=False)
    lam, v = sla.eig(a, overwrite_a=True, check_finite=False)
    pick = _upper(lam, model.n)
    q = v[:model.n, pick]
    return lam[pick], q / np.maximum(np.linalg.norm(q, axis=0), 1e-300)


def _companion(k: np.ndarray, c: np.ndarray) -> np.ndarray:
    """[[0, I], [-K, -C]]: its eigenvalues are the roots of det(lambda^2 I + lambda C + K)."""
    n = k.shape[0]
    a = np.zeros((2 * n, 2 * n))
    a[:n, n:] = np.eye(n)
    a[n:, :n] = -k
    a[n:, n:] = -c
    return a


def _upper(lam: np.ndarray, n: int) -> np.ndarray:
    """Indices of the ``n`` roots of the upper half-plane (each conjugate pair once; real roots,
    if any, fill up to n, the largest first)."""
    tiny = 1e-12 * max(np.abs(lam).max(), 1e-300)
    upper = np.flatnonzero(lam.imag > tiny)
    real = np.flatnonzero(np.abs(lam.imag) <= tiny)
    return np.concatenate([upper, real[np.argsort(-lam[real].real)]])[:n]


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


def _advance(model, state, a, b, depth=0):
    """The roots at ``b`` in the tracked order of ``state`` (roots, vectors) at ``a``; a step in
    which one root starts to grow while another stops, or a pair leaves the imaginary axis while
    another returns to it, is halved (up to MAX_SUBDIVISIONS), as in the undamped analysis, so
    that a pair that splits and another that merges within one step keep their names."""
    now = damped_roots(model, b, vectors=True)
    order = _match(state, now)
    lam, vec = now[0][order], now[1][:, order]
    both_ways = False
    for test in (_grows, _off_axis):  # growing roots, and (undamped) the members of merged pairs
        before, after = test(state[0]), test(lam)
        both_ways |= bool(np.any(after & ~before) and np.any(before & ~after))
    if depth < MAX_SUBDIVISIONS and both_ways:
        m = 0.5 * (a + b)
        return _advance(model, _advance(model, state, a, m, depth + 1), m, b, depth + 1)
    return lam, vec


def _grows(lam: np.ndarray) -> np.ndarray:
    return lam.real > GROWTH_TOL * np.abs(lam)


def _off_axis(lam: np.ndarray) -> np.ndarray:
    """Roots that grow or decay (both members of a merged undamped pair; every damped root), by
    the undamped tracker's test: |Im s| > COMPLEX_TOL |s| for s = -lambda^2."""
    s = -lam ** 2
    return np.abs(s.imag) > COMPLEX_TOL * np.abs(s)


def damped_stability(model: ReducedModel, mu: np.ndarray, workers: int | None = None,
                     **values: float) -> DampedStabilityResult:
    """Track the roots of the damped model over ``mu`` and find every interval of growth.

    Parameters
    ----------
    model
        A reduced model (undamped models are analysed as damped with D = 0).
    mu
        Friction grid, ascending (its first value is where the roots are named).
    workers
        Processes for the half-turn blocks (default: one per core).
    values
        Other parameter values (default: the model's nominal values).

    Notes
    -----
    A half-turn symmetric model is analysed as its two exact blocks (its damping commutes with the
    rotation too: modal damping per component, friction damping on a symmetric contact grid), in
    parallel, as the undamped analysis. Rigid-body motion (zero static frequency) is left out, as
    there: an unsupported shoe that a falling friction law drags round is outside the model.
    """
    mu = np.asarray(mu, dtype=float)
    model = model.with_parameters(**values) if values else model
    blocks = half_turn_blocks(model)
    parts = [b.model for b in blocks] if blocks else [model]
    s0_all = np.concatenate([static_order(m)[0] for m in parts])
    order = np.argsort(s0_all.real, kind="stable")
    rank = np.empty(order.size, dtype=int)
    rank[order] = np.arange(order.size)  # global 0-based static number of each block mode
    f0 = np.sqrt(np.maximum(s0_all[order].real, 0.0)) / (2 * np.pi)
    zero = tuple(int(i) + 1 for i in np.flatnonzero(f0 < _ZERO * max(f0.max(), 1e-300)))
    tracks, names, events, start = [], [], [], 0
    for part, (t, local, found) in zip(parts, map_jobs(_block_job, [(p, mu) for p in parts], workers)):
        to_global = {j + 1: int(rank[start + j]) + 1 for j in range(part.n)}
        start += part.n
        tracks.append(t)
        names += [to_global[n] for n in local]
        events += [replace(x, modes=tuple(sorted(to_global[m] for m in x.modes))) for x in found]
    tracks = np.hstack(tracks)
    by_name = np.argsort(names)
    return DampedStabilityResult(mu, tracks[:, by_name], tuple(int(names[i]) for i in by_name), f0, zero,
                                 tuple(sorted(events, key=lambda x: (x.mu_cr, x.modes))))


def _block_job(job: tuple) -> tuple[np.ndarray, list[int], tuple[Instability, ...]]:
    return _damped_block(*job)


def _damped_block(model: ReducedModel, mu: np.ndarray) -> tuple[np.ndarray, list[int], tuple[Instability, ...]]:
    """Tracked oscillating roots of one (block) model, the 1-based static mode (in its own order)
    each starts from, and its intervals of growth in those names."""
    s0, _ = static_order(model)
    f0 = np.sqrt(np.maximum(s0.real, 0.0)) / (2 * np.pi)
    moving = np.flatnonzero(f0 >= _ZERO * max(f0.max(), 1e-300))
    with threadpool_limits(limits=1, user_api="blas"):
        state = damped_roots(model, mu[0], vectors=True)
        tracks = np.empty((mu.size, state[0].size), dtype=complex)
        tracks[0] = state[0]
        for i in range(1, mu.size):
            state = _advance(model, state, mu[i - 1], mu[i])
            tracks[i] = state[0]
        # the oscillating roots, named by the static mode they start from (nearest frequency)
        keep = np.flatnonzero(tracks[0].imag > _ZERO * np.abs(tracks[0]).max())
        cost = np.abs(tracks[0, keep].imag[:, None] / (2 * np.pi) - f0[moving][None, :])
        rows, cols = linear_sum_assignment(cost)
        tracks = tracks[:, keep[rows]]
        names = moving[cols] + 1
        events = _events(model, mu, tracks, names)
    return tracks, [int(n) for n in names], events


def _root_near(model: ReducedModel, m: float, guess: complex) -> complex:
    """The root at ``m`` that continues ``guess``: among the roots of about its frequency (within
    PAIR_TOL) and near it (1 % of |guess|) the one that grows most -- the two members of a merged
    undamped pair share a frequency, and it is the growing member that is followed -- else the
    nearest root."""
    lam = damped_roots(model, m)
    near = np.flatnonzero((np.abs(lam.imag - guess.imag) <= PAIR_TOL * abs(guess.imag))
                          & (np.abs(lam - guess) <= 0.01 * abs(guess)))
    if near.size:
        return lam[near[np.argmax(lam[near].real)]]
    return lam[np.argmin(np.abs(lam - guess))]


def _crossing(model, a: float, b: float, la: complex, lb: complex) -> tuple[float, bool]:
    """Where the root followed from ``la`` (at mu = a) to ``lb`` (at b) starts or stops growing.

    Where the root decays on the stable side (a damped mode) the crossing of sigma = 0 itself is
    found; where it is neutral there (an undamped pair about to merge, sigma zero to round-off)
    the crossing of the threshold of :func:`_grows`, which lies within round-off of the merge
    (sigma grows as the square root of the distance to it).
    """
    stable = la if not _grows(np.array([la]))[0] else lb
    offset = 0.0 if stable.real < -GROWTH_TOL * abs(stable) else GROWTH_TOL

    def sigma(m: float) -> float:
        guess = la + (lb - la) * (m - a) / (b - a)
        lam = _root_near(model, m, guess)
        return lam.real - offset * abs(lam)

    try:
        return float(brentq(sigma, a, b, xtol=1e-14, rtol=1e-13)), True
    except ValueError:  # no sign change of the followed root: the grid value
        return float(b), False


#: Samples of a friction step in which a growing root changes partner (to find its dip).
_SWITCH_SAMPLES = 32


def _follow(model, points: np.ndarray, start: complex) -> np.ndarray:
    """The root continuing ``start`` at each of ``points`` in turn (see :func:`_root_near`)."""
    lam = [start]
    for m in points[1:]:
        lam.append(_root_near(model, m, lam[-1]))
    return np.array(lam)


def _stops(model, a, b, la) -> tuple[float, bool, complex]:
    """Where the root growing at ``a`` (``la``) stops growing before ``b``, found on samples of
    the step followed forward, then refined (the root at ``b`` of the same track may belong to
    another pair: an undamped pair that splits and a next one that merges within the step);
    also the followed root on the quiet side."""
    ms = np.linspace(a, b, _SWITCH_SAMPLES + 2)
    ahead = _follow(model, ms, la)
    quiet = np.flatnonzero(~_grows(ahead))
    if quiet.size == 0:
        return float(b), False, ahead[-1]
    i = quiet[0]
    return (*_crossing(model, ms[i - 1], ms[i], ahead[i - 1], ahead[i]), ahead[i])


def _starts(model, a, b, lb) -> tuple[float, bool, complex]:
    """Where the root growing at ``b`` (``lb``) started to grow after ``a``: as :func:`_stops`,
    followed backward."""
    ms = np.linspace(a, b, _SWITCH_SAMPLES + 2)
    back = _follow(model, ms[::-1], lb)[::-1]
    quiet = np.flatnonzero(~_grows(back))
    if quiet.size == 0 or quiet[-1] == ms.size - 1:
        return float(b), False, back[0]
    i = quiet[-1]
    return (*_crossing(model, ms[i], ms[i + 1], back[i], back[i + 1]), back[i])


def _onset(model, mu, track, s) -> tuple[float, bool, complex]:
    """The start of a run of growth at grid index ``s`` of a track: refined directly where the
    track is one root through the step, else on samples; with the root on the quiet side."""
    found = _crossing(model, mu[s - 1], mu[s], track[s - 1], track[s])
    return (*found, track[s - 1]) if found[1] else _starts(model, mu[s - 1], mu[s], track[s])


def _end(model, mu, track, e) -> tuple[float, bool, complex]:
    """The end of a run of growth before grid index ``e``: as :func:`_onset`."""
    if _grows(np.array([track[e]]))[0]:  # the track grows on with another partner
        return _stops(model, mu[e - 1], mu[e], track[e - 1])
    found = _crossing(model, mu[e - 1], mu[e], track[e - 1], track[e])
    return (*found, track[e]) if found[1] else _stops(model, mu[e - 1], mu[e], track[e - 1])


#: Share of its largest static-mode participation above which a second static mode makes a
#: growing damped root a flutter pair of the two.
PAIR_SHARE = 0.3


def _made_of(model, static: np.ndarray, onset: float, end: float | None, guess: complex) -> tuple[int, int]:
    """The static modes (1-based) a growing root is made of just after its onset: the two of
    largest participation |phi_k^T q| if the second is at least PAIR_SHARE of the first (a damped
    flutter pair, whose frequencies approach without coinciding), else the first twice (a mode
    that grows on its own, e.g. through a falling friction law)."""
    stop = onset + 1e-3 if end is None else min(onset + 1e-3, 0.5 * (onset + end))
    m = onset + 1e-3 * (stop - onset) + 1e-12
    lam, q = damped_roots(model, m, vectors=True)
    k = np.argmin(np.abs(lam - guess))
    share = np.abs(static.T @ q[:, k])
    order = np.argsort(share)[::-1]
    a = int(order[0]) + 1
    if order.size < 2 or share[order[1]] < PAIR_SHARE * share[order[0]]:
        return a, a
    return tuple(sorted((a, int(order[1]) + 1)))


def _keys(tracks: np.ndarray, grows: np.ndarray, names: np.ndarray) -> list[list]:
    """For each grid point and growing root its pair (its name and that of the decaying root of
    the same frequency, within PAIR_TOL, ascending; its own name twice if none); None elsewhere.
    A partner is kept while it still qualifies, so that two nearly coincident candidates (e.g. an
    in-phase and an anti-phase mode) do not make the pair flicker."""
    n_mu, n = tracks.shape
    keys = [[None] * n for _ in range(n_mu)]
    for j in range(n):
        partner = None
        for i in np.flatnonzero(grows[:, j]):
            others = np.flatnonzero(~grows[i])
            tol = PAIR_TOL * abs(tracks[i, j].imag)
            near = others[np.abs(tracks[i, others].imag - tracks[i, j].imag) <= tol]
            if partner not in near:
                partner = (int(near[np.argmin(np.abs(tracks[i, near].imag - tracks[i, j].imag))])
                           if near.size else None)
            keys[i][j] = tuple(sorted((int(names[j]), int(names[j] if partner is None else names[partner]))))
    return keys


#: Distances (shares of the friction step) on either side of a boundary at which it is verified.
_SIDES = 1e-7 * 4.0 ** np.arange(10)
#: Samples of a friction step scanned for a boundary the followed root did not verify.
_SCAN = 128
#: Margin (share of the frequency) of the band of the roots counted about the frequencies the
#: track passes in a step: a root elsewhere in the spectrum (a neutral one flickering about the
#: growth threshold) does not count.
_WINDOW = 0.02


def _growing(model, m: float, band: tuple[float, float]) -> np.ndarray:
    """The growing roots at ``m`` (:func:`_grows`) whose Im(lambda) lies in ``band`` [rad/s],
    independent of tracking."""
    lam = damped_roots(model, m)
    lam = lam[(lam.imag >= band[0]) & (lam.imag <= band[1])]
    return lam[_grows(lam)]


def _holds(model, value: float, kind: int, step: float, decays: bool, band: tuple[float, float]) -> bool:
    """Whether the number of growing roots in ``band`` changes by ``kind`` (+1 onset, -1 end)
    across ``value``: counted at value -+ h, h = 1e-7 of the step where the quiet
    side is neutral (an undamped pair's growth rises as the square root of the distance to its
    merge); where it decays, for h from there up (a damped root crosses zero linearly, so it
    exceeds the growth threshold only some way past its boundary), the first h at which the
    counts differ deciding."""
    for h in (_SIDES if decays else _SIDES[:1]) * step:
        change = _growing(model, value + h, band).size - _growing(model, value - h, band).size
        if change:
            return change == kind
    return False


def _checked(model, found: tuple[float, bool, complex], kind: int, a: float, b: float,
             centre: complex) -> tuple[float, bool]:
    """A boundary verified: an onset (``kind`` +1) or end (-1) at ``found[0]`` in the friction
    step [a, b] must change the number of growing roots in the band of frequencies the track
    passes in the step (:func:`_holds`), a count independent of the tracking that placed it. One that does not -- the
    followed root jumped to another inside a step where a pair splits and the next merges -- is
    replaced by a transition of that count (a scan of the step, then bisection to 1e-14): of those
    of its kind, the one whose root is nearest in frequency to the track's; unrefined (the grid
    value) if there is none. ``centre`` is the track's root on the growing side of the step and
    ``found[2]`` its followed root on the quiet side; the track's frequency at any mu of the step
    is interpolated between them. A transition so found is where the root's growth crosses
    GROWTH_TOL |lambda|; where its quiet side decays, it is then refined to sigma = 0
    (:func:`_zero_near`)."""
    value, refined, quiet = found
    # a damped root crossing zero linearly; never in an undamped model, whose decaying roots are
    # the mirror images of growing ones (a merged pair)
    decays = bool(quiet.real < -GROWTH_TOL * abs(quiet)) and model.damped and any(
        np.any(t.matrix) for t in model.damping.terms)
    grow_side, quiet_side = (b, a) if kind > 0 else (a, b)
    band = ((1 - _WINDOW) * min(quiet.imag, centre.imag), (1 + _WINDOW) * max(quiet.imag, centre.imag))

    def track(m: float) -> float:  # the track's Im(lambda) at m, interpolated through the step
        return quiet.imag + (centre.imag - quiet.imag) * (m - quiet_side) / (grow_side - quiet_side)

    if refined and _holds(model, value, kind, b - a, decays, band):
        return value, refined
    ms = np.linspace(a, b, _SCAN + 1)
    counts = np.array([_growing(model, m, band).size for m in ms])
    best = None
    for k in np.flatnonzero(kind * np.diff(counts) > 0):
        lo, hi, below = float(ms[k]), float(ms[k + 1]), counts[k]
        while hi - lo > 1e-14 * max(1.0, abs(hi)):
            m = 0.5 * (lo + hi)
            lo, hi = (m, hi) if _growing(model, m, band).size == below else (lo, m)
        new = _growing(model, hi if kind > 0 else lo, band)
        old = _growing(model, lo if kind > 0 else hi, band)
        # the root that starts (or stops) growing: the one of ``new`` with no twin in ``old``
        lone = new[np.argmax([np.min(np.abs(old - x), initial=np.inf) for x in new])]
        miss = abs(lone.imag - track(hi))
        if best is None or miss < best[0]:
            best = (miss, 0.5 * (lo + hi), lone)
    if best is None:
        return (float(b), False) if kind > 0 else (float(a), False)
    if decays:
        return _zero_near(model, best[1], best[2], kind, b - a), True
    return best[1], True


def _zero_near(model, m: float, root: complex, kind: int, step: float) -> float:
    """sigma = 0 of the root ``root`` found growing just past ``m`` (its growth threshold), by
    following it (nearest root) over a bracket widened from 1e-9 of the step, then brentq; ``m``
    itself where no bracket of its kind is found within 1 % of the step."""
    def sigma(x: float) -> float:
        lam = damped_roots(model, x)
        return float(lam[np.argmin(np.abs(lam - root))].real)

    for d in 1e-9 * step * 4.0 ** np.arange(9):
        lo, hi = (m - d, m) if kind > 0 else (m, m + d)
        if sigma(lo) * sigma(hi) < 0:
            return float(brentq(sigma, lo, hi, xtol=1e-14, rtol=1e-13))
    return m


def _events(model, mu, tracks, names) -> tuple[Instability, ...]:
    """Every interval in which a tracked root grows, refined at both ends. A root that changes
    partner while growing is split into two intervals only where it stops growing in between (an
    undamped pair that splits and the next that merges within one friction step); a damped root
    that grows on through a near approach to another mode is one interval, named by the partner
    it had at its onset. Every refined boundary is verified by :func:`_checked`."""
    grows = _grows(tracks)
    keys = _keys(tracks, grows, names)
    out = []

    _, static = static_order(model)

    def close(start, end):
        (value, refined), s, pair = start
        f = abs(_root_near(model, value, tracks[s, j]).imag) / (2 * np.pi)
        if pair[0] == pair[1]:  # no partner of its frequency: which modes is it made of?
            pair = _made_of(model, static, value, end[0], tracks[s, j])
        out.append(Instability(pair, value, float(f), end[0], refined, end[1]))

    def onset_at(i, found):
        return _checked(model, found, +1, mu[i - 1], mu[i], tracks[i, j])

    def end_at(i, found):
        return _checked(model, found, -1, mu[i - 1], mu[i], tracks[i - 1, j])

    for j in range(tracks.shape[1]):
        start = None  # (onset, its grid index, pair) of the interval under way
        for i in range(mu.size):
            if grows[i, j] and start is None:
                onset = ((float(mu[0]), bool(mu[0] == 0)) if i == 0
                         else onset_at(i, _onset(model, mu, tracks[:, j], i)))
                start = (onset, i, keys[i][j])
            elif grows[i, j] and keys[i][j] != keys[i - 1][j]:
                stop = _stops(model, mu[i - 1], mu[i], tracks[i - 1, j])
                if stop[1]:  # it stopped growing within the step: two intervals
                    close(start, end_at(i, stop))
                    start = (onset_at(i, _starts(model, mu[i - 1], mu[i], tracks[i, j])), i, keys[i][j])
            elif not grows[i, j] and start is not None:
                close(start, end_at(i, _end(model, mu, tracks[:, j], i)))
                start = None
        if start is not None:
            close(start, (None, True))
    return tuple(sorted(out, key=lambda x: (x.mu_cr, x.modes)))


def complex_modes(model: ReducedModel, mu_values, unstable_only: bool = True) -> list[dict]:
    """The complex modes at each friction value, as a commercial solver tabulates them: one row
    ``{"mu", "frequency_hz", "real_part_per_s", "damping_ratio"}`` per root of the upper
    half-plane (each conjugate pair once), only the growing ones with ``unstable_only``,
    ascending in frequency; rigid-body roots left out. For damped and undamped models alike."""
    rows = []
    for mu in np.atleast_1d(np.asarray(mu_values, dtype=float)):
        lam = damped_roots(model, float(mu))
        lam = lam[(lam.imag > 0) & (np.abs(lam) > _ZERO * np.abs(lam).max())]
        if unstable_only:
            lam = lam[_grows(lam)]
        for x in lam[np.argsort(lam.imag)]:
            rows.append({"mu": float(mu), "frequency_hz": float(x.imag / (2 * np.pi)),
                         "real_part_per_s": float(x.real), "damping_ratio": float(-x.real / abs(x))})
    return rows


def selected(result: DampedStabilityResult, first_only: bool = False, f_max: float | None = None,
             min_gap: float | None = None) -> DampedStabilityResult:
    """``result`` with the intervals the undamped analysis would report under the same options:
    squeal frequency <= ``f_max`` [Hz], a pair's static frequencies >= ``min_gap`` x its squeal
    frequency apart (a single growing mode has no pair to resolve), with ``first_only`` the
    earliest of those alone."""
    f0 = result.static_frequencies_hz
    keep = [x for x in result.instabilities
            if (f_max is None or x.frequency_hz <= f_max)
            and (min_gap is None or x.modes[0] == x.modes[1]
                 or abs(f0[x.modes[1] - 1] - f0[x.modes[0] - 1]) >= min_gap * x.frequency_hz)]
    return replace(result, instabilities=tuple(keep[:1] if first_only else keep))


def root_derivatives(model: ReducedModel, parameter: str, mu: float) -> tuple[np.ndarray, np.ndarray]:
    """The roots lambda of the upper half-plane (as :func:`damped_roots` with ``vectors``) and
    their derivatives d lambda / d p [rad/s per unit of p] for any parameter of the model
    (``"mu"``, a short name, case field or alias), from left and right eigenvectors.

    With Q(lambda) = lambda^2 I + lambda C + K, right vector x (Q x = 0) and left vector y
    (y^H Q = 0), differentiating y^H Q(lambda(p), p) x = 0 gives

        d lambda / d p = -y^H (lambda dC/dp + dK/dp) x / y^H (2 lambda I + C) x,

    dK/dp and dC/dp from the affine operators (dC/dmu = D1). x and y are the displacement
    parts of the companion matrix's right and left vectors ([x; lambda x] and [., y]). Valid for
    simple roots; at a coalescence (an undamped pair merging) the derivative is infinite.
    """
    lam, d = _root_derivatives(model, (parameter,), mu)
    return lam, d[parameter]


def _root_derivatives(model: ReducedModel, parameters, mu: float) -> tuple[np.ndarray, dict]:
    """:func:`root_derivatives` for several parameters from one eigen-solve: the roots and
    {parameter: d lambda / d p}."""
    n = model.n
    values = {**model.values, "mu": float(mu)}
    c = model.damping_matrix(mu)
    lam, left, right = sla.eig(_companion(model.stiffness(mu), c), left=True, right=True, check_finite=False)
    pick = _upper(lam, n)
    lam, x, y = lam[pick], right[:n, pick], left[n:, pick]
    den = np.einsum("ij,ij->j", y.conj(), 2 * lam * x + c @ x)
    # y^H Q'(lambda) x vanishes at a defective root (a coalescence) and at a neutral rigid-body
    # root of an undamped model (lambda = 0, C = 0): no derivative there (NaN), not a warning
    scale = np.linalg.norm(y, axis=0) * np.linalg.norm(2 * lam * x + c @ x, axis=0)
    simple = np.abs(den) > 1e-12 * np.maximum(scale, 1e-300)
    out = {}
    for parameter in parameters:
        name = parameter_name(parameter)
        dk = model.operator.derivative(name, values)
        dc = np.zeros((n, n)) if model.damping is None else model.damping.derivative(name, values)
        num = -np.einsum("ij,ij->j", y.conj(), lam * (dc @ x) + dk @ x)
        out[parameter] = np.where(simple, num / np.where(simple, den, 1.0), np.nan + 0j)
    return lam, out


def damped_onset_derivative(model: ReducedModel, mu_cr: float, frequency_hz: float, parameter: str) -> float:
    """d mu_cr / d p of the damped root that starts to grow at ``mu_cr`` with frequency
    ``frequency_hz`` [Hz], for any parameter p of the model but mu.

    Along the boundary the growth rate sigma(mu, p) = Re lambda stays zero, so
    d mu_cr / d p = -(d sigma / d p) / (d sigma / d mu), both from :func:`root_derivatives` at the
    root on the imaginary axis nearest the squeal frequency. NaN where there is no linear
    estimate: sigma does not cross zero there (a root that grows from the start of the friction
    range, e.g. unstable without friction), or its derivative in mu is zero.

    Returns
    -------
    d mu_cr / d p in 1 / [unit of p].
    """
    return damped_onset_derivatives(model, mu_cr, frequency_hz, (parameter,))[parameter]


def damped_onset_derivatives(model: ReducedModel, mu_cr: float, frequency_hz: float,
                             parameters) -> dict[str, float]:
    """:func:`damped_onset_derivative` for several parameters from one eigen-solve:
    {parameter: d mu_cr / d p}."""
    lam, d = _root_derivatives(model, ("mu", *parameters), mu_cr)
    k = int(np.argmin(np.abs(lam - 2j * np.pi * frequency_hz)))
    crossing = abs(lam[k].real) <= 1e-6 * abs(lam[k]) and d["mu"][k].real > 0
    return {p: float(-d[p][k].real / d["mu"][k].real) if crossing else float("nan") for p in parameters}

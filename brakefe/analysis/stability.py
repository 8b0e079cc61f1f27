"""Complex eigenvalue analysis of the reduced model (Eq. 11) versus the friction coefficient.

With q = r e^{lambda t}, (lambda^2 I + K(mu)) r = 0, so lambda^2 = -s for every eigenvalue s of
K(mu). Each s gives the root lambda = i sqrt(s) (principal root, frequency omega = Re sqrt(s) >= 0,
growth rate sigma = -Im sqrt(s)); a merged pair s, conj(s) gives one stable and one unstable
root at the same frequency. Damping ratio zeta = -sigma / |lambda| (negative = unstable).

Modes are numbered 1..N in ascending order of the statically coupled (mu = 0) frequencies, zero
(rigid-body) modes included, as in the paper, and followed along mu by eigenvector correlation
(MAC) with eigenvalue proximity, solved as an assignment problem, never by sorting.

A pair (i, j) is unstable where its two eigenvalues s form a complex pair. Every interval of the
friction range in which a pair is merged is one event (:class:`Instability`): a pair may merge,
restabilise and merge again, a mode may merge with several partners in turn. Both ends of an
interval are refined by root finding on the pair's discriminant d(mu) = Re(((s_i - s_j) / 2)^2)
(> 0 while the two are real and distinct, < 0 once merged; for a two-mode model exactly the
discriminant of its characteristic quadratic) -- beyond the step where d is <= 0 already at its
unmerged grid value (a weakly coupled, nearly degenerate pair: complex there, but below
COMPLEX_TOL) --, or, where a third mode nearby spoils that bracket, by bisection with the spectrum
tracked; an end that neither can refine, or whose bisection converges to a grid value, is flagged,
never reported as a silent grid value.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Mapping

import numpy as np
import scipy.linalg as sla
from scipy.optimize import brentq, linear_sum_assignment
from threadpoolctl import threadpool_limits

from brakefe.analysis.spectrum import (
    COMPLEX_TOL,
    MAX_SUBDIVISIONS,
    ZERO_TOL,
    Instability,
    Spectrum,
    eigen,
    roots,
    static_order,
)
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

#: Friction grids shorter than this are tracked in one process (forking costs ~0.1 s).
PARALLEL_MIN_POINTS = 200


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
        Every interval of flutter, sorted by mu_cr (a pair or a mode may appear in several).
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
        """Smallest onset mu_cr, None if stable over the range."""
        return min((i.mu_cr for i in self.instabilities), default=None)


def _track(prev_s, prev_v, s, v, scale):
    """Assignment of new eigenpairs to the previous ones: MAC plus eigenvalue proximity."""
    mac = np.abs(prev_v.conj().T @ v) ** 2
    dist = np.abs(prev_s[:, None] - s[None, :]) / scale
    _, col = linear_sum_assignment((1.0 - mac) + dist)
    return s[col], v[:, col]


def _is_complex(s: np.ndarray, scale: float) -> np.ndarray:
    """Which eigenvalues s are complex (part of a merged pair)."""
    return np.abs(s.imag) > COMPLEX_TOL * np.maximum(np.abs(s), scale * ZERO_TOL)




def _advance(model, prev_s, prev_v, a, b, scale, depth=0):
    """The spectrum at mu = ``b`` in the tracked order of the state (prev_s, prev_v) at ``a``.

    A step in which one mode becomes complex while another becomes real is ambiguous (a real
    eigenvalue passing close by a merged pair can swap labels with it, which would invent a
    restabilisation and a merge that never happened): such a step is halved, recursively, until
    each half changes the merged set one way only, or MAX_SUBDIVISIONS halvings.
    """
    s, v = _track(prev_s, prev_v, *eigen(model.stiffness(b)), scale)
    was, now = _is_complex(prev_s, scale), _is_complex(s, scale)
    if depth < MAX_SUBDIVISIONS and np.any(now & ~was) and np.any(was & ~now):
        m = 0.5 * (a + b)
        s_m, v_m = _advance(model, prev_s, prev_v, a, m, scale, depth + 1)
        s, v = _advance(model, s_m, v_m, m, b, scale, depth + 1)
    return s, v


def _pair_discriminant(model, mu, centre):
    s = sla.eigvals(model.stiffness(mu), check_finite=False)
    near = s[np.argsort(np.abs(s - centre))[:2]]
    return float((((near[0] - near[1]) / 2) ** 2).real), complex(near.mean())


def stability_analysis(
    model: ReducedModel,
    mu: np.ndarray,
    *,
    k: float | None = None,
    k_h: float | None = None,
    parameters: Mapping[str, float] | None = None,
    workers: int | None = 1,
    first_only: bool = False,
    f_max: float | None = None,
    min_gap: float | None = None,
) -> Spectrum:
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
    parameters
        Other nominal values by name (:data:`brakefe.affine.PARAMETERS`: short name, case
        field or alias), e.g. ``{"supports.backing_plate_stiffness_z": 1e6}``.
    workers
        Processes for the two blocks of a half-turn symmetric model (None: one per core; 1: in
        this process, as inside the workers of a parameter sweep).
    first_only
        Refine only the pairs that can have the smallest mu_cr: in order of onset, up to one grid
        step past the first that passes ``f_max`` and ``min_gap`` (enough for mu_cr,min, as in the
        stiffness maps; their ``mu_end`` is left unrefined, flagged); the others are left out.
    f_max
        Only pairs merging at or below f_max [Hz] are reported (a trust band); None: all.
    min_gap
        Only pairs whose static frequencies differ by at least min_gap x their merging frequency
        are reported (:data:`brakefe.study.trust.GAP_RULE`); None: all. With ``first_only`` the
        nearly coincident pairs that merge first cost one refinement each, no second pass.

    Returns
    -------
    A :class:`StabilityResult`, or for a damped model (``model.damped``) the
    :class:`~brakefe.analysis.damped.DampedStabilityResult` of its damped analysis: both are a
    :class:`~brakefe.analysis.spectrum.Spectrum`.

    Notes
    -----
    A half-turn symmetric model (:mod:`brakefe.rom.symmetry`) is tracked as its two exact blocks:
    in-phase modes never couple to anti-phase ones. Small dense eigen-solves run with one BLAS
    thread: on 2 cores a 150 x 150 ``eig`` took 16 ms single-threaded against 122 ms with
    OpenBLAS's two threads.
    """
    model = model.with_parameters(k=k, k_h=k_h).with_parameters(**(parameters or {}))
    if model.damped:  # q'' + (D + mu D1) q' + K q = 0: the damped analysis, the same filters
        from brakefe.analysis.damped import damped_stability, selected

        mu = np.unique(np.concatenate([[0.0], np.asarray(mu, dtype=float)]))
        return selected(damped_stability(model, mu, workers), first_only, f_max, min_gap)
    with threadpool_limits(limits=1, user_api="blas"):
        return _stability_analysis(model, mu, workers, first_only, f_max, min_gap)


def _stability_analysis(model, mu, workers, first_only, f_max=None, min_gap=None) -> StabilityResult:
    mu = np.unique(np.concatenate([[0.0], np.asarray(mu, dtype=float)]))
    if np.any(mu < 0):
        raise ValueError("mu must be >= 0; reverse the drum rotation for negative friction")
    blocks = half_turn_blocks(model)
    parts = [b.model for b in blocks] if blocks else [model]
    s0_all = np.concatenate([static_order(m)[0] for m in parts])
    scale = max(np.abs(s0_all).max(), 1e-300)
    order = np.argsort(s0_all.real, kind="stable")
    rank = np.empty(order.size, dtype=int)
    rank[order] = np.arange(order.size)  # global 0-based static number of each block column
    track = np.empty((mu.size, model.n), dtype=complex)
    found: list[Instability] = []
    start = 0
    tracked = map_jobs(_track_job, [(part, mu, scale, first_only, f_max, min_gap) for part in parts],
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


def _partners(track: np.ndarray, complex_: np.ndarray) -> np.ndarray:
    """Per friction step and mode, the mode it is merged with (-1 if none): the complex branch
    closest to its conjugate, kept only where the two choose each other."""
    partner = np.full(track.shape, -1, dtype=int)
    for t in np.flatnonzero(complex_.sum(axis=1) >= 2):
        c = np.flatnonzero(complex_[t])
        dist = np.abs(track[t, c][None, :] - np.conj(track[t, c])[:, None])
        np.fill_diagonal(dist, np.inf)
        choice = c[np.argmin(dist, axis=1)]
        partner[t, c] = choice
    mutual = np.take_along_axis(partner, np.maximum(partner, 0), axis=1) == np.arange(track.shape[1])
    partner[(partner < 0) | ~mutual] = -1
    return partner


def _events(partner: np.ndarray) -> list[tuple[int, int, int, int]]:
    """Every merged interval ``(j, p, first, last)`` (j < p, step indices inclusive) of ``partner``."""
    events = []
    n_mu = partner.shape[0]
    for j in range(partner.shape[1]):
        col = partner[:, j]
        t = 0
        while t < n_mu:
            p = col[t]
            if p <= j:  # not merged, or counted from its partner's column
                t += 1
                continue
            end = t
            while end + 1 < n_mu and col[end + 1] == p:
                end += 1
            events.append((j, int(p), t, end))
            t = end + 1
    return events


def _track_block(model, mu, scale, first_only=False, f_max=None,
                 min_gap=None) -> tuple[np.ndarray, list[Instability]]:
    """Tracked eigenvalues of one (block) model in its own static order, and every merging
    interval with 0-based block-local mode indices (with ``f_max`` and ``min_gap``: those that
    can pass them; with ``first_only``: the earliest of those, their ends not refined)."""
    s0, v = static_order(model)
    zero = np.abs(s0) < ZERO_TOL * scale
    track = np.empty((mu.size, model.n), dtype=complex)
    track[0], prev_s = s0, s0
    for i in range(1, mu.size):
        prev_s, v = _advance(model, prev_s, v, mu[i - 1], mu[i], scale)
        track[i] = prev_s
    complex_ = _is_complex(track, scale)
    complex_[:, zero] = False
    events = _events(_partners(track, complex_))
    # cheap pre-filters on the tracked onset frequency (a merging frequency moves little from
    # it), then the exact rules on the refined onsets
    f0 = np.sqrt(np.maximum(s0.real, 0.0)) / (2 * np.pi)
    f_onset = {e: np.sqrt(max(track[e[2], e[0]].real, 0.0)) / (2 * np.pi) for e in events}
    if f_max is not None:
        events = [e for e in events if f_onset[e] <= 1.1 * f_max]
    if min_gap is not None:
        events = [e for e in events if abs(f0[e[1]] - f0[e[0]]) >= 0.98 * min_gap * f_onset[e]]

    def passes(x: Instability) -> bool:
        j, p = x.modes
        return ((f_max is None or x.frequency_hz <= f_max)
                and (min_gap is None or abs(f0[p] - f0[j]) >= min_gap * x.frequency_hz))

    pair = _Pair(model, mu, track, scale)
    found: list[Instability] = []
    limit = None  # first_only: refine in order of onset up to one step past the first that counts
    for j, p, first, last in sorted(events, key=lambda e: e[2]):
        if first_only and limit is not None and first > limit:
            break
        mu_cr, freq, refined = pair.onset(j, p, first)
        if last == mu.size - 1:
            mu_end, end_refined = None, True
        elif first_only:
            mu_end, end_refined = float(mu[last + 1]), False
        else:
            mu_end, end_refined = pair.end(j, p, last)
        x = Instability((j, p), mu_cr, freq, mu_end, refined, end_refined)
        if passes(x):
            found.append(x)
            limit = first + 1 if limit is None else limit
    return track, found


class _Pair:
    """Root finding of the boundaries of a merged interval of two tracked modes.

    First the pair's discriminant d(mu) = Re(((s_i - s_j) / 2)^2) of the two eigenvalues nearest
    the pair's centre, by Brent's method; where a third eigenvalue nearby spoils that bracket,
    bisection on "the two tracked modes are merged", following the whole spectrum from the
    unmerged side by the same assignment as the tracking.
    """

    def __init__(self, model, mu, track, scale):
        self.model, self.mu, self.track, self.scale = model, mu, track, scale

    def _d(self, m: float, centre: float) -> float:
        return _pair_discriminant(self.model, m, centre)[0]

    def _root(self, lo: float, hi: float, centre: float, merging: bool) -> float | None:
        """The mu in [lo, hi] where d changes sign from > 0 to < 0 (``merging``) or from < 0 to
        > 0, by Brent's method, or None if d does not bracket such a change. A grid end is never
        taken for the root: |d| small at an end says nothing of how near the root is (a nearly
        degenerate pair, weakly coupled, has a flat d: |d| < 1e-13 centre^2 a whole step from it)."""
        d_lo, d_hi = self._d(lo, centre), self._d(hi, centre)
        sign = 1.0 if merging else -1.0
        if not sign * d_lo > 0 > sign * d_hi:
            return None
        return self._brent(lo, hi, centre)

    def _brent(self, lo: float, hi: float, centre: float) -> float | None:
        """The root of d in [lo, hi] (d(lo) d(hi) <= 0) by Brent's method, None where d jumps
        there instead: d is continuous through a true boundary, a jump means the two nearest
        eigenvalues changed across the root (a third mode), not that the pair merged there."""
        root = brentq(lambda m: self._d(m, centre), lo, hi, xtol=1e-12, rtol=1e-12)
        return root if abs(self._d(root, centre)) <= 1e-6 * centre**2 else None

    def _alone(self, m: float, centre: float) -> float | None:
        """d at ``m`` if its two eigenvalues nearest ``centre`` are nearer each other than either
        is to any other eigenvalue, else None."""
        s = sla.eigvals(self.model.stiffness(m), check_finite=False)
        s = s[np.argsort(np.abs(s - centre))]
        if s.size > 2 and abs(s[0] - s[1]) >= np.min(np.abs(s[2:, None] - s[None, :2])):
            return None
        return float((((s[0] - s[1]) / 2) ** 2).real)

    def _beyond(self, quiet: float, merged: float, centre: float, bound: float) -> float | None:
        """The root of d beyond the step's unmerged grid point ``quiet`` (the other, ``merged``,
        shows the pair merged), where d is already <= 0 at ``quiet``: the pair is a complex pair
        there too, below COMPLEX_TOL (a weakly coupled, nearly degenerate pair has a flat d), or
        d is zero there to round-off. Brackets widened from 1e-9 of the step away from
        ``merged`` up to ``bound`` (0 for an onset, the end of the range for an end); ``bound``
        itself where d <= 0 there too (a doublet merging from mu = 0 on) if the secant of d from
        it to ``merged`` puts the root within 1e-12 of it; None if no root is found."""
        d_merged = self._d(merged, centre)
        if not (self._d(quiet, centre) <= 0 and d_merged < 0):
            return None
        step = quiet - merged  # < 0: an onset, widened downwards
        inner = quiet
        for h in np.concatenate([[0.0], 1e-9 * 4.0 ** np.arange(40)]):
            outer = max(quiet + h * step, bound) if step < 0 else min(quiet + h * step, bound)
            d = self._alone(outer, centre)
            if d is None:  # a third eigenvalue as near: d no longer the pair's
                return None
            if d > 0:  # d(inner) <= 0: exactly 0 where the boundary is on the grid point
                return self._brent(*sorted((inner, outer)), centre)
            if outer == bound:
                slope = abs(d_merged - d) / abs(merged - bound)
                return bound if abs(d) <= 1e-12 * slope else None
            inner = outer
        return None

    def onset(self, j: int, p: int, first: int) -> tuple[float, float, bool]:
        """mu_cr, the merging frequency [Hz], and whether mu_cr was found by root finding (else
        it is the first grid value at which the pair is merged)."""
        mu, track = self.mu, self.track
        centre = float(0.5 * (track[first, j] + track[first, p]).real)
        lo, hi = float(mu[first - 1]), float(mu[first])
        mu_cr = self._root(lo, hi, centre, merging=True)
        if mu_cr is None:
            mu_cr = self._beyond(lo, hi, centre, 0.0)
        if mu_cr is None:
            mu_cr = self._bisect(j, p, first - 1, first)
        refined = mu_cr is not None
        if not refined:
            mu_cr = hi
        _, s_cr = _pair_discriminant(self.model, mu_cr, centre)
        return float(mu_cr), float(np.sqrt(max(s_cr.real, 0.0)) / (2 * np.pi)), refined

    def end(self, j: int, p: int, last: int) -> tuple[float, bool]:
        """mu_end, where the pair merged at step ``last`` (and not at the next) splits, and
        whether it was found by root finding (else the first grid value after the interval)."""
        mu, track = self.mu, self.track
        centre = float(0.5 * (track[last, j] + track[last, p]).real)
        lo, hi = float(mu[last]), float(mu[last + 1])
        mu_end = self._root(lo, hi, centre, merging=False)
        if mu_end is None:
            mu_end = self._beyond(hi, lo, centre, float(mu[-1]))
        if mu_end is None:
            mu_end = self._bisect(j, p, last + 1, last)
        return (float(hi), False) if mu_end is None else (float(mu_end), True)

    def _merged(self, s: np.ndarray, j: int, p: int) -> bool:
        a, b = s[j], s[p]
        return bool(_is_complex(s[[j]], self.scale)[0]
                    and abs(a - np.conj(b)) <= 1e-6 * max(abs(a), self.scale * ZERO_TOL))

    def _bisect(self, j: int, p: int, apart: int, merged: int) -> float | None:
        """The boundary between grid steps ``apart`` (pair not merged) and ``merged``, by
        bisection with the spectrum followed from the merged side (a merged pair's eigenvectors
        are distinct; two real modes just split, or about to merge, are nearly parallel); None if
        the two steps do not show the pair apart and merged, or if the bisection converges to
        either grid step (no boundary inside the step: not a refinement of it)."""
        mu, model = self.mu, self.model
        s, w = eigen(model.stiffness(mu[merged]))
        # the tracked order at step `merged`: nearest eigenvalue to each tracked one
        _, col = linear_sum_assignment(np.abs(self.track[merged][:, None] - s[None, :]))
        s, w = s[col], w[:, col]
        a, b = float(mu[apart]), float(mu[merged])
        s_a, _ = _advance(model, s, w, b, a, self.scale)
        if self._merged(s_a, j, p) or not self._merged(s, j, p):
            return None
        moved = [False, False]  # the apart end, the merged end
        while abs(b - a) > 1e-12 * max(abs(b), 1e-3):
            m = 0.5 * (a + b)
            s_m, w_m = _advance(model, s, w, b, m, self.scale)
            if self._merged(s_m, j, p):
                b, s, w = m, s_m, w_m
                moved[1] = True
            else:
                a = m
                moved[0] = True
        return b if all(moved) else None

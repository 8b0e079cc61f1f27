"""The one rule by which an instability of one model is found in another.

Used by every check of ``brakefe run`` (contact grid doubled, nested or richer basis, whole FE
brake) and by the coupled mesh-convergence study: mode numbers change with the basis, the contact
grid and the mesh, so two instabilities are the same one when they have the same shoe phase
(where both are known), squeal frequencies within :data:`FREQ_TOL` of each other, and -- among
those -- the closest onset mu_cr (a pair may merge more than once).
"""

from __future__ import annotations

from typing import NamedTuple, Sequence

import numpy as np

from brakefe.analysis.compatibility import PHASE_NAMES
from brakefe.analysis.stability import Instability, StabilityResult

__all__ = ["FREQ_TOL", "Compared", "pair_phase", "record_phase", "closest", "find", "unmatched"]

#: Largest relative difference of the squeal frequencies of two records of the same instability.
FREQ_TOL = 0.05

_PHASE_OF_NAME = {name: value for value, name in PHASE_NAMES.items()}


class Compared(NamedTuple):
    """Another model's instabilities and the shoe phase (+1, -1, 0) of each of its static modes."""

    result: StabilityResult
    phases: np.ndarray


def pair_phase(phases: np.ndarray | Sequence[str] | None, modes: Sequence[int]) -> int:
    """The shoe phase (+1 in-phase, -1 anti-phase) shared by both modes of a pair, 0 if mixed or
    unknown; ``phases`` per static mode (numbers, or the names of ``PHASE_NAMES``)."""
    if phases is None:
        return 0
    both = {_PHASE_OF_NAME[p] if isinstance(p, str) else int(p) for p in (phases[m - 1] for m in modes)}
    return both.pop() if len(both) == 1 else 0


def record_phase(row: dict) -> int:
    """:func:`pair_phase` of a summary record, whose ``"phases"`` are the names of its two modes'."""
    return pair_phase(row["phases"], (1, 2))


def closest(frequency_hz: float, mu_cr: float, phase: int,
            candidates: Sequence[tuple[float, float, int]]) -> int | None:
    """Index of the candidate ``(frequency_hz, mu_cr, phase)`` that is the same instability as
    ours, None if there is none: same phase where both are known, frequency within FREQ_TOL,
    closest mu_cr."""
    near = [i for i, (f, _, p) in enumerate(candidates)
            if abs(f - frequency_hz) <= FREQ_TOL * frequency_hz and phase * p >= 0]
    return min(near, key=lambda i: abs(candidates[i][1] - mu_cr), default=None)


def _candidates(other: Compared) -> list[tuple[float, float, int]]:
    return [(x.frequency_hz, x.mu_cr, pair_phase(other.phases, x.modes)) for x in other.result.instabilities]


def find(ins: Instability, phase: int, other: Compared | None,
         mu_tol: float) -> tuple[bool, dict | None]:
    """Does ``other`` have the instability ``ins`` (:func:`closest`, and its mu_cr within
    ``mu_tol``, relative)? Also the record found (None if none). True if there is nothing to
    compare with."""
    if other is None:
        return True, None
    i = closest(ins.frequency_hz, ins.mu_cr, phase, _candidates(other))
    if i is None:
        return False, None
    best = other.result.instabilities[i]
    return abs(best.mu_cr - ins.mu_cr) <= mu_tol * ins.mu_cr, best.as_dict()


def unmatched(other: Compared | None, result: StabilityResult, phases: np.ndarray,
              f_max: float) -> list | None:
    """The instabilities of ``other`` below ``f_max`` [Hz] that are none of ``result``'s (the same
    rule, read the other way), with their shoe phases; None if there is nothing to compare."""
    if other is None:
        return None
    ours = [(y.frequency_hz, y.mu_cr, pair_phase(phases, y.modes)) for y in result.instabilities]
    out = []
    for x in other.result.instabilities:
        if x.frequency_hz > f_max:
            continue
        mine = pair_phase(other.phases, x.modes)
        if not any(abs(x.frequency_hz - f) <= FREQ_TOL * f and mine * p >= 0 for f, _, p in ours):
            out.append({**x.as_dict(), "phases": [PHASE_NAMES[int(other.phases[m - 1])] for m in x.modes]})
    return out

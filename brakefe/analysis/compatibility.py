"""Mode compatibility (paper, section 3.1, Fig. 8): do the two shoes, and the drum wall under
them, move radially in phase or in anti-phase?

For a statically coupled mode r, the radial displacement field of shoe i and of the drum under it
is sampled at the shoe's contact centroids (the same shoe-frame points for every shoe). The phase
of the mode is the sign of the correlation of the two shoes' fields: +1 "in phase" (both shoes
move outward together, e.g. the paper's modes 29 and 32), -1 "anti-phase" (one outward, one
inward: modes 30 and 31), 0 where the correlation is weak (|c| < 0.5) or the shoes do not move.
Compatible pairs share a phase; only compatible pairs can merge. The phases are read by
:meth:`brakefe.rom.reduction.Reduction.phases` (a saved model carries those of its static modes).
"""

from __future__ import annotations

__all__ = ["PHASE_NAMES", "pair_compatibility"]

PHASE_NAMES = {1: "in-phase", -1: "anti-phase", 0: "mixed"}


def pair_compatibility(phases, modes) -> dict:
    """``{"phases": [name, name], "compatible": bool}`` of a pair (1-based static mode numbers):
    compatible when both modes have the same shoe phase (in phase or anti-phase), the paper's
    rule."""
    a, b = (int(phases[m - 1]) for m in modes)
    return {"phases": [PHASE_NAMES[a], PHASE_NAMES[b]], "compatible": bool(a == b != 0)}

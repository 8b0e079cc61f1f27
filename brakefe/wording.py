"""The words each kind of brake (``brake.kind``) is told in: what its rotor and its stators are
called and what the stators' phase means (:func:`brakefe.fom.contact.phase_correlation` measures
it: a drum's shoes across the interface, a disc's pads along the disc axis)."""

from __future__ import annotations

__all__ = ["ROTOR", "STATORS", "PHASE_WORDS", "stator", "stators", "phase_words"]

#: The rotor of each kind.
ROTOR = {"drum": "drum", "disc": "disc"}
#: Its stators, singular and plural.
STATORS = {"drum": ("shoe", "shoes"), "disc": ("pad", "pads")}
#: The stators' phases in words.
PHASE_WORDS = {
    "drum": {"in-phase": "in phase (both shoes move outward together)",
             "anti-phase": "in anti-phase (one shoe moves outward as the other moves inward)",
             "mixed": "mixed (no clear phase between the shoes)"},
    "disc": {"in-phase": "in phase (both pads move the same way along the disc axis)",
             "anti-phase": "in anti-phase (the pads move towards and away from each other: they squeeze the disc)",
             "mixed": "mixed (no clear phase between the pads)"},
}


def stator(kind: str) -> str:
    """A stator of a ``kind`` of brake (``"shoe"``, ``"pad"``)."""
    return STATORS[kind][0]


def stators(kind: str) -> str:
    """The stators of a ``kind`` of brake (``"shoes"``, ``"pads"``)."""
    return STATORS[kind][1]


def phase_words(kind: str, phase: str) -> str:
    """``phase`` (``"in-phase"``, ``"anti-phase"``, ``"mixed"``) of a ``kind`` of brake in words."""
    return PHASE_WORDS[kind].get(phase, phase)

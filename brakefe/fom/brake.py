"""The assembly of a case: which brake its file describes."""

from __future__ import annotations

from brakefe.fom.assembly import Assembly
from brakefe.fom.drum_brake import drum_brake
from brakefe.params import Case

__all__ = ["brake_assembly"]


def brake_assembly(case: Case) -> Assembly:
    """The :class:`~brakefe.fom.assembly.Assembly` of ``case``: today always the drum brake of its
    tables (:func:`brakefe.fom.drum_brake.drum_brake`); other kinds of brake add theirs here."""
    return drum_brake(case)

"""The assembly of a case: which brake its file describes."""

from __future__ import annotations

from brakefe.fe.friction_geometry import friction_geometry
from brakefe.fom.assembly import Assembly
from brakefe.fom.disc_brake import disc_brake, disc_interface
from brakefe.fom.drum_brake import drum_brake
from brakefe.params import Case

__all__ = ["brake_assembly", "interface_record"]


def brake_assembly(case: Case) -> Assembly:
    """The :class:`~brakefe.fom.assembly.Assembly` of ``case`` by its ``brake.kind``: the drum brake
    of its tables (:func:`brakefe.fom.drum_brake.drum_brake`) or a disc brake
    (:func:`brakefe.fom.disc_brake.disc_brake`)."""
    return disc_brake(case) if case.brake.kind == "disc" else drum_brake(case)


def interface_record(case: Case) -> dict:
    """The friction interface of ``case`` in numbers (``summary.json``'s ``interface``): a drum's
    (:meth:`brakefe.fe.friction_geometry.FrictionGeometry.record`, fitted on imported meshes) or
    a disc's pads (:func:`brakefe.fom.disc_brake.disc_interface`)."""
    return disc_interface(case) if case.brake.kind == "disc" else friction_geometry(case).record()

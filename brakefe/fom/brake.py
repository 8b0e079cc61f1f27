"""The assembly of a case: which brake its file describes."""

from __future__ import annotations

from brakefe.fe.component_mesh import ComponentMesh
from brakefe.fe.friction_geometry import friction_geometry
from brakefe.fe.mesh import mesh_component
from brakefe.fom.assembly import Assembly
from brakefe.fom.disc_brake import disc_brake, disc_interface, disc_interface_inputs
from brakefe.fom.drum_brake import drum_brake, drum_interface_inputs
from brakefe.params import Case, CaseError

__all__ = ["brake_assembly", "interface_inputs", "interface_record", "placed_mesh"]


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


def interface_inputs(case: Case) -> dict:
    """The fields of ``case`` the brake's contact grid and supports read beside its component
    meshes, by its ``brake.kind`` (:func:`brakefe.fom.drum_brake.drum_interface_inputs`,
    :func:`brakefe.fom.disc_brake.disc_interface_inputs`): part of the coupled model's key."""
    return disc_interface_inputs(case) if case.brake.kind == "disc" else drum_interface_inputs(case)


def placed_mesh(case: Case, part: str) -> ComponentMesh:
    """The mesh of ``part`` of the brake of ``case`` where the part sits, in the brake frame (its
    component's mesh turned and shifted as the assembly places it): e.g. the file of a shoe in
    place (``[shoe1]``, ``[shoe2]``).

    Raises
    ------
    CaseError
        For a part the brake does not have, naming its parts.
    """
    parts = {p.name: p for p in brake_assembly(case).parts}
    if part not in parts:
        raise CaseError(f"part = {part!r}: not a part of this {case.brake.kind} brake; its parts: {', '.join(parts)}")
    p = parts[part]
    mesh = mesh_component(case, p.component)
    return ComponentMesh(part, p.placed(mesh.nodes), mesh.elements, mesh.regions, mesh.surfaces, mesh.node_sets)

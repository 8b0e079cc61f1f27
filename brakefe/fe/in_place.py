"""A shoe given in place: its file holds the shoe where it sits in the brake (``[shoe1]``,
``[shoe2]``), and brakefe keeps it, like every shoe, in its own frame.

The place is read from the file: the friction surface's cylinder about z is fitted
(:func:`brakefe.fe.measure.fit_cylinder`), the shoe's angle is the middle of the
surface's angular extent and its axial place the middle of its axial extent. The mesh is turned
back by that angle and shifted back by that z (:func:`own_frame`: the frame ``brakefe mesh
--component shoe`` writes, centred on +x at z = 0), and its part in the brake is placed by the
same angle and shift (:class:`~brakefe.fom.assembly.Part`), so every node sits where the file put
it (to round-off) and the shoe's modes, node sets, lining footprint and contact grid are found as
for any shoe.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from brakefe.fe.component_mesh import ComponentMesh
from brakefe.fe.measure import fit_cylinder

__all__ = ["Place", "file_place", "own_frame"]


@dataclass(frozen=True)
class Place:
    """Where a shoe's own frame sits in the brake frame.

    Attributes
    ----------
    angle
        Rotation about z [rad] (its friction face's angular middle).
    offset
        Shift along z [m] (its friction face's axial middle, in the drum's frame).
    """

    angle: float
    offset: float


def file_place(mesh: ComponentMesh) -> Place:
    """The place of a shoe mesh given in the brake frame: the middle of its friction surface's
    angular and axial extents (module docstring)."""
    fit = fit_cylinder(mesh.nodes[np.unique(mesh.surfaces["friction_surface"])])
    angle = float(np.angle(np.exp(1j * (fit.mean_angle + 0.5 * (fit.angles[0] + fit.angles[1])))))
    return Place(angle, 0.5 * (fit.z[0] + fit.z[1]))


def own_frame(mesh: ComponentMesh, place: Place) -> ComponentMesh:
    """``mesh`` (in the brake frame) in the own frame of a shoe at ``place``: turned by
    ``-place.angle`` about z after the shift ``-place.offset`` along it."""
    c, s = np.cos(place.angle), np.sin(place.angle)
    x, y, z = mesh.nodes.T
    nodes = np.column_stack([c * x + s * y, -s * x + c * y, z - place.offset])
    return ComponentMesh(mesh.name, nodes, mesh.elements, mesh.regions, mesh.surfaces, mesh.node_sets)

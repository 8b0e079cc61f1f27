"""The paper's drum brake as an assembly (Huang, Krousgrill & Bajaj 2006, section 2).

One drum (clamped at its bolt holes) and ``len(placement.shoe_angles_deg)`` identical shoes
turned to their angles and lifted to the lining mid-plane z = ring_width / 2 + axial_offset; a
lining interface per shoe (the drum's inner cylinder over the lining's arc and width); and the
supports of Eq. 9. The paper says only that the cylinders' axial compliance is modelled by
springs between the shoe ends and that springs in z and theta connect the shoes to the ground at
their rest points on the backing plate. ASSUMED here (and in ``geometry/README.md``):

* each hydraulic cylinder is one spring of stiffness ``k_h`` between the facing rib end faces of
  two neighbouring shoes (counter-clockwise: the + end of a shoe to the - end of the next),
  acting along the chord between the face centres; a face moves as the mean displacement of its
  nodes (a rigid piston on the web end);
* each shoe rests on the backing plate at three pads on the rib's inner edge
  (:mod:`brakefe.fe.node_sets`); each pad has a z spring and a theta spring to ground.

This is the one place where the words "drum" and "shoe" meet the assembly; the whole FE brake,
the reductors and the checks read the :class:`~brakefe.fom.assembly.Assembly`.
"""

from __future__ import annotations

import numpy as np

from brakefe.fe.friction_geometry import friction_geometry
from brakefe.fe.node_sets import BACKING_PAD_ANGLES
from brakefe.expressions import Expression
from brakefe.fom.assembly import Assembly, CylinderPatch, Interface, LiningProfile, Part, Spring, SpringEnd, Support
from brakefe.params import Case

__all__ = ["drum_brake", "lining_surface"]


def lining_surface(case: Case) -> CylinderPatch:
    """The contact grid of one lining on the drum's inner cylinder, in its shoe's frame (the
    interface's geometry: :func:`brakefe.fe.friction_geometry.friction_geometry`), with the
    lining's chamfers, slot and modulus map (``[lining]``)."""
    g, lining = friction_geometry(case), case.lining
    profile = None
    if lining.chamfer_length or lining.slot_width or lining.modulus_map:
        profile = LiningProfile(lining.chamfer_length / g.radius, float(np.radians(lining.slot_angle_deg)),
                                lining.slot_width / g.radius,
                                Expression(lining.modulus_map) if lining.modulus_map else None)
    return CylinderPatch(g.radius, g.arc, g.width, case.contact.n_theta, case.contact.n_z, profile=profile)


def drum_brake(case: Case) -> Assembly:
    """The drum brake of ``case``: parts ``drum``, ``shoe1``, ``shoe2``, ...; interfaces
    ``lining1``, ...; supports ``hydraulic``, ``backing_z``, ``backing_theta``."""
    angles = np.radians(case.placement.shoe_angles_deg)
    g = friction_geometry(case)
    z_mid = g.band_centre + case.placement.axial_offset
    shoes = [Part(f"shoe{i + 1}", "shoe", float(a), z_mid) for i, a in enumerate(angles)]
    surface = lining_surface(case)
    interfaces = tuple(Interface(f"lining{i + 1}", "drum", s.name, surface, case.lining_material.youngs_modulus_r,
                                 g.thickness) for i, s in enumerate(shoes))
    order = np.argsort(np.mod(angles, 2 * np.pi))
    hydraulic = tuple(Spring((SpringEnd(shoes[a].name, "rib_end_plus"), SpringEnd(shoes[b].name, "rib_end_minus")),
                             "chord") for a, b in zip(order, np.roll(order, -1)))
    pads = [f"backing_pad_{k + 1}" for k in range(len(BACKING_PAD_ANGLES))]
    backing = {direction: tuple(Spring((SpringEnd(s.name, pad),), direction) for pad in pads for s in shoes)
               for direction in ("axial", "tangential")}
    return Assembly(
        parts=(Part("drum", "drum"), *shoes),
        interfaces=interfaces,
        supports=(Support("hydraulic", hydraulic), Support("backing_z", backing["axial"]),
                  Support("backing_theta", backing["tangential"])),
        rotation=case.placement.rotation,
    )

"""The paper's drum brake as an assembly (Huang, Krousgrill & Bajaj 2006, section 2).

One drum (clamped at its bolt holes) and ``len(placement.shoe_angles_deg)`` identical shoes
turned to their angles and lifted to the lining mid-plane z = ring_width / 2 + axial_offset (or
two shoes given in place, each where its file puts it); a lining interface per shoe (the drum's
inner cylinder over that lining's arc and width); and the supports of Eq. 9. The paper says only that the cylinders' axial compliance is modelled by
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

import dataclasses

import numpy as np

from brakefe.fe.friction_geometry import Lining, friction_geometry
from brakefe.fe.node_sets import BACKING_PAD_ANGLES
from brakefe.expressions import Expression
from brakefe.fom.assembly import Assembly, CylinderPatch, Interface, LiningProfile, Part, Spring, SpringEnd, Support
from brakefe.params import Case, CaseError

__all__ = ["drum_brake", "drum_interface_inputs", "lining_surface", "own_springs"]


def lining_surface(case: Case, lining: Lining) -> CylinderPatch:
    """The contact grid of ``lining`` on the drum's inner cylinder, in its shoe's frame (the
    interface's geometry: :func:`brakefe.fe.friction_geometry.friction_geometry`), with the
    lining's chamfers, slot and modulus map (``[lining]``)."""
    radius, profile_of = friction_geometry(case).radius, case.lining
    profile = None
    if profile_of.chamfer_length or profile_of.slot_width or profile_of.modulus_map:
        profile = LiningProfile(profile_of.chamfer_length / radius, float(np.radians(profile_of.slot_angle_deg)),
                                profile_of.slot_width / radius,
                                Expression(profile_of.modulus_map) if profile_of.modulus_map else None)
    return CylinderPatch(radius, lining.arc, lining.width, case.contact.n_theta, case.contact.n_z, profile=profile)


def drum_interface_inputs(case: Case) -> dict:
    """What the drum brake's contact grid and springs read of ``case`` beside its component
    meshes (for the coupled model's key: an imported shoe's FE inputs leave its geometry section
    out): the linings' profile, their radial modulus [Pa] and each lining's thickness [m]."""
    return {"lining": dataclasses.asdict(case.lining), "lining_modulus_r": case.lining_material.youngs_modulus_r,
            "lining_thickness": [lin.thickness for lin in friction_geometry(case).linings]}


def drum_brake(case: Case) -> Assembly:
    """The drum brake of ``case``: parts ``drum``, ``shoe1``, ``shoe2``, ... (instances of the
    component ``shoe``, or each its own component given in place); interfaces ``lining1``, ...;
    supports ``hydraulic`` (and ``anchor``, ``adjuster`` as the arrangement has them:
    :func:`_arrangement`), ``backing_z``, ``backing_theta`` and, if the case has its own
    (``supports.springs``), ``springs``."""
    linings = friction_geometry(case).linings
    shoes = [Part(f"shoe{i + 1}", f"shoe{i + 1}" if case.shoes_in_place else "shoe", lin.angle, lin.offset)
             for i, lin in enumerate(linings)]
    interfaces = tuple(Interface(f"lining{i + 1}", "drum", s.name, lining_surface(case, lin),
                                 case.lining_material.youngs_modulus_r, lin.thickness)
                       for i, (s, lin) in enumerate(zip(shoes, linings)))
    pads = [f"backing_pad_{k + 1}" for k in range(len(BACKING_PAD_ANGLES))]
    backing = {direction: tuple(Spring((SpringEnd(s.name, pad),), direction) for pad in pads for s in shoes)
               for direction in ("axial", "tangential")}
    parts = (Part("drum", "drum"), *shoes)
    own = (Support("springs", own_springs(case, parts)),) if case.supports.springs else ()
    return Assembly(
        parts=parts,
        interfaces=interfaces,
        supports=(*_arrangement(case, shoes, np.array([s.angle for s in shoes])), Support("backing_z", backing["axial"]),
                  Support("backing_theta", backing["tangential"]), *own),
        rotation=case.placement.rotation,
    )


def own_springs(case: Case, parts: tuple[Part, ...]) -> tuple[Spring, ...]:
    """The case's own springs (``supports.springs``), one per direction; an end naming no part
    of this brake is refused, naming the parts."""
    names = [p.name for p in parts]
    out = []
    for i, spec in enumerate(case.supports.springs):
        ends = []
        for key in ("at", "to"):
            value = getattr(spec, key)
            if value == "ground":
                continue
            part, _, node_set = value.partition(":")
            if part not in names:
                raise CaseError(f"supports.springs[{i}].{key} = {value!r}: no part {part!r} in this brake "
                                f"(its parts: {', '.join(names)})")
            ends.append(SpringEnd(part, node_set))
        out.extend(Spring(tuple(ends), d, spec.stiffness) for d in spec.directions)
    return tuple(out)


def _anchored(end: SpringEnd) -> tuple[Spring, Spring]:
    """An end held by an anchor pin or abutment: springs to ground, tangential and radial."""
    return Spring((end,), "tangential"), Spring((end,), "radial")


def _arrangement(case: Case, shoes: list[Part], angles: np.ndarray) -> tuple[Support, ...]:
    """The supports of the shoes' ends by ``placement.arrangement`` (ASSUMED layouts, the usual
    ones): the facing ends of neighbouring shoes (shoe a's rib_end_plus, shoe b's rib_end_minus)
    form a pair between their angles.

    * duo-duplex (the paper's): a cylinder (``hydraulic``, a chord) between every pair;
    * leading-trailing: the cylinder between the pair nearest ``placement.cylinder_angle_deg``,
      the other ends on anchors (``anchor``: tangential and radial springs to ground);
    * duplex: both shoes leading in the rotation: each its own cylinder (to ground, tangential)
      at its toe and an anchor at its heel, the end the friction drags it towards
      (rib_end_plus for ccw);
    * duo-servo: an anchor pin at the pair nearest ``cylinder_angle_deg`` holding both ends,
      with the cylinder between them, and the adjuster link (``adjuster``, a chord) between the
      other pair.
    """
    order = np.argsort(np.mod(angles, 2 * np.pi))
    # each pair sits midway between the two shoes' centres, counter-clockwise from a to b
    pairs = [(SpringEnd(shoes[a].name, "rib_end_plus"), SpringEnd(shoes[b].name, "rib_end_minus"),
              float(angles[a] + 0.5 * np.mod(angles[b] - angles[a], 2 * np.pi)))
             for a, b in zip(order, np.roll(order, -1))]
    kind = case.placement.arrangement
    if kind == "duo-duplex":
        return (Support("hydraulic", tuple(Spring((p, m), "chord") for p, m, _ in pairs)),)
    target = np.radians(case.placement.cylinder_angle_deg)
    near = int(np.argmin([abs(np.angle(np.exp(1j * (c - target)))) for _, _, c in pairs]))
    if kind == "leading-trailing":
        anchors = [s for i, (p, m, _) in enumerate(pairs) if i != near for e in (p, m) for s in _anchored(e)]
        return (Support("hydraulic", (Spring(pairs[near][:2], "chord"),)), Support("anchor", tuple(anchors)))
    if kind == "duplex":
        heel, toe = ("rib_end_plus", "rib_end_minus") if case.placement.rotation == "ccw" else \
            ("rib_end_minus", "rib_end_plus")
        return (Support("hydraulic", tuple(Spring((SpringEnd(s.name, toe),), "tangential") for s in shoes)),
                Support("anchor", tuple(x for s in shoes for x in _anchored(SpringEnd(s.name, heel)))))
    top, rest = pairs[near], [p for i, p in enumerate(pairs) if i != near]  # duo-servo
    return (Support("hydraulic", (Spring(top[:2], "chord"),)),
            Support("anchor", tuple(x for e in top[:2] for x in _anchored(e))),
            Support("adjuster", tuple(Spring((p, m), "chord") for p, m, _ in rest)))

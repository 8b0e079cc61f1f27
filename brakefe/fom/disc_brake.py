"""A disc brake as an assembly: the disc clamped at its hat's bolt holes, two pads on its faces,
the caliper as supports (``brake.kind = "disc"``; geometry: :mod:`brakefe.fe.disc_builders`).

Parts ``disc``; ``pad1``, the outboard pad on the disc's +z face (the hat's side), at
``pad.angle_deg`` (faces and pads: the case's tables, or read on imported meshes,
:mod:`brakefe.fe.pad_geometry`); ``pad2``, the inboard pad on its -z face, the same pad mesh turned by half a
turn about its centre line (:attr:`~brakefe.fom.assembly.Part.flip`). Interfaces ``outboard`` and
``inboard``: each pad's friction face (an :class:`~brakefe.fom.assembly.AnnulusPatch` of
``contact.n_theta x contact.n_r`` elements) on the disc's face under it, springs k_n = E_pad A_n /
h_pad with E_pad the friction material's modulus across the pad
(``friction_material.youngs_modulus_z``), friction along the disc's sliding direction e_theta.
The caliper (a floating caliper; ASSUMED, ``geometry/README.md``):

* ``piston``: an axial spring to ground on the inboard pad's back (node set ``piston``, the
  piston's contact circle; a rigid piston);
* ``finger``: an axial spring to ground on the outboard pad's back, over the same circle;
* ``abutment``: each pad's two ears (``ear_minus``, ``ear_plus``) on the carrier's abutments,
  tangential and radial springs to ground.

The case's own springs (``supports.springs``, naming these parts) are added as for a drum brake.
"""

from __future__ import annotations

import dataclasses
import math

from brakefe.fe.pad_geometry import pad_geometry
from brakefe.fom.assembly import AnnulusPatch, Assembly, Interface, Part, Spring, SpringEnd, Support
from brakefe.fom.drum_brake import own_springs
from brakefe.params import Case

__all__ = ["disc_brake", "pad_surface", "disc_interface", "disc_interface_inputs"]


def pad_surface(case: Case) -> AnnulusPatch:
    """The contact grid of one pad's friction face (its chamfers' strips out of contact), in the
    pad's frame (the pad's shape: :func:`brakefe.fe.pad_geometry.pad_geometry`)."""
    p = pad_geometry(case).pad
    return AnnulusPatch(p.inner_radius, p.outer_radius, math.radians(p.arc_deg), case.contact.n_r,
                        case.contact.n_theta, p.chamfer_length)


def disc_interface(case: Case) -> dict:
    """The friction interface in numbers (``summary.json``'s ``interface``): the pads' radii [m],
    arc [deg], thickness [m], the modulus across them [Pa], the disc's faces [m], and which
    components' meshes they were read from."""
    return pad_geometry(case).record(case.friction_material.youngs_modulus_z)


def disc_interface_inputs(case: Case) -> dict:
    """What the disc brake's contact grid and springs read of ``case`` beside its component
    meshes (for the coupled model's key: an imported pad's FE inputs leave its geometry section
    out): the pads' section (place, chamfers, piston circle) and the caliper's stiffnesses."""
    return {"caliper": dataclasses.asdict(case.caliper), "pad": dataclasses.asdict(case.pad)}


def disc_brake(case: Case) -> Assembly:
    """The disc brake of ``case`` (module docstring)."""
    g = pad_geometry(case)
    angle = math.radians(case.pad.angle_deg)
    pads = (Part("pad1", "pad", angle, g.faces_z[0]), Part("pad2", "pad", angle, g.faces_z[1], flip=True))
    surface, modulus = pad_surface(case), case.friction_material.youngs_modulus_z
    interfaces = tuple(Interface(name, "disc", pad.name, surface, modulus, g.pad.thickness,
                                 rotor_group=f"friction_{name}")
                       for name, pad in zip(("outboard", "inboard"), pads))
    parts = (Part("disc", "disc"), *pads)
    abutments = tuple(Spring((SpringEnd(pad.name, ear),), d) for pad in pads for ear in ("ear_minus", "ear_plus")
                      for d in ("tangential", "radial"))
    own = (Support("springs", own_springs(case, parts)),) if case.supports.springs else ()
    return Assembly(
        parts=parts,
        interfaces=interfaces,
        supports=(Support("piston", (Spring((SpringEnd("pad2", "piston"),), "axial"),)),
                  Support("finger", (Spring((SpringEnd("pad1", "piston"),), "axial"),)),
                  Support("abutment", abutments), *own),
        rotation=case.placement.rotation,
    )

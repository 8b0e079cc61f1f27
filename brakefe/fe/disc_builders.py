"""Parametric geometry of a disc brake's disc and pads (``brake.kind = "disc"``), meshed with gmsh
into second-order tetrahedra with their physical groups (their exact measures:
:mod:`brakefe.fe.measure`; the pad's node sets: :func:`brakefe.fe.node_sets.pad_node_sets`).

Frames (both about the brake axis z):

Both are meshed on y >= 0 and mirrored (:func:`mirror_copy`): symmetric meshes of symmetric
shapes (the bolt pattern has a hole at ``bolt_hole_phase_deg``; the pads are centred on +x).

* the disc: its plate's mid-plane z = 0, the hat rising on the outboard side (+z); volume
  ``disc``, surfaces ``clamp`` (the bolt holes' walls), ``friction_outboard`` (z = +t/2
  outside the hat) and ``friction_inboard`` (z = -t/2);
* a pad: its friction face on z = 0 with the pad above it (z > 0), centred on +x; volumes
  ``steel`` (the backing plate) and ``lining`` (the friction material), surface
  ``friction_surface`` (the friction face). Node sets (:func:`brakefe.fe.node_sets.pad_node_sets`): ``piston`` (the
  back of the backing plate within ``pad.piston_radius`` of the friction face's centroid, where
  the piston or the caliper's fingers push) and ``ear_minus`` / ``ear_plus`` (the backing plate's
  end faces at -/+ ``backing_arc_deg / 2``, on the abutments).
"""

from __future__ import annotations

import math

import numpy as np

from brakefe.fe.component_mesh import ComponentMesh, MeshError
from brakefe.fe.elements import boundary_faces, element
from brakefe.fe.gmsh_io import (_add_physical, _extract, _on_cylinder, _prism_beyond_chord, _sector,
                                _set_mesh_options, _surfaces_where, gmsh_session)
from brakefe.params import DiscGeometry, PadGeometry

__all__ = ["build_disc_mesh", "build_pad_mesh", "disc_solid", "pad_solids", "mirror_copy", "bolt_hole_centres"]


def _faces_on_plane(gmsh: object, z: float, r_max: float) -> list[int]:
    """The surfaces on the plane z = ``z`` whose extent reaches the radius ``r_max`` [m] (by their
    bounding boxes, which OpenCASCADE widens by its tolerance: a trimmed plane's parameter grid
    runs past its holes)."""
    tol = 1e-6 + 1e-6 * r_max  # [m]: OpenCASCADE widens a box by some 1e-7 m
    out = []
    for _, tag in gmsh.model.getEntities(2):  # type: ignore[attr-defined]
        x0, y0, z0, x1, y1, z1 = gmsh.model.getBoundingBox(2, tag)  # type: ignore[attr-defined]
        if abs(z0 - z) < tol and abs(z1 - z) < tol and max(abs(x0), abs(x1), abs(y0), abs(y1)) > r_max - 1e-6 * r_max:
            out.append(tag)
    return out


def _annulus(occ: object, r0: float, r1: float, z0: float, height: float) -> list:
    add = occ.addCylinder  # type: ignore[attr-defined]
    return occ.cut([(3, add(0, 0, z0, 0, 0, height, r1))], [(3, add(0, 0, z0, 0, 0, height, r0))])[0]  # type: ignore[attr-defined]


def _half(occ: object, volumes: list, radius: float, z: tuple[float, float]) -> list:
    """The part y >= 0 of ``volumes`` (OCC dim-tags within ``radius`` of the axis and the z range)."""
    box = occ.addBox(-2 * radius, 0.0, z[0], 4 * radius, 2 * radius, z[1] - z[0])  # type: ignore[attr-defined]
    return occ.intersect(volumes, [(3, box)])[0]  # type: ignore[attr-defined]


def _mirrored_mesh(gmsh: object, size: float, name: str) -> ComponentMesh:
    """The half on y >= 0 of the current model meshed at ``size`` [m] and mirrored (:func:`mirror_copy`)."""
    _set_mesh_options(gmsh, size)
    gmsh.model.mesh.generate(3)  # type: ignore[attr-defined]
    return mirror_copy(_extract(gmsh, name))


#: The node order of a triangle6 facet seen from its other side (gmsh's: corners, then the mid-edge
#: nodes of edges 01, 12, 20).
_TRIANGLE6_FLIPPED = [0, 2, 1, 5, 4, 3]


def mirror_copy(half: ComponentMesh) -> ComponentMesh:
    """Join ``half`` (a mesh of y >= 0) and its mirror image in the plane y = 0, sharing the nodes
    on the plane: a mesh that the reflection y -> -y maps onto itself, so that a brake symmetric
    in that plane (the disc and its pads about the pads' centre line) is so to round-off, and its
    two senses of rotation give the same spectrum.

    Raises
    ------
    MeshError
        If the two halves do not join conformingly.
    """
    scale = float(np.abs(half.nodes).max())
    nodes = half.nodes.copy()
    plane = np.abs(nodes[:, 1]) <= 1e-9 * scale
    nodes[plane, 1] = 0.0
    new = np.flatnonzero(~plane)
    image = np.arange(half.n_nodes)
    image[new] = half.n_nodes + np.arange(new.size)
    turned = element(half.element.name).mirror()
    elements = np.vstack([half.elements, image[half.elements][:, turned]])
    whole = ComponentMesh(half.name, np.vstack([nodes, nodes[new] * [1.0, -1.0, 1.0]]), elements,
                          {k: np.concatenate([v, v + half.n_elements]) for k, v in half.regions.items()},
                          {k: np.vstack([v, image[v][:, _TRIANGLE6_FLIPPED]]) for k, v in half.surfaces.items()})
    cut = np.all(plane[boundary_faces(half.elements)[:, :3]], axis=1).sum()
    if len(boundary_faces(whole.elements)) != 2 * (len(boundary_faces(half.elements)) - cut):
        raise MeshError(f"{half.name}: the two mirrored halves do not join conformingly")
    return whole


def bolt_hole_centres(disc: DiscGeometry) -> list[tuple[float, float]]:
    """Centres (x, y) [m] of the hat's bolt holes."""
    phase, n = math.radians(disc.bolt_hole_phase_deg), disc.bolt_hole_count
    return [(disc.bolt_hole_pitch_radius * math.cos(phase + 2 * math.pi * i / n),
             disc.bolt_hole_pitch_radius * math.sin(phase + 2 * math.pi * i / n)) for i in range(n)]


def disc_solid(occ: object, disc: DiscGeometry) -> list:
    """The whole disc (plate fused to the hat's wall and top, less the bore and the bolt holes)
    as OCC volume dim-tags."""
    t, ri = disc.thickness, disc.hat_inner_radius
    top = t / 2 + disc.hat_height
    add = occ.addCylinder  # type: ignore[attr-defined]
    plate = _annulus(occ, ri, disc.outer_radius, -t / 2, t) if not disc.vane_count else _vented_plate(occ, disc)
    wall = _annulus(occ, ri, disc.hat_radius, t / 2, disc.hat_height)
    cap = [(3, add(0, 0, top - disc.hat_top_thickness, 0, 0, disc.hat_top_thickness, ri))]
    below, through = top - 2 * disc.hat_top_thickness, 3 * disc.hat_top_thickness
    holes = [(3, add(0, 0, below, 0, 0, through, disc.bore_radius))]
    holes += [(3, add(cx, cy, below, 0, 0, through, disc.bolt_hole_diameter / 2)) for cx, cy in bolt_hole_centres(disc)]
    cap = occ.cut(cap, holes)[0]  # type: ignore[attr-defined]
    body, _ = occ.fuse(plate, wall + cap)  # type: ignore[attr-defined]
    if len(body) != 1:
        raise MeshError(f"disc: plate, hat and top did not fuse into one solid ({len(body)} solids)")
    return body


def _vented_plate(occ: object, disc: DiscGeometry) -> list:
    """A ventilated disc's plate: two cheeks joined by ``vane_count`` radial vanes (blocks of
    ``vane_width`` across their radial line, ``vent_height`` high, between the plate's radii)."""
    t, h, ri, ro = disc.thickness, disc.vent_height, disc.hat_inner_radius, disc.outer_radius
    cheeks = _annulus(occ, ri, ro, h / 2, (t - h) / 2) + _annulus(occ, ri, ro, -t / 2, (t - h) / 2)
    vanes = []
    for k in range(disc.vane_count):
        block = [(3, occ.addBox(0.0, -disc.vane_width / 2, -h / 2, 2 * ro, disc.vane_width, h))]  # type: ignore[attr-defined]
        occ.rotate(block, 0, 0, 0, 0, 0, 1, 2 * math.pi * k / disc.vane_count)  # type: ignore[attr-defined]
        vanes += block
    vanes = occ.intersect(vanes, _annulus(occ, ri, ro, -h / 2, h))[0]  # type: ignore[attr-defined]
    return occ.fuse(cheeks, vanes)[0]  # type: ignore[attr-defined]


def build_disc_mesh(disc: DiscGeometry, size: float) -> ComponentMesh:
    """Mesh the disc (plate, hat wall and hat top with its bore and bolt holes) with tetra10
    elements of target size ``size`` [m] (groups: module docstring)."""
    t = disc.thickness
    top = t / 2 + disc.hat_height
    with gmsh_session("disc") as gmsh:
        occ = gmsh.model.occ
        body = _half(occ, disc_solid(occ, disc), disc.outer_radius, (-t, top + t))
        occ.synchronize()
        radius = disc.bolt_hole_diameter / 2
        span = (top - disc.hat_top_thickness, top)
        clamp = _surfaces_where(gmsh, lambda p: any(_on_cylinder(p, c, radius, span) for c in bolt_hole_centres(disc)))
        outboard, inboard = (_faces_on_plane(gmsh, z, disc.outer_radius) for z in (t / 2, -t / 2))
        _add_physical(gmsh, 3, [body[0][1]], "disc", "disc")
        _add_physical(gmsh, 2, clamp, "clamp", "disc")
        _add_physical(gmsh, 2, outboard, "friction_outboard", "disc")
        _add_physical(gmsh, 2, inboard, "friction_inboard", "disc")
        return _mirrored_mesh(gmsh, size, "disc")


def _chamfer_prism(occ: object, pad: PadGeometry, end: float) -> list:
    """The prism a chamfer cuts from the friction material at its end ``end`` (+-1): in the plane
    across the end's radial edge, the triangle from the face at ``chamfer_length`` inside the edge
    to the end face at depth ``chamfer_length tan(chamfer_angle_deg)`` (widened beyond the
    corner), swept along the edge past both radii."""
    phi = end * math.radians(pad.arc_deg) / 2
    along = np.array([math.cos(phi), math.sin(phi), 0.0])
    inward = -end * np.array([-math.sin(phi), math.cos(phi), 0.0])  # into the pad, across the edge
    length = pad.chamfer_length
    depth = length * math.tan(math.radians(pad.chamfer_angle_deg))
    big = 2 * (length + depth)
    start = pad.inner_radius * math.cos(math.radians(pad.arc_deg) / 2) - big  # along the edge, past both radii
    return _prism_beyond_chord(occ, np.array([length, 0.0]), np.array([0.0, depth]), np.zeros(2), big, start * along,
                               np.array([inward, [0.0, 0.0, 1.0]]), (pad.outer_radius - start + big) * along)


def pad_solids(occ: object, pad: PadGeometry) -> tuple[list, list]:
    """The pad's backing plate and friction material (less its chamfers) as OCC volume dim-tags,
    not yet fragmented."""
    friction = _sector(occ, pad.inner_radius, pad.outer_radius, 0.0, pad.thickness, pad.arc_deg)
    if pad.chamfer_length > 0:
        friction = occ.cut(friction, [d for end in (-1.0, 1.0) for d in _chamfer_prism(occ, pad, end)])[0]  # type: ignore[attr-defined]
    backing = _sector(occ, pad.inner_radius, pad.outer_radius, pad.thickness, pad.backing_thickness,
                      pad.backing_arc_deg)
    return backing, friction


def build_pad_mesh(pad: PadGeometry, size: float) -> ComponentMesh:
    """Mesh a pad (friction material on its backing plate) as one conforming tetra10 mesh of
    target size ``size`` [m], in the pad's frame (module docstring)."""
    with gmsh_session("pad") as gmsh:
        occ = gmsh.model.occ
        backing, friction = (_half(occ, v, pad.outer_radius, (-pad.thickness, 3 * pad.thickness + pad.backing_thickness))
                             for v in pad_solids(occ, pad))
        _, parts = occ.fragment(backing + friction, [])
        occ.synchronize()
        steel = [tag for part in parts[:len(backing)] for _, tag in part]
        lining = [tag for part in parts[len(backing):] for _, tag in part]
        face = _faces_on_plane(gmsh, 0.0, pad.outer_radius * math.cos(math.radians(pad.arc_deg) / 2))
        _add_physical(gmsh, 3, steel, "steel", "pad")
        _add_physical(gmsh, 3, lining, "lining", "pad")
        _add_physical(gmsh, 2, face, "friction_surface", "pad")
        return _mirrored_mesh(gmsh, size, "pad")

"""Parametric geometry of the drum and the shoe (and of the test solids: ring, box), meshed with
gmsh into second-order tetrahedra with their physical groups (frames and groups:
:mod:`brakefe.fe.mesh`)."""

from __future__ import annotations

import contextlib
import math
import os
import sys
from pathlib import Path
from typing import Iterator

import numpy as np

from brakefe.fe.gmsh_io import (
    _add_physical, _extract, _on_cylinder, _prism_beyond_chord, _sector, _set_mesh_options, _surface_points,
    _surfaces_where, gmsh_session,
)
from brakefe.atomic import atomic_path
from brakefe.fe.elements import boundary_faces
from brakefe.fe.component_mesh import ComponentMesh, MeshError
from brakefe.fe.disc_builders import disc_solid, pad_solids
from brakefe.params import Case, DrumGeometry, LiningGeometry, ShoeGeometry

__all__ = ["build_drum_mesh", "build_shoe_mesh", "build_ring_mesh", "build_box_mesh", "write_cad"]


def build_drum_mesh(drum: DrumGeometry, size: float) -> ComponentMesh:
    """Mesh the drum (ring + cap with bolt holes) with tetra10 elements of target size ``size`` [m].

    With an even number of bolt holes the drum is symmetric under a half turn about its axis,
    and so is its mesh: one half is meshed (with periodic cut faces) and turned by 180 degrees.
    The two shoes (one the half-turn image of the other) then see identical meshes, so the
    coupled modes fall exactly into the paper's in-phase / anti-phase classes.

    Parameters
    ----------
    drum
        Drum geometry.
    size
        Target element edge length [m].

    Returns
    -------
    ComponentMesh
        With volume ``drum`` and surfaces ``clamp`` and ``friction_surface``.
    """
    symmetric = drum.bolt_hole_count % 2 == 0
    with gmsh_session("drum") as gmsh:
        occ = gmsh.model.occ
        rd, wd, hc = drum.inner_radius, drum.ring_width, drum.cap_thickness
        body = _drum_solid(occ, drum)
        centres = _bolt_hole_centres(drum)
        if symmetric:
            # keep theta in [cut, cut + pi], the cut midway between two bolt holes
            cut = math.radians(drum.bolt_hole_phase_deg) + math.pi / drum.bolt_hole_count
            big = 2 * drum.outer_radius
            half = occ.addBox(-big, 0, -hc - 1, 2 * big, big, wd + hc + 2)
            occ.rotate([(3, half)], 0, 0, 0, 0, 0, 1, cut)
            body, _ = occ.intersect(body, [(3, half)])
        occ.synchronize()
        radius = drum.bolt_hole_diameter / 2
        clamp = _surfaces_where(
            gmsh, lambda p: any(_on_cylinder(p, c, radius, (-hc, 0.0)) for c in centres)
        )
        friction = _surfaces_where(gmsh, lambda p: _on_cylinder(p, (0.0, 0.0), rd, (0.0, wd)))
        _add_physical(gmsh, 3, [body[0][1]], "drum", "drum")
        _add_physical(gmsh, 2, clamp, "clamp", "drum")
        _add_physical(gmsh, 2, friction, "friction_surface", "drum")
        _set_mesh_options(gmsh, size)
        if symmetric:
            _periodic_cut_faces(gmsh, cut)
        gmsh.model.mesh.generate(3)
        mesh = _extract(gmsh, "drum")
    return _half_turn_copy(mesh) if symmetric else mesh


def _drum_solid(occ: object, drum: DrumGeometry) -> list:
    """The drum (ring fused to the cap with its bolt holes) as OCC volume dim-tags."""
    rd, wd, hc = drum.inner_radius, drum.ring_width, drum.cap_thickness
    ring = occ.cut(  # type: ignore[attr-defined]
        [(3, occ.addCylinder(0, 0, 0, 0, 0, wd, drum.outer_radius))],  # type: ignore[attr-defined]
        [(3, occ.addCylinder(0, 0, 0, 0, 0, wd, rd))],  # type: ignore[attr-defined]
    )[0]
    holes = [(3, occ.addCylinder(0, 0, -hc, 0, 0, hc, drum.cap_inner_radius))]  # type: ignore[attr-defined]
    for cx, cy in _bolt_hole_centres(drum):
        holes.append((3, occ.addCylinder(cx, cy, -hc, 0, 0, hc, drum.bolt_hole_diameter / 2)))  # type: ignore[attr-defined]
    cap = occ.cut([(3, occ.addCylinder(0, 0, -hc, 0, 0, hc, drum.cap_outer_radius))], holes)[0]  # type: ignore[attr-defined]
    body, _ = occ.fuse(ring, cap)  # type: ignore[attr-defined]
    if len(body) != 1:
        raise MeshError(f"drum: ring and cap did not fuse into one solid ({len(body)} solids)")
    return body


def _shoe_solids(occ: object, shoe: ShoeGeometry, lining: LiningGeometry) -> tuple[list, list, list]:
    """The shoe's table, rib and lining as OCC volume dim-tags (not yet fragmented), the lining
    with its chamfers and slot cut away."""
    r_table = shoe.table_outer_radius
    r_rib = r_table - shoe.table_thickness
    r_out = r_table + lining.thickness
    table = _sector(occ, r_rib, r_table, -shoe.table_width / 2, shoe.table_width, shoe.arc_deg)
    rib = _sector(occ, shoe.rib_inner_radius, r_rib, -shoe.rib_width / 2, shoe.rib_width, shoe.arc_deg)
    pad = _sector(occ, r_table, r_out, -lining.width / 2, lining.width, lining.arc_deg)
    cuts = []
    if lining.chamfer_length > 0:
        depth = lining.chamfer_length * math.tan(math.radians(lining.chamfer_angle_deg))
        for side in (1.0, -1.0):
            cuts.append(_chamfer_prism(occ, r_out, depth, side * math.radians(lining.arc_deg) / 2,
                                       -side * lining.chamfer_length / r_out, lining.width))
    if lining.slot_width > 0:
        arc = math.degrees(lining.slot_width / r_out)
        margin = 1e-3 * lining.thickness
        slot = _sector(occ, r_table - margin, r_out + margin, -lining.width, 2 * lining.width, arc)
        occ.rotate(slot, 0, 0, 0, 0, 0, 1, math.radians(lining.slot_angle_deg))  # type: ignore[attr-defined]
        cuts.append(slot)
    if cuts:
        pad = occ.cut(pad, [c for cut in cuts for c in cut])[0]  # type: ignore[attr-defined]
    return table, rib, pad


def _chamfer_prism(occ: object, r_out: float, depth: float, end: float, back: float, width: float) -> list:
    """The prism a chamfer cuts from a lining: beyond the chord from the friction face at angle
    ``end + back`` [rad] to the end face ``end`` at depth ``depth`` [m], over the lining's width
    (with a margin)."""
    p1 = r_out * np.array([math.cos(end + back), math.sin(end + back)])
    p2 = (r_out - depth) * np.array([math.cos(end), math.sin(end)])
    corner = r_out * np.array([math.cos(end), math.sin(end)])
    big = 2 * (depth + np.linalg.norm(p2 - p1))
    return _prism_beyond_chord(occ, p1, p2, corner, big, np.array([0.0, 0.0, -width]), np.eye(3)[:2],
                               np.array([0.0, 0.0, 2 * width]))


def write_cad(case: Case, component: str, path: str | os.PathLike[str]) -> Path:
    """The built ``component``'s solid(s) as a CAD file (STEP or BREP, by extension: gmsh's
    OpenCASCADE writer; STEP in metres), in the frame its builder meshes it in
    (:func:`build_drum_mesh`, :func:`build_shoe_mesh`, :mod:`brakefe.fe.disc_builders`; the shoe's
    steel and lining, the pad's backing plate and friction material as two solids, fragmented so
    that they share their interface). Written atomically; returns the path."""
    path = Path(path)
    with gmsh_session(component) as gmsh:
        occ = gmsh.model.occ
        if component == "drum":
            _drum_solid(occ, case.drum)
        elif component == "shoe":
            table, rib, pad = _shoe_solids(occ, case.shoe, case.lining)
            steel, _ = occ.fuse(table, rib)
            occ.fragment(steel + pad, [])
        elif component == "disc":
            disc_solid(occ, case.disc)
        else:  # a pad: its backing plate and friction material, sharing their interface
            backing, friction = pad_solids(occ, case.pad)
            occ.fragment(backing + friction, [])
        occ.synchronize()
        gmsh.option.setString("Geometry.OCCTargetUnit", "M")
        with atomic_path(path) as tmp, _quiet_stdout():
            gmsh.write(str(tmp))
    return path


@contextlib.contextmanager
def _quiet_stdout() -> Iterator[None]:
    """The process' standard output (file descriptor 1) silenced: OpenCASCADE's STEP writer prints
    its transfer statistics there, past gmsh's own verbosity."""
    sys.stdout.flush()
    saved = os.dup(1)
    try:
        with open(os.devnull, "w") as null:
            os.dup2(null.fileno(), 1)
            yield
    finally:
        os.dup2(saved, 1)
        os.close(saved)


def _periodic_cut_faces(gmsh: object, cut: float) -> None:
    """Make the mesh of the cut faces at cut + pi the half-turn image of those at cut."""
    model = gmsh.model  # type: ignore[attr-defined]
    normal = np.array([-math.sin(cut), math.cos(cut)])
    sources, targets = [], []
    for _, tag in model.getEntities(2):
        p = _surface_points(gmsh, tag)
        if np.all(np.abs(p[:, :2] @ normal) < 1e-9):  # in the cut plane
            side = p[:, :2] @ np.array([math.cos(cut), math.sin(cut)])
            (sources if side.mean() > 0 else targets).append(tag)
    if not sources or len(sources) != len(targets):
        raise MeshError(f"drum: cut faces not paired ({len(sources)} vs {len(targets)})")
    half_turn = [-1, 0, 0, 0, 0, -1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]
    model.mesh.setPeriodic(2, targets, sources, half_turn)


def _half_turn_copy(half: ComponentMesh) -> ComponentMesh:
    """Join ``half`` and its image turned by 180 degrees about z, merging the shared nodes."""
    from scipy.spatial import cKDTree

    turned = half.nodes * np.array([-1.0, -1.0, 1.0])
    scale = float(np.abs(half.nodes).max())
    dist, match = cKDTree(half.nodes).query(turned, distance_upper_bound=1e-9 * scale)
    shared = np.isfinite(dist)
    new = np.flatnonzero(~shared)
    index = np.empty(half.n_nodes, dtype=np.int64)
    index[shared] = match[shared]
    index[new] = half.n_nodes + np.arange(new.size)
    # the shared nodes are exactly the cut-face nodes: all on the cut plane through the axis
    nodes = np.vstack([half.nodes, turned[new]])
    elements = np.vstack([half.elements, index[half.elements]])
    regions = {k: np.concatenate([v, v + half.n_elements]) for k, v in half.regions.items()}
    surfaces = {k: np.vstack([v, index[v]]) for k, v in half.surfaces.items()}
    whole = ComponentMesh(half.name, nodes, elements, regions, surfaces)
    # conformity: the cut faces of the two halves must pair up, i.e. the joined boundary is
    # twice the half's boundary without its cut faces
    half_faces = boundary_faces(half.elements)[:, :3]
    cut_faces = np.all(shared[half_faces], axis=1).sum()
    if len(boundary_faces(whole.elements)) != 2 * (len(half_faces) - cut_faces):
        raise MeshError("drum: the two halves do not join conformingly")
    return whole


def _bolt_hole_centres(drum: DrumGeometry) -> list[tuple[float, float]]:
    phase = math.radians(drum.bolt_hole_phase_deg)
    n = drum.bolt_hole_count
    return [
        (
            drum.bolt_hole_pitch_radius * math.cos(phase + 2 * math.pi * i / n),
            drum.bolt_hole_pitch_radius * math.sin(phase + 2 * math.pi * i / n),
        )
        for i in range(n)
    ]


def build_shoe_mesh(shoe: ShoeGeometry, lining: LiningGeometry, size: float) -> ComponentMesh:
    """Mesh the shoe (T-section table + rib) and its lining as one conforming tetra10 mesh.

    Parameters
    ----------
    shoe, lining
        Shoe and lining geometry; the lining sits on the table's outer face.
    size
        Target element edge length [m].

    Returns
    -------
    ComponentMesh
        In the shoe frame (centred on +x, mid-plane z = 0), with volumes ``steel`` and ``lining``
        and surface ``friction_surface`` (lining outer face).
    """
    with gmsh_session("shoe") as gmsh:
        occ = gmsh.model.occ
        table, rib, pad = _shoe_solids(occ, shoe, lining)
        _, parts = occ.fragment(table + rib + pad, [])
        occ.synchronize()
        n_steel = len(table) + len(rib)  # a slot leaves the lining in pieces
        steel = [tag for part in parts[:n_steel] for _, tag in part]
        lining_volumes = [tag for part in parts[n_steel:] for _, tag in part]
        r_out = shoe.table_outer_radius + lining.thickness
        friction = _surfaces_where(
            gmsh,
            lambda p: _on_cylinder(p, (0.0, 0.0), r_out, (-lining.width / 2, lining.width / 2)),
        )
        _add_physical(gmsh, 3, steel, "steel", "shoe")
        _add_physical(gmsh, 3, lining_volumes, "lining", "shoe")
        _add_physical(gmsh, 2, friction, "friction_surface", "shoe")
        _set_mesh_options(gmsh, size)
        gmsh.model.mesh.generate(3)
        return _extract(gmsh, "shoe")


def build_ring_mesh(inner_radius: float, outer_radius: float, width: float, size: float) -> ComponentMesh:
    """A free annular ring about the z axis, ``0 <= z <= width`` (validation against ring theory).

    Volume group ``ring``; surface group ``inner`` (the bore).
    """
    with gmsh_session("ring") as gmsh:
        occ = gmsh.model.occ
        body = occ.cut(
            [(3, occ.addCylinder(0, 0, 0, 0, 0, width, outer_radius))],
            [(3, occ.addCylinder(0, 0, 0, 0, 0, width, inner_radius))],
        )[0]
        occ.synchronize()
        inner = _surfaces_where(
            gmsh, lambda p: _on_cylinder(p, (0.0, 0.0), inner_radius, (0.0, width))
        )
        _add_physical(gmsh, 3, [body[0][1]], "ring", "ring")
        _add_physical(gmsh, 2, inner, "inner", "ring")
        _set_mesh_options(gmsh, size)
        gmsh.model.mesh.generate(3)
        return _extract(gmsh, "ring")


def build_box_mesh(lengths: tuple[float, float, float], size: float) -> ComponentMesh:
    """A box ``[0, lx] x [0, ly] x [0, lz]`` (validation against beam and wave solutions).

    Volume group ``box``; surface groups ``x0``, ``x1``, ``y0``, ``y1``, ``z0``, ``z1``.
    """
    with gmsh_session("box") as gmsh:
        occ = gmsh.model.occ
        tag = occ.addBox(0, 0, 0, *lengths)
        occ.synchronize()
        _add_physical(gmsh, 3, [tag], "box", "box")
        for axis, name in enumerate("xyz"):
            for end in (0, 1):
                level = end * lengths[axis]
                faces = _surfaces_where(
                    gmsh, lambda p, a=axis, v=level: bool(np.all(np.abs(p[:, a] - v) < 1e-9))
                )
                _add_physical(gmsh, 2, faces, f"{name}{end}", "box")
        _set_mesh_options(gmsh, size)
        gmsh.model.mesh.generate(3)
        return _extract(gmsh, "box")

"""The geometry of a disc brake's friction interface: from the case's tables for a built disc and
pads, read on the meshes of imported ones (``[disc] mesh``, ``[pad] mesh`` or ``cad``).

:func:`pad_geometry` is the one source of the pads' shape (a :class:`~brakefe.params.PadGeometry`:
the case's, or its radii, arcs and thicknesses read on the pad's mesh,
:func:`brakefe.fe.measure.fitted_pad`) and of the disc's two friction faces (the planes z =
const the pads sit on): the contact grid, the pads' parts, the caliper's node sets and the report
read it.

Refused before any FE work (:class:`~brakefe.fe.imported.ImportedMeshError`, naming the file and
the numbers): a disc friction face that is not a plane z = const (nodes off their mean plane by
more than :data:`PLANE_TOL` of the face's outer radius), its inboard face not below its outboard
one; a pad whose friction face is not the plane z = 0 under its friction material centred on +x
(the frame ``brakefe mesh --component pad`` writes), whose backing plate does not sit on its
friction material, whose friction face is not the annular sector less the chamfers
``pad.chamfer_length`` gives (area within :data:`AREA_TOL`), or that overhangs a disc face.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from dataclasses import dataclass

import numpy as np

from brakefe.fe.imported import ImportedMeshError, file_sha256
from brakefe.fe.elements import element
from brakefe.fe.measure import fitted_pad, pad_areas, pad_dimensions
from brakefe.fe.mesh import mesh_component, source_path
from brakefe.params import Case, CaseError, PadGeometry

__all__ = ["PadInterface", "pad_geometry", "PLANE_TOL", "AREA_TOL"]

#: Largest departure of a friction face from its plane, relative to its outer radius.
PLANE_TOL = 1e-3
#: Largest relative difference between a pad's friction face (its mesh's faces) and the contact
#: grid's area (the annular sector less the chamfers).
AREA_TOL = 1e-2


@dataclass(frozen=True)
class PadInterface:
    """The friction interface of a disc brake.

    Attributes
    ----------
    pad
        The pads' shape (both pads are one mesh, the inboard turned over).
    faces_z
        z of the disc's outboard and inboard friction faces [m] (the pads' friction faces sit on
        them).
    face_radii
        The radial extents (inner, outer) of the outboard and inboard faces [m].
    fitted
        Which components' meshes it was read from (``()``: the case's tables).
    """

    pad: PadGeometry
    faces_z: tuple[float, float]
    face_radii: tuple[tuple[float, float], tuple[float, float]]
    fitted: tuple[str, ...] = ()

    def record(self, modulus: float) -> dict:
        """As JSON (``summary.json``'s ``interface``), with the modulus across the pads [Pa]."""
        p = self.pad
        return {"kind": "annulus", "inner_radius": p.inner_radius, "outer_radius": p.outer_radius,
                "arc_deg": p.arc_deg, "thickness": p.thickness, "modulus": modulus, "faces_z": list(self.faces_z),
                "fitted": list(self.fitted)}


def _disc_faces(case: Case) -> tuple[tuple[float, float], tuple[tuple[float, float], tuple[float, float]]]:
    mesh, path = mesh_component(case, "disc"), source_path(case, "disc")
    z, radii = [], []
    for role in ("friction_outboard", "friction_inboard"):
        p = mesh.nodes[np.unique(mesh.surfaces[role])]
        r = np.hypot(p[:, 0], p[:, 1])
        mid = 0.5 * (p[:, 2].max() + p[:, 2].min())
        off = float(np.abs(p[:, 2] - mid).max())
        if off > PLANE_TOL * r.max():
            raise ImportedMeshError(f"{path}: groups.{role} is not a plane z = const: its nodes lie up to {off:.3g} m "
                                    f"off z = {mid:.6g} m (allowed {PLANE_TOL * r.max():.3g} m)")
        z.append(float(mid))
        radii.append((float(r.min()), float(r.max())))
    if z[1] >= z[0]:
        raise ImportedMeshError(f"{path}: groups.friction_inboard (z = {z[1]:.6g} m) is not below groups."
                                f"friction_outboard (z = {z[0]:.6g} m): the outboard face is the hat's side, +z")
    return (z[0], z[1]), (radii[0], radii[1])


def _flat_area(nodes: np.ndarray, faces: np.ndarray, kind) -> float:
    """The area [m^2] of plane faces by their corners (triangles, or quadrilaterals split in two)."""
    n = element(kind.face).n_corners
    fan = [(0, i, i + 1) for i in range(1, n - 1)]
    return float(sum(0.5 * np.linalg.norm(np.cross(nodes[faces[:, b]] - nodes[faces[:, a]],
                                                   nodes[faces[:, c]] - nodes[faces[:, a]]), axis=1).sum()
                     for a, b, c in fan))


def _read_pad(case: Case) -> PadGeometry:
    mesh, path = mesh_component(case, "pad"), source_path(case, "pad")
    steel, lining = (np.unique(mesh.elements[mesh.regions[v]]) for v in ("steel", "lining"))
    dims = pad_dimensions(mesh.nodes, steel, lining)
    face = mesh.nodes[np.unique(mesh.surfaces["friction_surface"])]
    tol = PLANE_TOL * dims["outer_radius"]
    if abs(dims["centre_deg"]) > math.degrees(1e-3) or np.abs(face[:, 2]).max() > tol or abs(dims["face_z"]) > tol:
        raise ImportedMeshError(
            f"{path}: the pad's friction material is centred at {dims['centre_deg']:.4g} deg with its friction face "
            f"up to {np.abs(face[:, 2]).max():.3g} m off z = 0: an imported pad is given centred on +x, its friction "
            "face on z = 0 and the pad above it, the frame brakefe mesh --component pad writes")
    if abs(dims["backing_z"] - dims["thickness"]) > tol:
        raise ImportedMeshError(f"{path}: the backing plate begins at z = {dims['backing_z']:.6g} m, the friction "
                                f"material ends at z = {dims['thickness']:.6g} m: the backing plate does not sit on it")
    try:
        pad = fitted_pad(case.pad, mesh.nodes, steel, lining)
    except CaseError as exc:
        read = ", ".join(f"{k} = {dims[k]:.6g}" for k in PadGeometry.SHAPE_FIELDS)
        raise ImportedMeshError(f"{path}: the pad read on the mesh ({read}) does not hold: {exc}") from None
    expected = pad_areas(dataclasses.replace(case, pad=pad))["friction_surface"]
    area = _flat_area(mesh.nodes, mesh.surfaces["friction_surface"], mesh.element)
    if abs(area / expected - 1) > AREA_TOL:
        raise ImportedMeshError(
            f"{path}: the friction face's area is {area:.6g} m^2, the annular sector ({pad.inner_radius:.4g}-"
            f"{pad.outer_radius:.4g} m, {pad.arc_deg:.4g} deg) less the chamfers pad.chamfer_length = "
            f"{pad.chamfer_length!r} m {expected:.6g} m^2 (allowed {AREA_TOL:.0%} apart): give the pad's chamfers in "
            "pad.chamfer_length and pad.chamfer_angle_deg")
    return pad


@functools.lru_cache(maxsize=16)
def _imported_geometry(case: Case, contents: tuple[str, ...]) -> PadInterface:
    """(``contents``: the imported files' sha256, so that a changed file is read again.)"""
    fitted = []
    half = case.disc.thickness / 2
    faces, radii = (half, -half), ((case.disc.hat_radius, case.disc.outer_radius),) * 2
    if source_path(case, "disc"):
        faces, radii = _disc_faces(case)
        fitted.append("disc")
    pad = case.pad
    if source_path(case, "pad"):
        pad = _read_pad(case)
        fitted.append("pad")
    where = source_path(case, "pad") or source_path(case, "disc")
    for name, (lo, hi) in zip(("outboard", "inboard"), radii):
        tol = PLANE_TOL * hi
        if pad.inner_radius < lo - tol or pad.outer_radius > hi + tol:
            raise ImportedMeshError(f"{where}: the pads' friction material ({pad.inner_radius:.6g}-{pad.outer_radius:.6g} m) "
                                    f"leaves the disc's {name} friction face ({lo:.6g}-{hi:.6g} m)")
    return PadInterface(pad, faces, radii, tuple(fitted))


def pad_geometry(case: Case) -> PadInterface:
    """The friction interface of the disc brake of ``case`` (module docstring).

    Raises
    ------
    ImportedMeshError
        An imported disc or pad whose friction faces do not fit (module docstring).
    """
    files = [f for f in (source_path(case, n) for n in ("disc", "pad")) if f]
    if not files:
        half = case.disc.thickness / 2
        return PadInterface(case.pad, (half, -half), ((case.disc.hat_radius, case.disc.outer_radius),) * 2)
    return _imported_geometry(case, tuple(file_sha256(f) for f in files))

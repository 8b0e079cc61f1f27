"""The geometry of the lining/drum friction interface: from the case's tables for built
components, fitted on the meshes for imported ones (:mod:`brakefe.fe.imported`).

:func:`friction_geometry` is the one source of the interface's radius, the axial centre of the
drum's friction band, and of each shoe's lining (its arc, width and thickness) and place (its
angle and axial shift): the virtual contact grid, the shoes' parts, the residual-flexibility
footprints and the cache keys read it. The shoes of ``[shoe]`` are alike, placed by
``[placement]``; shoes given in place (``[shoe1]``, ``[shoe2]``) each have their own lining and
the place their file gives (:mod:`brakefe.fe.in_place`).

An imported friction surface is fitted by a cylinder (:func:`brakefe.fe.measure.fit_cylinder`: the circle of least
squares through its nodes in x, y, with the tilt of its axis from the circles of its lowest and
highest fifth in z). Refused before any FE work (:class:`~brakefe.fe.imported.ImportedMeshError`,
naming the file and the numbers): a friction surface that is not a cylinder about z (axis off
the origin, tilted, or nodes off the cylinder by more than :data:`RADIUS_TOL` of its radius), a
shoe file for ``[shoe]`` whose friction face is not centred on +x and z = 0, a lining whose
radius differs from the drum's by more than :data:`RADIUS_TOL`, a lining that leaves the drum's
band, and shoes that overlap.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from brakefe.fe.component_mesh import ComponentMesh
from brakefe.fe.imported import ImportedMeshError, file_sha256
from brakefe.fe.measure import CylinderFit, fit_cylinder
from brakefe.fe.mesh import mesh_component, shoe_place, source_path
from brakefe.params import IN_PLACE_SHOES, Case, modulus_map_violation, profile_misfit

__all__ = ["FrictionGeometry", "Lining", "friction_geometry", "RADIUS_TOL", "TILT_TOL"]

#: Largest relative departure of a fitted friction surface from its cylinder, of its axis from
#: the origin, and of the lining's radius from the drum's (0.16 mm on the paper's drum: the sag of
#: a 10 mm facet of a first-order mesh is 0.08 mm).
RADIUS_TOL = 1e-3
#: Largest tilt of a fitted friction surface's axis from z [rad].
TILT_TOL = 1e-3


@dataclass(frozen=True)
class Lining:
    """One shoe's lining on the drum, and where its shoe sits in the brake.

    Attributes
    ----------
    angle
        The shoe's angle about z in the brake [rad] (its part's rotation; the lining is centred
        on it).
    offset
        z of the lining's mid-plane in the drum's frame [m] (its part's shift).
    arc_deg
        The lining's arc [deg] (:attr:`arc` in radians).
    width
        The lining's width [m].
    thickness
        The lining's thickness h_lin [m] (the springs' k_n = E A / h).
    """

    angle: float
    offset: float
    arc_deg: float
    width: float
    thickness: float

    @property
    def arc(self) -> float:
        """The lining's arc [rad]."""
        return float(np.radians(self.arc_deg))

    def at_origin(self) -> "Lining":
        """This lining in its shoe's own frame (centred on +x at z = 0)."""
        return dataclasses.replace(self, angle=0.0, offset=0.0)

    def record(self) -> dict:
        """As JSON (angles in degrees)."""
        return {"angle_deg": math.degrees(self.angle), "offset": self.offset, "arc_deg": self.arc_deg,
                "width": self.width, "thickness": self.thickness}


@dataclass(frozen=True)
class FrictionGeometry:
    """The friction interface of a case.

    Attributes
    ----------
    radius
        The drum's friction radius r_d [m].
    band_centre
        z of the middle of the drum's friction band, in the drum's frame [m] (shoes placed by
        ``[placement]`` sit at it plus ``placement.axial_offset``).
    linings
        Each shoe's lining and place, in the order of the parts ``shoe1``, ``shoe2``, ...
    fitted
        Which components' meshes it was read from (``()``: the case's tables).
    """

    radius: float
    band_centre: float
    linings: tuple[Lining, ...]
    fitted: tuple[str, ...] = ()

    def record(self) -> dict:
        """As JSON (the report's)."""
        return {"radius": self.radius, "band_centre": self.band_centre,
                "linings": [lin.record() for lin in self.linings], "fitted": list(self.fitted)}


def _surface_fit(case: Case, name: str) -> tuple[CylinderFit, ComponentMesh, Path]:
    mesh, path = mesh_component(case, name), source_path(case, name)
    faces = mesh.surfaces["friction_surface"]
    fit = fit_cylinder(mesh.nodes[np.unique(faces)])
    tol = RADIUS_TOL * fit.radius
    if math.hypot(*fit.centre) > tol or fit.tilt > TILT_TOL or fit.deviation > tol:
        raise ImportedMeshError(
            f"{path}: groups.friction_surface is not a cylinder about z: axis at ({fit.centre[0]:.4g}, "
            f"{fit.centre[1]:.4g}) m, tilted {fit.tilt:.2e} rad, nodes up to {fit.deviation:.3g} m off radius "
            f"{fit.radius:.6g} m (allowed: {tol:.3g} m off the origin and the radius, {TILT_TOL:g} rad)")
    return fit, mesh, path


@dataclass(frozen=True)
class _ShoeFit:
    """What a shoe's mesh says of its lining (in its own frame) and of its own arc."""

    arc_deg: float
    width: float
    thickness: float
    outer: float
    shoe_arc: float
    path: Path | None


def _fitted_shoe(case: Case, name: str) -> _ShoeFit:
    """The lining of the shoe mesh of ``name`` (``"shoe"``, ``"shoe1"``, ...), in its own frame
    (a ``[shoe]`` file must be given in it; a shoe in place is turned into it)."""
    shoe, mesh, path = _surface_fit(case, name)
    tol = RADIUS_TOL * shoe.radius
    centre = 0.5 * (shoe.angles[0] + shoe.angles[1]) + shoe.mean_angle
    if name == "shoe" and (abs(centre) > TILT_TOL or abs(0.5 * (shoe.z[0] + shoe.z[1])) > tol):
        raise ImportedMeshError(
            f"{path}: the shoe's friction face is centred at {math.degrees(centre):.4g} deg, z = "
            f"{0.5 * (shoe.z[0] + shoe.z[1]):.4g} m: an imported shoe is given centred on +x at z = 0, the "
            "frame brakefe mesh --component shoe writes (placement.shoe_angles_deg places it; or give each "
            "shoe in place: [shoe1], [shoe2])")
    lining = mesh.nodes[np.unique(mesh.elements[mesh.regions["lining"]])]
    r = np.hypot(lining[:, 0], lining[:, 1])
    steel = mesh.nodes[np.unique(mesh.elements[mesh.regions["steel"]])]
    theta = np.angle(np.exp(1j * np.arctan2(steel[:, 1], steel[:, 0])))
    return _ShoeFit(math.degrees(shoe.angles[1] - shoe.angles[0]), shoe.z[1] - shoe.z[0], float(r.max() - r.min()),
                    shoe.radius, float(theta.max() - theta.min()), path)


def _check_profile(case: Case, shoe: _ShoeFit, radius: float) -> None:
    """The lining's profile (``[lining]``: chamfers, slot, modulus map) on a lining read from a
    mesh: it must leave a friction face, its chamfers no deeper than the lining, its modulus
    factor finite and positive over it."""
    lin, face = case.lining, radius * math.radians(shoe.arc_deg)
    depth = lin.chamfer_length * math.tan(math.radians(lin.chamfer_angle_deg))
    if profile_misfit(lin, radius, shoe.arc_deg) or depth > shoe.thickness:
        raise ImportedMeshError(
            f"{shoe.path}: lining.chamfer_length = {lin.chamfer_length!r} (at {lin.chamfer_angle_deg!r} deg), "
            f"lining.slot_width = {lin.slot_width!r} at lining.slot_angle_deg = {lin.slot_angle_deg!r}: they do not fit "
            f"the lining read on the mesh ({face:.4g} m long on its face, {shoe.thickness:.4g} m thick)")
    bad = modulus_map_violation(lin.modulus_map, shoe.arc_deg, shoe.width) if lin.modulus_map else None
    if bad:
        raise ImportedMeshError(
            f"{shoe.path}: lining.modulus_map = {lin.modulus_map!r}: {bad[0]:.4g} at theta = {bad[1]:.4g} rad, z = "
            f"{bad[2]:.4g} m of the lining read on the mesh ({shoe.arc_deg:.4g} deg, {shoe.width:.4g} m wide); a factor "
            "on the modulus must be finite and > 0")


def _table_shoe(case: Case) -> _ShoeFit:
    lining = case.lining
    return _ShoeFit(lining.arc_deg, lining.width, lining.thickness, case.shoe.table_outer_radius + lining.thickness,
                    math.radians(case.shoe.arc_deg), None)


@functools.lru_cache(maxsize=16)
def _imported_geometry(case: Case, contents: tuple[str, ...]) -> FrictionGeometry:
    """(``contents``: the imported files' sha256, so that a changed file is fitted again.)"""
    radius, band = case.drum.inner_radius, case.drum.ring_width / 2
    fitted = []
    if source_path(case, "drum"):
        drum, _, _ = _surface_fit(case, "drum")
        radius, band = drum.radius, 0.5 * (drum.z[0] + drum.z[1])
        band_width = drum.z[1] - drum.z[0]
        fitted.append("drum")
    else:
        band_width = case.drum.ring_width
    if case.shoes_in_place:
        shoes = [_fitted_shoe(case, name) for name in IN_PLACE_SHOES]
        places = [shoe_place(case, name) for name in IN_PLACE_SHOES]
        angles, offsets = [p.angle for p in places], [p.offset for p in places]
        fitted += IN_PLACE_SHOES
    else:
        one = _fitted_shoe(case, "shoe") if source_path(case, "shoe") else _table_shoe(case)
        fitted += ["shoe"] if one.path else []
        angles = [float(a) for a in np.radians(case.placement.shoe_angles_deg)]
        shoes, offsets = [one] * len(angles), [band + case.placement.axial_offset] * len(angles)

    def where(shoe: _ShoeFit) -> Path | None:  # the file a message names
        return shoe.path or source_path(case, "drum")

    for shoe, offset in zip(shoes, offsets):
        if abs(shoe.outer - radius) > RADIUS_TOL * radius:
            raise ImportedMeshError(
                f"{where(shoe)}: the lining's face is at radius {shoe.outer:.6g} m, the drum's friction surface at "
                f"{radius:.6g} m: the lining does not sit on the drum (allowed: {RADIUS_TOL * radius:.3g} m apart)")
        if abs(offset - band) + shoe.width / 2 > band_width / 2 * (1 + RADIUS_TOL):
            raise ImportedMeshError(
                f"{where(shoe)}: the lining ({shoe.width:.4g} m wide, its mid-plane {offset - band:+.4g} m from the "
                f"band's) leaves the drum's friction band ({band_width:.4g} m wide)")
        if shoe.path:
            _check_profile(case, shoe, radius)
    gap = abs(float(np.angle(np.exp(1j * (angles[1] - angles[0])))))
    if gap < 0.5 * (shoes[0].shoe_arc + shoes[1].shoe_arc):
        placed = (f"the files of [shoe1], [shoe2] place the shoes at {math.degrees(angles[0]):.2f} and "
                  f"{math.degrees(angles[1]):.2f} deg" if case.shoes_in_place else
                  f"placement.shoe_angles_deg = {list(case.placement.shoe_angles_deg)}")
        raise ImportedMeshError(
            f"{where(shoes[1])}: {placed}, {math.degrees(gap):.2f} deg apart: the shoes "
            f"({' and '.join(f'{math.degrees(s.shoe_arc):.4g}' for s in shoes)} deg) overlap")
    linings = tuple(Lining(a, z, s.arc_deg, s.width, s.thickness) for s, a, z in zip(shoes, angles, offsets))
    return FrictionGeometry(radius, band, linings, tuple(fitted))


def friction_geometry(case: Case) -> FrictionGeometry:
    """The friction interface of ``case`` (module docstring).

    Raises
    ------
    ImportedMeshError
        An imported mesh whose friction surface or lining does not fit (module docstring).
    """
    names = ("drum", "shoe", *IN_PLACE_SHOES)
    files = [f for f in (source_path(case, n) for n in names) if f]
    if not files:
        lining, band = case.lining, case.drum.ring_width / 2
        return FrictionGeometry(case.drum.inner_radius, band, tuple(
            Lining(float(a), band + case.placement.axial_offset, lining.arc_deg, lining.width, lining.thickness)
            for a in np.radians(case.placement.shoe_angles_deg)))
    return _imported_geometry(case, tuple(file_sha256(f) for f in files))

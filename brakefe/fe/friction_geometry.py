"""The geometry of the lining/drum friction interface: from the case's tables for built
components, fitted on the meshes for imported ones (:mod:`brakefe.fe.imported`).

:func:`friction_geometry` is the one source of the interface's radius, the lining's arc, width
and thickness, and the axial centre of the drum's friction band: the virtual contact grid, the
shoes' placement, the residual-flexibility footprints and the cache keys read it.

An imported friction surface is fitted by a cylinder (:func:`fit_cylinder`: the circle of least
squares through its nodes in x, y, with the tilt of its axis from the circles of its lowest and
highest fifth in z). Refused before any FE work (:class:`~brakefe.fe.imported.ImportedMeshError`,
naming the file and the numbers): a friction surface that is not a cylinder about z (axis off
the origin, tilted, or nodes off the cylinder by more than :data:`RADIUS_TOL` of its radius), a
shoe whose friction face is not centred on +x and z = 0, a lining whose radius differs from the
drum's by more than :data:`RADIUS_TOL`, a lining wider than the drum's band, and shoes that
overlap.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from brakefe.fe.component_mesh import ComponentMesh
from brakefe.fe.imported import ImportedMeshError, file_sha256
from brakefe.fe.measure import fit_circle
from brakefe.fe.mesh import mesh_component, source_path
from brakefe.params import Case

__all__ = ["FrictionGeometry", "CylinderFit", "friction_geometry", "fit_cylinder", "RADIUS_TOL", "TILT_TOL"]

#: Largest relative departure of a fitted friction surface from its cylinder, of its axis from
#: the origin, and of the lining's radius from the drum's (0.16 mm on the paper's drum: the sag of
#: a 10 mm facet of a first-order mesh is 0.08 mm).
RADIUS_TOL = 1e-3
#: Largest tilt of a fitted friction surface's axis from z [rad].
TILT_TOL = 1e-3


@dataclass(frozen=True)
class CylinderFit:
    """A cylinder about z fitted to surface nodes.

    Attributes
    ----------
    radius
        [m].
    centre
        (x, y) of the axis [m].
    tilt
        Angle of the axis from z [rad].
    deviation
        Largest |distance from the axis - radius| of a node [m].
    angles
        Smallest and largest angle of a node about z [rad], measured from the nodes' mean
        direction (so a patch across -x is not split).
    mean_angle
        The nodes' mean direction [rad].
    z
        Smallest and largest z of a node [m].
    """

    radius: float
    centre: tuple[float, float]
    tilt: float
    deviation: float
    angles: tuple[float, float]
    mean_angle: float
    z: tuple[float, float]


def fit_cylinder(points: np.ndarray) -> CylinderFit:
    """The cylinder about z through ``points`` (n, 3) [m] (module docstring)."""
    cx, cy, r = fit_circle(points[:, :2])
    z = points[:, 2]
    lo, hi = np.quantile(z, [0.2, 0.8])
    low, high = points[z <= lo], points[z >= hi]
    tilt = 0.0
    dz = float(high[:, 2].mean() - low[:, 2].mean()) if len(low) >= 3 and len(high) >= 3 else 0.0
    if dz > 1e-6 * r:
        c0, c1 = fit_circle(low[:, :2]), fit_circle(high[:, :2])
        tilt = math.atan2(math.hypot(c1[0] - c0[0], c1[1] - c0[1]), dz)
    deviation = float(np.abs(np.hypot(points[:, 0] - cx, points[:, 1] - cy) - r).max())
    theta = np.arctan2(points[:, 1], points[:, 0])
    mean = math.atan2(np.sin(theta).mean(), np.cos(theta).mean())
    rel = np.angle(np.exp(1j * (theta - mean)))
    return CylinderFit(r, (cx, cy), tilt, deviation, (float(rel.min()), float(rel.max())), float(mean),
                       (float(z.min()), float(z.max())))


@dataclass(frozen=True)
class FrictionGeometry:
    """The friction interface of a case.

    Attributes
    ----------
    radius
        The drum's friction radius r_d [m].
    arc_deg
        The lining's arc [deg] (:attr:`arc` in radians).
    width
        The lining's width [m].
    thickness
        The lining's thickness h_lin [m] (the springs' k_n = E A / h).
    band_centre
        z of the middle of the drum's friction band, in the drum's frame [m] (the shoes sit at
        it plus ``placement.axial_offset``).
    fitted
        Which components' meshes it was read from (``()``: the case's tables).
    """

    radius: float
    arc_deg: float
    width: float
    thickness: float
    band_centre: float
    fitted: tuple[str, ...] = ()

    @property
    def arc(self) -> float:
        """The lining's arc [rad]."""
        return float(np.radians(self.arc_deg))

    def record(self) -> dict:
        """As JSON (the report's)."""
        return {"radius": self.radius, "arc_deg": self.arc_deg, "width": self.width, "thickness": self.thickness,
                "band_centre": self.band_centre, "fitted": list(self.fitted)}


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


@functools.lru_cache(maxsize=16)
def _imported_geometry(case: Case, contents: tuple[str, ...]) -> FrictionGeometry:
    """(``contents``: the imported files' sha256, so that a changed file is fitted again.)"""
    radius, band, arc, width, thickness = (case.drum.inner_radius, case.drum.ring_width / 2,
                                           case.lining.arc_deg, case.lining.width, case.lining.thickness)
    fitted = []
    if source_path(case, "drum"):
        drum, _, _ = _surface_fit(case, "drum")
        radius, band = drum.radius, 0.5 * (drum.z[0] + drum.z[1])
        band_width = drum.z[1] - drum.z[0]
        fitted.append("drum")
    else:
        band_width = case.drum.ring_width
    if source_path(case, "shoe"):
        shoe, mesh, path = _surface_fit(case, "shoe")
        tol = RADIUS_TOL * shoe.radius
        centre = 0.5 * (shoe.angles[0] + shoe.angles[1]) + shoe.mean_angle
        if abs(centre) > TILT_TOL or abs(0.5 * (shoe.z[0] + shoe.z[1])) > tol:
            raise ImportedMeshError(
                f"{path}: the shoe's friction face is centred at {math.degrees(centre):.4g} deg, z = "
                f"{0.5 * (shoe.z[0] + shoe.z[1]):.4g} m: an imported shoe is given centred on +x at z = 0, the "
                "frame brakefe mesh --component shoe writes (placement.shoe_angles_deg places it)")
        arc, width = math.degrees(shoe.angles[1] - shoe.angles[0]), shoe.z[1] - shoe.z[0]
        lining = mesh.nodes[np.unique(mesh.elements[mesh.regions["lining"]])]
        r = np.hypot(lining[:, 0], lining[:, 1])
        thickness = float(r.max() - r.min())
        outer = shoe.radius
        steel = mesh.nodes[np.unique(mesh.elements[mesh.regions["steel"]])]
        theta = np.angle(np.exp(1j * np.arctan2(steel[:, 1], steel[:, 0])))
        shoe_arc = float(theta.max() - theta.min())
        fitted.append("shoe")
    else:
        outer, shoe_arc, path = case.shoe.table_outer_radius + case.lining.thickness, math.radians(case.shoe.arc_deg), None
    where = path or source_path(case, "drum")
    if abs(outer - radius) > RADIUS_TOL * radius:
        raise ImportedMeshError(
            f"{where}: the lining's face is at radius {outer:.6g} m, the drum's friction surface at {radius:.6g} m: "
            f"the lining does not sit on the drum (allowed: {RADIUS_TOL * radius:.3g} m apart)")
    if abs(case.placement.axial_offset) + width / 2 > band_width / 2 * (1 + RADIUS_TOL):
        raise ImportedMeshError(
            f"{where}: the lining ({width:.4g} m wide, placement.axial_offset = {case.placement.axial_offset:g} m) "
            f"leaves the drum's friction band ({band_width:.4g} m wide)")
    angles = sorted(a % 360.0 for a in case.placement.shoe_angles_deg)
    gap = math.radians(min(angles[1] - angles[0], 360.0 - (angles[1] - angles[0])))
    if gap < shoe_arc:
        raise ImportedMeshError(
            f"{where}: placement.shoe_angles_deg = {list(case.placement.shoe_angles_deg)}: the shoes "
            f"({math.degrees(shoe_arc):.4g} deg each) overlap")
    return FrictionGeometry(radius, arc, width, thickness, band, tuple(fitted))


def friction_geometry(case: Case) -> FrictionGeometry:
    """The friction interface of ``case`` (module docstring).

    Raises
    ------
    ImportedMeshError
        An imported mesh whose friction surface or lining does not fit (module docstring).
    """
    files = [source_path(case, n) for n in ("drum", "shoe")]
    if not any(files):
        return FrictionGeometry(case.drum.inner_radius, case.lining.arc_deg, case.lining.width,
                                case.lining.thickness, case.drum.ring_width / 2)
    return _imported_geometry(case, tuple(file_sha256(f) for f in files if f))

"""Measures of meshes and of the analytic solids they approximate: volumes, areas, Jacobians.

Used to check meshes against the geometry they were built from (tests, ``brakefe mesh`` summary).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from brakefe.params import Case

if TYPE_CHECKING:
    import skfem

    from brakefe.params import PadGeometry

__all__ = [
    "CylinderFit",
    "fit_cylinder",
    "drum_volumes",
    "shoe_volumes",
    "drum_areas",
    "shoe_areas",
    "disc_volumes",
    "disc_areas",
    "pad_volumes",
    "pad_areas",
    "pad_centroid",
    "pad_dimensions",
    "fitted_pad",
    "mesh_volumes",
    "mesh_areas",
    "min_jacobian",
]


def _annulus(r0: float, r1: float) -> float:
    return math.pi * (r1**2 - r0**2)


def drum_volumes(case: Case) -> dict[str, float]:
    """Exact volume [m^3] of the drum (ring + cap - bolt holes)."""
    d = case.drum
    ring = _annulus(d.inner_radius, d.outer_radius) * d.ring_width
    cap = _annulus(d.cap_inner_radius, d.cap_outer_radius) * d.cap_thickness
    holes = d.bolt_hole_count * math.pi * (d.bolt_hole_diameter / 2) ** 2 * d.cap_thickness
    return {"drum": ring + cap - holes}


def shoe_volumes(case: Case) -> dict[str, float]:
    """Exact volumes [m^3] of the shoe's steel (table + rib) and lining (less its chamfers and
    slot)."""
    s, lin = case.shoe, case.lining
    r_rib = s.table_outer_radius - s.table_thickness
    sector = math.radians(s.arc_deg) / (2 * math.pi)
    table = sector * _annulus(r_rib, s.table_outer_radius) * s.table_width
    rib = sector * _annulus(s.rib_inner_radius, r_rib) * s.rib_width
    r_out = s.table_outer_radius + lin.thickness
    pad = math.radians(lin.arc_deg) / (2 * math.pi) * _annulus(s.table_outer_radius, r_out) * lin.width
    if lin.chamfer_length > 0:  # per end: the sector to the chord, less the triangle under it
        angle, depth = lin.chamfer_length / r_out, lin.chamfer_length * math.tan(math.radians(lin.chamfer_angle_deg))
        pad -= 2 * lin.width * 0.5 * (r_out ** 2 * angle - r_out * (r_out - depth) * math.sin(angle))
    if lin.slot_width > 0:  # radial sides, through the thickness
        pad -= (lin.slot_width / r_out) / (2 * math.pi) * _annulus(s.table_outer_radius, r_out) * lin.width
    return {"steel": table + rib, "lining": pad}


def drum_areas(case: Case) -> dict[str, float]:
    """Exact areas [m^2] of the drum's clamp (bolt-hole walls) and friction surface."""
    d = case.drum
    return {
        "clamp": d.bolt_hole_count * math.pi * d.bolt_hole_diameter * d.cap_thickness,
        "friction_surface": 2 * math.pi * d.inner_radius * d.ring_width,
    }


def shoe_areas(case: Case) -> dict[str, float]:
    """Exact area [m^2] of the lining's friction face (on r = r_d)."""
    lin = case.lining
    return {"friction_surface": math.radians(lin.arc_deg) * case.drum.inner_radius * lin.width}


def disc_volumes(case: Case) -> dict[str, float]:
    """Exact volume [m^3] of the disc (plate + hat wall + hat top - bore - bolt holes)."""
    d = case.disc
    ri = d.hat_inner_radius
    plate = math.pi * (d.outer_radius ** 2 - ri ** 2) * d.thickness
    if d.vane_count:  # two cheeks and the vanes: each the strip |y| <= w/2, x > 0 between the radii
        def strip(r: float) -> float:
            return d.vane_width / 2 * math.sqrt(r * r - d.vane_width ** 2 / 4) + r * r * math.asin(d.vane_width / (2 * r))

        plate = math.pi * (d.outer_radius ** 2 - ri ** 2) * (d.thickness - d.vent_height) \
            + d.vane_count * d.vent_height * (strip(d.outer_radius) - strip(ri))
    wall = math.pi * (d.hat_radius ** 2 - ri ** 2) * d.hat_height
    top = math.pi * (ri ** 2 - d.bore_radius ** 2 - d.bolt_hole_count * (d.bolt_hole_diameter / 2) ** 2) \
        * d.hat_top_thickness
    return {"disc": plate + wall + top}


def disc_areas(case: Case) -> dict[str, float]:
    """Exact areas [m^2] of the disc's clamp and friction faces."""
    d = case.disc
    return {"clamp": d.bolt_hole_count * math.pi * d.bolt_hole_diameter * d.hat_top_thickness,
            "friction_outboard": math.pi * (d.outer_radius ** 2 - d.hat_radius ** 2),
            "friction_inboard": math.pi * (d.outer_radius ** 2 - d.hat_inner_radius ** 2)}


def _sector_area(pad: "PadGeometry", arc_deg: float) -> float:
    return 0.5 * math.radians(arc_deg) * (pad.outer_radius ** 2 - pad.inner_radius ** 2)


def _chamfer_measures(pad: "PadGeometry") -> tuple[float, float]:
    """The area [m^2] of the face strip one chamfer takes out of contact, {d < L}, and the volume
    [m^3] it cuts, the integral of h (1 - d / L) over the strip (d the distance from the end's
    radial edge, L the chamfer's width, h its depth), in closed form over the radii:
    int r asin(L/r) dr = r^2/2 asin(L/r) + L/2 sqrt(r^2 - L^2), and the strip's height integral
    int r (asin(L/r) - r/L + sqrt(r^2 - L^2)/L) dr."""
    length = pad.chamfer_length
    if length == 0:
        return 0.0, 0.0
    depth = length * math.tan(math.radians(pad.chamfer_angle_deg))

    def strip(r: float) -> float:
        return r * r / 2 * math.asin(length / r) + length / 2 * math.sqrt(r * r - length * length)

    def wedge(r: float) -> float:
        return strip(r) - r ** 3 / (3 * length) + (r * r - length * length) ** 1.5 / (3 * length)

    r0, r1 = pad.inner_radius, pad.outer_radius
    return strip(r1) - strip(r0), depth * (wedge(r1) - wedge(r0))


def pad_volumes(case: Case) -> dict[str, float]:
    """Exact volumes [m^3] of a pad's backing plate (``steel``) and friction material (``lining``,
    less its chamfers)."""
    p = case.pad
    return {"steel": _sector_area(p, p.backing_arc_deg) * p.backing_thickness,
            "lining": _sector_area(p, p.arc_deg) * p.thickness - 2 * _chamfer_measures(p)[1]}


def pad_areas(case: Case) -> dict[str, float]:
    """Exact area [m^2] of a pad's friction face (less the strips its chamfers take)."""
    return {"friction_surface": _sector_area(case.pad, case.pad.arc_deg) - 2 * _chamfer_measures(case.pad)[0]}


def pad_centroid(pad: "PadGeometry") -> float:
    """Radius [m] of the friction face's centroid (on +x): 2/3 (r1^3 - r0^3) / (r1^2 - r0^2)
    sin(a/2) / (a/2) for the sector of angle a."""
    half = math.radians(pad.arc_deg) / 2
    r0, r1 = pad.inner_radius, pad.outer_radius
    return 2 / 3 * (r1 ** 3 - r0 ** 3) / (r1 ** 2 - r0 ** 2) * math.sin(half) / half



def _one(w: object) -> np.ndarray:
    return 1.0 + 0.0 * w.x[0]  # type: ignore[attr-defined]


def mesh_volumes(mesh: "skfem.MeshTet2") -> dict[str, float]:
    """Volumes [m^3] of the mesh's subdomains, integrated over the curved (P2) geometry."""
    from skfem import Basis, ElementTetP2, Functional

    one = Functional(_one)
    return {
        name: float(one.assemble(Basis(mesh, ElementTetP2(), elements=ids, intorder=2)))
        for name, ids in mesh.subdomains.items()
    }


def mesh_areas(mesh: "skfem.MeshTet2") -> dict[str, float]:
    """Areas [m^2] of the mesh's named boundaries, integrated over the curved (P2) facets."""
    from skfem import ElementTetP2, FacetBasis, Functional

    one = Functional(_one)
    return {
        name: float(one.assemble(FacetBasis(mesh, ElementTetP2(), facets=ids, intorder=2)))
        for name, ids in mesh.boundaries.items()
    }


def min_jacobian(mesh: "skfem.MeshTet2", intorder: int = 4) -> float:
    """Smallest Jacobian determinant of the element maps over all quadrature points.

    Positive means every element is valid (not inverted) everywhere it is integrated. The
    corners and mid-edge points of each element are included besides the quadrature points.
    """
    from skfem import ElementTetP2
    from skfem.quadrature import get_quadrature

    X, _ = get_quadrature(mesh.refdom, intorder)
    nodes = ElementTetP2().doflocs.T
    X = np.hstack([X, nodes])
    return float(mesh.mapping().detDF(X).min())


def fit_circle(xy: np.ndarray) -> tuple[float, float, float]:
    """The circle of least squares (Kasa's algebraic fit) through the points ``xy`` (n, 2) [m]:
    centre x, y and radius [m]."""
    a = np.column_stack([2 * xy[:, 0], 2 * xy[:, 1], np.ones(len(xy))])
    (cx, cy, c), *_ = np.linalg.lstsq(a, (xy ** 2).sum(axis=1), rcond=None)
    return float(cx), float(cy), float(math.sqrt(c + cx * cx + cy * cy))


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


def pad_dimensions(nodes: np.ndarray, steel: np.ndarray, lining: np.ndarray) -> dict[str, float]:
    """A pad's dimensions read on its mesh in its own frame (:class:`~brakefe.params.PadGeometry`'s
    fields, and where its friction face lies), from the nodes [m] (n, 3) and the node indices of
    its backing plate (``steel``) and friction material (``lining``).

    Returns
    -------
    dict
        ``inner_radius``, ``outer_radius``, ``thickness`` [m] and ``arc_deg`` of the friction
        material (its radial, axial and angular extents), ``backing_arc_deg`` and
        ``backing_thickness`` of the backing plate, ``centre_deg`` (the friction material's
        angular middle, 0 for a pad centred on +x), ``face_z`` and ``backing_z`` (the lowest z of
        the friction material and of the backing plate) [m].
    """
    def extents(ids: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        p = nodes[ids]
        return np.hypot(p[:, 0], p[:, 1]), np.arctan2(p[:, 1], p[:, 0]), p[:, 2]

    r, t, z = extents(lining)
    _, ts, zs = extents(steel)
    return {"inner_radius": float(r.min()), "outer_radius": float(r.max()), "thickness": float(z.max() - z.min()),
            "arc_deg": math.degrees(t.max() - t.min()), "backing_arc_deg": math.degrees(ts.max() - ts.min()),
            "backing_thickness": float(zs.max() - zs.min()), "centre_deg": math.degrees(0.5 * (t.max() + t.min())),
            "face_z": float(z.min()), "backing_z": float(zs.min())}


def fitted_pad(pad: "PadGeometry", nodes: np.ndarray, steel: np.ndarray, lining: np.ndarray) -> "PadGeometry":
    """``pad`` (an imported pad's section) with the fields its mesh decides (``pad.SHAPE_FIELDS``)
    read on the mesh (:func:`pad_dimensions`): the parametric pad the contact grid, the caliper's node sets and the
    report read. Its checks run on the values read (a CaseError names them)."""
    import dataclasses

    from brakefe.params import Groups

    dims = pad_dimensions(nodes, steel, lining)
    return dataclasses.replace(pad, **{k: dims[k] for k in pad.SHAPE_FIELDS}, mesh="", cad="", units="m", groups=Groups())

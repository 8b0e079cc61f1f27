"""Measures of meshes and of the analytic solids they approximate: volumes, areas, Jacobians.

Used to check meshes against the geometry they were built from (tests, ``brakefe mesh`` summary).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from brakefe.params import Case

if TYPE_CHECKING:
    import skfem

__all__ = [
    "drum_volumes",
    "shoe_volumes",
    "drum_areas",
    "shoe_areas",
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


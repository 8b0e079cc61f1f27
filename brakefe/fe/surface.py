"""Interpolation of FE fields at points on a surface group of a component mesh: a cylinder about
the z axis (a drum's friction surface) or a plane normal to it (a disc's face, a pad's).

Points are located on the facets of the group (triangle6 of tetra10 meshes; quad, quad8, quad9
of hexahedral ones): the facet is found in the surface's parameter plane ((r theta, z) on a
cylinder, (x, y) on a plane) on its
corners (a quadrilateral as two triangles), then the reference coordinates are refined by
Gauss-Newton on the curved facet, and the displacement is interpolated with the facet's shape
functions (the trace of the solid's field). Every point must be found. Used by the virtual contact mesh and by
the interface loads of the residual-flexibility vectors.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from scipy.spatial import cKDTree

from brakefe.errors import BrakefeError
from brakefe.fe.component_mesh import ComponentMesh
from brakefe.fe.elements import element

__all__ = ["ContactError", "surface_interpolation", "cylindrical_rows", "directional_rows"]

#: Facets (nearest centroids in the parameter plane) tested for each point before the
#: bounding-box search.
NEAREST_FACETS = 12


class ContactError(BrakefeError, RuntimeError):
    """A point could not be located on its surface."""




def _barycentric(tri: np.ndarray, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Linear coordinates of points ``q`` (..., 2) in plane triangles ``tri`` (..., 3, 2), and
    whether each point is inside (edges included)."""
    a = tri[..., 0, :]
    lam = np.linalg.solve(np.stack([tri[..., 1, :] - a, tri[..., 2, :] - a], axis=-1),
                          (q - a)[..., None])[..., 0]
    return lam, np.all(lam >= -1e-9, axis=-1) & (lam.sum(axis=-1) <= 1 + 1e-9)


def _locate_in_plane(
    x: np.ndarray, p: np.ndarray, radius: float | None, cut: float
) -> tuple[np.ndarray, np.ndarray]:
    """Facet index (or -1) and linear reference coordinates of each point in the surface's
    parameter plane: (x, y) for a plane z = const (``radius`` None), else (r theta, z) with the
    angle measured from ``cut + pi`` so that the cut lies at ``cut``."""
    if radius is None:
        corners, ps = x[:, :3, :2], p[:, :2]
    else:
        def unwrap(xy: np.ndarray) -> np.ndarray:
            return radius * np.angle(np.exp(1j * (np.arctan2(xy[..., 1], xy[..., 0]) - cut - np.pi)))

        corners = np.stack([unwrap(x[:, :3, :2]), x[:, :3, 2]], axis=-1)  # (F, 3, 2)
        ps = np.column_stack([unwrap(p[:, :2]), p[:, 2]])
    lo, hi = corners.min(axis=1), corners.max(axis=1)
    usable = np.ones(len(corners), dtype=bool) if radius is None else \
        (hi[:, 0] - lo[:, 0]) < 0.5 * np.pi * radius  # not straddling the cut
    idx = np.flatnonzero(usable)
    lo, hi, corners = lo[idx], hi[idx], corners[idx]
    face_of = np.full(len(ps), -1)
    lam_of = np.zeros((len(ps), 2))
    if idx.size == 0:
        return face_of, lam_of
    # candidates: the facets with the nearest centroids, all points at once
    tree = cKDTree(corners.mean(axis=1))
    _, cand = tree.query(ps, k=min(NEAREST_FACETS, idx.size))
    cand = cand.reshape(len(ps), -1)
    lam, inside = _barycentric(corners[cand], ps[:, None, :])
    hit = inside.any(axis=1)
    first = np.argmax(inside, axis=1)
    rows = np.flatnonzero(hit)
    face_of[rows] = idx[cand[rows, first[rows]]]
    lam_of[rows] = lam[rows, first[rows]]
    # the rare point whose facet is not among the nearest centroids: bounding-box search
    pad = 1e-9 + 1e-6 * float((hi - lo).max())
    order = np.argsort(lo[:, 0])
    lo_sorted = lo[order, 0]
    width = float((hi[:, 0] - lo[:, 0]).max())
    for i in np.flatnonzero(~hit):
        q = ps[i]
        start = np.searchsorted(lo_sorted, q[0] - width - pad)
        stop = np.searchsorted(lo_sorted, q[0] + pad, side="right")
        near = order[start:stop]
        near = near[np.all((q >= lo[near] - pad) & (q <= hi[near] + pad), axis=1)]
        if near.size == 0:
            continue
        lam, inside = _barycentric(corners[near], q)
        if np.any(inside):
            j = np.flatnonzero(inside)[0]
            face_of[i], lam_of[i] = idx[near[j]], lam[j]
    return face_of, lam_of


def surface_interpolation(
    mesh: ComponentMesh, group: str, points: np.ndarray, tol: float = 1e-9
) -> sp.csr_matrix:
    """Sparse map from nodal displacements to displacements at ``points`` on a z-axis cylinder
    or on a plane z = const.

    Parameters
    ----------
    mesh
        Component mesh whose surface ``group`` is part of a cylinder about the z axis or of a
        plane normal to it.
    group
        Surface group name (e.g. ``friction_surface``).
    points
        Points on that surface [m], shape (P, 3).
    tol
        Largest allowed distance [m] between a point and the located facet point, tangentially.

    Returns
    -------
    T of shape (3 P, 3 n_nodes) with u_points.ravel() = T @ u_nodes.ravel() (node-major).

    Raises
    ------
    ContactError
        If any point lies outside the surface group.
    """
    faces = mesh.surfaces[group]
    face = element(mesh.element.face)
    x = mesh.nodes[faces]  # (F, k, 3)
    extent = float(np.ptp(x.reshape(-1, 3), axis=0).max())
    planar = float(np.ptp(x[..., 2])) <= 1e-9 * max(extent, 1e-3)  # a plane z = const
    radius = None if planar else float(np.median(np.hypot(x[..., 0], x[..., 1])))
    # the corners as plane triangles (a quadrilateral's two), each with its reference corners
    split = np.array([[0, 1, 2]] if face.n_corners == 3 else [[0, 1, 2], [0, 2, 3]])
    triangles = x[:, split].reshape(-1, 3, 3)
    tri_ref = np.tile(face.nodes[split], (len(faces), 1, 1))  # (F S, 3, 2)
    p = np.asarray(points, dtype=float)
    face_of = np.full(len(p), -1)
    ref_xy = np.zeros((len(p), 2))
    # locate in the parameter plane (r theta, z); a second pass with the angle cut turned by
    # pi finds the points near the first cut (facets straddling a cut are skipped)
    for cut in ((0.0,) if planar else (0.0, np.pi)):
        todo = np.flatnonzero(face_of < 0)
        if todo.size == 0:
            break
        found, lam = _locate_in_plane(triangles, p[todo], radius, cut)
        ok = found >= 0
        r = tri_ref[found[ok]]
        face_of[todo[ok]] = found[ok] // len(split)
        ref_xy[todo[ok]] = r[:, 0] + lam[ok, :1] * (r[:, 1] - r[:, 0]) + lam[ok, 1:] * (r[:, 2] - r[:, 0])
    missing = np.flatnonzero(face_of < 0)
    if missing.size:
        raise ContactError(
            f"{mesh.name}: {missing.size} of {len(p)} points are not on surface {group!r}, e.g. "
            f"{p[missing[0]].tolist()} (radius {np.hypot(*p[missing[0], :2]):.6g} m)"
        )
    # Gauss-Newton on the curved facet: x(xi, eta) closest to the point
    xf = x[face_of]
    ref = ref_xy.copy()
    for _ in range(8):
        n, dn = face.shape(ref)
        pos = np.einsum("pk,pki->pi", n, xf)
        jac = np.einsum("pka,pki->pia", dn, xf)
        jtj = np.einsum("pia,pib->pab", jac, jac)
        rhs = np.einsum("pia,pi->pa", jac, p - pos)
        d = np.linalg.solve(jtj, rhs[..., None])[..., 0]
        ref = ref + d
        if np.abs(d).max() < 1e-14:
            break
    n, dn = face.shape(ref)
    pos = np.einsum("pk,pki->pi", n, xf)
    jac = np.einsum("pka,pki->pia", dn, xf)
    normal = np.cross(jac[..., 0], jac[..., 1])
    normal /= np.linalg.norm(normal, axis=1, keepdims=True)
    gap = p - pos
    tangential = gap - np.sum(gap * normal, axis=1, keepdims=True) * normal
    if np.abs(tangential).max() > tol:
        worst = int(np.argmax(np.linalg.norm(tangential, axis=1)))
        raise ContactError(
            f"{mesh.name}: point {p[worst].tolist()} not resolved on surface {group!r} "
            f"(tangential residual {np.linalg.norm(tangential[worst]):.3e} m)"
        )
    nodes = faces[face_of]  # (P, k)
    rows = (3 * np.arange(len(p))[:, None, None] + np.arange(3)[None, None, :]).repeat(face.n_nodes, axis=1)
    cols = 3 * nodes[:, :, None] + np.arange(3)[None, None, :]
    vals = np.repeat(n[:, :, None], 3, axis=2)
    return sp.csr_matrix(
        (vals.ravel(), (rows.ravel(), cols.ravel())), shape=(3 * len(p), 3 * mesh.n_nodes)
    )


def cylindrical_rows(t: sp.csr_matrix, theta: np.ndarray) -> tuple[sp.csr_matrix, ...]:
    """Radial, tangential and axial rows from an x, y, z point map ``t`` (3 P x ndof).

    ``theta`` are the point angles [rad] in the frame of ``t``. Returns three (P x ndof) maps.
    """
    c, s, zero = np.cos(theta), np.sin(theta), np.zeros(np.shape(theta))
    return (directional_rows(t, np.column_stack([c, s, zero])), directional_rows(t, np.column_stack([-s, c, zero])),
            t[2::3].tocsr())


def directional_rows(t: sp.csr_matrix, directions: np.ndarray) -> sp.csr_matrix:
    """Rows d_p . u(x_p) from an x, y, z point map ``t`` (3 P x ndof) and one unit vector per
    point, ``directions`` (P, 3) in the frame of ``t``: shape (P, ndof)."""
    d = np.asarray(directions, dtype=float)
    return (sp.diags(d[:, 0]) @ t[0::3] + sp.diags(d[:, 1]) @ t[1::3] + sp.diags(d[:, 2]) @ t[2::3]).tocsr()

"""Hexahedral component meshes: a structured ring (the closed-form check of the hexahedra) and
any tetra10 mesh subdivided into hexahedra (each tetrahedron into four, one per corner), so a
built drum or shoe can be written, read and solved as bricks like a mesh from another FE code.

The subdivided hexahedra take their nodes from the tetra10 map (the curved geometry of the
built mesh, to its P2 accuracy), their corners at the tetrahedra's corners, edge midpoints,
face centroids and centroids. Their quality is that of the subdivision (angles near 90 and 120
degrees), not of a swept mesh; a surface group of triangles becomes the quadrilaterals on it.
"""

from __future__ import annotations

import numpy as np

from brakefe.fe.component_mesh import ComponentMesh, MeshError
from brakefe.fe.elements import SOLIDS, boundary_faces, element

__all__ = ["ring_mesh", "subdivide"]

#: The hexahedra of a subdivided tetrahedron: per corner i, the even permutation (i, j, k, l) of
#: the tetrahedron's corners whose edges i->j, i->k, i->l are the hexahedron's axes (positive
#: orientation for a positively oriented tetrahedron).
_CORNER_AXES = ((0, 1, 2, 3), (1, 0, 3, 2), (2, 3, 0, 1), (3, 2, 1, 0))
#: Common denominator of the barycentric weights of the hexahedra's nodes (halves of centroids
#: of up to four corners): 48 makes every weight an integer, a node's exact identity.
_DENOMINATOR = 48


def _hex_kind(kind: str):
    if not kind.startswith("hexahedron") or kind not in SOLIDS:
        raise MeshError(f"element = {kind!r}: one of {', '.join(s for s in SOLIDS if s.startswith('hex'))}")
    return element(kind)


def ring_mesh(kind: str, inner_radius: float, outer_radius: float, width: float, n_theta: int, n_r: int,
              n_z: int, name: str = "ring") -> ComponentMesh:
    """A structured hexahedral mesh of a ring about the z axis (z from 0 to ``width`` [m]),
    ``n_theta x n_r x n_z`` elements of type ``kind`` (``hexahedron``, ``hexahedron20``,
    ``hexahedron27``), every node on its exact cylinder; one volume group ``name`` and the
    surface groups ``inner``, ``outer`` (the cylinders), ``bottom`` (z = 0) and ``top``."""
    el = _hex_kind(kind)
    if min(n_theta, n_r, n_z) < 1 or n_theta < 3:
        raise MeshError(f"ring_mesh: n_theta >= 3, n_r, n_z >= 1 elements (got {n_theta}, {n_r}, {n_z})")
    s = 1 if kind == "hexahedron" else 2  # grid points per element edge, less one
    nr, nt, nz = s * n_r + 1, s * n_theta, s * n_z + 1
    r, z = np.linspace(inner_radius, outer_radius, nr), np.linspace(0.0, width, nz)
    t = np.arange(nt) * 2 * np.pi / nt
    rr, tt, zz = np.meshgrid(r, t, z, indexing="ij")
    nodes = np.column_stack([(rr * np.cos(tt)).ravel(), (rr * np.sin(tt)).ravel(), zz.ravel()])
    offset = np.rint((el.nodes + 1) * s / 2).astype(np.int64)  # each node's grid step in the element
    a, b, c = (g.ravel() for g in np.meshgrid(np.arange(n_r), np.arange(n_theta), np.arange(n_z), indexing="ij"))
    i = s * a[:, None] + offset[:, 0]
    j = (s * b[:, None] + offset[:, 1]) % nt
    k = s * c[:, None] + offset[:, 2]
    conn = (i * nt + j) * nz + k
    used = np.unique(conn)  # hexahedron20 leaves the face and centre points unused
    renumber = np.full(len(nodes), -1, dtype=np.int64)
    renumber[used] = np.arange(used.size)
    nodes, conn = nodes[used], renumber[conn]
    faces = boundary_faces(conn)
    centre = nodes[faces[:, :4]].mean(axis=1)
    radius = np.hypot(centre[:, 0], centre[:, 1])
    tol = 1e-9 * outer_radius
    groups = {"inner": radius < inner_radius + (outer_radius - inner_radius) / (4 * n_r),
              "outer": radius > outer_radius - (outer_radius - inner_radius) / (4 * n_r),
              "bottom": centre[:, 2] < tol, "top": centre[:, 2] > width - tol}
    return ComponentMesh(name, nodes, conn, {name: np.arange(conn.shape[0])},
                         {g: faces[where] for g, where in groups.items()})


def subdivide(mesh: ComponentMesh, kind: str = "hexahedron20") -> ComponentMesh:
    """``mesh`` (tetra10) as hexahedra of type ``kind``, four per tetrahedron, with the same
    volume and surface groups (module docstring)."""
    el = _hex_kind(kind)
    if mesh.element.name != "tetra10":
        raise MeshError(f"{mesh.name}: subdivide takes a tetra10 mesh, not {mesh.element.name}")
    tet = element("tetra10")
    # barycentric weights (4 hexes, n nodes, 4 tet corners) of each hexahedron's nodes
    trilinear = element("hexahedron").shape(el.nodes)[0]  # (n, 8) weights of the hex corners
    weights = np.zeros((4, el.n_nodes, 4))
    for h, (i, j, k, l) in enumerate(_CORNER_AXES):
        corners = np.zeros((8, 4))  # the hexahedron's corners as barycentric points
        for c, members in enumerate([(i,), (i, j), (i, j, k), (i, k), (i, l), (i, j, l), (i, j, k, l), (i, k, l)]):
            corners[c, list(members)] = 1.0 / len(members)
        weights[h] = trilinear @ corners
    ref = weights[..., 1:].reshape(-1, 3)  # tet reference coordinates = barycentric 1..3
    n_tet = tet.shape(ref)[0]  # (4 n, 10)
    xe = mesh.nodes[mesh.elements]  # (e, 10, 3)
    positions = np.einsum("pk,eki->epi", n_tet, xe).reshape(-1, 3)  # (e 4 n, 3)
    # exact identities: (corner id, integer weight) pairs, sorted by id, zero weights dropped
    w = np.rint(weights.reshape(-1, 4) * _DENOMINATOR).astype(np.int64)  # (4 n, 4)
    ids = np.where(w[None] > 0, mesh.elements[:, None, :4], -1)  # (e, 4 n, 4)
    wts = np.broadcast_to(np.where(w > 0, w, 0), ids.shape)
    order = np.argsort(ids, axis=2)
    key = np.concatenate([np.take_along_axis(ids, order, 2), np.take_along_axis(wts, order, 2)], axis=2)
    key = key.reshape(-1, 8)
    _, first, inverse = np.unique(key, axis=0, return_index=True, return_inverse=True)
    conn = inverse.reshape(-1, el.n_nodes)  # (e 4, n)
    nodes = positions[first]
    regions = {g: (4 * members[:, None] + np.arange(4)).ravel() for g, members in mesh.regions.items()}
    surfaces = {}
    if mesh.surfaces:
        faces = boundary_faces(conn)
        support = key[first][:, :4]  # each node's corner ids (-1 padded)
        # the union of a boundary quad's corners' supports: the three corners of the tet face it lies on
        supports = support[faces[:, :4]].reshape(len(faces), -1)
        by_face: dict[tuple, list[int]] = {}
        for i, row in enumerate(supports):
            by_face.setdefault(tuple(np.unique(row[row >= 0])), []).append(i)
        for group, tris in mesh.surfaces.items():
            picked = [by_face.get(tuple(t), []) for t in np.sort(tris[:, :3], axis=1)]
            if any(len(p) != 3 for p in picked):
                raise MeshError(f"{mesh.name}: surface {group!r}: a face is not on the boundary of the hexahedra")
            surfaces[group] = faces[np.concatenate(picked)]
    return ComponentMesh(mesh.name, nodes, conn, regions, surfaces)

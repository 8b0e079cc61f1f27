"""The finite elements brakefe integrates: reference cells, node orders, shape functions,
quadrature rules and faces, for every element type a component mesh may hold.

Solid elements (meshio's names; node orders those of :class:`~brakefe.fe.component_mesh.ComponentMesh`):

* ``tetra10`` -- the quadratic tetrahedron (gmsh's node order: mid-edge nodes of edges 01, 12,
  02, 03, 23, 13), on the reference simplex;
* ``hexahedron`` (8 nodes, trilinear), ``hexahedron20`` (serendipity) and ``hexahedron27``
  (triquadratic Lagrange) on [-1, 1]^3, in VTK's order (corners 0-3 at zeta = -1, 4-7 above
  them; mid-edge nodes of edges 01, 12, 23, 30, 45, 56, 67, 74, 04, 15, 26, 37; face centres of
  the faces at xi = -1, +1, eta = -1, +1, zeta = -1, +1; the centre), which is also Abaqus' and
  Nastran's order for C3D8/C3D20 and CHEXA.

The wedges (``wedge``, ``wedge15``: the reference triangle times [-1, 1], VTK's order) are here
for their maps only: a file's wedges are split into tetra10 (:mod:`brakefe.fe.tetrahedralise`).

Faces: ``triangle6`` (tetra10) and ``quad``, ``quad8``, ``quad9`` (the hexahedra), their corners
in cyclic order (counter-clockwise seen from outside the element), then their mid-edge nodes in
the same order, then (quad9) the centre.

Shape functions are the unique interpolants of each element's polynomial space at its nodes
(a Vandermonde inverse; the serendipity space of hexahedron20 is the 20 monomials
x^a y^b z^c with a, b, c <= 2, at most one of them 2). Quadrature, exact for elements with
straight edges (affine maps):

* tetra10: stiffness 4 points (degree 2), mass 14 points (degree 5);
* hexahedron: stiffness and mass 2 x 2 x 2 Gauss points (full integration: exact for the
  parallelepiped, no hourglass modes; it locks in bending, which the thin-ring test measures);
* hexahedron20, hexahedron27: stiffness and mass 3 x 3 x 3 (full integration; the 2 x 2 x 2
  reduced rule has spurious zero-energy modes).
"""

from __future__ import annotations

import functools
import itertools
from dataclasses import dataclass

import numpy as np

__all__ = ["ReferenceElement", "element", "SOLIDS", "FACES", "WEDGE_FACES", "HEX_FACES", "element_for_nodes", "jacobians", "simplex_rule", "vtk_order",
           "boundary_faces"]


@dataclass(frozen=True, eq=False)
class ReferenceElement:
    """One element type on its reference cell.

    Attributes
    ----------
    name
        meshio's cell type (``tetra10``, ``hexahedron20``, ``quad8``, ...).
    nodes
        Reference coordinates of the nodes, shape (n_nodes, dim).
    exponents
        Monomial exponents spanning the element's polynomial space, shape (n_nodes, dim).
    n_corners
        Number of corner nodes (they come first).
    faces
        Local node indices of each face, in the face element's order, shape (n_faces, face nodes).
    face
        The face element's name (None for a face element).
    stiffness_points, mass_points
        Quadrature points (q, dim) and weights (q,) of the stiffness and of the mass.
    """

    name: str
    nodes: np.ndarray
    exponents: np.ndarray
    n_corners: int
    faces: np.ndarray
    face: str | None
    stiffness_points: tuple[np.ndarray, np.ndarray]
    mass_points: tuple[np.ndarray, np.ndarray]

    @property
    def n_nodes(self) -> int:
        """Number of nodes."""
        return int(self.nodes.shape[0])

    @property
    def dim(self) -> int:
        """Reference dimension (3 for solids, 2 for faces)."""
        return int(self.nodes.shape[1])

    @functools.cached_property
    def _coefficients(self) -> np.ndarray:
        return np.linalg.inv(_monomials(self.nodes, self.exponents)[0])

    def shape(self, xi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Shape functions and their reference derivatives at the points ``xi`` (q, dim).

        Returns
        -------
        N : (q, n_nodes), dN : (q, n_nodes, dim).
        """
        values, derivatives = _monomials(np.atleast_2d(np.asarray(xi, dtype=float)), self.exponents)
        c = self._coefficients
        return values @ c, np.einsum("qmd,mn->qnd", derivatives, c)

    @functools.cached_property
    def corners(self) -> "ReferenceElement":
        """The first-order element of the same cell (tetra, hexahedron): its map of the corners
        places the other nodes straight, on the edges' and faces' centres."""
        return element(next(c for c in ("tetra", "wedge", "hexahedron") if self.name.startswith(c)))

    def mirror(self) -> np.ndarray:
        """The node permutation that turns an element inside out (a reflection of the reference
        cell onto itself): a mesh written in the other orientation convention reads right
        after it."""
        x = self.nodes.copy()
        if self.name.startswith("tetra"):
            x[:, [0, 1]] = x[:, [1, 0]]
        else:
            x[:, -1] = -x[:, -1]
        return _match(self.nodes, x)


def _monomials(x: np.ndarray, exponents: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Monomials x^e (q, m) and their gradients (q, m, dim) at the points ``x`` (q, dim)."""
    powers = x[:, None, :] ** exponents[None, :, :]
    values = powers.prod(axis=2)
    grads = np.empty(values.shape + (x.shape[1],))
    for d in range(x.shape[1]):
        lowered = exponents.copy()
        lowered[:, d] = np.maximum(lowered[:, d] - 1, 0)
        grads[..., d] = exponents[:, d] * (x[:, None, :] ** lowered[None]).prod(axis=2)
    return values, grads


def _match(reference: np.ndarray, moved: np.ndarray) -> np.ndarray:
    """perm such that reference[perm[i]] == moved[i]."""
    d = np.linalg.norm(moved[:, None, :] - reference[None, :, :], axis=2)
    perm = np.argmin(d, axis=1)
    assert np.all(d[np.arange(len(perm)), perm] < 1e-12) and len(set(perm)) == len(perm)
    return perm


def _gauss(n: int, dim: int) -> tuple[np.ndarray, np.ndarray]:
    """Tensor Gauss-Legendre rule with n points per direction on [-1, 1]^dim."""
    x, w = np.polynomial.legendre.leggauss(n)
    points = np.array(list(itertools.product(x, repeat=dim)))
    weights = np.array([np.prod(c) for c in itertools.product(w, repeat=dim)])
    return points, weights


def simplex_rule(order: int) -> tuple[np.ndarray, np.ndarray]:
    """scikit-fem's rule of polynomial degree ``order`` on the reference tetrahedron: points
    (q, 3), weights (q,)."""
    from skfem.quadrature import get_quadrature
    from skfem.refdom import RefTet

    x, w = get_quadrature(RefTet, order)
    return x.T, w


def _entity_nodes(corners: np.ndarray, entities: list[tuple[int, ...]]) -> np.ndarray:
    """Corner coordinates, then the centre of each entity (edges, faces, the cell)."""
    return np.vstack([corners] + [corners[list(e)].mean(axis=0) for e in entities])


def _faces(nodes: np.ndarray, corner_faces: list[tuple[int, ...]], full: bool) -> np.ndarray:
    """Face node lists: the corners, the mid-edge nodes in the same cyclic order and (``full``)
    the face centre, each looked up by its reference position."""
    out = []
    for face in corner_faces:
        k = len(face)
        points = [nodes[c] for c in face] + [0.5 * (nodes[face[i]] + nodes[face[(i + 1) % k]]) for i in range(k)]
        if full:
            points.append(nodes[list(face)].mean(axis=0))
        available = [p for p in points if np.min(np.linalg.norm(nodes - p, axis=1)) < 1e-12]
        out.append(_match(nodes, np.array(available)))
    return np.array(out)


_TET_CORNERS = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], dtype=float)
_TET_EDGES = [(0, 1), (1, 2), (0, 2), (0, 3), (2, 3), (1, 3)]
_HEX_CORNERS = np.array([[-1, -1, -1], [1, -1, -1], [1, 1, -1], [-1, 1, -1],
                         [-1, -1, 1], [1, -1, 1], [1, 1, 1], [-1, 1, 1]], dtype=float)
_HEX_EDGES = [(0, 1), (1, 2), (2, 3), (3, 0), (4, 5), (5, 6), (6, 7), (7, 4), (0, 4), (1, 5), (2, 6), (3, 7)]
#: Faces at xi = -1, +1, eta = -1, +1, zeta = -1, +1 (VTK's order of hexahedron27's face nodes),
#: corners counter-clockwise seen from outside.
HEX_FACES = [(0, 4, 7, 3), (1, 2, 6, 5), (0, 1, 5, 4), (3, 7, 6, 2), (0, 3, 2, 1), (4, 5, 6, 7)]
#: The wedge (prism) on the reference triangle times [-1, 1]: corners 0-2 at zeta = -1, 3-5 above
#: them; mid-edge nodes of edges 01, 12, 20, 34, 45, 53, 03, 14, 25 (VTK's order); its faces, the
#: two triangles and three quadrilaterals, corners counter-clockwise seen from outside.
_WEDGE_CORNERS = np.array([[0, 0, -1], [1, 0, -1], [0, 1, -1], [0, 0, 1], [1, 0, 1], [0, 1, 1]], dtype=float)
_WEDGE_EDGES = [(0, 1), (1, 2), (2, 0), (3, 4), (4, 5), (5, 3), (0, 3), (1, 4), (2, 5)]
WEDGE_FACES = ((0, 2, 1), (3, 4, 5), (0, 1, 4, 3), (1, 2, 5, 4), (2, 0, 3, 5))
_QUAD_CORNERS = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]], dtype=float)
_QUAD_EDGES = [(0, 1), (1, 2), (2, 3), (3, 0)]


def _exponents(dim: int, top: int, keep=lambda e: True) -> np.ndarray:
    return np.array([e for e in itertools.product(range(top + 1), repeat=dim) if keep(e)])


def _serendipity(e: tuple[int, ...]) -> bool:
    """Whether x^e is in the quadratic serendipity space: at most one variable squared
    (x^2 y z is, x^2 y^2 is not)."""
    return sum(1 for p in e if p == 2) <= 1


@functools.lru_cache(maxsize=None)
def element(name: str) -> ReferenceElement:
    """The :class:`ReferenceElement` called ``name`` (a key of :data:`SOLIDS` or :data:`FACES`)."""
    if name == "tetra10":
        nodes = _entity_nodes(_TET_CORNERS, _TET_EDGES)
        exps = np.array([e for e in itertools.product(range(3), repeat=3) if sum(e) <= 2])
        return ReferenceElement(name, nodes, exps, 4,
                                _faces(nodes, [(0, 2, 1), (0, 1, 3), (0, 3, 2), (1, 2, 3)], False), "triangle6",
                                simplex_rule(2), simplex_rule(5))
    if name == "tetra":  # the corner map of tetra10 (a file's first-order tetrahedra become tetra10)
        exps = np.array([e for e in itertools.product(range(2), repeat=3) if sum(e) <= 1])
        return ReferenceElement(name, _TET_CORNERS, exps, 4, np.zeros((0, 0), int), None,
                                simplex_rule(1), simplex_rule(2))
    if name == "triangle6":
        corners = np.array([[0, 0], [1, 0], [0, 1]], dtype=float)
        nodes = _entity_nodes(corners, [(0, 1), (1, 2), (2, 0)])
        exps = np.array([e for e in itertools.product(range(3), repeat=2) if sum(e) <= 2])
        return ReferenceElement(name, nodes, exps, 3, np.zeros((0, 0), int), None, _NONE, _NONE)
    if name.startswith("hexahedron"):
        order = {"hexahedron": 1, "hexahedron20": 2, "hexahedron27": 2}[name]
        entities = [] if order == 1 else _HEX_EDGES + ([] if name == "hexahedron20" else
                                                        HEX_FACES + [tuple(range(8))])
        nodes = _entity_nodes(_HEX_CORNERS, entities)
        exps = _exponents(3, order, _serendipity if name == "hexahedron20" else (lambda e: True))
        face = {"hexahedron": "quad", "hexahedron20": "quad8", "hexahedron27": "quad9"}[name]
        faces = _faces(nodes, HEX_FACES, name == "hexahedron27")
        rule = _gauss(order + 1, 3)
        return ReferenceElement(name, nodes, exps, 8, faces, face, rule, rule)
    if name.startswith("wedge"):  # the split's element maps only (brakefe.fe.tetrahedralise): no faces, no rules
        entities = [] if name == "wedge" else _WEDGE_EDGES
        nodes = _entity_nodes(_WEDGE_CORNERS, entities)
        triangle = [e for e in itertools.product(range(3), repeat=2) if sum(e) <= (1 if name == "wedge" else 2)]
        exps = [(a, b, c) for a, b in triangle for c in range(2)]
        if name == "wedge15":
            exps += [(a, b, 2) for a, b in triangle if a + b <= 1]
        return ReferenceElement(name, nodes, np.array(exps), 6, np.zeros((0, 0), int), None, _NONE, _NONE)
    if name.startswith("quad"):
        order = 1 if name == "quad" else 2
        entities = [] if order == 1 else _QUAD_EDGES + ([] if name == "quad8" else [(0, 1, 2, 3)])
        nodes = _entity_nodes(_QUAD_CORNERS, entities)
        exps = _exponents(2, order, _serendipity if name == "quad8" else (lambda e: True))
        return ReferenceElement(name, nodes, exps, 4, np.zeros((0, 0), int), None, _NONE, _NONE)
    raise KeyError(f"element type {name!r}: one of {', '.join(SOLIDS + FACES)}")


_NONE = (np.zeros((0, 2)), np.zeros(0))
#: The solid element types, by meshio name.
SOLIDS = ("tetra10", "hexahedron", "hexahedron20", "hexahedron27")
#: The face element types, by meshio name.
FACES = ("triangle6", "quad", "quad8", "quad9")


def element_for_nodes(n_nodes: int) -> ReferenceElement:
    """The solid element with ``n_nodes`` nodes (10, 8, 20 or 27: each type has its own count)."""
    for name in SOLIDS:
        if element(name).n_nodes == n_nodes:
            return element(name)
    raise KeyError(f"{n_nodes}-node elements: brakefe's solids have "
                   + ", ".join(f"{element(s).n_nodes} ({s})" for s in SOLIDS) + " nodes")


def vtk_order(conn: np.ndarray) -> np.ndarray:
    """Connectivity of a solid mesh (any of :data:`SOLIDS`) in meshio's (VTK's) node order, for
    files: tetra10's mid-edge nodes of edges 23 and 13 swap, the hexahedra are VTK's already."""
    return conn[:, [0, 1, 2, 3, 4, 5, 6, 7, 9, 8]] if conn.shape[1] == 10 else conn


def boundary_faces(elements: np.ndarray) -> np.ndarray:
    """The faces of ``elements`` (any of :data:`SOLIDS`, by their node count) that belong to one
    element only, in the face element's order (n, face nodes), corners counter-clockwise seen
    from outside."""
    kind = element_for_nodes(elements.shape[1])
    faces = elements[:, kind.faces].reshape(-1, kind.faces.shape[1])
    key = np.sort(faces[:, :element(kind.face).n_corners], axis=1)
    _, first, count = np.unique(key, axis=0, return_index=True, return_counts=True)
    return faces[np.sort(first[count == 1])]


def jacobians(kind: ReferenceElement, xe: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Jacobian determinants of the element maps of the node coordinates ``xe`` (e, n, 3) at
    reference ``points`` (q, 3), shape (e, q) [m^3 per unit reference volume]."""
    _, dn = kind.shape(points)
    return np.linalg.det(np.einsum("eni,qnj->eqij", xe, dn))

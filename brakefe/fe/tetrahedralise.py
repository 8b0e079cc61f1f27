"""Wedges and meshes that mix element types, made one type: every solid element split into
tetrahedra (tetra10), conformingly, on its own geometry.

A :class:`~brakefe.fe.component_mesh.ComponentMesh` is one element type; a file of wedges
(Abaqus C3D6 / C3D15, Nastran CPENTA, gmsh prisms: the sweeps of discs and rings) or of several
types (hexahedra beside wedges, tetrahedra beside wedges) is split here before it is read
(:func:`split_mesh`, a meshio mesh in, a meshio mesh of ``tetra10`` out). The split cuts every
shared face the same way from both sides, whatever the element beyond it; a tetrahedron stays
whole:

* wedges (beside tetrahedra or alone): three tetrahedra each, every quadrilateral face cut on
  its diagonal through its smallest node number (Dompierre, Labbe, Vallet & Camarero, "How to
  subdivide pyramids, prisms and hexahedra into tetrahedra", 1999: a wedge so cut always splits
  into three);
* with hexahedra in the mesh (which that rule cannot always split without a new point): every
  quadrilateral face cut into four triangles at its centre, each wedge or hexahedron into the
  tetrahedra that join its (cut) faces to its centre (wedge 2 + 3 x 4 = 14, hexahedron 24).

The nodes of the element are kept; the new corners (face and element centres) and the new
mid-edge nodes lie on the element's own map (its quadratic geometry, or its straight one: a
first-order element's edges), so the tetrahedra fill the element's solid (exactly for
straight-sided elements; a curved element's faces to the quadratic tetrahedra's order). What the file's groups name follows: a solid element's cell sets
and tags pass to its tetrahedra, a surface cell's to its triangles, and a node set takes the new
nodes whose parents are all in it.

The model is then brakefe's quadratic tetrahedra on the wedges' geometry, not the wedge elements
(a finer discretisation of the same solid; the reader warns with the counts). Refused (naming
the types): a mesh that mixes first- and second-order elements, 27-node hexahedra beside other
types (their face centres have nodes no neighbour shares), pyramids and other solids.
"""

from __future__ import annotations

import numpy as np

from brakefe.fe.component_mesh import ImportedMeshError
from brakefe.fe.elements import HEX_FACES, WEDGE_FACES, ReferenceElement, element
from brakefe.fe.node_order import high_order_nodes

__all__ = ["SPLIT", "needs_split", "split_mesh"]

#: The solid types the split takes, by meshio name: their reference element and corner faces.
SPLIT = {"tetra": ("tetra", ()), "tetra10": ("tetra10", ()),
         "wedge": ("wedge", WEDGE_FACES), "wedge15": ("wedge15", WEDGE_FACES),
         "hexahedron": ("hexahedron", tuple(HEX_FACES)), "hexahedron20": ("hexahedron20", tuple(HEX_FACES))}
#: The surface cells a split file's surface groups may hold.
SURFACES = ("triangle", "triangle6", "quad", "quad8")
_LINEAR = ("tetra", "wedge", "hexahedron")


def needs_split(types: set[str]) -> bool:
    """Whether a file whose solid element types are ``types`` is split: it has wedges or mixes
    types."""
    return bool(types) and (len(types) > 1 or any(t.startswith("wedge") for t in types))


class _Nodes:
    """The split's nodes: the file's, then new ones, each new one made once by its key."""

    def __init__(self, points: np.ndarray):
        self.points = [points]
        self.count = points.shape[0]
        self.ids: dict[tuple, int] = {}
        self.parents: list[tuple[int, ...]] = []  # of each new node: the nodes it is made from

    def known(self, keys: np.ndarray, ids: np.ndarray) -> None:
        """Name the file's own nodes ``ids`` by ``keys`` (an element's mid-edge nodes), so that
        the surface cells on them find them."""
        for key, i in zip(map(tuple, keys), ids):
            self.ids.setdefault(key, int(i))

    def add(self, keys: np.ndarray, positions: np.ndarray, parents: np.ndarray) -> np.ndarray:
        """Ids of the nodes with these keys (rows of ``keys``), new ones at ``positions``."""
        out = np.empty(keys.shape[0], dtype=np.int64)
        new = []
        for i, key in enumerate(map(tuple, keys)):
            found = self.ids.get(key)
            if found is None:
                found = self.ids[key] = self.count + len(new)
                new.append(i)
                self.parents.append(tuple(int(p) for p in parents[i] if p >= 0))
            out[i] = found
        if new:
            self.points.append(positions[new])
            self.count += len(new)
        return out


def _centre_template(kind: ReferenceElement, faces: tuple) -> tuple[np.ndarray, list[tuple[int, ...]], np.ndarray]:
    """The centre split: the element's local points (corners, the centres of its quadrilateral
    faces, its own centre if it has any), their reference coordinates and its tetrahedra (4
    local points each)."""
    corners = kind.nodes[:kind.n_corners]
    quads = [f for f in faces if len(f) == 4]
    if not faces:  # a tetrahedron stays whole
        return corners, [], np.array([[0, 1, 2, 3]])
    ref = np.vstack([corners, [corners[list(f)].mean(axis=0) for f in quads], corners.mean(axis=0)])
    centre = len(ref) - 1
    tets = []
    for f in faces:
        if len(f) == 3:
            tets.append((*f, centre))
        else:
            c = kind.n_corners + quads.index(f)
            tets += [(f[i], f[(i + 1) % 4], c, centre) for i in range(4)]
    return ref, quads, np.array(tets)


#: The wedge's rotations, each taking one corner to corner 0 (turns of the triangle, and the half
#: turns that swap the two triangles, their cyclic order reversed so that none is a reflection):
#: row v maps the reference corners to the element's, with corner v first.
_WEDGE_TURNS = np.array([[v, (v + 1) % 3, (v + 2) % 3, v + 3, (v + 1) % 3 + 3, (v + 2) % 3 + 3] for v in range(3)]
                        + [[v + 3, (v + 2) % 3 + 3, (v + 1) % 3 + 3, v, (v + 2) % 3, (v + 1) % 3] for v in range(3)])
#: A wedge with corner 0 its smallest, as three tetrahedra (Dompierre, Labbe, Vallet & Camarero
#: 1999): the faces at corner 0 cut on the diagonals from it, the third face on 1-5 or on 2-4.
_WEDGE_THREE = {True: np.array([[0, 1, 2, 5], [0, 1, 5, 4], [0, 4, 5, 3]]),
                False: np.array([[0, 1, 2, 4], [0, 4, 2, 5], [0, 4, 5, 3]])}


def _diagonal_tets(conn: np.ndarray) -> np.ndarray:
    """Each wedge's three tetrahedra (local corner indices, (e, 3, 4)), every quadrilateral face
    cut on the diagonal through its smallest node (so neighbours cut a shared face alike)."""
    corners = conn[:, :6]
    turn = _WEDGE_TURNS[np.argmin(corners, axis=1)]  # (e, 6)
    g = np.take_along_axis(corners, turn, axis=1)
    first = np.minimum(g[:, 1], g[:, 5]) < np.minimum(g[:, 2], g[:, 4])
    local = np.where(first[:, None, None], _WEDGE_THREE[True], _WEDGE_THREE[False])  # in turned corners
    return np.take_along_axis(turn[:, None, :].repeat(3, axis=1), local, axis=2)


#: A tetrahedron's edges in meshio's (VTK's) tetra10 order.
_TET_EDGES = ((0, 1), (1, 2), (0, 2), (0, 3), (1, 3), (2, 3))


def _split_block(kind: ReferenceElement, faces: tuple, conn: np.ndarray, points: np.ndarray, nodes: _Nodes,
                 centred: bool) -> np.ndarray:
    """The tetra10 (VTK's order) of one block's elements, (e, k, 10) for k tetrahedra each: by
    the centre split (``centred``), or a wedge into three on its faces' diagonals."""
    e = conn.shape[0]
    x = points[conn]  # (e, n, 3)
    if centred or not kind.name.startswith("wedge"):
        ref, quads, tets = _centre_template(kind, faces)
        tets = np.broadcast_to(tets, (e, *tets.shape))
    else:
        ref, quads, tets = kind.nodes[:kind.n_corners], [], _diagonal_tets(conn)
    shape = kind.shape(ref)[0]  # (p, n)
    gids = [conn[:, :kind.n_corners]]
    for j, q in enumerate(quads):
        keys = np.column_stack([np.full(e, -1), np.sort(conn[:, list(q)], axis=1)])  # -1: a face centre
        gids.append(nodes.add(keys, np.einsum("n,eni->ei", shape[kind.n_corners + j], x), conn[:, list(q)])[:, None])
    if quads:
        keys = np.column_stack([np.full(e, -2), np.sort(conn[:, :kind.n_corners], axis=1)])  # -2: an element centre
        gids.append(nodes.add(keys, np.einsum("n,eni->ei", shape[-1], x), conn[:, :kind.n_corners])[:, None])
    local = np.hstack(gids)  # (e, p) global ids of the local points
    p = ref.shape[0]
    own = np.full((p, p), -1)  # the element's own mid-edge node of local points a, b
    for i in range(kind.n_corners, kind.n_nodes):
        for a in range(kind.n_corners):
            for b in range(kind.n_corners):
                if a != b and np.allclose(kind.nodes[i], 0.5 * (kind.nodes[a] + kind.nodes[b])):
                    own[a, b] = i
    mids = kind.shape((0.5 * (ref[:, None] + ref[None, :])).reshape(-1, 3))[0].reshape(p, p, -1)  # (p, p, n)
    rows = np.arange(e)
    out = np.empty((e, tets.shape[1], 10), dtype=np.int64)
    for t in range(tets.shape[1]):
        out[:, t, :4] = np.take_along_axis(local, tets[:, t], axis=1)
        for m, (a, b) in enumerate(_TET_EDGES):
            pa, pb = tets[:, t, a], tets[:, t, b]
            ends = np.sort(out[:, t, [a, b]], axis=1)
            keys = np.column_stack([np.full(e, -3), ends])  # -3: a mid-edge node
            mine = own[pa, pb]
            have = mine >= 0  # an edge of the element: its own mid-edge node
            ids = np.empty(e, dtype=np.int64)
            ids[have] = conn[rows[have], mine[have]]
            nodes.known(keys[have], ids[have])
            made = ~have
            if made.any():
                where = np.einsum("en,eni->ei", mids[pa[made], pb[made]], x[made])
                ids[made] = nodes.add(keys[made], where, ends[made])
            out[:, t, 4 + m] = ids
    return out


def _oriented(tets: np.ndarray, points: np.ndarray, path) -> np.ndarray:
    """Each tetrahedron turned to positive volume (corners 0 and 1 swapped, with their mid-edge
    nodes); an element whose tetrahedra disagree folds, and a block whose elements disagree has
    inverted ones: refused."""
    c = points[tets[..., :4]]
    vol = np.einsum("eki,eki->ek", np.cross(c[..., 1, :] - c[..., 0, :], c[..., 2, :] - c[..., 0, :]),
                    c[..., 3, :] - c[..., 0, :])
    sign = np.sign(vol)
    folds = np.flatnonzero((sign != sign[:, :1]).any(axis=1) | (sign[:, 0] == 0))
    if folds.size:
        raise ImportedMeshError(f"{path}: element {int(folds[0])} of its block folds or is degenerate (its split "
                                "tetrahedra turn both ways)")
    if (sign[:, 0] < 0).any() and (sign[:, 0] > 0).any():
        raise ImportedMeshError(f"{path}: {int((sign[:, 0] < 0).sum())} of {sign.shape[0]} elements of one type are "
                                "inverted (the rest positive)")
    swapped = tets[..., [1, 0, 2, 3, 4, 6, 5, 8, 7, 9]]  # corners 0 <-> 1: edges 12 <-> 02, 03 <-> 13
    return np.where((sign < 0)[..., None], swapped, tets)


def split_mesh(mesh, path):
    """``mesh`` (a meshio mesh of the types of :data:`SPLIT`, surface cells of :data:`SURFACES`)
    as a meshio mesh of ``tetra10`` and ``triangle6`` cells, its groups carried over (module
    docstring). Returns (the mesh, the number of elements split, the number of tetrahedra).

    Raises
    ------
    ImportedMeshError
        For types it does not split, or orders it cannot join (module docstring).
    """
    import meshio

    if "hexahedron27" in {b.type for b in mesh.cells}:
        raise ImportedMeshError(f"{path}: 27-node hexahedra beside other element types: their face centres have nodes "
                                "no neighbour shares; give hexahedron20 there, or the 27-node hexahedra alone")
    solids = [i for i, b in enumerate(mesh.cells) if b.type in SPLIT]
    types = sorted({mesh.cells[i].type for i in solids})
    other = sorted({b.type for b in mesh.cells} - set(SPLIT) - set(SURFACES) - {"line", "line3", "vertex"})
    if other:
        raise ImportedMeshError(f"{path}: element types {other} are not read (solid elements read: "
                                f"{', '.join([*SPLIT, 'hexahedron27'])}); mesh the component without them")
    order = {t in _LINEAR for t in types}
    if len(order) > 1:
        raise ImportedMeshError(f"{path}: mixes first- and second-order elements ({', '.join(types)}): their faces "
                                "do not meet; give one order")
    points = np.asarray(mesh.points, dtype=float)[:, :3]
    nodes = _Nodes(points)
    centred = any(t.startswith("hexahedron") for t in types)  # quadrilaterals cut at their centres
    blocks, per_element = [], []
    for n, i in enumerate(solids):
        name, faces = SPLIT[mesh.cells[i].type]
        kind = element(name)
        conn = np.asarray(mesh.cells[i].data, dtype=np.int64)
        if kind.n_nodes > kind.n_corners:
            conn = high_order_nodes(points, conn, kind, path)
        block = _split_block(kind, faces, conn, points, nodes, centred)
        blocks.append(block)
        per_element.append(block.shape[1])
    all_points = np.vstack(nodes.points)
    tets = [_oriented(b, all_points, path).reshape(-1, 10) for b in blocks]
    surfaces, surface_blocks = _surface_cells(mesh, points, nodes, centred)
    all_points = np.vstack(nodes.points)
    cells = [("tetra10", np.vstack(tets))] + ([("triangle6", np.vstack(surfaces))] if surfaces else [])
    # what each new cell comes from: (its block in the file, its cell there)
    sources = [(i, np.repeat(np.arange(b.shape[0]), k)) for i, b, k in zip(solids, blocks, per_element)]
    sources += surface_blocks
    solid_rows = sum(b.shape[0] * k for b, k in zip(blocks, per_element))
    out = meshio.Mesh(all_points, cells)
    out.point_sets = {k: _with_children(np.asarray(v, dtype=np.int64), nodes) for k, v in mesh.point_sets.items()}
    out.cell_sets = {k: _carried(v, sources, len(solids)) for k, v in mesh.cell_sets.items()}
    out.cell_data = {k: [np.concatenate([np.asarray(v[i])[c] for i, c in sources[:len(solids)]])]
                     + ([np.concatenate([np.asarray(v[i])[c] for i, c in sources[len(solids):]])] if surfaces else [])
                     for k, v in mesh.cell_data.items() if all(len(v[i]) == len(mesh.cells[i].data) for i in solids)}
    out.field_data = dict(mesh.field_data)
    return out, sum(b.shape[0] for b in blocks), solid_rows


def _surface_cells(mesh, points: np.ndarray, nodes: _Nodes, centred: bool) -> tuple[list[np.ndarray], list]:
    """The file's surface cells as triangle6: a triangle as it is (its mid-edge nodes the
    split's), a quadrilateral as the four triangles at its centre (``centred``) or the two on
    its diagonal through its smallest node. Returns the triangle blocks and, per block, (its
    block in the file, the cell each triangle comes from)."""
    out, sources = [], []
    for i, b in enumerate(mesh.cells):
        if b.type not in SURFACES:
            continue
        conn = np.asarray(b.data, dtype=np.int64)
        k = 3 if b.type.startswith("triangle") else 4
        corners = conn[:, :k]
        if k == 4 and not centred:
            first = np.argmin(corners, axis=1)
            turned = np.take_along_axis(corners, (first[:, None] + np.arange(4)) % 4, axis=1)
            tri = np.stack([turned[:, [0, 1, 2]], turned[:, [0, 2, 3]]], axis=1)
        elif k == 4:
            keys = np.column_stack([np.full(len(conn), -1), np.sort(corners, axis=1)])
            centre = nodes.add(keys, points[corners].mean(axis=1), corners)  # found: the solid's face centre
            tri = np.stack([np.column_stack([corners[:, j], corners[:, (j + 1) % 4], centre]) for j in range(4)], axis=1)
        else:
            tri = corners[:, None, :]
        flat = tri.reshape(-1, 3)
        mids = []
        for a, c in ((0, 1), (1, 2), (2, 0)):
            ends = np.sort(flat[:, [a, c]], axis=1)
            keys = np.column_stack([np.full(len(flat), -3), ends])
            mids.append(nodes.add(keys, np.vstack(nodes.points)[ends].mean(axis=1), ends))
        out.append(np.column_stack([flat, *mids]))
        sources.append((i, np.repeat(np.arange(len(conn)), tri.shape[1])))
    return out, sources


def _with_children(members: np.ndarray, nodes: _Nodes) -> np.ndarray:
    """A node set with the new nodes whose parents are all in it (in the order they were made,
    so a mid-edge node after the centres it joins)."""
    inside = np.zeros(nodes.count, dtype=bool)
    inside[members] = True
    first = nodes.count - len(nodes.parents)
    for n, parents in enumerate(nodes.parents):
        inside[first + n] = all(inside[p] for p in parents)
    return np.flatnonzero(inside)


def _carried(sets: list, sources: list, n_solid: int) -> list[np.ndarray]:
    """A cell set (per file block) as the new cells that come from its cells: [tetrahedra,
    triangles] (``sources``: the solid blocks' first, ``n_solid`` of them)."""
    rows = [[], []]
    offset = [0, 0]
    for n, (block, cell) in enumerate(sources):
        which = 0 if n < n_solid else 1
        members = sets[block] if block < len(sets) and sets[block] is not None else []
        hit = np.flatnonzero(np.isin(cell, np.asarray(members, dtype=np.int64)))
        rows[which].append(offset[which] + hit)
        offset[which] += cell.size
    return [np.concatenate(r) if r else np.zeros(0, np.int64) for r in rows]

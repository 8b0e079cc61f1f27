"""A component's mesh read from a file of another FE code (meshio): Abaqus ``.inp``, Nastran
``.bdf``/``.nas``, gmsh ``.msh``, VTK ``.vtu``, Salome ``.med``.

The file gives the component's solid elements and, by name, the groups of its roles (the case's
``groups``: a role -> the name in the file). A name is looked up as a node set (meshio's
``point_sets``: Abaqus ``*NSET``), then as a cell set (``cell_sets``: Abaqus ``*ELSET``) or a
gmsh physical name, then, if it is an integer, as a cell tag (Nastran property ID, gmsh physical
tag, medit reference: the file's integer cell data). A volume role (the shoe's ``steel``,
``lining``) takes the solid elements of a cell set, or those whose nodes all lie in a node set; a
surface role (``clamp``, ``friction_surface``) takes the surface cells of a cell set, or the
boundary faces whose six nodes all lie in a node set.

Elements (a component is one type): ``tetra10``, ``hexahedron20`` and ``hexahedron27`` as they
are (their mid-edge, mid-face and centre nodes matched to the edges, faces and centre by
position, so any format's node order reads right), ``hexahedron`` (8 nodes) as the trilinear
element with an :class:`ImportWarning` that says what it costs (it locks in bending: the thin
ring's bending frequencies come out high, ``tests/test_hexahedra.py``), and ``tetra`` (4 nodes),
to which mid-edge nodes are added on the straight edges, with a warning: the geometry stays the
file's facets (their sag from the fitted friction cylinder is stated). Wedges (6 and 15 nodes)
and files that mix element types are split into tetra10 on their own geometry, with a warning
(:mod:`brakefe.fe.tetrahedralise`); pyramids and other solids are refused, naming them.

Refused before any FE work (:class:`ImportedMeshError`, naming the file, the group and the
numbers): an unreadable file, no solid elements, a role without its group or with an empty one,
elements inverted (mixed orientation) or degenerate, curved elements whose Jacobian changes sign,
and units that make the component smaller than 1 cm or larger than 10 m.
"""

from __future__ import annotations

import dataclasses
import functools
import hashlib
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from brakefe.atomic import atomic_path
from brakefe.fe.component_mesh import ComponentMesh, ImportedMeshError
from brakefe.fe.elements import ReferenceElement, boundary_faces, element, jacobians, vtk_order
from brakefe.fe.node_order import high_order_nodes
from brakefe.fe.tetrahedralise import SPLIT, needs_split, split_mesh
from brakefe.params import UNITS, Case

__all__ = ["ImportedMeshError", "UNITS", "SOLID", "MeshSource", "mesh_source", "read_component_mesh", "read_cached",
           "write_component_mesh", "file_sha256"]

#: The solid element types read (meshio names).
SOLID = ("tetra10", "tetra", "hexahedron", "hexahedron20", "hexahedron27")
#: What first-order hexahedra cost (measured, ``tests/test_hexahedra.py``: a free ring of radius
#: 0.1 m, 4 x 10 mm section, its in-plane n = 2 bending frequency against the closed form).
HEX8_LOCKING = ("a thin ring's bending frequency comes out 51 % high with 96 x 1 x 1 elements, 15 % with "
                "192 x 2 x 2, 4 % with 384 x 4 x 4 (second-order hexahedra: 0.015 % with 96 x 1 x 1)")
#: The surface cell types a file's surface groups may hold, per solid element type.
_SURFACE_CELLS = {"tetra": ("triangle", "triangle6"), "hexahedron": ("quad", "quad8", "quad9")}
#: Size bounds [m] of a component's largest extent (beyond them the units are wrong).
EXTENT = (0.01, 10.0)
#: The corner pairs of tetra10's mid-edge nodes 4..9 in gmsh's order (ComponentMesh's).
_EDGES = np.array([[0, 1], [1, 2], [0, 2], [0, 3], [2, 3], [1, 3]])
#: Integer cell data that tag cells (Nastran property, gmsh physical group, medit reference).
_TAGS = ("nastran:ref", "gmsh:physical", "medit:ref", "cell_tags", "CellEntityIds")


@dataclass(frozen=True, eq=False)
class MeshSource:
    """Where an imported component mesh comes from.

    Attributes
    ----------
    path
        The mesh file.
    units
        Its length unit (a key of :data:`UNITS`).
    volumes
        Volume role -> the name of its group in the file (None: the component is one volume,
        all solid elements).
    surfaces
        Surface role -> the name of its group in the file.
    node_sets
        Node-set role (where a support acts) -> the name of its group in the file.
    """

    path: Path
    units: str
    volumes: dict | None
    surfaces: dict
    node_sets: dict = dataclasses.field(default_factory=dict)

    def _key(self) -> tuple:
        def pairs(d: dict | None) -> tuple | None:
            return None if d is None else tuple(sorted(d.items()))

        return str(self.path), self.units, pairs(self.volumes), pairs(self.surfaces), pairs(self.node_sets)

    def __hash__(self) -> int:  # a key of the per-process caches of read and meshed files
        return hash(self._key())

    def __eq__(self, other: object) -> bool:
        return isinstance(other, MeshSource) and self._key() == other._key()


def mesh_source(case: Case, name: str, key: str = "mesh") -> MeshSource | None:
    """Where component ``name``'s file is (its case section's ``key``: ``mesh`` or ``cad``), or
    None if it has none; its section's ``VOLUME_ROLES`` are its volume groups."""
    section = getattr(case, name, None)
    if section is None or not getattr(section, key, ""):
        return None
    groups = section.groups.as_dict()
    volumes = {r: groups[r] for r in section.VOLUME_ROLES} or None  # None: one volume, the component
    sets = {r: g for r, g in groups.items() if r in section.NODE_SET_ROLES}
    surfaces = {r: g for r, g in groups.items() if r not in section.VOLUME_ROLES and r not in sets}
    return MeshSource(Path(getattr(section, key)), section.units, volumes, surfaces, sets)


@functools.lru_cache(maxsize=8)
def _read_once(name: str, source: MeshSource, sha256: str) -> ComponentMesh:
    return read_component_mesh(name, source)


def read_cached(name: str, source: MeshSource) -> ComponentMesh:
    """:func:`read_component_mesh`, once per process and file content (its sha256)."""
    return _read_once(name, source, file_sha256(source.path))


def file_sha256(path: str | Path) -> str:
    """sha256 of a file's bytes (an imported mesh's cache identity), read once per state of
    the file (its size and modification time): the interface, the keys and the reader ask for
    it many times in a run."""
    st = Path(path).stat()
    return _sha256(str(Path(path).resolve()), st.st_size, st.st_mtime_ns)


@functools.lru_cache(maxsize=32)
def _sha256(path: str, size: int, mtime_ns: int) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def _read(path: Path):
    import meshio
    from meshio import _mesh

    # meshio 5.3.5 names Abaqus C3D15, Nastran CPENTA15 and VTK's quadratic wedge "wedge15" but
    # cannot make a mesh of them (KeyError: its table of cell dimensions lacks the type; meshio
    # issues #1247, #1505, open pull request #1334): the entry it is missing
    _mesh.topological_dimension.setdefault("wedge15", 3)

    if not path.is_file():
        raise ImportedMeshError(f"{path}: no such mesh file")
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return meshio.read(str(path))
    except Exception as exc:  # noqa: BLE001 -- meshio raises many kinds; the user needs the file and why
        raise ImportedMeshError(f"{path}: not a mesh meshio can read ({type(exc).__name__}: {exc})") from None


def _quadratic(points: np.ndarray, tets: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """tetra4 -> tetra10 with mid-edge nodes on the straight edges (shared between elements)."""
    pairs = np.sort(tets[:, _EDGES].reshape(-1, 2), axis=1)
    unique, inverse = np.unique(pairs, axis=0, return_inverse=True)
    mids = 0.5 * (points[unique[:, 0]] + points[unique[:, 1]])
    ids = points.shape[0] + inverse.reshape(-1, 6)
    return np.vstack([points, mids]), np.hstack([tets, ids])


def _volumes(points: np.ndarray, conn: np.ndarray, kind: ReferenceElement, path: Path) -> np.ndarray:
    """Each element's corner-map Jacobian at its reference centre (its orientation); degenerate
    elements are refused."""
    c = points[conn[:, :kind.n_corners]]
    det = jacobians(kind.corners, c, kind.corners.nodes.mean(axis=0, keepdims=True))[:, 0]
    scale = np.max(np.linalg.norm(c[:, :, None] - c[:, None], axis=3), axis=(1, 2)) ** 3
    flat = np.abs(det) < 1e-9 * scale
    if np.any(flat):
        raise ImportedMeshError(f"{path}: {int(flat.sum())} degenerate element(s) (volume below 1e-9 of the "
                                f"cube of their longest edge), e.g. element {int(np.flatnonzero(flat)[0])}")
    return det


def _oriented(points: np.ndarray, conn: np.ndarray, kind: ReferenceElement, path: Path) -> np.ndarray:
    """The elements with positive volume: all as given, or all reflected (a file whose
    convention is the other one); mixed signs are refused."""
    negative = _volumes(points, conn, kind, path) < 0
    if negative.any() and not negative.all():
        raise ImportedMeshError(f"{path}: {int(negative.sum())} of {conn.shape[0]} elements are inverted "
                                f"(negative volume, the rest positive), e.g. element {int(np.flatnonzero(negative)[0])}")
    return conn[:, kind.mirror()] if negative.all() else conn


def _cell_members(mesh, name: str, kinds: tuple[str, ...]) -> list[np.ndarray] | None:
    """Per cell block of a kind in ``kinds``: the indices of its cells in the group ``name``
    (a cell set, a gmsh physical name, or an integer tag), or None if the file has no such group."""
    blocks = [i for i, b in enumerate(mesh.cells) if b.type in kinds]
    if name in mesh.cell_sets:
        sets = mesh.cell_sets[name]
        return [np.asarray(sets[i], dtype=np.int64) if i < len(sets) and sets[i] is not None
                else np.zeros(0, np.int64) for i in blocks]
    if name in mesh.field_data:  # a gmsh physical name -> its tag
        tag = int(np.asarray(mesh.field_data[name]).ravel()[0])
    else:
        try:
            tag = int(name)
        except ValueError:
            return None
    for key in _TAGS:
        if key in mesh.cell_data:
            return [np.flatnonzero(np.asarray(mesh.cell_data[key][i]) == tag) for i in blocks]
    return None


def _names(mesh) -> str:
    found = sorted(mesh.point_sets) + sorted(mesh.cell_sets) + sorted(mesh.field_data)
    tags = sorted({int(t) for key in _TAGS if key in mesh.cell_data for a in mesh.cell_data[key] for t in np.unique(a)})
    return ", ".join(found + [str(t) for t in tags]) or "none"


def read_component_mesh(name: str, source: MeshSource) -> ComponentMesh:
    """The :class:`ComponentMesh` of component ``name`` from ``source`` (module docstring), in
    metres, its volume groups named by their roles (or ``name`` for a one-volume component) and
    its surface groups by theirs.

    Raises
    ------
    ImportedMeshError
        Naming the file, the group and the numbers (module docstring).
    """
    path = Path(source.path)
    if source.units not in UNITS:
        raise ImportedMeshError(f"{path}: units = {source.units!r}: one of {', '.join(UNITS)}")
    mesh = _read(path)
    given = {b.type for b in mesh.cells if b.type in SOLID or b.type in SPLIT}
    split = needs_split(given)
    if split:  # wedges, or several types: tetra10 on the elements' geometry
        mesh, n_split, n_tets = split_mesh(mesh, path)
    kinds = {b.type for b in mesh.cells}
    solid = [i for i, b in enumerate(mesh.cells) if b.type in SOLID]
    if not solid:
        raise ImportedMeshError(f"{path}: no solid elements (element types {sorted(kinds)}; read: "
                                f"{', '.join([*SOLID, *(t for t in SPLIT if t not in SOLID)])})")
    faces_read = sum(_SURFACE_CELLS.values(), ())
    other = sorted(k for k in kinds if k not in SOLID and k not in faces_read + ("line", "line3", "vertex"))
    if other:
        raise ImportedMeshError(f"{path}: element types {other} are not read (solid elements read: "
                                f"{', '.join(SOLID)}); mesh the component with tetrahedra or hexahedra")
    types = sorted({mesh.cells[i].type for i in solid})
    if len(types) > 1:
        raise ImportedMeshError(f"{path}: mixes element types {types}; a component is one type (of {', '.join(SOLID)})")
    points = np.asarray(mesh.points, dtype=float)[:, :3] * UNITS[source.units]
    extent = float(np.max(points.max(axis=0) - points.min(axis=0)))
    if not EXTENT[0] <= extent <= EXTENT[1]:
        raise ImportedMeshError(f"{path}: units = {source.units!r} make the {name} {extent:.4g} m across; a brake "
                                f"component is {EXTENT[0]:g}-{EXTENT[1]:g} m: are the units right?")
    linear = types[0] == "tetra"
    kind = element("tetra10" if linear else types[0])
    blocks = [np.asarray(mesh.cells[i].data, dtype=np.int64) for i in solid]
    conn = np.vstack(blocks)
    _volumes(points, conn, kind, path)  # degenerate corners first: their other nodes cannot be matched
    if linear:
        points, conn = _quadratic(points, conn)
    else:
        conn = high_order_nodes(points, conn, kind, path)
    conn = _oriented(points, conn, kind, path)
    offsets = np.cumsum([0] + [b.shape[0] for b in blocks])
    regions = _volume_groups(mesh, source, name, conn, kind, offsets, solid, path)
    faces = boundary_faces(conn)
    surfaces = {role: _surface_group(mesh, group, faces, kind, points, path, role)
                for role, group in source.surfaces.items()}
    node_sets = _node_sets(mesh, source, path)
    used = np.unique(conn)
    if used.size < points.shape[0]:  # nodes no element uses (e.g. of a dropped surface mesh)
        renumber = np.full(points.shape[0], -1, dtype=np.int64)
        renumber[used] = np.arange(used.size)
        points, conn = points[used], renumber[conn]
        surfaces = {k: renumber[v] for k, v in surfaces.items()}
        node_sets = {k: renumber[v][renumber[v] >= 0] for k, v in node_sets.items()}
    empty = sorted(r for r in source.node_sets if node_sets[r].size == 0)
    if empty:
        raise ImportedMeshError(f"{path}: groups.{empty[0]} = {source.node_sets[empty[0]]!r}: no node of the solid in it")
    out = ComponentMesh(name, points, conn, regions, surfaces, {k: v for k, v in node_sets.items() if v.size})
    _check_jacobian(out, path)
    if split:
        warnings.warn(f"{path}: {', '.join(sorted(given))}: a component is one element type, so its {n_split} "
                      f"elements became {n_tets} tetra10 on their own geometry (brakefe.fe.tetrahedralise): "
                      "brakefe's quadratic tetrahedra on the file's solid, not its elements", ImportWarning,
                      stacklevel=2)
    if linear:
        warnings.warn(f"{path}: first-order tetrahedra: brakefe's elements are quadratic; mid-edge nodes were "
                      "added on the straight edges, so curved surfaces keep the file's facets (their sag is "
                      "stated with the fitted friction surface). A tetra10 mesh of the CAD is more accurate.",
                      ImportWarning, stacklevel=2)
    elif kind.name == "hexahedron":
        warnings.warn(f"{path}: first-order hexahedra: the trilinear element locks in bending (shear locking); "
                      f"{HEX8_LOCKING}. A hexahedron20 or hexahedron27 mesh (second order) is more accurate.",
                      ImportWarning, stacklevel=2)
    return out


def _group_nodes(mesh, name: str) -> np.ndarray | None:
    """The nodes (file numbering) of the group ``name``: a node set, or the nodes of the cells of
    a cell set, a gmsh physical name or an integer tag; None if the file has no such group."""
    if name in mesh.point_sets:
        return np.unique(np.asarray(mesh.point_sets[name], dtype=np.int64))
    cells = _cell_members(mesh, name, tuple({b.type for b in mesh.cells}))
    if cells is None:
        return None
    nodes = [np.asarray(b.data, dtype=np.int64)[c].ravel() for b, c in zip(mesh.cells, cells) if c.size]
    return np.unique(np.concatenate(nodes)) if nodes else np.zeros(0, np.int64)


def _node_sets(mesh, source: MeshSource, path: Path) -> dict[str, np.ndarray]:
    """Every named group of the file as a node set (its node sets, element sets, gmsh physical
    names), and the case's node-set roles as the groups they name."""
    out = {}
    for name in [*mesh.point_sets, *mesh.cell_sets, *mesh.field_data]:
        nodes = _group_nodes(mesh, name)
        if nodes is not None and nodes.size:
            out[str(name)] = nodes
    for role, group in source.node_sets.items():
        nodes = _group_nodes(mesh, group)
        if nodes is None:
            raise ImportedMeshError(f"{path}: groups.{role} = {group!r}: no such node set, element set or tag "
                                    f"(the file has: {_names(mesh)})")
        out[role] = nodes
    return out


def _volume_groups(mesh, source: MeshSource, name: str, conn: np.ndarray, kind: ReferenceElement,
                   offsets: np.ndarray, solid: list[int], path: Path) -> dict:
    if source.volumes is None:
        return {name: np.arange(conn.shape[0])}
    regions = {}
    for role, group in source.volumes.items():
        if group in mesh.point_sets:
            members = np.zeros(mesh.points.shape[0], dtype=bool)
            members[np.asarray(mesh.point_sets[group], dtype=np.int64)] = True
            idx = np.flatnonzero(members[conn[:, :kind.n_corners]].all(axis=1))
        else:
            cells = _cell_members(mesh, group, tuple(mesh.cells[i].type for i in solid))
            if cells is None:
                raise ImportedMeshError(f"{path}: groups.{role} = {group!r}: no such node set, element set or tag "
                                        f"(the file has: {_names(mesh)})")
            idx = np.concatenate([offsets[k] + c for k, c in enumerate(cells)])
        if idx.size == 0:
            raise ImportedMeshError(f"{path}: groups.{role} = {group!r}: holds no solid element")
        regions[role] = np.unique(idx)
    both = np.intersect1d(*regions.values()) if len(regions) == 2 else np.zeros(0)
    if both.size:
        raise ImportedMeshError(f"{path}: {both.size} element(s) in both {' and '.join(regions)}")
    covered = np.zeros(conn.shape[0], dtype=bool)
    for v in regions.values():
        covered[v] = True
    if not covered.all():
        raise ImportedMeshError(f"{path}: {int((~covered).sum())} of {conn.shape[0]} elements in none of the groups "
                                f"{', '.join(f'{r} = {g!r}' for r, g in source.volumes.items())}")
    return regions


def _surface_group(mesh, group: str, faces: np.ndarray, kind: ReferenceElement, points: np.ndarray, path: Path,
                   role: str) -> np.ndarray:
    if group in mesh.point_sets:
        members = np.zeros(points.shape[0], dtype=bool)
        members[np.asarray(mesh.point_sets[group], dtype=np.int64)] = True
        out = faces[members[faces].all(axis=1)]
    else:
        kinds = _SURFACE_CELLS[kind.corners.name]
        c = element(kind.face).n_corners
        cells = _cell_members(mesh, group, kinds)
        if cells is None:
            raise ImportedMeshError(f"{path}: groups.{role} = {group!r}: no such node set, surface set or tag "
                                    f"(the file has: {_names(mesh)})")
        tri = [np.asarray(b.data, dtype=np.int64)[c] for b, c in
               zip([b for b in mesh.cells if b.type in kinds], cells)]
        tri = [t[:, :c] for t in tri if t.size]
        if not tri:
            out = np.zeros((0, faces.shape[1]), np.int64)
        else:  # the boundary faces with these corners (their mid nodes: the solid's, whatever the file's)
            wanted = {tuple(r) for r in np.sort(np.vstack(tri), axis=1)}
            keys = np.sort(faces[:, :c], axis=1)
            out = faces[np.array([tuple(k) in wanted for k in keys], dtype=bool)]
            if out.shape[0] < len(wanted):
                raise ImportedMeshError(f"{path}: groups.{role} = {group!r}: {len(wanted) - out.shape[0]} of its "
                                        f"{len(wanted)} faces are not on the solid's boundary")
    if out.shape[0] == 0:
        raise ImportedMeshError(f"{path}: groups.{role} = {group!r}: no boundary face of the solid lies in it")
    return out


def _check_jacobian(mesh: ComponentMesh, path: Path) -> None:
    """Refuse curved elements whose map folds (Jacobian <= 0 at a quadrature or node point)."""
    kind = mesh.element
    points = np.vstack([kind.stiffness_points[0], kind.mass_points[0], kind.nodes])
    smallest = min(float(jacobians(kind, mesh.nodes[mesh.elements[i:i + 20000]], points).min())
                   for i in range(0, mesh.n_elements, 20000))
    if smallest <= 0:
        raise ImportedMeshError(f"{path}: curved elements fold (smallest Jacobian {smallest:.3g} m^3): their "
                                "higher-order nodes are too far from their straight places")


def write_component_mesh(mesh: ComponentMesh, path: str | Path, units: str = "m") -> Path:
    """``mesh`` as a file meshio writes (format by extension), in ``units``: its solid elements
    and, as face cells (triangle6, quad, quad8, quad9), its surface groups; its groups as node sets (every format that keeps
    them: Abaqus ``*NSET``) and element sets (``*ELSET``), and as integer tags where the format
    keeps only those (Nastran property IDs, gmsh physical groups with their names: volume groups
    1.., surface groups after them, in the order of ``regions`` then ``surfaces``). Nastran's
    fields keep 11 significant digits of a coordinate (relative 5e-12). Written atomically.
    Returns the path."""
    import meshio

    path = Path(path)
    kind = mesh.element
    suffix = path.suffix.lower()
    if kind.name == "hexahedron27" and suffix in (".inp", ".bdf", ".nas"):
        raise ImportedMeshError(f"{path}: meshio writes no 27-node hexahedra in Abaqus or Nastran files; "
                                "write .msh or .vtu (or hexahedron20)")
    tri = [mesh.surfaces[k] for k in mesh.surfaces]
    cells = [(kind.name, vtk_order(mesh.elements))] + ([(kind.face, np.vstack(tri))] if tri else [])
    tags = np.zeros(mesh.n_elements, dtype=np.int64)
    for i, members in enumerate(mesh.regions.values(), start=1):
        tags[members] = i
    start = len(mesh.regions) + 1
    face_tags = np.concatenate([np.full(t.shape[0], start + i) for i, t in enumerate(tri)]) if tri else None
    cell_sets = {k: [np.asarray(v), np.zeros(0, np.int64)] if tri else [np.asarray(v)]
                 for k, v in mesh.regions.items()}
    offset = 0
    for k, t in zip(mesh.surfaces, tri):
        cell_sets[k] = [np.zeros(0, np.int64), np.arange(offset, offset + t.shape[0])]
        offset += t.shape[0]
    point_sets = {**{k: np.unique(mesh.elements[v]) for k, v in mesh.regions.items()},
                  **{k: np.unique(v) for k, v in mesh.surfaces.items()}}
    points = mesh.nodes / UNITS[units]
    if suffix in (".bdf", ".nas"):  # Nastran's 16-character fields: 11 significant digits, one exponent digit
        points = np.array([[float(f"{v:.10e}") if abs(v) >= 1e-9 else 0.0 for v in row] for row in points])
    all_tags = [tags] + ([face_tags] if tri else [])
    out = meshio.Mesh(points, cells, cell_data={"nastran:ref": all_tags})
    fmt = None
    if suffix == ".inp":
        out.point_sets = {f"N_{k}": v for k, v in point_sets.items()}
        out.cell_sets = cell_sets
    elif suffix == ".msh":  # gmsh's format (meshio would take .msh for ANSYS'), groups as physical names
        fmt = "gmsh22"
        out.cell_data = {"gmsh:physical": all_tags, "gmsh:geometrical": all_tags}
        out.field_data = {k: np.array([i, 3]) for i, k in enumerate(mesh.regions, start=1)}
        out.field_data.update({k: np.array([start + i, 2]) for i, k in enumerate(mesh.surfaces)})
    with warnings.catch_warnings(), atomic_path(path) as tmp:
        warnings.simplefilter("ignore")
        meshio.write(str(tmp), out, file_format=fmt)
    return path

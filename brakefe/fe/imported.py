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

Elements: ``tetra10`` as they are (their mid-edge nodes matched to the edges by position, so any
of the formats' node orders is read right) and ``tetra`` (4 nodes), to which mid-edge nodes are
added on the straight edges, with a :class:`ImportWarning` that says what it costs: the geometry
stays the file's facets (their sag from the fitted friction cylinder is stated). Other solid
elements are refused, naming them.

Refused before any FE work (:class:`ImportedMeshError`, naming the file, the group and the
numbers): an unreadable file, no solid elements, a role without its group or with an empty one,
elements inverted (mixed orientation) or degenerate, curved elements whose Jacobian changes sign,
and units that make the component smaller than 1 cm or larger than 10 m.
"""

from __future__ import annotations

import functools
import hashlib
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from brakefe.atomic import atomic_path
from brakefe.fe.component_mesh import ComponentMesh, MeshError
from brakefe.params import UNITS, Case

__all__ = ["ImportedMeshError", "UNITS", "SOLID", "MeshSource", "mesh_source", "read_component_mesh", "read_cached",
           "write_component_mesh", "file_sha256", "boundary_faces"]

#: The solid element types read (meshio names).
SOLID = ("tetra10", "tetra")
#: Size bounds [m] of a component's largest extent (beyond them the units are wrong).
EXTENT = (0.01, 10.0)
#: The corner pairs of tetra10's mid-edge nodes 4..9 in gmsh's order (ComponentMesh's).
_EDGES = np.array([[0, 1], [1, 2], [0, 2], [0, 3], [2, 3], [1, 3]])
#: The four faces of a tetra10 as triangle6 (corners, then the mid-edge nodes ab, bc, ca).
_FACES = np.array([[0, 1, 2, 4, 5, 6], [0, 1, 3, 4, 9, 7], [0, 2, 3, 6, 8, 7], [1, 2, 3, 5, 8, 9]])
#: Integer cell data that tag cells (Nastran property, gmsh physical group, medit reference).
_TAGS = ("nastran:ref", "gmsh:physical", "medit:ref", "cell_tags", "CellEntityIds")


class ImportedMeshError(MeshError, ValueError):
    """A mesh file that cannot be used; the message names the file, the group and the numbers."""


@dataclass(frozen=True)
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
    """

    path: Path
    units: str
    volumes: dict | None
    surfaces: dict


def mesh_source(case: Case, name: str, key: str = "mesh") -> MeshSource | None:
    """Where component ``name``'s file is (its case section's ``key``: ``mesh`` or ``cad``), or
    None if it has none; its section's ``VOLUME_ROLES`` are its volume groups."""
    section = getattr(case, name, None)
    if section is None or not getattr(section, key, ""):
        return None
    groups = section.groups.as_dict()
    volumes = {r: groups[r] for r in section.VOLUME_ROLES} or None  # None: one volume, the component
    surfaces = {r: g for r, g in groups.items() if r not in section.VOLUME_ROLES}
    return MeshSource(Path(getattr(section, key)), section.units, volumes, surfaces)


@functools.lru_cache(maxsize=8)
def _read_once(name: str, path: str, sha256: str, units: str, volumes: tuple | None, surfaces: tuple) -> ComponentMesh:
    return read_component_mesh(name, MeshSource(Path(path), units, None if volumes is None else dict(volumes),
                                                dict(surfaces)))


def read_cached(name: str, source: MeshSource) -> ComponentMesh:
    """:func:`read_component_mesh`, once per process and file content (its sha256)."""
    return _read_once(name, str(source.path), file_sha256(source.path), source.units,
                 None if source.volumes is None else tuple(sorted(source.volumes.items())),
                 tuple(sorted(source.surfaces.items())))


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

    if not path.is_file():
        raise ImportedMeshError(f"{path}: no such mesh file")
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return meshio.read(str(path))
    except Exception as exc:  # noqa: BLE001 -- meshio raises many kinds; the user needs the file and why
        raise ImportedMeshError(f"{path}: not a mesh meshio can read ({type(exc).__name__}: {exc})") from None


def _mid_nodes(points: np.ndarray, tets: np.ndarray, path: Path) -> np.ndarray:
    """tetra10 connectivity in gmsh's order, each mid-edge node matched to the edge whose
    midpoint it is nearest (the formats order them differently)."""
    corners = points[tets[:, :4]]
    mids = points[tets[:, 4:]]
    centres = 0.5 * (corners[:, _EDGES[:, 0]] + corners[:, _EDGES[:, 1]])  # (n, 6, 3)
    d = np.linalg.norm(mids[:, :, None, :] - centres[:, None, :, :], axis=3)  # mid node i vs edge j
    owner = np.argmin(d, axis=1)  # for edge j, the mid node nearest its midpoint
    if np.any(np.sort(owner, axis=1) != np.arange(6)):
        bad = int(np.flatnonzero(np.any(np.sort(owner, axis=1) != np.arange(6), axis=1))[0])
        raise ImportedMeshError(f"{path}: element {bad}: its mid-edge nodes do not lie near its edges' midpoints "
                                "(not a tetra10 this reader understands)")
    length = np.linalg.norm(corners[:, _EDGES[:, 0]] - corners[:, _EDGES[:, 1]], axis=2)
    far = np.take_along_axis(d, owner[:, None, :], axis=1)[:, 0, :] / length
    if far.max() > 0.25:
        raise ImportedMeshError(f"{path}: element {int(np.argmax(far.max(axis=1)))}: a mid-edge node lies "
                                f"{far.max():.2f} edge lengths from its edge's midpoint (at most 0.25 allowed)")
    return np.hstack([tets[:, :4], np.take_along_axis(tets[:, 4:], owner, axis=1)])


def _quadratic(points: np.ndarray, tets: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """tetra4 -> tetra10 with mid-edge nodes on the straight edges (shared between elements)."""
    pairs = np.sort(tets[:, _EDGES].reshape(-1, 2), axis=1)
    unique, inverse = np.unique(pairs, axis=0, return_inverse=True)
    mids = 0.5 * (points[unique[:, 0]] + points[unique[:, 1]])
    ids = points.shape[0] + inverse.reshape(-1, 6)
    return np.vstack([points, mids]), np.hstack([tets, ids])


def _volumes(points: np.ndarray, corners: np.ndarray, path: Path) -> np.ndarray:
    """Six times each element's signed corner volume; degenerate elements are refused."""
    c = points[corners]
    det = np.einsum("ij,ij->i", np.cross(c[:, 1] - c[:, 0], c[:, 2] - c[:, 0]), c[:, 3] - c[:, 0])
    scale = np.max(np.linalg.norm(c[:, _EDGES[:, 0]] - c[:, _EDGES[:, 1]], axis=2), axis=1) ** 3
    flat = np.abs(det) < 1e-9 * scale
    if np.any(flat):
        raise ImportedMeshError(f"{path}: {int(flat.sum())} degenerate element(s) (volume below 1e-9 of the "
                                f"cube of their longest edge), e.g. element {int(np.flatnonzero(flat)[0])}")
    return det


def _oriented(points: np.ndarray, tets: np.ndarray, path: Path) -> np.ndarray:
    """The elements with positive volume: all as given, or all reversed (a file whose
    convention is the other one); mixed signs are refused."""
    negative = _volumes(points, tets[:, :4], path) < 0
    if negative.any() and not negative.all():
        raise ImportedMeshError(f"{path}: {int(negative.sum())} of {tets.shape[0]} elements are inverted "
                                f"(negative volume, the rest positive), e.g. element {int(np.flatnonzero(negative)[0])}")
    if negative.all():  # swap corners 1 and 2: edges (0,1)<->(0,2), (2,3)<->(1,3), (1,2) stays
        tets = tets[:, [0, 2, 1, 3, 6, 5, 4, 7, 9, 8]]
    return tets


def boundary_faces(elements: np.ndarray) -> np.ndarray:
    """The faces of tetra10 ``elements`` (gmsh order) that belong to one element only, as
    triangle6 (n, 6)."""
    faces = elements[:, _FACES].reshape(-1, 6)
    key = np.sort(faces[:, :3], axis=1)
    _, first, count = np.unique(key, axis=0, return_index=True, return_counts=True)
    return faces[np.sort(first[count == 1])]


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
    kinds = {b.type for b in mesh.cells}
    solid = [i for i, b in enumerate(mesh.cells) if b.type in SOLID]
    if not solid:
        raise ImportedMeshError(f"{path}: no tetrahedra (element types {sorted(kinds)}; read: {', '.join(SOLID)})")
    other = sorted(k for k in kinds if k not in SOLID and k not in ("triangle", "triangle6", "line", "line3", "vertex",
                                                                     "quad", "quad8", "quad9"))
    if other:
        raise ImportedMeshError(f"{path}: element types {other} are not read (solid elements read: "
                                f"{', '.join(SOLID)}); mesh the component with tetrahedra")
    points = np.asarray(mesh.points, dtype=float)[:, :3] * UNITS[source.units]
    extent = float(np.max(points.max(axis=0) - points.min(axis=0)))
    if not EXTENT[0] <= extent <= EXTENT[1]:
        raise ImportedMeshError(f"{path}: units = {source.units!r} make the {name} {extent:.4g} m across; a brake "
                                f"component is {EXTENT[0]:g}-{EXTENT[1]:g} m: are the units right?")
    linear = [i for i in solid if mesh.cells[i].type == "tetra"]
    if linear and len(linear) != len(solid):
        raise ImportedMeshError(f"{path}: mixes tetra and tetra10 elements; give one order")
    blocks = [np.asarray(mesh.cells[i].data, dtype=np.int64) for i in solid]
    tets = np.vstack(blocks)
    _volumes(points, tets[:, :4], path)  # degenerate corners first: their mid nodes cannot be matched
    if linear:
        points, tets = _quadratic(points, tets)
    else:
        tets = _mid_nodes(points, tets, path)
    tets = _oriented(points, tets, path)
    offsets = np.cumsum([0] + [b.shape[0] for b in blocks])
    regions = _volume_groups(mesh, source, name, tets, offsets, solid, path)
    faces = boundary_faces(tets)
    surfaces = {role: _surface_group(mesh, group, faces, points, path, role)
                for role, group in source.surfaces.items()}
    used = np.unique(tets)
    if used.size < points.shape[0]:  # nodes no element uses (e.g. of a dropped surface mesh)
        renumber = np.full(points.shape[0], -1, dtype=np.int64)
        renumber[used] = np.arange(used.size)
        points, tets = points[used], renumber[tets]
        surfaces = {k: renumber[v] for k, v in surfaces.items()}
    out = ComponentMesh(name, points, tets, regions, surfaces)
    _check_jacobian(out, path)
    if linear:
        warnings.warn(f"{path}: first-order tetrahedra: brakefe's elements are quadratic; mid-edge nodes were "
                      "added on the straight edges, so curved surfaces keep the file's facets (their sag is "
                      "stated with the fitted friction surface). A tetra10 mesh of the CAD is more accurate.",
                      ImportWarning, stacklevel=2)
    return out


def _volume_groups(mesh, source: MeshSource, name: str, tets: np.ndarray, offsets: np.ndarray, solid: list[int],
                   path: Path) -> dict:
    if source.volumes is None:
        return {name: np.arange(tets.shape[0])}
    regions = {}
    for role, group in source.volumes.items():
        if group in mesh.point_sets:
            members = np.zeros(mesh.points.shape[0], dtype=bool)
            members[np.asarray(mesh.point_sets[group], dtype=np.int64)] = True
            idx = np.flatnonzero(members[tets[:, :4]].all(axis=1))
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
    covered = np.zeros(tets.shape[0], dtype=bool)
    for v in regions.values():
        covered[v] = True
    if not covered.all():
        raise ImportedMeshError(f"{path}: {int((~covered).sum())} of {tets.shape[0]} elements in none of the groups "
                                f"{', '.join(f'{r} = {g!r}' for r, g in source.volumes.items())}")
    return regions


def _surface_group(mesh, group: str, faces: np.ndarray, points: np.ndarray, path: Path, role: str) -> np.ndarray:
    if group in mesh.point_sets:
        members = np.zeros(points.shape[0], dtype=bool)
        members[np.asarray(mesh.point_sets[group], dtype=np.int64)] = True
        out = faces[members[faces].all(axis=1)]
    else:
        kinds = ("triangle6", "triangle")
        cells = _cell_members(mesh, group, kinds)
        if cells is None:
            raise ImportedMeshError(f"{path}: groups.{role} = {group!r}: no such node set, surface set or tag "
                                    f"(the file has: {_names(mesh)})")
        tri = [np.asarray(b.data, dtype=np.int64)[c] for b, c in
               zip([b for b in mesh.cells if b.type in kinds], cells)]
        tri = [t[:, :3] for t in tri if t.size]
        if not tri:
            out = np.zeros((0, 6), np.int64)
        else:  # the boundary faces with these corners (their mid nodes: the solid's, whatever the file's)
            wanted = {tuple(r) for r in np.sort(np.vstack(tri), axis=1)}
            keys = np.sort(faces[:, :3], axis=1)
            out = faces[np.array([tuple(k) in wanted for k in keys], dtype=bool)]
            if out.shape[0] < len(wanted):
                raise ImportedMeshError(f"{path}: groups.{role} = {group!r}: {len(wanted) - out.shape[0]} of its "
                                        f"{len(wanted)} faces are not on the solid's boundary")
    if out.shape[0] == 0:
        raise ImportedMeshError(f"{path}: groups.{role} = {group!r}: no boundary face of the solid lies in it")
    return out


def _check_jacobian(mesh: ComponentMesh, path: Path) -> None:
    """Refuse curved elements whose map folds (Jacobian <= 0 at a quadrature or node point)."""
    from brakefe.fe.measure import min_jacobian
    from brakefe.fe.skfem_adapter import to_skfem

    try:
        smallest = min_jacobian(to_skfem(ComponentMesh(mesh.name, mesh.nodes, mesh.elements)))
    except MeshError as exc:
        raise ImportedMeshError(f"{path}: {exc}") from None
    if smallest <= 0:
        raise ImportedMeshError(f"{path}: curved elements fold (smallest Jacobian {smallest:.3g} m^3): their "
                                "mid-edge nodes are too far from the straight edges")


def write_component_mesh(mesh: ComponentMesh, path: str | Path, units: str = "m") -> Path:
    """``mesh`` as a file meshio writes (format by extension), in ``units``: its tetra10 and,
    as triangle6 cells, its surface groups; its groups as node sets (every format that keeps
    them: Abaqus ``*NSET``) and element sets (``*ELSET``), and as integer tags where the format
    keeps only those (Nastran property IDs, gmsh physical groups with their names: volume groups
    1.., surface groups after them, in the order of ``regions`` then ``surfaces``). Nastran's
    fields keep 11 significant digits of a coordinate (relative 5e-12). Written atomically.
    Returns the path."""
    import meshio

    path = Path(path)
    vtk = mesh.elements[:, [0, 1, 2, 3, 4, 5, 6, 7, 9, 8]]  # meshio's (VTK's) tetra10 order
    tri = [mesh.surfaces[k] for k in mesh.surfaces]
    cells = [("tetra10", vtk)] + ([("triangle6", np.vstack(tri))] if tri else [])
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
    suffix = path.suffix.lower()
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

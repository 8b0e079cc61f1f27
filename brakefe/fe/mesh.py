"""Second-order tetrahedral meshes of the drum and the shoe: the only module that talks to gmsh.

Frames
------
* Drum: axis z; the ring occupies ``0 <= z <= w_d``, the cap ``-h_c <= z <= 0``.
* Shoe (with lining): its own frame, centred on the +x axis (theta = 0) with its mid-plane at
  ``z = 0``. :mod:`brakefe.rom` places each shoe rigidly (rotation about z, axial shift), so the
  shoe's modes never depend on where the shoe sits.

Physical groups
---------------
* drum: volume ``drum``; surfaces ``clamp`` (bolt-hole walls), ``friction_surface``
  (ring inner surface ``r = r_d``).
* shoe: volumes ``steel`` (table + rib) and ``lining``; surface ``friction_surface`` (lining outer
  surface ``r = r_d``).

Elements are gmsh ``tetra10`` with the mid-edge nodes placed on the CAD geometry (curved
boundaries); connectivity is stored in gmsh's node order.
"""

from __future__ import annotations

import contextlib
import math
import multiprocessing
import os
import signal
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Iterator, Mapping

import numpy as np

from brakefe.errors import BrakefeError
from brakefe.io import atomic_path
from brakefe.params import Case, DrumGeometry, LiningGeometry, ShoeGeometry

if TYPE_CHECKING:
    import skfem

__all__ = [
    "ComponentMesh",
    "MeshError",
    "gmsh_session",
    "build_drum_mesh",
    "build_shoe_mesh",
    "build_ring_mesh",
    "build_box_mesh",
    "mesh_component",
    "write_mesh",
    "read_msh",
    "to_skfem",
]

#: Components that have a mesh of their own.

#: gmsh element type codes.
_TETRA10, _TRIANGLE6 = 11, 9
#: gmsh tetra10 -> scikit-fem ElementTetP2 node order (mid-edge nodes 8 and 9 swapped).
_GMSH_TO_SKFEM_TET10 = np.array([0, 1, 2, 3, 4, 5, 6, 7, 9, 8])


class MeshError(BrakefeError, RuntimeError):
    """Meshing failed or produced an unusable mesh."""


def _frozen(array: np.ndarray, dtype: type) -> np.ndarray:
    out = np.ascontiguousarray(array, dtype=dtype)
    out.flags.writeable = False
    return out


@dataclass(frozen=True, eq=False)
class ComponentMesh:
    """A tagged second-order tetrahedral mesh of one component.

    Attributes
    ----------
    name
        Component name (``"drum"`` or ``"shoe"``).
    nodes
        Node coordinates, shape (n_nodes, 3) [m].
    elements
        tetra10 connectivity in gmsh node order, shape (n_elements, 10).
    regions
        Volume physical group name -> indices into ``elements``.
    surfaces
        Surface physical group name -> triangle6 connectivity, shape (n_faces, 6).
    """

    name: str
    nodes: np.ndarray
    elements: np.ndarray
    regions: Mapping[str, np.ndarray] = field(default_factory=dict)
    surfaces: Mapping[str, np.ndarray] = field(default_factory=dict)

    def __post_init__(self) -> None:
        object.__setattr__(self, "nodes", _frozen(self.nodes, np.float64))
        object.__setattr__(self, "elements", _frozen(self.elements, np.int64))
        object.__setattr__(
            self, "regions", {k: _frozen(v, np.int64) for k, v in self.regions.items()}
        )
        object.__setattr__(
            self, "surfaces", {k: _frozen(v, np.int64) for k, v in self.surfaces.items()}
        )
        if self.nodes.ndim != 2 or self.nodes.shape[1] != 3:
            raise MeshError(f"{self.name}: nodes must have shape (n, 3), got {self.nodes.shape}")
        if self.elements.ndim != 2 or self.elements.shape[1] != 10:
            raise MeshError(f"{self.name}: elements must be tetra10, got {self.elements.shape}")

    @property
    def n_nodes(self) -> int:
        """Number of nodes."""
        return int(self.nodes.shape[0])

    @property
    def n_elements(self) -> int:
        """Number of tetra10 elements."""
        return int(self.elements.shape[0])

    def region_ids(self) -> np.ndarray:
        """1-based index of each element's volume group (in ``regions`` order), (n_elements,)."""
        ids = np.zeros(self.n_elements, dtype=np.int32)
        for i, members in enumerate(self.regions.values(), start=1):
            ids[members] = i
        return ids

    def free_dofs(self, clamp: str | None) -> np.ndarray:
        """DOFs (3 * node + component) not fixed by clamping the surface group ``clamp``
        in all directions; all DOFs when ``clamp`` is None."""
        free = np.ones(3 * self.n_nodes, dtype=bool)
        if clamp is not None:
            if clamp not in self.surfaces:
                raise MeshError(f"{self.name}: no surface group {clamp!r} to clamp")
            fixed = np.unique(self.surfaces[clamp])
            free[(3 * fixed[:, None] + np.arange(3)).ravel()] = False
        return np.flatnonzero(free)


# --------------------------------------------------------------------------------------------
# gmsh


@contextlib.contextmanager
def gmsh_session(name: str = "brakefe") -> Iterator[object]:
    """Initialise gmsh headless and quiet for the duration of the block, then finalise it.

    Yields the ``gmsh`` module. Meshing is single-threaded so that it is reproducible.
    """
    import gmsh

    if gmsh.isInitialized():
        raise MeshError("gmsh is already initialised: gmsh sessions cannot be nested")
    gmsh.initialize(readConfigFiles=False, interruptible=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.option.setNumber("General.NumThreads", 1)
        gmsh.model.add(name)
        yield gmsh
    finally:
        gmsh.finalize()


def _set_mesh_options(gmsh: object, size: float) -> None:
    opt = gmsh.option  # type: ignore[attr-defined]
    opt.setNumber("Mesh.MeshSizeMax", size)
    opt.setNumber("Mesh.MeshSizeMin", 0.0)
    opt.setNumber("Mesh.MeshSizeFromPoints", 0)  # OCC points carry sizes of their own
    opt.setNumber("Mesh.MeshSizeFromCurvature", 12)  # elements per 2*pi of curvature
    opt.setNumber("Mesh.MeshSizeExtendFromBoundary", 1)
    opt.setNumber("Mesh.Algorithm", 6)  # Frontal-Delaunay surfaces
    opt.setNumber("Mesh.Algorithm3D", 1)  # Delaunay volumes
    opt.setNumber("Mesh.ElementOrder", 2)
    opt.setNumber("Mesh.SecondOrderLinear", 0)  # mid-edge nodes on the CAD surfaces
    opt.setNumber("Mesh.HighOrderOptimize", 0)
    opt.setNumber("Mesh.Optimize", 1)


def _surface_points(gmsh: object, tag: int, n: int = 4) -> np.ndarray:
    """Points on surface ``tag`` at an n x n grid of interior parameter values, shape (n*n, 3)."""
    model = gmsh.model  # type: ignore[attr-defined]
    lo, hi = model.getParametrizationBounds(2, tag)
    s = (np.arange(n) + 0.5) / n
    u, v = np.meshgrid(lo[0] + s * (hi[0] - lo[0]), lo[1] + s * (hi[1] - lo[1]))
    uv = np.column_stack([u.ravel(), v.ravel()]).ravel()
    return np.asarray(model.getValue(2, tag, uv)).reshape(-1, 3)


def _on_cylinder(
    points: np.ndarray, centre: tuple[float, float], radius: float, z_range: tuple[float, float]
) -> bool:
    """Whether all ``points`` lie on the z-parallel cylinder of ``radius`` about ``centre``."""
    tol = 1e-6 * max(radius, 1e-3)
    r = np.hypot(points[:, 0] - centre[0], points[:, 1] - centre[1])
    z = points[:, 2]
    return bool(
        np.all(np.abs(r - radius) < tol)
        and np.all(z > z_range[0] - tol)
        and np.all(z < z_range[1] + tol)
    )


def _surfaces_where(gmsh: object, predicate: object) -> list[int]:
    model = gmsh.model  # type: ignore[attr-defined]
    return [tag for _, tag in model.getEntities(2) if predicate(_surface_points(gmsh, tag))]


def _extract(gmsh: object, name: str) -> ComponentMesh:
    """Read the generated mesh of the current model, keeping only physical groups."""
    model = gmsh.model  # type: ignore[attr-defined]
    tags, coords, _ = model.mesh.getNodes()
    order = np.argsort(tags)
    tags, coords = tags[order], coords.reshape(-1, 3)[order]
    index = np.full(int(tags.max()) + 1, -1, dtype=np.int64)
    index[tags] = np.arange(tags.size)

    def connectivity(dim: int, ent: int, etype: int, nper: int) -> np.ndarray:
        ent_types, _, ent_nodes = model.mesh.getElements(dim, ent)
        blocks = [
            np.asarray(nodes, dtype=np.int64).reshape(-1, nper)
            for t, nodes in zip(ent_types, ent_nodes)
            if t == etype
        ]
        if len(blocks) != len(ent_types):
            raise MeshError(f"{name}: unexpected element types {list(ent_types)} in entity {ent}")
        return index[np.vstack(blocks)] if blocks else np.empty((0, nper), dtype=np.int64)

    elements, regions, surfaces = [], {}, {}
    count = 0
    for dim, ptag in model.getPhysicalGroups(3):
        group = model.getPhysicalName(dim, ptag)
        conn = np.vstack([connectivity(3, e, _TETRA10, 10) for e in model.getEntitiesForPhysicalGroup(dim, ptag)])
        elements.append(conn)
        regions[group] = np.arange(count, count + len(conn))
        count += len(conn)
    for dim, ptag in model.getPhysicalGroups(2):
        group = model.getPhysicalName(dim, ptag)
        surfaces[group] = np.vstack(
            [connectivity(2, e, _TRIANGLE6, 6) for e in model.getEntitiesForPhysicalGroup(dim, ptag)]
        )
    conn = np.vstack(elements)
    used = np.unique(conn)
    if used.size != tags.size:
        # drop nodes that belong to no volume element (none expected for a solid mesh)
        remap = np.full(tags.size, -1, dtype=np.int64)
        remap[used] = np.arange(used.size)
        conn = remap[conn]
        surfaces = {k: remap[v] for k, v in surfaces.items()}
        coords = coords[used]
    mesh = ComponentMesh(name, coords, conn, regions, surfaces)
    for group, faces in mesh.surfaces.items():
        if faces.size == 0 or np.any(faces < 0):
            raise MeshError(f"{name}: physical surface {group!r} is empty or off the volume mesh")
    return mesh


def _add_physical(gmsh: object, dim: int, tags: list[int], name: str, component: str) -> None:
    if not tags:
        raise MeshError(f"{component}: no geometric entity found for physical group {name!r}")
    gmsh.model.addPhysicalGroup(dim, tags, name=name)  # type: ignore[attr-defined]


def build_drum_mesh(drum: DrumGeometry, size: float) -> ComponentMesh:
    """Mesh the drum (ring + cap with bolt holes) with tetra10 elements of target size ``size`` [m].

    With an even number of bolt holes the drum is symmetric under a half turn about its axis,
    and so is its mesh: one half is meshed (with periodic cut faces) and turned by 180 degrees.
    The two shoes (one the half-turn image of the other) then see identical meshes, so the
    coupled modes fall exactly into the paper's in-phase / anti-phase classes.

    Parameters
    ----------
    drum
        Drum geometry.
    size
        Target element edge length [m].

    Returns
    -------
    ComponentMesh
        With volume ``drum`` and surfaces ``clamp`` and ``friction_surface``.
    """
    symmetric = drum.bolt_hole_count % 2 == 0
    with gmsh_session("drum") as gmsh:
        occ = gmsh.model.occ
        rd, wd, hc = drum.inner_radius, drum.ring_width, drum.cap_thickness
        ring = occ.cut(
            [(3, occ.addCylinder(0, 0, 0, 0, 0, wd, drum.outer_radius))],
            [(3, occ.addCylinder(0, 0, 0, 0, 0, wd, rd))],
        )[0]
        holes = [(3, occ.addCylinder(0, 0, -hc, 0, 0, hc, drum.cap_inner_radius))]
        centres = _bolt_hole_centres(drum)
        for cx, cy in centres:
            holes.append((3, occ.addCylinder(cx, cy, -hc, 0, 0, hc, drum.bolt_hole_diameter / 2)))
        cap = occ.cut([(3, occ.addCylinder(0, 0, -hc, 0, 0, hc, drum.cap_outer_radius))], holes)[0]
        body, _ = occ.fuse(ring, cap)
        if len(body) != 1:
            raise MeshError(f"drum: ring and cap did not fuse into one solid ({len(body)} solids)")
        if symmetric:
            # keep theta in [cut, cut + pi], the cut midway between two bolt holes
            cut = math.radians(drum.bolt_hole_phase_deg) + math.pi / drum.bolt_hole_count
            big = 2 * drum.outer_radius
            half = occ.addBox(-big, 0, -hc - 1, 2 * big, big, wd + hc + 2)
            occ.rotate([(3, half)], 0, 0, 0, 0, 0, 1, cut)
            body, _ = occ.intersect(body, [(3, half)])
        occ.synchronize()
        radius = drum.bolt_hole_diameter / 2
        clamp = _surfaces_where(
            gmsh, lambda p: any(_on_cylinder(p, c, radius, (-hc, 0.0)) for c in centres)
        )
        friction = _surfaces_where(gmsh, lambda p: _on_cylinder(p, (0.0, 0.0), rd, (0.0, wd)))
        _add_physical(gmsh, 3, [body[0][1]], "drum", "drum")
        _add_physical(gmsh, 2, clamp, "clamp", "drum")
        _add_physical(gmsh, 2, friction, "friction_surface", "drum")
        _set_mesh_options(gmsh, size)
        if symmetric:
            _periodic_cut_faces(gmsh, cut)
        gmsh.model.mesh.generate(3)
        mesh = _extract(gmsh, "drum")
    return _half_turn_copy(mesh) if symmetric else mesh


def _periodic_cut_faces(gmsh: object, cut: float) -> None:
    """Make the mesh of the cut faces at cut + pi the half-turn image of those at cut."""
    model = gmsh.model  # type: ignore[attr-defined]
    normal = np.array([-math.sin(cut), math.cos(cut)])
    sources, targets = [], []
    for _, tag in model.getEntities(2):
        p = _surface_points(gmsh, tag)
        if np.all(np.abs(p[:, :2] @ normal) < 1e-9):  # in the cut plane
            side = p[:, :2] @ np.array([math.cos(cut), math.sin(cut)])
            (sources if side.mean() > 0 else targets).append(tag)
    if not sources or len(sources) != len(targets):
        raise MeshError(f"drum: cut faces not paired ({len(sources)} vs {len(targets)})")
    half_turn = [-1, 0, 0, 0, 0, -1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]
    model.mesh.setPeriodic(2, targets, sources, half_turn)


def _half_turn_copy(half: ComponentMesh) -> ComponentMesh:
    """Join ``half`` and its image turned by 180 degrees about z, merging the shared nodes."""
    from scipy.spatial import cKDTree

    turned = half.nodes * np.array([-1.0, -1.0, 1.0])
    scale = float(np.abs(half.nodes).max())
    dist, match = cKDTree(half.nodes).query(turned, distance_upper_bound=1e-9 * scale)
    shared = np.isfinite(dist)
    new = np.flatnonzero(~shared)
    index = np.empty(half.n_nodes, dtype=np.int64)
    index[shared] = match[shared]
    index[new] = half.n_nodes + np.arange(new.size)
    # the shared nodes are exactly the cut-face nodes: all on the cut plane through the axis
    nodes = np.vstack([half.nodes, turned[new]])
    elements = np.vstack([half.elements, index[half.elements]])
    regions = {k: np.concatenate([v, v + half.n_elements]) for k, v in half.regions.items()}
    surfaces = {k: np.vstack([v, index[v]]) for k, v in half.surfaces.items()}
    whole = ComponentMesh(half.name, nodes, elements, regions, surfaces)
    # conformity: the cut faces of the two halves must pair up, i.e. the joined boundary is
    # twice the half's boundary without its cut faces
    def boundary_faces(conn: np.ndarray) -> np.ndarray:
        faces = np.sort(conn[:, [[0, 1, 2], [0, 1, 3], [0, 2, 3], [1, 2, 3]]].reshape(-1, 3), axis=1)
        uniq, counts = np.unique(faces, axis=0, return_counts=True)
        return uniq[counts == 1]

    half_faces = boundary_faces(half.elements)
    cut_faces = np.all(shared[half_faces], axis=1).sum()
    if len(boundary_faces(whole.elements)) != 2 * (len(half_faces) - cut_faces):
        raise MeshError("drum: the two halves do not join conformingly")
    return whole


def _bolt_hole_centres(drum: DrumGeometry) -> list[tuple[float, float]]:
    phase = math.radians(drum.bolt_hole_phase_deg)
    n = drum.bolt_hole_count
    return [
        (
            drum.bolt_hole_pitch_radius * math.cos(phase + 2 * math.pi * i / n),
            drum.bolt_hole_pitch_radius * math.sin(phase + 2 * math.pi * i / n),
        )
        for i in range(n)
    ]


def _sector(occ: object, r0: float, r1: float, z0: float, width: float, arc_deg: float) -> list:
    """Annular sector r0..r1, z0..z0+width, centred on +x, as OCC volume dim-tags."""
    arc = math.radians(arc_deg)
    add = occ.addCylinder  # type: ignore[attr-defined]
    body = occ.cut(  # type: ignore[attr-defined]
        [(3, add(0, 0, z0, 0, 0, width, r1, angle=arc))],
        [(3, add(0, 0, z0, 0, 0, width, r0, angle=arc))],
    )[0]
    occ.rotate(body, 0, 0, 0, 0, 0, 1, -arc / 2)  # type: ignore[attr-defined]
    return body


def build_shoe_mesh(shoe: ShoeGeometry, lining: LiningGeometry, size: float) -> ComponentMesh:
    """Mesh the shoe (T-section table + rib) and its lining as one conforming tetra10 mesh.

    Parameters
    ----------
    shoe, lining
        Shoe and lining geometry; the lining sits on the table's outer face.
    size
        Target element edge length [m].

    Returns
    -------
    ComponentMesh
        In the shoe frame (centred on +x, mid-plane z = 0), with volumes ``steel`` and ``lining``
        and surface ``friction_surface`` (lining outer face).
    """
    with gmsh_session("shoe") as gmsh:
        occ = gmsh.model.occ
        r_table = shoe.table_outer_radius
        r_rib = r_table - shoe.table_thickness
        table = _sector(
            occ, r_rib, r_table, -shoe.table_width / 2, shoe.table_width, shoe.arc_deg
        )
        rib = _sector(
            occ, shoe.rib_inner_radius, r_rib, -shoe.rib_width / 2, shoe.rib_width, shoe.arc_deg
        )
        pad = _sector(
            occ, r_table, r_table + lining.thickness, -lining.width / 2, lining.width,
            lining.arc_deg,
        )
        _, parts = occ.fragment(table + rib + pad, [])
        occ.synchronize()
        steel = [tag for _, tag in parts[0] + parts[1]]
        lining_volumes = [tag for _, tag in parts[2]]
        r_out = r_table + lining.thickness
        friction = _surfaces_where(
            gmsh,
            lambda p: _on_cylinder(p, (0.0, 0.0), r_out, (-lining.width / 2, lining.width / 2)),
        )
        _add_physical(gmsh, 3, steel, "steel", "shoe")
        _add_physical(gmsh, 3, lining_volumes, "lining", "shoe")
        _add_physical(gmsh, 2, friction, "friction_surface", "shoe")
        _set_mesh_options(gmsh, size)
        gmsh.model.mesh.generate(3)
        return _extract(gmsh, "shoe")


def build_ring_mesh(inner_radius: float, outer_radius: float, width: float, size: float) -> ComponentMesh:
    """A free annular ring about the z axis, ``0 <= z <= width`` (validation against ring theory).

    Volume group ``ring``; surface group ``inner`` (the bore).
    """
    with gmsh_session("ring") as gmsh:
        occ = gmsh.model.occ
        body = occ.cut(
            [(3, occ.addCylinder(0, 0, 0, 0, 0, width, outer_radius))],
            [(3, occ.addCylinder(0, 0, 0, 0, 0, width, inner_radius))],
        )[0]
        occ.synchronize()
        inner = _surfaces_where(
            gmsh, lambda p: _on_cylinder(p, (0.0, 0.0), inner_radius, (0.0, width))
        )
        _add_physical(gmsh, 3, [body[0][1]], "ring", "ring")
        _add_physical(gmsh, 2, inner, "inner", "ring")
        _set_mesh_options(gmsh, size)
        gmsh.model.mesh.generate(3)
        return _extract(gmsh, "ring")


def build_box_mesh(lengths: tuple[float, float, float], size: float) -> ComponentMesh:
    """A box ``[0, lx] x [0, ly] x [0, lz]`` (validation against beam and wave solutions).

    Volume group ``box``; surface groups ``x0``, ``x1``, ``y0``, ``y1``, ``z0``, ``z1``.
    """
    with gmsh_session("box") as gmsh:
        occ = gmsh.model.occ
        tag = occ.addBox(0, 0, 0, *lengths)
        occ.synchronize()
        _add_physical(gmsh, 3, [tag], "box", "box")
        for axis, name in enumerate("xyz"):
            for end in (0, 1):
                level = end * lengths[axis]
                faces = _surfaces_where(
                    gmsh, lambda p, a=axis, v=level: bool(np.all(np.abs(p[:, a] - v) < 1e-9))
                )
                _add_physical(gmsh, 2, faces, f"{name}{end}", "box")
        _set_mesh_options(gmsh, size)
        gmsh.model.mesh.generate(3)
        return _extract(gmsh, "box")


def mesh_component(case: Case, component: str) -> ComponentMesh:
    """Mesh ``component`` (``"drum"`` or ``"shoe"``) of ``case`` at the case's mesh size.

    gmsh runs in a child process: a call into gmsh cannot be interrupted from Python, so on
    Ctrl-C (KeyboardInterrupt) the child is killed at once and the interrupt goes on; gmsh's
    memory is returned when the child ends.
    """
    from brakefe.fe.components import check_mesh_sizes, component as describe

    described = describe(component)
    check_mesh_sizes(case)
    mesh = _in_child(described.build, case)
    # unpickled arrays are writeable again: rebuild to freeze them
    return ComponentMesh(mesh.name, mesh.nodes, mesh.elements, mesh.regions, mesh.surfaces)


def _child_main(conn, fn, args) -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the parent decides, and kills
    try:
        conn.send(("ok", fn(*args)))
    except Exception as exc:  # sent to the parent, raised there
        try:
            conn.send(("error", exc))
        except Exception:  # not picklable
            conn.send(("error", MeshError(f"{type(exc).__name__}: {exc}")))
    finally:
        conn.close()


def _in_child(fn, *args):
    """``fn(*args)`` in a forked child process (spawned where fork does not exist); the child
    is killed on KeyboardInterrupt in the parent."""
    method = "fork" if "fork" in multiprocessing.get_all_start_methods() else "spawn"
    ctx = multiprocessing.get_context(method)
    receive, send = ctx.Pipe(duplex=False)
    child = ctx.Process(target=_child_main, args=(send, fn, args), daemon=True)
    child.start()
    send.close()
    try:
        try:
            status, value = receive.recv()
        except EOFError:
            child.join()
            raise MeshError(f"meshing process ended without a result (exit code {child.exitcode}; "
                            "out of memory?)") from None
    except BaseException:
        child.kill()
        child.join()
        raise
    finally:
        receive.close()
    child.join()
    if status == "error":
        raise value
    return value


# --------------------------------------------------------------------------------------------
# files


def write_mesh(mesh: ComponentMesh, path: str | os.PathLike[str]) -> Path:
    """Write ``mesh`` atomically: ``.msh`` (gmsh 4.1 binary, physical groups kept) or ``.vtu``.

    Returns
    -------
    Path
        The written path.
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in (".msh", ".vtu"):
        raise ValueError(f"mesh file {str(path)!r}: extension must be .msh or .vtu")
    with atomic_path(path) as tmp:
        if suffix == ".msh":
            _write_msh(mesh, tmp)
        else:
            _write_vtu(mesh, tmp)
    return path


def _write_msh(mesh: ComponentMesh, path: Path) -> None:
    with gmsh_session(mesh.name) as gmsh:
        model = gmsh.model
        node_tags = np.arange(1, mesh.n_nodes + 1)
        vol_entities = []
        next_element = 1
        for dim, groups, etype in ((3, mesh.regions, _TETRA10), (2, mesh.surfaces, _TRIANGLE6)):
            for group, data in groups.items():
                conn = mesh.elements[data] if dim == 3 else data
                ent = model.addDiscreteEntity(dim)
                if dim == 3 and not vol_entities:
                    model.mesh.addNodes(dim, ent, node_tags, mesh.nodes.ravel())
                if dim == 3:
                    vol_entities.append(ent)
                etags = np.arange(next_element, next_element + len(conn))
                next_element += len(conn)
                model.mesh.addElementsByType(ent, etype, etags, (conn + 1).ravel())
                model.addPhysicalGroup(dim, [ent], name=group)
        gmsh.option.setNumber("Mesh.MshFileVersion", 4.1)
        gmsh.option.setNumber("Mesh.Binary", 1)  # exact coordinates on a round trip
        gmsh.option.setNumber("Mesh.SaveAll", 0)
        gmsh.write(str(path))


def _write_vtu(mesh: ComponentMesh, path: Path) -> None:
    import meshio

    meshio.Mesh(
        mesh.nodes,
        [("tetra10", mesh.elements)],
        cell_data={"region": [mesh.region_ids()]},
        field_data={name: np.array([i, 3]) for i, name in enumerate(mesh.regions, start=1)},
    ).write(str(path), file_format="vtu", binary=True, compression=None)  # see io.atomic_write_vtu


def read_msh(path: str | os.PathLike[str], name: str | None = None) -> ComponentMesh:
    """Read a gmsh ``.msh`` written by :func:`write_mesh` (or any tetra10 mesh with groups)."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"mesh file {str(path)!r} does not exist")
    with gmsh_session() as gmsh:
        gmsh.open(str(path))
        return _extract(gmsh, name or path.stem)


# --------------------------------------------------------------------------------------------
# scikit-fem


def to_skfem(mesh: ComponentMesh) -> "skfem.MeshTet2":
    """Convert to a scikit-fem ``MeshTet2`` with named subdomains and boundaries.

    Subdomains are the volume groups; boundaries are the surface groups, re-tagged as scikit-fem
    facet indices from their corner nodes (second-order gmsh imports otherwise lose them).
    """
    from skfem import MeshTet2

    t = mesh.elements[:, _GMSH_TO_SKFEM_TET10].T
    base = MeshTet2(mesh.nodes.T, t)
    # MeshTet2 renumbers the corner nodes (sorted unique); map gmsh node -> skfem vertex
    corners = np.unique(mesh.elements[:, :4])
    vertex = np.full(mesh.n_nodes, -1, dtype=np.int64)
    vertex[corners] = np.arange(corners.size)
    facets = np.sort(base.facets, axis=0)
    key = _facet_keys(facets.T, corners.size)
    order = np.argsort(key)
    boundaries = {}
    for group, faces in mesh.surfaces.items():
        tri = np.sort(vertex[faces[:, :3]], axis=1)
        if np.any(tri < 0):
            raise MeshError(f"{mesh.name}: surface {group!r} uses nodes that are no tet corners")
        wanted = _facet_keys(tri, corners.size)
        pos = np.searchsorted(key, wanted, sorter=order)
        pos = np.minimum(pos, key.size - 1)
        found = order[pos]
        if np.any(key[found] != wanted):
            raise MeshError(f"{mesh.name}: surface {group!r} has faces that are not mesh facets")
        boundaries[group] = np.sort(found).astype(np.int32)
    subdomains = {k: np.asarray(v, dtype=np.int32) for k, v in mesh.regions.items()}
    return base.with_boundaries(boundaries).with_subdomains(subdomains)


def _facet_keys(sorted_triples: np.ndarray, n: int) -> np.ndarray:
    """Unique int64 keys of sorted vertex triples (n < 2**21 vertices)."""
    if n >= 2**21:
        raise MeshError(f"{n} vertices: too many for facet keys")
    a = sorted_triples.astype(np.int64)
    return (a[:, 0] << 42) | (a[:, 1] << 21) | a[:, 2]

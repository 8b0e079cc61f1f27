"""gmsh: the session, mesh extraction into :class:`~brakefe.fe.mesh.ComponentMesh`, and mesh
files (``.msh`` gmsh 4.1 with physical groups, ``.vtu``). The only module that talks to gmsh."""

from __future__ import annotations

import contextlib
import math
import os
import signal
import threading
from pathlib import Path
from typing import Iterator

import numpy as np

from brakefe.fe.component_mesh import ComponentMesh, MeshError
from brakefe.fe.elements import vtk_order
from brakefe.atomic import atomic_path

__all__ = ["gmsh_session", "write_mesh", "read_msh"]

#: gmsh element type codes.
_TETRA10, _TRIANGLE6 = 11, 9


#: One gmsh session at a time in this process (gmsh's state is global).
_SESSION = threading.Lock()


@contextlib.contextmanager
def gmsh_session(name: str = "brakefe") -> Iterator[object]:
    """Initialise gmsh headless and quiet for the duration of the block, then finalise it.

    Yields the ``gmsh`` module. Meshing is single-threaded so that it is reproducible.
    ``gmsh.initialize`` resets SIGPIPE to its default action behind Python's back (the process is
    then killed, exit 141, by a write to a closed pipe -- a dead pool worker's, or ``| head``'s --
    instead of raising BrokenPipeError); Python's own handler is put back.

    gmsh is one global state per process: sessions of several threads (tasks of a Dask worker
    with ``--nthreads 2``, which mesh in-process) take turns.
    """
    import gmsh

    with _SESSION:
        if gmsh.isInitialized():
            raise MeshError("gmsh is already initialised: gmsh sessions cannot be nested")
        gmsh.initialize(readConfigFiles=False, interruptible=False)
        _restore_sigpipe()
        try:
            gmsh.option.setNumber("General.Terminal", 0)
            gmsh.option.setNumber("General.NumThreads", 1)
            gmsh.model.add(name)
            yield gmsh
        finally:
            gmsh.finalize()



def _restore_sigpipe() -> None:
    """Re-install Python's SIGPIPE handler at the OS level (where there is one to re-install)."""
    if hasattr(signal, "SIGPIPE") and threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGPIPE, signal.getsignal(signal.SIGPIPE))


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


def _prism_beyond_chord(occ: object, p1: np.ndarray, p2: np.ndarray, corner: np.ndarray, big: float,
                        origin: np.ndarray, axes: np.ndarray, sweep: np.ndarray) -> list:
    """The prism a chamfer from ``p1`` to ``p2`` cuts from a solid's ``corner`` (2-D coordinates
    [m] in the plane ``origin + a axes[0] + b axes[1]``): the quadrilateral beyond the chord on
    the corner's side, ``big`` [m] deep and widened by 1e-3 of the chord at both ends, swept along
    ``sweep`` [m], as OCC volume dim-tags."""
    u = (p2 - p1) / np.linalg.norm(p2 - p1)
    n = np.array([-u[1], u[0]])
    n = n if np.dot(corner - p1, n) > 0 else -n  # toward the corner the chamfer removes
    eps = 1e-3 * np.linalg.norm(p2 - p1)
    quad = [p1 - eps * u, p2 + eps * u, p2 + eps * u + big * n, p1 - eps * u + big * n]
    points = [occ.addPoint(*(origin + a * axes[0] + b * axes[1])) for a, b in quad]  # type: ignore[attr-defined]
    lines = [occ.addLine(points[i], points[(i + 1) % 4]) for i in range(4)]  # type: ignore[attr-defined]
    face = occ.addPlaneSurface([occ.addCurveLoop(lines)])  # type: ignore[attr-defined]
    return [d for d in occ.extrude([(2, face)], *sweep) if d[0] == 3]  # type: ignore[attr-defined]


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


def write_mesh(mesh: ComponentMesh, path: str | os.PathLike[str]) -> Path:
    """Write ``mesh`` atomically: ``.msh`` (gmsh 4.1 binary, physical groups kept; hexahedral
    meshes gmsh 2.2 through meshio) or ``.vtu``.

    Returns
    -------
    Path
        The written path.
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in (".msh", ".vtu"):
        raise ValueError(f"mesh file {str(path)!r}: extension must be .msh or .vtu")
    if suffix == ".msh" and mesh.element.name != "tetra10":  # gmsh 2.2 by meshio, which orders the hexahedra
        from brakefe.fe.imported import write_component_mesh

        return write_component_mesh(mesh, path)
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
        [(mesh.element.name, vtk_order(mesh.elements))],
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

"""Pictures of (complex) mode shapes on the FE meshes: ParaView files (meshio) and off-screen
renders (pyvista). Rendering is optional: without a working off-screen OpenGL the VTU files are
still written and the reason is returned."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from brakefe.io import atomic_path

__all__ = ["merge_fields", "write_shape_vtu", "render_shape", "boundary_triangles"]


def merge_fields(
    fields: dict[str, tuple[np.ndarray, np.ndarray]], elements: dict[str, np.ndarray]
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """One point cloud of several placed components.

    Returns nodes (n, 3), tetra10 connectivity (e, 10), complex displacement (n, 3) and a
    component id per element.
    """
    nodes, conn, disp, part = [], [], [], []
    offset = 0
    for i, (name, (x, u)) in enumerate(fields.items()):
        nodes.append(x)
        disp.append(u)
        conn.append(elements[name] + offset)
        part.append(np.full(len(elements[name]), i, dtype=np.int32))
        offset += len(x)
    return np.vstack(nodes), np.vstack(conn), np.vstack(disp), np.concatenate(part)


def write_shape_vtu(nodes: np.ndarray, elements: np.ndarray, displacement: np.ndarray,
                    part: np.ndarray, path: str | os.PathLike[str]) -> Path:
    """VTU with point data ``real``, ``imag`` and ``magnitude`` of a complex displacement."""
    import meshio

    path = Path(path)
    with atomic_path(path) as tmp:
        meshio.Mesh(
            nodes, [("tetra10", elements)],
            point_data={"real": displacement.real, "imag": displacement.imag,
                        "magnitude": np.linalg.norm(np.abs(displacement), axis=1)},
            cell_data={"component": [part]},
        ).write(str(tmp), file_format="vtu")
    return path


def boundary_triangles(elements: np.ndarray) -> np.ndarray:
    """Corner triangles (f, 3) on the boundary of a tetrahedral mesh (faces of one element only).

    The surface is the same for every mode shape of a mesh: compute it once, render many.
    """
    corners = np.asarray(elements)[:, :4]
    faces = corners[:, [[1, 2, 3], [0, 3, 2], [0, 1, 3], [0, 2, 1]]].reshape(-1, 3)
    key = np.sort(faces, axis=1)
    _, first, count = np.unique(key, axis=0, return_index=True, return_counts=True)
    return faces[first[count == 1]]


def render_shape(nodes: np.ndarray, elements: np.ndarray, displacement: np.ndarray,
                 path: str | os.PathLike[str], title: str = "",
                 surface: np.ndarray | None = None) -> str | None:
    """Render the real part of a displacement (warped, coloured by magnitude) to PNG.

    ``surface``: the mesh's :func:`boundary_triangles`, if already known. Returns None on
    success, else the reason the picture was skipped.
    """
    try:
        import pyvista as pv

        pv.OFF_SCREEN = True
        u = displacement.real
        mag = np.linalg.norm(u, axis=1)
        scale = 0.02 * np.ptp(nodes, axis=0).max() / max(mag.max(), 1e-300)
        tri = boundary_triangles(elements) if surface is None else surface
        faces = np.hstack([np.full((len(tri), 1), 3), tri]).ravel()
        shell = pv.PolyData(nodes + scale * u, faces)
        shell.point_data["|u|"] = mag / max(mag.max(), 1e-300)
        plotter = pv.Plotter(off_screen=True, window_size=(900, 700))
        plotter.add_mesh(shell, scalars="|u|", cmap="viridis", show_scalar_bar=False)
        plotter.add_text(title, font_size=10)
        plotter.view_isometric()
        path = Path(path)
        with atomic_path(path) as tmp:
            plotter.screenshot(str(tmp))
        plotter.close()
        return None
    except Exception as exc:  # no OpenGL context, missing libraries, ...
        return f"{type(exc).__name__}: {exc}"

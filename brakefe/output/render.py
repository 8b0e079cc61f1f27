"""Pictures of (complex) mode shapes on the FE meshes: ParaView files (meshio) and off-screen
renders (pyvista). Rendering is optional: without a working off-screen OpenGL the VTU files are
still written and the reason is returned."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from brakefe.io import atomic_path

__all__ = ["merge_fields", "write_shape_vtu", "render_shape"]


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


def render_shape(nodes: np.ndarray, elements: np.ndarray, displacement: np.ndarray,
                 path: str | os.PathLike[str], title: str = "") -> str | None:
    """Render the real part of a displacement (warped, coloured by magnitude) to PNG.

    Returns None on success, else the reason the picture was skipped.
    """
    try:
        import pyvista as pv

        pv.OFF_SCREEN = True
        u = displacement.real
        mag = np.linalg.norm(u, axis=1)
        scale = 0.02 * np.ptp(nodes, axis=0).max() / max(mag.max(), 1e-300)
        cells = np.hstack([np.full((len(elements), 1), 4), elements[:, :4]]).ravel()
        grid = pv.UnstructuredGrid(cells, np.full(len(elements), pv.CellType.TETRA), nodes + scale * u)
        grid.point_data["|u|"] = mag / max(mag.max(), 1e-300)
        plotter = pv.Plotter(off_screen=True, window_size=(900, 700))
        try:
            surface = grid.extract_surface(algorithm="dataset_surface")
        except TypeError:  # pyvista before the algorithm keyword
            surface = grid.extract_surface()
        plotter.add_mesh(surface, scalars="|u|", cmap="viridis", show_scalar_bar=False)
        plotter.add_text(title, font_size=10)
        plotter.view_isometric()
        path = Path(path)
        with atomic_path(path) as tmp:
            plotter.screenshot(str(tmp))
        plotter.close()
        return None
    except Exception as exc:  # no OpenGL context, missing libraries, ...
        return f"{type(exc).__name__}: {exc}"

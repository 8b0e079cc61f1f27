"""Pictures of (complex) mode shapes on the FE meshes: ParaView files (meshio) and off-screen
renders (pyvista). Rendering is optional: without a working off-screen OpenGL the VTU files are
still written and the reason is returned."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from brakefe.io import atomic_path, atomic_write_vtu

__all__ = ["merge_fields", "write_shape_vtu", "ShapeRenderer", "boundary_triangles"]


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
                    part: np.ndarray, path: str | os.PathLike[str], precision: str = "float32") -> Path:
    """VTU with point data ``real``, ``imag`` and ``magnitude`` of a complex displacement.

    ``precision`` of coordinates and fields: ``"float32"`` (the default: 7 digits, far below what
    a picture or ParaView shows; half the file) or ``"float64"``.
    """
    import meshio

    dtype = np.dtype(precision)
    return atomic_write_vtu(path, meshio.Mesh(
        np.asarray(nodes, dtype), [("tetra10", np.asarray(elements, np.int32))],
        point_data={"real": displacement.real.astype(dtype), "imag": displacement.imag.astype(dtype),
                    "magnitude": np.linalg.norm(np.abs(displacement), axis=1).astype(dtype)},
        cell_data={"component": [np.asarray(part, np.int32)]},
    ))


def boundary_triangles(elements: np.ndarray) -> np.ndarray:
    """Corner triangles (f, 3) on the boundary of a tetrahedral mesh (faces of one element only).

    The surface is the same for every mode shape of a mesh: compute it once, render many.
    """
    corners = np.asarray(elements)[:, :4]
    faces = corners[:, [[1, 2, 3], [0, 3, 2], [0, 1, 3], [0, 2, 1]]].reshape(-1, 3)
    key = np.sort(faces, axis=1)
    _, first, count = np.unique(key, axis=0, return_index=True, return_counts=True)
    return faces[first[count == 1]]


class ShapeRenderer:
    """Off-screen pictures of many displacement fields on one tetrahedral mesh.

    The boundary surface is found once per mesh and reduced to its own corner nodes, and one
    render window serves every picture (a new pyvista Plotter per picture cost ~0.3 s more each).
    Use as a context manager; :meth:`render` returns None on success, else the reason the
    picture was skipped (no OpenGL context, missing libraries, ...).
    """

    def __init__(self, window_size: tuple[int, int] = (900, 700)):
        self._window_size = window_size
        self._plotter = None
        self._elements = self._points = self._faces = None

    def _surface(self, elements: np.ndarray) -> None:
        if self._elements is not None and np.array_equal(self._elements, elements):
            return
        tri = boundary_triangles(elements)
        self._points, inverse = np.unique(tri, return_inverse=True)
        self._faces = np.hstack([np.full((len(tri), 1), 3), inverse.reshape(tri.shape)]).ravel()
        self._elements = elements

    def __enter__(self) -> "ShapeRenderer":
        return self

    def __exit__(self, *exc) -> None:
        if self._plotter is not None:
            self._plotter.close()
            self._plotter = None

    def render(self, nodes: np.ndarray, elements: np.ndarray, displacement: np.ndarray,
               path: str | os.PathLike[str], title: str = "") -> str | None:
        """Render the real part of ``displacement`` (n_nodes, 3) on the tetrahedra ``elements``
        (warped, coloured by magnitude) to the PNG ``path``."""
        try:
            import pyvista as pv

            self._surface(elements)
            x, u = nodes[self._points], displacement[self._points].real
            mag = np.linalg.norm(u, axis=1)
            scale = 0.02 * np.ptp(x, axis=0).max() / max(mag.max(), 1e-300)
            shell = pv.PolyData(x + scale * u, self._faces)
            shell.point_data["|u|"] = mag / max(mag.max(), 1e-300)
            if self._plotter is None:
                self._plotter = pv.Plotter(off_screen=True, window_size=self._window_size)
            plotter = self._plotter
            plotter.clear()
            # one render per picture (the screenshot): each call below would render again
            plotter.add_mesh(shell, scalars="|u|", cmap="viridis", show_scalar_bar=False,
                             render=False)
            plotter.add_text(title, font_size=10, render=False)
            plotter.view_isometric(render=False)
            plotter.reset_camera(render=False)
            path = Path(path)
            with atomic_path(path) as tmp:
                plotter.screenshot(str(tmp))
            return None
        except Exception as exc:  # no OpenGL context, missing libraries, ...
            return f"{type(exc).__name__}: {exc}"

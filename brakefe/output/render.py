"""Mode shapes on the FE meshes for ParaView (meshio VTU) and the boundary surface they are drawn
on (the pictures: :mod:`brakefe.output.views`)."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from brakefe.atomic import atomic_write_vtu
from brakefe.fe.elements import boundary_faces, element, element_for_nodes, vtk_order

__all__ = ["merge_fields", "write_shape_vtu", "boundary_triangles"]


def merge_fields(
    fields: dict[str, tuple[np.ndarray, np.ndarray]], elements: dict[str, np.ndarray]
) -> tuple[np.ndarray, list[np.ndarray], np.ndarray, list[np.ndarray]]:
    """One point cloud of several placed components.

    Returns nodes (n, 3), the connectivity of each component (its own element type, numbered
    in the cloud), complex displacement (n, 3) and the component id of each block's elements.
    """
    nodes, conn, disp, part = [], [], [], []
    offset = 0
    for i, (name, (x, u)) in enumerate(fields.items()):
        nodes.append(x)
        disp.append(u)
        conn.append(elements[name] + offset)
        part.append(np.full(len(elements[name]), i, dtype=np.int32))
        offset += len(x)
    return np.vstack(nodes), conn, np.vstack(disp), part


def write_shape_vtu(nodes: np.ndarray, elements: list[np.ndarray], displacement: np.ndarray,
                    part: list[np.ndarray], path: str | os.PathLike[str], precision: str = "float32") -> Path:
    """VTU with point data ``real``, ``imag`` and ``magnitude`` of a complex displacement.

    ``elements`` are blocks of connectivity (any of brakefe's solids, by their node count) and
    ``part`` the component id of each block's elements. ``precision`` of coordinates and
    fields: ``"float32"`` (the default: 7 digits, far below what a picture or ParaView shows;
    half the file) or ``"float64"``.
    """
    import meshio

    dtype = np.dtype(precision)
    cells = [(element_for_nodes(c.shape[1]).name, vtk_order(np.asarray(c, np.int32))) for c in elements]
    return atomic_write_vtu(path, meshio.Mesh(
        np.asarray(nodes, dtype), cells,
        point_data={"real": displacement.real.astype(dtype), "imag": displacement.imag.astype(dtype),
                    "magnitude": np.linalg.norm(np.abs(displacement), axis=1).astype(dtype)},
        cell_data={"component": [np.asarray(p, np.int32) for p in part]},
    ))


def boundary_triangles(elements: np.ndarray) -> np.ndarray:
    """Corner triangles (f, 3) on the boundary of a solid mesh (faces of one element only; a
    quadrilateral face as two triangles), for any of brakefe's solids (by their node count).

    The surface is the same for every mode shape of a mesh: compute it once, render many.
    """
    elements = np.asarray(elements)
    faces = boundary_faces(elements)[:, :element(element_for_nodes(elements.shape[1]).face).n_corners]
    if faces.shape[1] == 3:
        return faces
    return faces[:, [[0, 1, 2], [0, 2, 3]]].reshape(-1, 3)

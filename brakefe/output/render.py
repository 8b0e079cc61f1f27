"""Mode shapes on the FE meshes for ParaView (meshio VTU) and the boundary surface they are drawn
on (the pictures: :mod:`brakefe.output.views`)."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from brakefe.atomic import atomic_write_vtu

__all__ = ["merge_fields", "write_shape_vtu", "boundary_triangles"]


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

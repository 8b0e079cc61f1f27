"""The higher-order nodes of a file's elements matched to their places: each node past the
corners to the edge, face or centre whose straight position (the corners' map) it is nearest, so
any format's node order reads right."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from brakefe.fe.component_mesh import ImportedMeshError
from brakefe.fe.elements import ReferenceElement

__all__ = ["high_order_nodes"]


def high_order_nodes(points: np.ndarray, conn: np.ndarray, kind: ReferenceElement, path: Path) -> np.ndarray:
    """Connectivity in ``kind``'s node order: each node past the corners matched to the edge,
    face or centre whose straight position (the corners' map) it is nearest (the formats order
    them differently)."""
    c = kind.n_corners
    if kind.n_nodes == c:
        return conn
    corners = points[conn[:, :c]]
    given = points[conn[:, c:]]
    straight = np.einsum("nc,eci->eni", kind.corners.shape(kind.nodes[c:])[0], corners)  # (e, m, 3)
    d = np.linalg.norm(given[:, :, None, :] - straight[:, None, :, :], axis=3)  # given node i vs place j
    owner = np.argmin(d, axis=1)  # for place j, the given node nearest it
    wrong = np.any(np.sort(owner, axis=1) != np.arange(kind.n_nodes - c), axis=1)
    if np.any(wrong):
        raise ImportedMeshError(f"{path}: element {int(np.flatnonzero(wrong)[0])}: its higher-order nodes do not lie "
                                f"near its edges' (faces') centres (not a {kind.name} this reader understands)")
    edges = corners[:, :, None, :] - corners[:, None, :, :]
    length = np.linalg.norm(edges, axis=3).max(axis=(1, 2))
    far = np.take_along_axis(d, owner[:, None, :], axis=1)[:, 0, :] / length[:, None]
    if far.max() > 0.25:
        raise ImportedMeshError(f"{path}: element {int(np.argmax(far.max(axis=1)))}: a higher-order node lies "
                                f"{far.max():.2f} element sizes from its straight place (at most 0.25 allowed)")
    return np.hstack([conn[:, :c], np.take_along_axis(conn[:, c:], owner, axis=1)])

"""The scikit-fem view of a :class:`~brakefe.fe.mesh.ComponentMesh`: ``skfem.MeshTet2`` with the
volume groups as subdomains and the surface groups as named boundaries."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from brakefe.fe.component_mesh import ComponentMesh, MeshError

if TYPE_CHECKING:
    import skfem

__all__ = ["to_skfem"]

#: gmsh tetra10 -> scikit-fem ElementTetP2 node order (mid-edge nodes 8 and 9 swapped).
_GMSH_TO_SKFEM_TET10 = np.array([0, 1, 2, 3, 4, 5, 6, 7, 9, 8])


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

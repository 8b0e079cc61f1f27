"""The mesh of one component: :class:`ComponentMesh` (tagged solid elements) and :class:`MeshError`.

A leaf of :mod:`brakefe.fe`: every stage that reads a mesh imports it from here; making one is
:func:`brakefe.fe.mesh.mesh_component`'s (frames and physical groups: :mod:`brakefe.fe.mesh`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping

import numpy as np

from brakefe.errors import BrakefeError
from brakefe.fe.elements import ReferenceElement, element_for_nodes

__all__ = ["ComponentMesh", "MeshError", "ImportedMeshError"]


class MeshError(BrakefeError, RuntimeError):
    """Meshing failed or produced an unusable mesh."""


class ImportedMeshError(MeshError, ValueError):
    """A mesh file that cannot be used; the message names the file, the group and the numbers
    (raised by :mod:`brakefe.fe.imported` and the modules it reads with)."""


def _frozen(array: np.ndarray, dtype: type) -> np.ndarray:
    out = np.ascontiguousarray(array, dtype=dtype)
    out.flags.writeable = False
    return out


@dataclass(frozen=True, eq=False)
class ComponentMesh:
    """A tagged solid mesh of one component, of one element type.

    Attributes
    ----------
    name
        Component name (``"drum"`` or ``"shoe"``).
    nodes
        Node coordinates, shape (n_nodes, 3) [m].
    elements
        Connectivity, shape (n_elements, k): tetra10 (k = 10, gmsh's node order, the built
        meshes'), or hexahedra of 8, 20 or 27 nodes (VTK's order): :mod:`brakefe.fe.elements`.
    regions
        Volume physical group name -> indices into ``elements``.
    surfaces
        Surface physical group name -> face connectivity, shape (n_faces, face nodes): triangle6
        for tetra10, quad, quad8, quad9 for the hexahedra.
    node_sets
        Named node sets a mesh file brings (its node sets, element sets and physical groups,
        and the roles of its case section that name them), where supports act -> node indices.
        Built meshes have none: their sets are found by geometry (:mod:`brakefe.fe.node_sets`).
    """

    name: str
    nodes: np.ndarray
    elements: np.ndarray
    regions: Mapping[str, np.ndarray] = field(default_factory=dict)
    surfaces: Mapping[str, np.ndarray] = field(default_factory=dict)
    node_sets: Mapping[str, np.ndarray] = field(default_factory=dict)

    def __post_init__(self) -> None:
        object.__setattr__(self, "nodes", _frozen(self.nodes, np.float64))
        object.__setattr__(self, "elements", _frozen(self.elements, np.int64))
        object.__setattr__(
            self, "regions", {k: _frozen(v, np.int64) for k, v in self.regions.items()}
        )
        object.__setattr__(
            self, "surfaces", {k: _frozen(v, np.int64) for k, v in self.surfaces.items()}
        )
        object.__setattr__(
            self, "node_sets", {k: _frozen(v, np.int64) for k, v in self.node_sets.items()}
        )
        if self.nodes.ndim != 2 or self.nodes.shape[1] != 3:
            raise MeshError(f"{self.name}: nodes must have shape (n, 3), got {self.nodes.shape}")
        if self.elements.ndim != 2:
            raise MeshError(f"{self.name}: elements must have shape (n, nodes per element), got {self.elements.shape}")
        try:
            kind = element_for_nodes(self.elements.shape[1])
        except KeyError as exc:
            raise MeshError(f"{self.name}: {exc.args[0]}") from None
        width = kind.faces.shape[1]
        for group, faces in self.surfaces.items():
            if faces.ndim != 2 or faces.shape[1] != width:
                raise MeshError(f"{self.name}: surface {group!r} must be {kind.face} faces ({width} nodes) "
                                f"of its {kind.name} elements, got shape {faces.shape}")

    @property
    def element(self) -> ReferenceElement:
        """The element type (:mod:`brakefe.fe.elements`)."""
        return element_for_nodes(self.elements.shape[1])

    @property
    def n_nodes(self) -> int:
        """Number of nodes."""
        return int(self.nodes.shape[0])

    @property
    def n_elements(self) -> int:
        """Number of elements."""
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

"""Named node sets of the components: where the supports hold them.

A support of the assembled brake (:mod:`brakefe.fom.assembly`) names the node sets it acts on;
:class:`NodeSets` finds a name on a component's mesh, in this order: the sets the mesh brings
(an imported file's node sets, element sets and physical groups, and the case roles that name
them: ``[shoe] groups = { rib_end_minus = "HEEL" }``), a ``box:X0,Y0,Z0,X1,Y1,Z1`` rule (the
nodes inside that box [m], in the component's own frame), and the component's rule for its
built shape, found here by geometry. The shoe's (paper, section 2, Eq. 9; ASSUMED in
``geometry/README.md``):

* ``rib_end_minus``, ``rib_end_plus``: the rib's end faces at shoe angles -gamma_s/2 and
  +gamma_s/2, where the hydraulic cylinders push (a face moves as the mean of its nodes);
* ``backing_pad_1..3``: the rib's inner edge within 3 degrees of the shoe angles -gamma_s/3, 0,
  +gamma_s/3, where the shoe rests on the backing plate.

A disc brake's pad's (:func:`pad_node_sets`): ``piston`` (the back of the backing plate within
``pad.piston_radius`` of the friction face's centroid) and ``ear_minus``, ``ear_plus`` (the
backing plate's end faces, on the abutments).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator, Mapping

import numpy as np

from brakefe.fe.component_mesh import ComponentMesh, MeshError
from brakefe.fe.measure import pad_centroid
from brakefe.params import Case, parse_box

__all__ = ["shoe_node_sets", "pad_node_sets", "NodeSets", "BACKING_PAD_HALF_WIDTH", "BACKING_PAD_ANGLES"]

#: Half-width [rad] of the rib patch that forms one backing-plate pad.
BACKING_PAD_HALF_WIDTH = np.radians(3.0)
#: Angles of the backing-plate pads as fractions of the shoe arc gamma_s.
BACKING_PAD_ANGLES = (-1 / 3, 0.0, 1 / 3)


def _polar(nodes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    return np.hypot(nodes[:, 0], nodes[:, 1]), np.arctan2(nodes[:, 1], nodes[:, 0])


def _rib_end_face(case: Case, nodes: np.ndarray, end: int) -> np.ndarray:
    """Nodes on the rib's end face at shoe angle ``end * gamma_s / 2`` (end = +-1)."""
    s = case.shoe
    r, t = _polar(nodes)
    tip = end * np.radians(s.arc_deg) / 2
    r_top = s.table_outer_radius - s.table_thickness
    on = (
        (np.abs(t - tip) < 1e-7)
        & (r <= r_top + 1e-9)
        & (r >= s.rib_inner_radius - 1e-9)
        & (np.abs(nodes[:, 2]) <= s.rib_width / 2 + 1e-9)
    )
    found = np.flatnonzero(on)
    if found.size < 3:
        raise MeshError(f"shoe mesh: rib end face at {np.degrees(tip):.2f} deg has {found.size} nodes")
    return found


def _backing_pads(case: Case, nodes: np.ndarray) -> list[np.ndarray]:
    """Node sets of the backing-plate pads on the rib's inner edge."""
    s = case.shoe
    r, t = _polar(nodes)
    inner = np.abs(r - s.rib_inner_radius) < 1e-7
    pads = []
    for angle in np.radians(s.arc_deg) * np.array(BACKING_PAD_ANGLES):
        found = np.flatnonzero(inner & (np.abs(t - angle) <= BACKING_PAD_HALF_WIDTH))
        if found.size < 3:
            raise MeshError(f"shoe mesh: backing pad at {np.degrees(angle):.1f} deg has {found.size} nodes")
        pads.append(found)
    return pads


def shoe_node_sets(case: Case, nodes: np.ndarray) -> dict[str, np.ndarray]:
    """The shoe's named node sets (indices into ``nodes``, the shoe mesh in its own frame:
    centred on +x, lining mid-plane z = 0)."""
    out = {"rib_end_minus": _rib_end_face(case, nodes, -1), "rib_end_plus": _rib_end_face(case, nodes, 1)}
    out.update({f"backing_pad_{i + 1}": pad for i, pad in enumerate(_backing_pads(case, nodes))})
    return out


def pad_node_sets(case: Case, nodes: np.ndarray) -> dict[str, np.ndarray]:
    """A pad's named node sets (module docstring; indices into ``nodes``, the pad's own frame)."""
    p = case.pad
    r, t = np.hypot(nodes[:, 0], nodes[:, 1]), np.arctan2(nodes[:, 1], nodes[:, 0])
    back = np.abs(nodes[:, 2] - (p.thickness + p.backing_thickness)) < 1e-9
    out = {"piston": np.flatnonzero(back & (np.hypot(nodes[:, 0] - pad_centroid(p), nodes[:, 1]) <= p.piston_radius))}
    in_backing = (nodes[:, 2] >= p.thickness - 1e-9) & (r >= p.inner_radius - 1e-9) & (r <= p.outer_radius + 1e-9)
    for name, end in (("ear_minus", -1), ("ear_plus", 1)):
        out[name] = np.flatnonzero(in_backing & (np.abs(t - end * math.radians(p.backing_arc_deg) / 2) < 1e-7))
    for name, found in out.items():
        if found.size < 3:
            raise MeshError(f"pad mesh: node set {name!r} has {found.size} nodes")
    return out


class NodeSets(Mapping):
    """The named node sets of one component's mesh (module docstring for the order a name is
    looked up in). A built shape's rule runs once, on the first name it is asked for.

    Parameters
    ----------
    case
        The case (the built shape's dimensions).
    mesh
        The component's mesh, in its own frame.
    rule
        The built shape's rule ``rule(case, nodes) -> {name: node indices}``
        (:attr:`brakefe.fe.components.Component.node_sets`).
    section
        The component's case section (for messages: where to name a set).
    """

    def __init__(self, case: Case, mesh: ComponentMesh, rule: Callable[[Case, np.ndarray], dict], section: str):
        self._case, self._mesh, self._rule, self._section = case, mesh, rule, section
        self._built: dict | MeshError | None = None

    def _rule_sets(self) -> dict:
        if self._built is None:
            try:
                self._built = self._rule(self._case, self._mesh.nodes)
            except MeshError as exc:
                self._built = exc
        if isinstance(self._built, MeshError):
            raise MeshError(f"{self._built} (the {self._section}'s built shape; an imported {self._section} names "
                            f"its sets in [{self._section}] groups, or a spring gives a box: rule)")
        return self._built

    def __getitem__(self, name: str) -> np.ndarray:
        if name in self._mesh.node_sets:
            return self._mesh.node_sets[name]
        if name.startswith("box:"):
            lo, hi = parse_box(name)
            inside = np.flatnonzero(np.all((self._mesh.nodes >= lo) & (self._mesh.nodes <= hi), axis=1))
            if inside.size == 0:
                raise MeshError(f"{self._section} mesh: no node inside {name}")
            return inside
        return self._rule_sets()[name]

    def __iter__(self) -> Iterator[str]:
        names = list(self._mesh.node_sets)
        try:
            names += [n for n in self._rule_sets() if n not in names]
        except MeshError:
            pass  # the built shape's sets are not on this mesh: only its own
        return iter(names)

    def __len__(self) -> int:
        return sum(1 for _ in self)

"""Named node sets of the components: where the supports hold them.

A support of the assembled brake (:mod:`brakefe.fom.assembly`) names the node sets it acts on;
:class:`NodeSets` finds a name on a component's mesh, in this order: the sets the mesh brings
(an imported file's node sets, element sets and physical groups, and the case roles that name
them: ``[shoe] groups = { rib_end_minus = "HEEL" }``), a ``box:X0,Y0,Z0,X1,Y1,Z1`` rule (the
nodes inside that box [m], in the component's own frame), and the component's rule for its
shape, found here by geometry. The shoe's (paper, section 2, Eq. 9; ASSUMED in
``geometry/README.md``), read on the steel's nodes of any T-section shoe, built or imported
(the arc gamma_s is the steel's angular extent, the rib's width its inner edge's, the table
begins where the end face widens):

* ``rib_end_minus``, ``rib_end_plus``: the rib's end faces at shoe angles -gamma_s/2 and
  +gamma_s/2, where the hydraulic cylinders push (a face moves as the mean of its nodes);
* ``backing_pad_1..3``: the rib's inner edge within 3 degrees of the shoe angles -gamma_s/3, 0,
  +gamma_s/3, where the shoe rests on the backing plate.

A disc brake's pad's (:func:`pad_node_sets`; an imported pad's dimensions read on its mesh):
``piston`` (the back of the backing plate within ``pad.piston_radius`` of the friction face's
centroid) and ``ear_minus``, ``ear_plus`` (the backing plate's end faces, on the abutments).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator, Mapping

import numpy as np

from brakefe.fe.component_mesh import ComponentMesh, MeshError
from brakefe.fe.measure import fitted_pad, pad_centroid
from brakefe.params import Case, parse_box

__all__ = ["shoe_node_sets", "pad_node_sets", "NodeSets", "BACKING_PAD_HALF_WIDTH", "BACKING_PAD_ANGLES"]

#: Half-width [rad] of the rib patch that forms one backing-plate pad.
BACKING_PAD_HALF_WIDTH = np.radians(3.0)
#: Angles of the backing-plate pads as fractions of the shoe arc gamma_s.
BACKING_PAD_ANGLES = (-1 / 3, 0.0, 1 / 3)


def _polar(nodes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    return np.hypot(nodes[:, 0], nodes[:, 1]), np.arctan2(nodes[:, 1], nodes[:, 0])


def _rib_end_face(steel: np.ndarray, r: np.ndarray, t: np.ndarray, z: np.ndarray, tip: float) -> np.ndarray:
    """The steel nodes (indices ``steel``) of the rib's end face at shoe angle ``tip``: of the
    nodes on the end plane, those no wider than the rib's inner edge and below the table (the
    smallest radius at which the end face is wider)."""
    face = steel[np.abs(t[steel] - tip) < 1e-7]
    if face.size < 3:
        raise MeshError(f"shoe mesh: the end face at {np.degrees(tip):.2f} deg has {face.size} nodes")
    edge = face[np.abs(r[face] - r[face].min()) < 1e-9]
    half = np.abs(z[edge]).max()  # the rib's half-width, at its inner edge
    table = face[np.abs(z[face]) > half + 1e-9]
    r_top = r[table].min() if table.size else r[face].max()
    found = face[(r[face] <= r_top + 1e-9) & (np.abs(z[face]) <= half + 1e-9)]
    if found.size < 3:
        raise MeshError(f"shoe mesh: rib end face at {np.degrees(tip):.2f} deg has {found.size} nodes")
    return found


def shoe_node_sets(case: Case, mesh: ComponentMesh) -> dict[str, np.ndarray]:
    """The shoe's named node sets (indices into its nodes; the shoe in its own frame: centred
    on +x, lining mid-plane z = 0), found on the steel's nodes as the shape gives them (a built
    shoe's or an imported one's): its arc is the steel's angular extent, the backing pads lie
    on its smallest radius (the rib's inner edge)."""
    r, t = _polar(mesh.nodes)
    z = mesh.nodes[:, 2]
    steel = np.unique(mesh.elements[mesh.regions["steel"]])
    lo, hi = t[steel].min(), t[steel].max()
    out = {"rib_end_minus": _rib_end_face(steel, r, t, z, lo), "rib_end_plus": _rib_end_face(steel, r, t, z, hi)}
    inner = steel[np.abs(r[steel] - r[steel].min()) < 1e-7]
    for i, fraction in enumerate(BACKING_PAD_ANGLES):
        angle = 0.5 * (lo + hi) + fraction * (hi - lo)
        found = inner[np.abs(t[inner] - angle) <= BACKING_PAD_HALF_WIDTH]
        if found.size < 3:
            raise MeshError(f"shoe mesh: backing pad at {np.degrees(angle):.1f} deg has {found.size} nodes")
        out[f"backing_pad_{i + 1}"] = np.sort(found)
    return out


def pad_node_sets(case: Case, mesh: ComponentMesh) -> dict[str, np.ndarray]:
    """A pad's named node sets (module docstring; indices into its nodes, the pad's own frame).
    An imported pad's dimensions, its back's plane, where its backing plate begins and its
    ends' angles are read on its mesh (the planes to 1e-6 of its radius: a file's round-off)."""
    p, nodes = case.pad, mesh.nodes
    r, t = np.hypot(nodes[:, 0], nodes[:, 1]), np.arctan2(nodes[:, 1], nodes[:, 0])
    half = math.radians(p.backing_arc_deg) / 2
    back, start, ends, tol = p.thickness + p.backing_thickness, p.thickness, (-half, half), 1e-9
    if p.mesh or p.cad:
        steel = np.unique(mesh.elements[mesh.regions["steel"]])
        p = fitted_pad(p, nodes, steel, np.unique(mesh.elements[mesh.regions["lining"]]))
        back, start, ends = nodes[steel, 2].max(), nodes[steel, 2].min(), (t[steel].min(), t[steel].max())
        tol = 1e-6 * p.outer_radius
    on_back = np.abs(nodes[:, 2] - back) < tol
    out = {"piston": np.flatnonzero(on_back & (np.hypot(nodes[:, 0] - pad_centroid(p), nodes[:, 1]) <= p.piston_radius))}
    in_backing = (nodes[:, 2] >= start - tol) & (r >= p.inner_radius - tol) & (r <= p.outer_radius + tol)
    for name, end in zip(("ear_minus", "ear_plus"), ends):
        out[name] = np.flatnonzero(in_backing & (np.abs(t - end) < 1e-7))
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
        The built shape's rule ``rule(case, mesh) -> {name: node indices}``
        (:attr:`brakefe.fe.components.Component.node_sets`).
    section
        The component's case section (for messages: where to name a set).
    """

    def __init__(self, case: Case, mesh: ComponentMesh, rule: Callable[[Case, ComponentMesh], dict], section: str):
        self._case, self._mesh, self._rule, self._section = case, mesh, rule, section
        self._built: dict | MeshError | None = None

    def _rule_sets(self) -> dict:
        if self._built is None:
            try:
                self._built = self._rule(self._case, self._mesh)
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

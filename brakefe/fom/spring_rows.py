"""The lining springs and supports as sparse operators on the FE degrees of freedom.

Every coupling of a brake (:class:`~brakefe.fom.assembly.Assembly`) is a set of springs whose
elongations are linear in the nodal displacements of the stacked parts u = [part 1, part 2, ...]
(each part in its own frame, node-major x, y, z):

* lining springs: normal (radial for a drum), sliding (tangential) and across gaps g = u_rotor -
  u_stator at the contact centroids, along the grid's directions
  (:class:`~brakefe.fom.contact.ContactGrid`), interpolated on the interface's surface groups of
  both parts (stiffness k_n, Eq. 2);
* supports: d . (u_2 - u_1) between the mean displacements of two node sets (a chord), or
  d . u_1 of one node set to ground.

:meth:`CouplingOperators.project` turns them into the modal gaps and support matrices of the
reduced model (rows times the mode shapes); :mod:`brakefe.fom.system` uses them as they
are, on the full FE system. One definition serves both, so the two models differ only by the
basis.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from brakefe.fe.component_mesh import ComponentMesh
from brakefe.fe.components import component
from brakefe.fe.node_sets import NodeSets
from brakefe.fe.surface import directional_rows, surface_interpolation
from brakefe.fom.assembly import Assembly, Spring
from brakefe.fom.brake import brake_assembly
from brakefe.fom.contact import ContactGrid, contact_grid
from brakefe.fom.coupling import Gaps, spring_matrix
from brakefe.params import Case

__all__ = ["CouplingOperators", "coupling_operators", "brake_operators", "component_node_sets", "SpringGeometry",
           "support_geometry"]


@dataclass(frozen=True, eq=False)
class CouplingOperators:
    """Spring elongations per unit nodal displacement, on the stacked parts' DOFs.

    Attributes
    ----------
    radial, tangential, axial
        Lining gaps, rotor minus stator, at the contact centroids, shape (M, n_dofs) [-].
    stiffness
        Lining spring stiffnesses k_n [N/m], shape (M,).
    supports
        Support spring elongations by term name (:data:`brakefe.affine.TERM_FACTORS`), each of
        unit stiffness (a spring of its own stiffness k: sqrt(k) times its elongation, so that
        rows^T rows is its stiffness matrix), shape (n_springs, n_dofs) [-].
    blocks
        DOF count of each part's block, in the assembly's order.
    components
        The component of each part (whose mode shapes :meth:`project` uses for it).
    """

    radial: sp.csr_matrix
    tangential: sp.csr_matrix
    axial: sp.csr_matrix
    stiffness: np.ndarray
    supports: dict[str, sp.csr_matrix]
    blocks: tuple[int, ...]
    components: tuple[str, ...]

    def _modal(self, rows: sp.csr_matrix, shapes: dict[str, np.ndarray]) -> np.ndarray:
        edges = np.concatenate([[0], np.cumsum(self.blocks)])
        return np.hstack([rows[:, a:b] @ shapes[c] for a, b, c in zip(edges[:-1], edges[1:], self.components)])

    def project(self, shapes: dict[str, np.ndarray]) -> tuple[Gaps, dict[str, np.ndarray]]:
        """Modal gaps and support matrices for a basis per component (``shapes[component]``:
        3 n_nodes x n, in the component's frame; every part of a component uses its shapes).

        Returns
        -------
        gaps, and the support matrices per unit stiffness by name.
        """
        gaps = Gaps(self._modal(self.radial, shapes), self._modal(self.tangential, shapes),
                    self.stiffness, self._modal(self.axial, shapes))
        supports = {}
        for name, rows in self.supports.items():
            modal = self._modal(rows, shapes)
            supports[name] = spring_matrix(modal, np.ones(len(modal)))
        return gaps, supports


def _node_rows(n_dofs: int, offset: int, nodes: np.ndarray, vectors: np.ndarray) -> sp.csr_matrix:
    """Rows ``vectors[s] . mean_{nodes} u`` on the DOFs of one block, shape (S, n_dofs)."""
    vectors = np.atleast_2d(vectors)
    cols = (offset + 3 * nodes[:, None] + np.arange(3)[None, :]).ravel()
    data = np.tile(vectors / len(nodes), (1, len(nodes)))  # (S, 3 n) in node-major order
    rows = np.repeat(np.arange(len(vectors)), cols.size)
    return sp.csr_matrix((data.ravel(), (rows, np.tile(cols, len(vectors)))),
                         shape=(len(vectors), n_dofs))


def _selection(rows: np.ndarray, n: int) -> sp.csr_matrix:
    """The (n, len(rows)) matrix that puts row j of a block at row ``rows[j]``."""
    return sp.csr_matrix((np.ones(rows.size), (rows, np.arange(rows.size))), shape=(n, rows.size))


@dataclass(frozen=True)
class SpringGeometry:
    """Where one spring acts, in the brake frame (also what the picture of the brake draws).

    Attributes
    ----------
    term
        Its support's term (``hydraulic``, ``anchor``, ``springs``, ...).
    ends
        The centroid of each end's node set [m], shape (1 or 2, 3): one end is to ground.
    direction
        The unit vector d of its elongation d . (u_2 - u_1) (d . u_1 to ground), shape (3,).
    """

    term: str
    ends: np.ndarray
    direction: np.ndarray


def _ends(spring: Spring, assembly: Assembly, node_sets: dict) -> list[tuple[int, np.ndarray]]:
    """(part index, node indices) of each end."""
    out = []
    for end in spring.ends:
        i = assembly.index(end.part)
        component = assembly.parts[i].component
        try:
            out.append((i, node_sets[component][end.node_set]))
        except KeyError:
            raise ValueError(f"spring at part {end.part!r}: its component {component!r} has no node set "
                             f"{end.node_set!r} ({sorted(node_sets.get(component, {}))})") from None
    return out


def _geometry(term: str, spring: Spring, assembly: Assembly, meshes: dict[str, ComponentMesh],
              ends: list[tuple[int, np.ndarray]]) -> SpringGeometry:
    parts = [assembly.parts[i] for i, _ in ends]
    centroids = np.array([p.placed(meshes[p.component].nodes[ids].mean(axis=0, keepdims=True))[0]
                          for p, (_, ids) in zip(parts, ends)])
    if spring.direction == "chord":
        d = centroids[1] - centroids[0]
        d /= np.linalg.norm(d)
    elif spring.direction == "axial":
        d = np.array([0.0, 0.0, 1.0])
    else:  # at the first end's centroid
        theta = np.arctan2(centroids[0, 1], centroids[0, 0])
        d = (np.array([np.cos(theta), np.sin(theta), 0.0]) if spring.direction == "radial"
             else np.array([-np.sin(theta), np.cos(theta), 0.0]))
    return SpringGeometry(term, centroids, d)


def _spring_rows(spring: Spring, geometry: SpringGeometry, assembly: Assembly, offsets: np.ndarray,
                 ends: list[tuple[int, np.ndarray]]) -> sp.csr_matrix:
    """The elongation of one spring per unit nodal displacement, shape (1, n_dofs): d . (u_2 -
    u_1) (or d . u_1 to ground), each end's displacement in its part's frame."""
    n = int(offsets[-1])
    row = sp.csr_matrix((1, n))
    for k, (i, ids) in enumerate(ends):
        sign = -1.0 if len(ends) == 2 and k == 0 else 1.0
        row = row + _node_rows(n, int(offsets[i]), ids, sign * (geometry.direction @ assembly.parts[i].rotation))
    return np.sqrt(spring.stiffness) * row


def support_geometry(assembly: Assembly, meshes: dict[str, ComponentMesh], node_sets: dict) -> list[SpringGeometry]:
    """Every support spring of ``assembly`` where it acts (:class:`SpringGeometry`)."""
    return [_geometry(s.term, spring, assembly, meshes, _ends(spring, assembly, node_sets))
            for s in assembly.supports for spring in s.springs]


def coupling_operators(assembly: Assembly, grid: ContactGrid, meshes: dict[str, ComponentMesh],
                       node_sets: dict[str, dict[str, np.ndarray]]) -> CouplingOperators:
    """The lining springs and supports of ``assembly`` on the stacked FE DOFs of its parts.

    Parameters
    ----------
    assembly
        The brake.
    grid
        Its contact grid (:func:`brakefe.fom.contact.contact_grid`, or one with other moduli).
    meshes
        The mesh of each component (by component name; a part's mesh in its own frame).
    node_sets
        The named node sets of each component (by component name), where supports act.
    """
    blocks = tuple(3 * meshes[p.component].n_nodes for p in assembly.parts)
    offsets = np.concatenate([[0], np.cumsum(blocks)])
    m = grid.n_elements
    directions = (grid.normal, grid.slip, grid.cross)
    gaps: list[list[sp.csr_matrix]] = [[], [], []]
    for i, part in enumerate(assembly.parts):
        mesh = meshes[part.component]
        block = [sp.csr_matrix((m, blocks[i])) for _ in directions]
        # the rotor's side of each interface it turns in (+), the stator's (-), one surface group at a time
        sides: dict[tuple[float, str], list[int]] = {}
        for n, face in enumerate(assembly.interfaces):
            for sign, role, group in ((1.0, face.rotor, face.groups[0]), (-1.0, face.stator, face.groups[1])):
                if role == part.name:
                    sides.setdefault((sign, group), []).append(n)
        for (sign, group), faces in sides.items():
            mine = np.flatnonzero(np.isin(grid.interface, faces))
            # the stator carries the grid: its centroids are given in its frame
            points = grid.local_points[mine] if sign < 0 else part.local(grid.points[mine])
            t = surface_interpolation(mesh, group, points)
            rows = [directional_rows(t, d[mine] @ part.rotation) for d in directions]  # R^T d: its own frame
            if mine.size < m:
                rows = [_selection(mine, m) @ r for r in rows]
            block = [b + sign * r for b, r in zip(block, rows)]
        for out, b in zip(gaps, block):
            out.append(b)
    supports = {}
    for s in assembly.supports:
        rows = []
        for spring in s.springs:
            ends = _ends(spring, assembly, node_sets)
            rows.append(_spring_rows(spring, _geometry(s.term, spring, assembly, meshes, ends), assembly, offsets,
                                     ends))
        supports[s.term] = sp.vstack(rows).tocsr()
    radial, tangential, axial = (sp.hstack(g).tocsr() for g in gaps)
    return CouplingOperators(radial=radial, tangential=tangential, axial=axial, stiffness=grid.stiffness,
                             supports=supports, blocks=blocks,
                             components=tuple(p.component for p in assembly.parts))


def brake_operators(case: Case, meshes: dict[str, ComponentMesh], grid: ContactGrid | None = None) -> CouplingOperators:
    """:func:`coupling_operators` of the brake of ``case`` (:func:`brakefe.fom.brake.brake_assembly`)
    on the component ``meshes`` (by name), its node sets found by each component's rule, on
    ``grid`` (default: the case's uniform grid)."""
    assembly = brake_assembly(case)
    return coupling_operators(assembly, contact_grid(assembly) if grid is None else grid, meshes,
                              component_node_sets(case, assembly, meshes))


def component_node_sets(case: Case, assembly: Assembly, meshes: dict[str, ComponentMesh]) -> dict:
    """The named node sets of every component of ``assembly`` (by component name) on its mesh:
    :class:`brakefe.fe.node_sets.NodeSets` (the mesh's own sets, box rules, the component's rule
    for its built shape: :attr:`brakefe.fe.components.Component.node_sets`)."""
    return {c: NodeSets(case, meshes[c], component(c).node_sets, component(c).sections[0]) for c in assembly.components}

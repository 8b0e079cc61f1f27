"""The lining springs and supports as sparse operators on the FE degrees of freedom.

Every coupling of the brake is a set of springs whose elongations are linear in the nodal
displacements of the stacked components u = [drum, shoe 1, shoe 2, ...] (each shoe in its own
frame, node-major x, y, z):

* lining springs: radial and tangential gaps g = u_drum - u_shoe at the contact centroids,
  interpolated on the friction surfaces (stiffness k_n, Eq. 2);
* hydraulic cylinders: the chord elongation between facing rib end faces of neighbouring shoes;
* backing-plate pads: z and theta displacements of rib patches against the ground.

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
from brakefe.fe.surface import cylindrical_rows, surface_interpolation
from brakefe.fom.contact import ContactGrid
from brakefe.fom.coupling import Gaps, spring_matrix
from brakefe.fom.supports import backing_pad_nodes, rib_end_face_nodes
from brakefe.params import Case

__all__ = ["CouplingOperators", "coupling_operators", "rotation_z"]


def rotation_z(angle: float) -> np.ndarray:
    """Rotation matrix [3 x 3] by ``angle`` [rad] about +z."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


@dataclass(frozen=True, eq=False)
class CouplingOperators:
    """Spring elongations per unit nodal displacement, on the stacked component DOFs.

    Attributes
    ----------
    radial, tangential, axial
        Lining gaps, drum minus shoe, at the contact centroids, shape (M, n_dofs) [-].
    stiffness
        Lining spring stiffnesses k_n [N/m], shape (M,).
    hydraulic
        Cylinder elongations, shape (n_cylinders, n_dofs) [-] (stiffness k_h each).
    ground_z, ground_theta
        Backing-plate spring elongations in z and theta, shape (n_pads x n_shoes, n_dofs) [-]
        (stiffness k_bz, k_bt each).
    blocks
        DOF count of each component block: (drum, shoe, shoe, ...).
    """

    radial: sp.csr_matrix
    tangential: sp.csr_matrix
    stiffness: np.ndarray
    hydraulic: sp.csr_matrix
    ground_z: sp.csr_matrix
    ground_theta: sp.csr_matrix
    blocks: tuple[int, ...]
    axial: sp.csr_matrix

    def supports(self) -> dict[str, sp.csr_matrix]:
        """Support spring elongations by term name (:data:`brakefe.affine.TERM_FACTORS`),
        each of unit stiffness."""
        return {"hydraulic": self.hydraulic, "backing_z": self.ground_z, "backing_theta": self.ground_theta}

    def _modal(self, rows: sp.csr_matrix, drum: np.ndarray, shoe: np.ndarray) -> np.ndarray:
        edges = np.concatenate([[0], np.cumsum(self.blocks)])
        shapes = [drum] + [shoe] * (len(self.blocks) - 1)
        return np.hstack([rows[:, a:b] @ phi for a, b, phi in zip(edges[:-1], edges[1:], shapes)])

    def project(self, drum: np.ndarray, shoe: np.ndarray) -> tuple[Gaps, dict[str, np.ndarray]]:
        """Modal gaps and support matrices for drum and shoe bases (3 n_nodes x n each).

        Returns
        -------
        gaps, and the support matrices per unit stiffness by name (:meth:`supports`).
        """
        gaps = Gaps(self._modal(self.radial, drum, shoe), self._modal(self.tangential, drum, shoe),
                    self.stiffness, self._modal(self.axial, drum, shoe))
        supports = {}
        for name, rows in self.supports().items():
            modal = self._modal(rows, drum, shoe)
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


def coupling_operators(case: Case, grid: ContactGrid, drum: ComponentMesh,
                       shoe: ComponentMesh) -> CouplingOperators:
    """The lining, hydraulic and backing-plate springs of ``case`` on the stacked FE DOFs."""
    angles = np.radians(case.placement.shoe_angles_deg)
    nd, ns = 3 * drum.n_nodes, 3 * shoe.n_nodes
    blocks = (nd,) + (ns,) * len(angles)
    n = sum(blocks)
    dr, dt, dz = cylindrical_rows(surface_interpolation(drum, "friction_surface", grid.centroids()),
                                  grid.theta)
    sr, st, sz = cylindrical_rows(surface_interpolation(shoe, "friction_surface", grid.local_points()),
                                  grid.local_theta)
    radial, tangential, axial = [dr], [dt], [dz]
    for i in range(len(angles)):
        mine = sp.diags((grid.shoe == i).astype(float))
        radial.append(-(mine @ sr))
        tangential.append(-(mine @ st))
        axial.append(-(mine @ sz))
    nodes = shoe.nodes
    tips = {end: rib_end_face_nodes(case, nodes, end) for end in (-1, 1)}
    tip_points = {end: nodes[ids].mean(axis=0) for end, ids in tips.items()}
    order = np.argsort(np.mod(angles, 2 * np.pi))
    # hydraulic cylinders: from the +end of each shoe to the -end of the next one (ccw)
    cylinders = []
    for a, b in zip(order, np.roll(order, -1)):
        ra, rb = rotation_z(angles[a]), rotation_z(angles[b])
        d = rb @ tip_points[-1] - ra @ tip_points[1]
        d /= np.linalg.norm(d)
        cylinders.append(_node_rows(n, nd + a * ns, tips[1], -(d @ ra))
                         + _node_rows(n, nd + b * ns, tips[-1], d @ rb))
    # backing plate: z and theta springs to ground at three pads per shoe (shoe frame)
    ground_z, ground_theta = [], []
    for pad in backing_pad_nodes(case, nodes):
        theta = np.arctan2(nodes[pad, 1].mean(), nodes[pad, 0].mean())
        e_t = np.array([-np.sin(theta), np.cos(theta), 0.0])
        for i in range(len(angles)):
            ground_z.append(_node_rows(n, nd + i * ns, pad, np.array([0.0, 0.0, 1.0])))
            ground_theta.append(_node_rows(n, nd + i * ns, pad, e_t))
    return CouplingOperators(
        radial=sp.hstack(radial).tocsr(), tangential=sp.hstack(tangential).tocsr(),
        stiffness=grid.stiffness, hydraulic=sp.vstack(cylinders).tocsr(),
        ground_z=sp.vstack(ground_z).tocsr(), ground_theta=sp.vstack(ground_theta).tocsr(), blocks=blocks,
        axial=sp.hstack(axial).tocsr(),
    )

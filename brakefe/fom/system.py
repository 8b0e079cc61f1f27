"""The assembled brake: the whole FE system without component-mode truncation.

The component stiffness and mass matrices (drum clamped at its bolt holes, both shoes free) are
stacked, and the lining, hydraulic and backing-plate springs of :mod:`brakefe.fom.spring_rows`
are assembled on the nodal DOFs:

    M u'' + (K_s + k A1 + mu k B1 + k_h C1 + C0) u = 0.

* :func:`full_order_system` assembles it and finds its half-turn classes
  (:mod:`brakefe.fom.symmetry`);
* :func:`regridded`: the same brake on another contact grid;
* :func:`full_order_eigenvalues`: the complex eigenvalues s = -lambda^2 nearest a target
  frequency, by shift-invert Arnoldi on the sparse non-symmetric system -- the truth for a given
  mesh, affordable on coarse meshes.

Its coupled modes and the reduced model projected on them: :mod:`brakefe.rom.coupled_modes`.
"""

from __future__ import annotations

import dataclasses
import os
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from brakefe.affine import TERM_FACTORS, case_values, coefficient
from brakefe.fe import pardiso
from brakefe.fe.component_mesh import ComponentMesh
from brakefe.fe.elasticity import assemble
from brakefe.fe.modal import component_materials
from brakefe.fom.contact import ContactGrid, contact_grid
from brakefe.fom.spring_rows import coupling_operators
from brakefe.fom.symmetry import HalfTurnSplit, fe_half_turn_split
from brakefe.params import Case

__all__ = ["FullOrderSystem", "full_order_system", "full_order_eigenvalues", "lining_fe_matrices", "regridded"]


@dataclass(frozen=True, eq=False)
class FullOrderSystem:
    """Sparse matrices of the whole brake on its free DOFs (drum, shoe 1, shoe 2, ...).

    Attributes
    ----------
    structure, mass
        Block-diagonal component stiffness [N/m] and mass [kg].
    a1, b1
        Lining springs at k = 1 and friction per unit mu [N/m].
    supports
        Support springs of unit stiffness by term name (``hydraulic``, ``backing_z``,
        ``backing_theta``) [-].
    values
        The case's nominal parameter values (k; k_h, k_bz, k_bt [N/m]).
    drum_radial, shoe_radial
        Radial displacement of the drum surface and of each shoe's lining face at the contact
        centroids, per free DOF, shape (M, n_dofs) (for the shoes' phases).
    tangential, axial
        Tangential and axial gaps (drum minus lining) at the contact centroids per free DOF,
        shape (M, n_dofs) (for the friction damping).
    contact_area
        Contact element areas [m^2], shape (M,).
    contact_shoe
        Shoe index of each contact centroid, shape (M,).
    grid
        The contact grid.
    split
        The half-turn symmetry classes of the DOFs (:func:`brakefe.fom.symmetry.fe_half_turn_split`),
        or None for a brake that is not half-turn symmetric.
    drum_mesh, shoe_mesh
        The component meshes (every shoe uses the shoe mesh in its own frame).
    drum_free
        The drum's free DOFs (3 * node + direction), the first ``drum_free.size`` system DOFs.
    masses
        Component masses [kg] (``drum``, ``shoe``).
    timings
        Wall time [s] of assembly.
    """

    structure: sp.csc_matrix
    mass: sp.csc_matrix
    a1: sp.csc_matrix
    b1: sp.csc_matrix
    supports: dict
    values: dict
    drum_radial: sp.csr_matrix
    shoe_radial: sp.csr_matrix
    tangential: sp.csr_matrix
    axial: sp.csr_matrix
    contact_area: np.ndarray
    contact_shoe: np.ndarray
    grid: ContactGrid
    split: HalfTurnSplit | None
    drum_mesh: ComponentMesh
    shoe_mesh: ComponentMesh
    drum_free: np.ndarray
    masses: dict
    timings: dict

    @property
    def n_dofs(self) -> int:
        """Number of free DOFs."""
        return int(self.structure.shape[0])

    @property
    def free_fe_dofs(self) -> np.ndarray:
        """Index of every free DOF among all FE DOFs (drum nodes, then each shoe's)."""
        nd = 3 * self.drum_mesh.n_nodes
        return np.concatenate([self.drum_free, nd + np.arange(self.n_dofs - self.drum_free.size)])

    def dof_map(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Component (0 drum, 1.. shoe number), node (in that component's mesh) and direction
        (0, 1, 2 = x, y, z: the drum frame for the drum, each shoe's own frame for a shoe) of
        every free DOF, each shape (n_dofs,)."""
        ns = 3 * self.shoe_mesh.n_nodes
        n_shoes = (self.n_dofs - self.drum_free.size) // ns
        local = np.concatenate([self.drum_free] + [np.arange(ns)] * n_shoes)
        component = np.concatenate([np.zeros(self.drum_free.size, dtype=int)]
                                   + [np.full(ns, i + 1) for i in range(n_shoes)])
        return component, local // 3, local % 3

    @property
    def k(self) -> float:
        """Nominal lining stiffness scale."""
        return self.values["k"]

    @property
    def k_h(self) -> float:
        """Nominal hydraulic stiffness [N/m]."""
        return self.values["k_h"]

    def support_stiffness(self, **values: float | None) -> sp.csc_matrix:
        """sum of k_s C_s over the supports (nominal stiffnesses unless given) [N/m]."""
        at = {**self.values, **{n: v for n, v in values.items() if v is not None}}
        out = sp.csc_matrix(self.structure.shape)
        for name, c in self.supports.items():
            out = out + coefficient(TERM_FACTORS[name], at) * c
        return sp.csc_matrix(out)

    def stiffness(self, mu: float, k: float | None = None, k_h: float | None = None) -> sp.csc_matrix:
        """K_s + k A1 + mu k B1 + sum of the supports (nominal k, k_h if None)."""
        k = self.k if k is None else k
        return sp.csc_matrix(self.structure + k * self.a1 + (mu * k) * self.b1 + self.support_stiffness(k_h=k_h))



def lining_fe_matrices(case: Case, ops) -> tuple[sp.csr_matrix, sp.csr_matrix]:
    """Lining springs at k = 1 (A1) and friction per unit mu (B1) on all FE DOFs of the
    coupling operators ``ops`` (:func:`brakefe.fom.spring_rows.coupling_operators`) [N/m]."""
    kr = sp.diags(ops.stiffness) @ ops.radial
    a1 = ops.radial.T @ kr
    b1 = -(ops.tangential.T @ kr) * (1.0 if case.placement.rotation == "ccw" else -1.0)
    return sp.csr_matrix(a1), sp.csr_matrix(b1)


def _radial_rows(ops, nd: int, free: np.ndarray) -> tuple[sp.csr_matrix, sp.csr_matrix]:
    """Radial displacement of the drum surface and of the lining faces at the contact centroids
    per free DOF (``nd``: the drum's DOFs, first in the FE numbering of ``ops``)."""
    radial = ops.radial.tocsc()
    drum = sp.hstack([radial[:, :nd], sp.csr_matrix((radial.shape[0], radial.shape[1] - nd))])
    return sp.csr_matrix(drum)[:, free], sp.csr_matrix(drum - radial)[:, free]


def _contact_rows(ops, grid: ContactGrid, free: np.ndarray) -> dict:
    """The contact rows of a :class:`FullOrderSystem` on the free DOFs (``free``) of ``ops``."""
    drum_radial, shoe_radial = _radial_rows(ops, ops.blocks[0], free)
    return {"drum_radial": drum_radial, "shoe_radial": shoe_radial,
            "tangential": sp.csr_matrix(ops.tangential)[:, free], "axial": sp.csr_matrix(ops.axial)[:, free],
            "contact_area": np.asarray(grid.area, dtype=float), "contact_shoe": grid.shoe, "grid": grid}


def _mass(m: sp.spmatrix) -> float:
    """Total mass [kg] of a consistent mass matrix on (x, y, z) nodal DOFs: u_x^T M u_x."""
    ex = np.zeros(m.shape[0])
    ex[0::3] = 1.0
    return float(ex @ (m @ ex))


def full_order_system(case: Case, drum: ComponentMesh, shoe: ComponentMesh,
                      grid: ContactGrid | None = None) -> FullOrderSystem:
    """Assemble the whole brake of ``case`` on the given component meshes."""
    t0 = time.perf_counter()
    grid = contact_grid(case) if grid is None else grid
    # the two assemblies overlap in two threads (numpy releases the GIL in the element kernel):
    # nominal meshes 9.1 -> 6.8 s
    with ThreadPoolExecutor(max_workers=2) as pool:
        jobs = [pool.submit(assemble, mesh, component_materials(case, name))
                for mesh, name in ((drum, "drum"), (shoe, "shoe"))]
        (kd, md), (ks, ms) = (job.result() for job in jobs)
    n_shoes = len(case.placement.shoe_angles_deg)
    ops = coupling_operators(case, grid, drum, shoe)
    free = np.concatenate([drum.free_dofs("clamp"), kd.shape[0] + np.arange(n_shoes * ks.shape[0])])

    def on_free(a: sp.spmatrix) -> sp.csc_matrix:
        return sp.csc_matrix(sp.csr_matrix(a)[free][:, free])

    a1, b1 = lining_fe_matrices(case, ops)
    supports = {name: on_free(rows.T @ rows) for name, rows in ops.supports().items()}
    nd = kd.shape[0]
    structure = on_free(sp.block_diag([kd] + [ks] * n_shoes))
    mass = on_free(sp.block_diag([md] + [ms] * n_shoes))
    a1, b1 = on_free(a1), on_free(b1)
    t1 = time.perf_counter()
    split = None
    if n_shoes == 2:
        split = fe_half_turn_split(drum.nodes, free[free < nd], ks.shape[0],
                                   (structure, mass, a1, b1, *supports.values()))
    return FullOrderSystem(
        structure=structure, mass=mass, a1=a1, b1=b1, supports=supports, values=case_values(case),
        **_contact_rows(ops, grid, free),
        split=split,
        drum_mesh=drum, shoe_mesh=shoe, drum_free=free[free < nd],
        masses={"drum": _mass(md), "shoe": _mass(ms)},
        timings={"assemble": t1 - t0, "symmetry": time.perf_counter() - t1},
    )


def regridded(system: FullOrderSystem, case: Case) -> FullOrderSystem:
    """``system`` with the lining springs of ``case``'s contact grid (e.g. the doubled grid); the
    component matrices, supports and symmetry classes are kept (the classes only if the new lining
    matrices commute with the half-turn rotation as well)."""
    grid = contact_grid(case)
    ops = coupling_operators(case, grid, system.drum_mesh, system.shoe_mesh)
    free = system.free_fe_dofs
    a1, b1 = (sp.csc_matrix(x[free][:, free]) for x in lining_fe_matrices(case, ops))
    split = system.split
    if split is not None:
        split = fe_half_turn_split(system.drum_mesh.nodes, system.drum_free,
                                   (system.n_dofs - system.drum_free.size) // 2, (a1, b1))
    return dataclasses.replace(system, a1=a1, b1=b1, **_contact_rows(ops, grid, free), split=split)


def full_order_eigenvalues(system: FullOrderSystem, mu: float, target_hz: float, n: int = 12,
                           k: float | None = None, k_h: float | None = None) -> np.ndarray:
    """The ``n`` eigenvalues s of M^-1 K(mu) nearest (2 pi target_hz)^2, by sparse shift-invert
    Arnoldi (s = omega^2 for a stable mode; a merged pair is s, conj(s)). Sorted by Re s.

    K(mu) - sigma M is factorised by PARDISO's non-symmetric LU where MKL is available (about 10x
    faster than SuperLU on the coarse test meshes), else by SuperLU."""
    sigma = (2 * np.pi * target_hz) ** 2
    kmu = system.stiffness(mu, k, k_h)
    opinv = None
    if pardiso.available() and os.environ.get("BRAKEFE_SOLVER", "auto") != "superlu":
        lu = pardiso.Pardiso(kmu - sigma * system.mass, symmetric=False)
        opinv = spla.LinearOperator(kmu.shape, matvec=lu.solve, dtype=np.float64)
    s = spla.eigs(kmu, k=n, M=system.mass, sigma=sigma, which="LM", OPinv=opinv,
                  return_eigenvectors=False, tol=1e-12)
    return s[np.argsort(s.real)]

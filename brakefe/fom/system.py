"""The assembled brake: the whole FE system without component-mode truncation.

The component stiffness and mass matrices of the assembly's parts (:mod:`brakefe.fom.assembly`:
for the drum brake, the drum clamped at its bolt holes and both shoes free) are stacked, and the
lining springs and supports of :mod:`brakefe.fom.spring_rows` are assembled on the nodal DOFs:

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
from brakefe.fe.components import component
from brakefe.fe.modal import component_materials
from brakefe.fom.assembly import Assembly
from brakefe.fom.brake import brake_assembly
from brakefe.fom.contact import ContactGrid, contact_grid
from brakefe.fom.spring_rows import CouplingOperators, component_node_sets, coupling_operators
from brakefe.fom.symmetry import HalfTurnSplit, fe_half_turn_split
from brakefe.params import Case

__all__ = ["FullOrderSystem", "full_order_system", "full_order_eigenvalues", "lining_fe_matrices", "regridded"]


@dataclass(frozen=True, eq=False)
class FullOrderSystem:
    """Sparse matrices of a whole brake on its free DOFs (its parts in the assembly's order).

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
    rotor_radial, stator_radial
        Displacement across the interface of the rotor surface and of the lining face (outward
        positive) at the contact centroids, per free DOF, shape (M, n_dofs) (for the phases).
    tangential, axial
        Tangential and axial gaps (rotor minus lining) at the contact centroids per free DOF,
        shape (M, n_dofs) (for the friction damping).
    contact_area
        Contact element areas [m^2], shape (M,).
    contact_interface
        Interface index of each contact centroid, shape (M,).
    grid
        The contact grid.
    split
        The half-turn symmetry classes of the DOFs (:func:`brakefe.fom.symmetry.fe_half_turn_split`),
        or None for a brake that is not half-turn symmetric.
    assembly
        The brake: its parts, interfaces and supports.
    meshes
        The mesh of each component, by component name (each part uses its component's mesh in
        its own frame).
    part_free
        Each part's free DOFs (3 * node + direction in its mesh), in system order.
    node_sets
        The named node sets of each component, by component name.
    masses
        Component masses [kg], by component name.
    timings
        Wall time [s] of assembly.
    """

    structure: sp.csc_matrix
    mass: sp.csc_matrix
    a1: sp.csc_matrix
    b1: sp.csc_matrix
    supports: dict
    values: dict
    rotor_radial: sp.csr_matrix
    stator_radial: sp.csr_matrix
    tangential: sp.csr_matrix
    axial: sp.csr_matrix
    contact_area: np.ndarray
    contact_interface: np.ndarray
    grid: ContactGrid
    split: HalfTurnSplit | None
    assembly: Assembly
    meshes: dict
    part_free: tuple
    node_sets: dict
    masses: dict
    timings: dict

    @property
    def n_dofs(self) -> int:
        """Number of free DOFs."""
        return int(self.structure.shape[0])

    def part_dofs(self, index: int) -> slice:
        """The system DOFs of part ``index`` (a contiguous block)."""
        edges = np.cumsum([0] + [f.size for f in self.part_free])
        return slice(int(edges[index]), int(edges[index + 1]))

    def component_dofs(self, component: str) -> np.ndarray:
        """The system DOFs of every part of ``component``."""
        blocks = [self.part_dofs(i) for i, p in enumerate(self.assembly.parts) if p.component == component]
        return np.concatenate([np.arange(b.start, b.stop) for b in blocks])

    @property
    def free_fe_dofs(self) -> np.ndarray:
        """Index of every free DOF among all FE DOFs (each part's nodes, in order)."""
        sizes = [3 * self.meshes[p.component].n_nodes for p in self.assembly.parts]
        return np.concatenate([o + f for o, f in zip(np.cumsum([0] + sizes[:-1]), self.part_free)])

    def dof_map(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Part (its index in the assembly), node (in that part's mesh) and direction (0, 1, 2 =
        x, y, z in the part's own frame) of every free DOF, each shape (n_dofs,)."""
        local = np.concatenate(self.part_free)
        part = np.concatenate([np.full(f.size, i) for i, f in enumerate(self.part_free)])
        return part, local // 3, local % 3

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


def lining_fe_matrices(ops: CouplingOperators, rotation: str) -> tuple[sp.csr_matrix, sp.csr_matrix]:
    """Lining springs at k = 1 (A1) and friction per unit mu (B1) on all FE DOFs of the
    coupling operators ``ops`` (:func:`brakefe.fom.spring_rows.coupling_operators`) [N/m], for
    rotors turning ``rotation`` (``"ccw"`` or ``"cw"`` seen from +z)."""
    kr = sp.diags(ops.stiffness) @ ops.radial
    a1 = ops.radial.T @ kr
    b1 = -(ops.tangential.T @ kr) * (1.0 if rotation == "ccw" else -1.0)
    return sp.csr_matrix(a1), sp.csr_matrix(b1)


def _contact_rows(ops: CouplingOperators, assembly: Assembly, grid: ContactGrid, free: np.ndarray) -> dict:
    """The contact rows of a :class:`FullOrderSystem` on the free DOFs (``free``) of ``ops``:
    the radial rows split into the rotors' columns and the stators' (sign turned: outward)."""
    edges = np.cumsum([0] + list(ops.blocks))
    on_rotor = np.zeros(ops.radial.shape[1])
    for i, p in enumerate(assembly.parts):
        if p.name in assembly.rotors:
            on_rotor[edges[i]:edges[i + 1]] = 1.0
    radial = ops.radial.tocsc()
    rotor = sp.csr_matrix(radial @ sp.diags(on_rotor))
    stator = sp.csr_matrix(rotor - radial)
    rotor.eliminate_zeros()
    stator.eliminate_zeros()
    return {"rotor_radial": rotor[:, free], "stator_radial": stator[:, free],
            "tangential": sp.csr_matrix(ops.tangential)[:, free], "axial": sp.csr_matrix(ops.axial)[:, free],
            "contact_area": np.asarray(grid.area, dtype=float), "contact_interface": grid.interface, "grid": grid}


def _mass(m: sp.spmatrix) -> float:
    """Total mass [kg] of a consistent mass matrix on (x, y, z) nodal DOFs: u_x^T M u_x."""
    ex = np.zeros(m.shape[0])
    ex[0::3] = 1.0
    return float(ex @ (m @ ex))


def full_order_system(case: Case, meshes: dict[str, ComponentMesh], grid: ContactGrid | None = None,
                      assembly: Assembly | None = None) -> FullOrderSystem:
    """Assemble the whole brake on the given component meshes (by component name).

    Parameters
    ----------
    case
        Materials, node-set rules of its components and nominal parameter values.
    meshes
        The mesh of every component of the assembly.
    grid
        The contact grid (default: the assembly's uniform grid).
    assembly
        The brake (default: the one ``case`` describes, :func:`brakefe.fom.brake.brake_assembly`).
    """
    t0 = time.perf_counter()
    assembly = brake_assembly(case) if assembly is None else assembly
    grid = contact_grid(assembly) if grid is None else grid
    names = assembly.components
    # the component assemblies overlap in two threads (numpy releases the GIL in the element
    # kernel): nominal meshes 9.1 -> 6.8 s
    with ThreadPoolExecutor(max_workers=2) as pool:
        jobs = [pool.submit(assemble, meshes[c], component_materials(case, c)) for c in names]
        matrices = dict(zip(names, (job.result() for job in jobs)))
    node_sets = component_node_sets(case, assembly, meshes)
    ops = coupling_operators(assembly, grid, meshes, node_sets)
    part_free = tuple(meshes[p.component].free_dofs(component(p.component).clamp) for p in assembly.parts)
    offsets = np.cumsum([0] + list(ops.blocks[:-1]))
    free = np.concatenate([o + f for o, f in zip(offsets, part_free)])

    def on_free(a: sp.spmatrix) -> sp.csc_matrix:
        return sp.csc_matrix(sp.csr_matrix(a)[free][:, free])

    a1, b1 = lining_fe_matrices(ops, assembly.rotation)
    supports = {name: on_free(rows.T @ rows) for name, rows in ops.supports.items()}
    structure = on_free(sp.block_diag([matrices[p.component][0] for p in assembly.parts]))
    mass = on_free(sp.block_diag([matrices[p.component][1] for p in assembly.parts]))
    a1, b1 = on_free(a1), on_free(b1)
    t1 = time.perf_counter()
    split = fe_half_turn_split(assembly, meshes, part_free, (structure, mass, a1, b1, *supports.values()))
    return FullOrderSystem(
        structure=structure, mass=mass, a1=a1, b1=b1, supports=supports, values=case_values(case),
        **_contact_rows(ops, assembly, grid, free),
        split=split, assembly=assembly, meshes=dict(meshes), part_free=part_free, node_sets=node_sets,
        masses={c: _mass(m) for c, (_, m) in matrices.items()},
        timings={"assemble": t1 - t0, "symmetry": time.perf_counter() - t1},
    )


def regridded(system: FullOrderSystem, case: Case) -> FullOrderSystem:
    """``system`` with the lining springs of ``case``'s contact grid (e.g. the doubled grid); the
    component matrices, supports and symmetry classes are kept (the classes only if the new lining
    matrices commute with the half-turn rotation as well)."""
    assembly = brake_assembly(case)
    grid = contact_grid(assembly)
    ops = coupling_operators(assembly, grid, system.meshes, system.node_sets)
    free = system.free_fe_dofs
    a1, b1 = (sp.csc_matrix(x[free][:, free]) for x in lining_fe_matrices(ops, assembly.rotation))
    split = system.split
    if split is not None:
        split = fe_half_turn_split(assembly, system.meshes, system.part_free, (a1, b1))
    return dataclasses.replace(system, a1=a1, b1=b1, **_contact_rows(ops, assembly, grid, free), split=split,
                               assembly=assembly)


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

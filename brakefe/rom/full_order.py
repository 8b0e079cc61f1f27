"""The brake as one FE system, without component-mode truncation: the layer under the default
model (:mod:`brakefe.rom.whole_brake`) and the reference for the paper's reduced model.

The component stiffness and mass matrices (drum clamped at its bolt holes, both shoes free) are
stacked, and the lining, hydraulic and backing-plate springs of :mod:`brakefe.rom.spring_rows` are
assembled on the nodal DOFs:

    M u'' + (K_s + k A1 + mu k B1 + k_h C1 + C0) u = 0.

* :func:`full_order_system` assembles it and finds its half-turn classes;
* :func:`coupled_modes` computes its lowest real modes at mu = 0 (block Lanczos on each class) and
  :func:`coupled_mode_model` projects the system on them (the subspace method of commercial
  brake-squeal solvers): the basis already satisfies the stiff lining coupling, which
  free-interface component modes do not, so only the friction matrix is truncated;
* :func:`regridded` and :func:`enriched_modes` give the same brake on another contact grid and a
  Ritz basis for it from the nominal modes;
* :func:`full_order_eigenvalues`: the complex eigenvalues s = -lambda^2 nearest a target
  frequency, by shift-invert Arnoldi on the sparse non-symmetric system -- the truth for a given
  mesh, affordable on coarse meshes.
"""

from __future__ import annotations

import dataclasses
import logging
import os
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from brakefe.fe import pardiso
from brakefe.fe.component_mesh import ComponentMesh
from brakefe.fe.eigen import m_orthonormalise
from brakefe.fe.elasticity import assemble
from brakefe.fe.modal import component_materials, solve_modes
from brakefe.fe.solver import factorise
from brakefe.params import Case
from brakefe.progress import solves
from brakefe.rom.affine import AffineOperator, Term, coefficient
from brakefe.rom.contact import ContactGrid, contact_grid, phase_correlation
from brakefe.rom.damping import DampingBasis, friction_sums
from brakefe.rom.model import TERM_FACTORS, ReducedModel, case_values, lining_terms, support_terms
from brakefe.rom.spring_rows import coupling_operators
from brakefe.rom.symmetry import COUPLED_CLASS_LABELS, HalfTurnSplit, fe_half_turn_split

__all__ = [
    "FullOrderSystem",
    "full_order_system",
    "coupled_modes",
    "coupled_mode_model",
    "full_order_eigenvalues",
    "shoe_phases",
    "lining_fe_matrices",
    "regridded",
    "enriched_modes",
]

_log = logging.getLogger(__name__)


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
        The half-turn symmetry classes of the DOFs (:func:`brakefe.rom.symmetry.fe_half_turn_split`),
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

    def damping_basis(self, basis: np.ndarray, structure: np.ndarray | None = None) -> DampingBasis:
        """What the damping terms on ``basis`` (M-orthonormal columns, (n_dofs, N)) are made of:
        the drum's block of the mass and structural stiffness projected on it, the shoes' the
        rest (the identity, and ``structure``: the projected structural stiffness, computed here
        if not given), and the friction-damping sums of the contact elements."""
        nd = self.drum_free.size
        x = basis[:nd]

        def drum(a: sp.spmatrix) -> np.ndarray:
            p = x.T @ (a[:nd, :nd] @ x)
            return 0.5 * (p + p.T)

        if structure is None:
            structure = basis.T @ (self.structure @ basis)
        structure = 0.5 * (structure + structure.T)
        mass, stiffness = drum(self.mass), drum(self.structure)
        slope, slip = friction_sums(np.asarray(self.tangential @ basis), np.asarray(self.axial @ basis),
                                    self.contact_area)
        return DampingBasis(mass, stiffness, np.eye(basis.shape[1]) - mass, structure - stiffness, slope, slip)


def lining_fe_matrices(case: Case, ops) -> tuple[sp.csr_matrix, sp.csr_matrix]:
    """Lining springs at k = 1 (A1) and friction per unit mu (B1) on all FE DOFs of the
    coupling operators ``ops`` (:func:`brakefe.rom.spring_rows.coupling_operators`) [N/m]."""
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


def enriched_modes(system: FullOrderSystem, guess: np.ndarray, classes: np.ndarray,
                   n_modes: int, corrections: dict | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The lowest ``n_modes`` modes of ``system`` at mu = 0 by Rayleigh-Ritz on
    span[X, (K - sigma M)^{-1} M X], X = ``guess`` (the modes of a nearby system, e.g. of the
    nominal contact grid): one block inverse-iteration step instead of a new eigen-solve. Per
    half-turn class where both systems have them (``classes`` +1 / -1 of each guess column).

    ``corrections`` (class sign -> directions in class coordinates, one per guess of the class
    in order; :func:`coupled_modes` with ``perturbation``) replaces that step by its first-order
    form (K0 - sigma M)^{-1} (K - K0) X with the nearby system's factorisation K0: no new
    factorisation. The two differ by second-order terms of K - K0 (the doubled contact grid:
    mu_cr within 0.4 % of each other, tests).

    Returns omega2 (n_modes,), M-orthonormal vectors (n_dofs, n_modes) and their classes.
    """
    k = system.stiffness(0.0)
    parts = ([(system.split.in_phase, 1), (system.split.anti_phase, -1)]
             if system.split is not None and np.all(classes != 0) else [(None, 0)])
    keep = slice(0, min(guess.shape[1], n_modes + 16))  # the lowest guesses suffice
    guess, classes = guess[:, keep], np.asarray(classes)[keep]
    found = []
    for t, sign in parts:
        x = guess[:, classes == sign] if t is not None else guess
        kc, mc = (sp.csr_matrix(k), sp.csr_matrix(system.mass)) if t is None else (
            sp.csr_matrix(t.T @ (a @ t)) for a in (k, system.mass))
        xc = x if t is None else t.T @ x
        mx = mc @ xc
        if corrections is not None and sign in corrections:
            w = np.array(corrections[sign][:, :xc.shape[1]])
        else:
            sigma = -1e-7 * float(np.median(kc.diagonal() / mc.diagonal()))
            op, _ = factorise(kc - sigma * mc)
            w = op.matmat(mx)
        for _ in range(2):  # the new directions, M-orthogonal to the guess
            w -= xc @ (mx.T @ w)
        q, mq, _ = m_orthonormalise(w, mc @ w)
        v = np.column_stack([xc, q])
        kr, mr = v.T @ (kc @ v), v.T @ np.column_stack([mx, mq])
        w, q = sla.eigh(0.5 * (kr + kr.T), 0.5 * (mr + mr.T))
        w, vec = w[:n_modes], v @ q[:, :n_modes]
        found.append((w, vec, t, sign))
    return _lowest_of_classes(found, n_modes, system.n_dofs)


def _lowest_of_classes(found: list, n_modes: int, n_dofs: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The ``n_modes`` lowest of several classes' eigenpairs, lifted to the full DOFs.

    ``found``: per class (omega2 (m,), vectors in class coordinates (n_class, m), basis T of the
    class (sparse, or None for full-size vectors), class sign)."""
    omega2 = np.concatenate([f[0] for f in found])
    order = np.argsort(omega2, kind="stable")[:n_modes]
    vectors = np.empty((n_dofs, order.size))
    start = 0
    for w, vec, t, _ in found:
        cols = np.flatnonzero((order >= start) & (order < start + w.size))
        picked = vec[:, order[cols] - start]
        vectors[:, cols] = picked if t is None else t @ picked
        start += w.size
    classes = np.concatenate([np.full(f[0].size, f[3]) for f in found])
    return omega2[order], vectors, classes[order]


#: Lanczos tolerance of the coupled modes (relative residual in the shift-inverted operator):
#: after the refinement step the frequencies agree with a 1e-8 solve to 1.1e-10 (nominal) and
#: with the unsplit solve to 2.4e-9 in omega^2 (coarse test); 1e-6 costs ~18 % more solves.
REFERENCE_TOL = 1e-4
#: Lanczos solves per wanted coupled mode at REFERENCE_TOL, for the progress estimate (the coarse
#: whole brake of the tests: 510 solves for 2 x 68 modes, 3.75 per mode).
EXPECTED_SOLVES = 4


def coupled_modes(system: FullOrderSystem, n_modes: int,
                  perturbation: sp.spmatrix | None = None) -> tuple[np.ndarray, np.ndarray, dict]:
    """The ``n_modes`` lowest real modes of the coupled brake at mu = 0 (nominal k, k_h).

    A half-turn symmetric brake (``system.split``) is solved as its two half-size classes, which
    together hold every mode: each class is asked for half the modes plus a margin, and for more
    until the lowest ``n_modes`` of the union are certainly all found (every class's highest
    computed frequency lies above the n-th lowest). Otherwise the whole system is solved.

    ``perturbation`` (a stiffness change dK on the free DOFs, e.g. of the doubled contact grid):
    while each class's factorisation is at hand, also the first-order corrections
    (K - sigma M)^-1 dK X of its modes, for :func:`enriched_modes` (``info["corrections"]``:
    class sign -> directions in class coordinates).

    Returns
    -------
    omega2 (n_modes,) [rad^2/s^2], M-orthonormal modes (n_dofs, n_modes), and solver facts
    (``timings``: factorise, lanczos, refine summed over the classes; ``classes``: +1 in-phase,
    -1 anti-phase, 0 unknown, per mode; ``n_solves``).
    """
    say = _log.info
    # the coupled brake may keep zero modes (the shoes' axial slide and spin without backing
    # plate): shift below zero, as for a free body
    k = system.stiffness(0.0)
    if system.split is None:
        omega2, psi, info = solve_modes(k, system.mass, n_modes, semidefinite=True, tol=REFERENCE_TOL)
        return omega2, psi, {**info, "classes": np.zeros(n_modes, dtype=int)}
    parts = []
    corrections = {}
    for (name, t), sign in zip(system.split.blocks(), (1, -1)):
        kc, mc = (sp.csc_matrix(t.T @ (x @ t)) for x in (k, system.mass))
        want = min(n_modes // 2 + 8, kc.shape[0] - 1)
        dk = None if perturbation is None else sp.csr_matrix(t.T @ (perturbation @ t))
        parts.append([name, t, kc, mc, sign, want, None, dk])
    del k
    timings = {"factorise": 0.0, "lanczos": 0.0, "refine": 0.0}
    n_solves = 0
    while True:
        for part in parts:
            name, t, kc, mc, sign, want, done, dk = part
            if done is not None and done[0].size >= want:
                continue
            say(f"reference: {want} coupled modes of the {name.replace('_', '-')} class "
                f"({kc.shape[0]} DOFs)")
            also = None if dk is None else (lambda solve, x, dk=dk: solve.matmat(dk @ x))
            task = f"{name.replace('_', '-')} class"
            w, x, info = solve_modes(kc, mc, want, semidefinite=True, tol=REFERENCE_TOL, also=also,
                                     on_solve=lambda n, task=task, want=want: solves(task, n, EXPECTED_SOLVES * want))
            if dk is not None:
                corrections[sign] = info.pop("also")
            for stage, value in info["timings"].items():
                timings[stage] = timings.get(stage, 0.0) + value
            n_solves += info.get("n_solves", 0)
            part[6] = (w, x)
        omega2 = np.concatenate([p[6][0] for p in parts])
        nth = np.sort(omega2)[n_modes - 1]
        short = [p for p in parts if p[6][0][-1] <= nth and p[5] < p[2].shape[0] - 1]
        if not short:
            break
        for p in short:
            p[5] = min(int(1.5 * p[5]) + 8, p[2].shape[0] - 1)
    omega2, psi, classes = _lowest_of_classes([(p[6][0], p[6][1], p[1], p[4]) for p in parts],
                                              n_modes, system.n_dofs)
    info = {"timings": timings, "classes": classes, "n_solves": n_solves, "solver": "half-turn classes",
            "corrections": corrections}
    return omega2, psi, info


def coupled_mode_model(system: FullOrderSystem, basis: np.ndarray,
                       classes: np.ndarray | None = None) -> ReducedModel:
    """Galerkin projection of the full system on ``basis`` (M-orthonormal columns, e.g. the
    coupled modes of :func:`coupled_modes` or the first of them).

    The basis is that of the nominal parameters; the projected model keeps every term of the
    system (structure, lining, friction, each support per unit stiffness), so it stays affine in
    all parameters (a Ritz basis, exact at the nominal point for mu = 0). Labels
    ``(COUPLED_CLASS_LABELS[class], i)``: with the half-turn class of each mode (``classes``,
    +1 / -1) the model splits into its exact blocks (:func:`brakefe.rom.symmetry.half_turn_blocks`);
    without, ``("coupled", i)``.
    """

    def project(a: sp.spmatrix) -> np.ndarray:
        return basis.T @ (a @ basis)

    def symmetric(a: sp.spmatrix) -> np.ndarray:
        p = project(a)
        return 0.5 * (p + p.T)

    n = basis.shape[1]
    classes = np.zeros(n, dtype=int) if classes is None else np.asarray(classes, dtype=int)
    terms = (Term("structure", symmetric(system.structure)),
             *lining_terms(symmetric(system.a1), project(system.b1)),
             *support_terms({name: symmetric(c) for name, c in system.supports.items()}))
    return ReducedModel(
        AffineOperator(terms),
        tuple((COUPLED_CLASS_LABELS[int(c)], i + 1) for i, c in enumerate(classes)),
        system.values,
    )


def shoe_phases(system: FullOrderSystem, vectors: np.ndarray) -> np.ndarray:
    """+1 (shoes in phase), -1 (anti-phase) or 0 (mixed) per column of ``vectors`` (n_dofs x n),
    by the correlation of the two shoes' radial fields (:func:`brakefe.rom.contact.phase_correlation`, as
    :meth:`brakefe.rom.reductor.Reduction.phases` reads them for a component-mode model); all 0
    unless there are two shoes."""
    if np.unique(system.contact_shoe).size != 2:
        return np.zeros(vectors.shape[1], dtype=int)
    return phase_correlation(system.drum_radial, system.shoe_radial, system.contact_shoe, vectors)[0]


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

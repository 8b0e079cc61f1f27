"""Component modal analysis: clamped drum, free-free shoe, mass-normalised modes.

The generalised eigenproblem K phi = omega^2 M phi is solved by block shift-invert Lanczos
(:func:`brakefe.fe.eigen.block_lanczos`) on a sparse factorisation of K - sigma M
(:func:`brakefe.fe.solver.factorise`), followed by a Rayleigh-Ritz step with K and M in the
converged subspace, so that Phi^T M Phi = I and Phi^T K Phi = diag(omega^2) hold to round-off. For a free body
the shift is negative (K - sigma M is then positive definite), and the six rigid-body modes are
returned as exact M-orthonormal translations and rotations.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass, field, replace
from typing import Any, Callable, Mapping, Sequence

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from brakefe.errors import BrakefeError
from brakefe.fe.elasticity import Constitutive, assemble, constitutive_for
from brakefe.fe.component_mesh import ComponentMesh
from brakefe.fe.eigen import block_lanczos
from brakefe.fe.solver import factorise
from brakefe.params import Case

__all__ = [
    "ComponentModes",
    "ModalError",
    "solve_modes",
    "rigid_body_modes",
    "component_materials",
    "component_modes",
    "component_residuals",
    "residual_vectors",
    "stiffness_shift",
]

#: A computed mode counts as rigid-body if its frequency is below this fraction of the first
#: elastic frequency.
RIGID_TOL = 1e-3

_log = logging.getLogger(__name__)


class ModalError(BrakefeError, RuntimeError):
    """The modal analysis failed or gave results that do not pass their own checks."""


@dataclass(frozen=True, eq=False)
class ComponentModes:
    """Mass-normalised modes of one component.

    Attributes
    ----------
    mesh
        The mesh the shapes live on.
    omega2
        Eigenvalues omega^2 [rad^2/s^2], ascending, shape (n_modes,); exactly 0 for rigid modes.
    shapes
        Mode shapes, shape (3 * n_nodes, n_modes), node-major DOFs (3 * node + component) [m/sqrt(kg)].
    mass
        Total mass [kg].
    n_rigid
        Number of rigid-body modes (6 free-free, 0 clamped); they come first.
    fixed_nodes
        Nodes with all displacements clamped.
    inputs
        The canonical inputs that produced these modes (for the cache and for reports).
    timings
        Wall time [s] per stage (assemble, factorise, lanczos, refine).
    diagnostics
        Solver facts: factorisation used, shift, rigid-body checks (see :func:`solve_modes`).
    residual_omega2, residual_shapes
        Residual-flexibility vectors (None: modes only): static responses to interface loads,
        made M-orthogonal to the modes and to each other and K-diagonal (Rayleigh-Ritz), with
        their Rayleigh quotients [rad^2/s^2] (all above omega2[-1]). Not eigenmodes: they carry
        the quasi-static flexibility that the truncated modes lack (see :func:`residual_vectors`).
    """

    mesh: ComponentMesh
    omega2: np.ndarray
    shapes: np.ndarray
    mass: float
    n_rigid: int
    fixed_nodes: np.ndarray
    inputs: Mapping[str, Any] = field(default_factory=dict)
    timings: Mapping[str, float] = field(default_factory=dict)
    diagnostics: Mapping[str, Any] = field(default_factory=dict)
    residual_omega2: np.ndarray | None = None
    residual_shapes: np.ndarray | None = None

    @property
    def n_residual(self) -> int:
        """Number of residual-flexibility vectors."""
        return 0 if self.residual_omega2 is None else int(self.residual_omega2.size)

    def augmented(self) -> "ComponentModes":
        """The reduction basis: modes followed by the residual vectors, as one set of "modes"
        (M-orthonormal, K-diagonal) for the reduced model."""
        if self.n_residual == 0:
            return self
        return replace(
            self, omega2=np.concatenate([self.omega2, self.residual_omega2]),
            shapes=np.hstack([self.shapes, self.residual_shapes]),
            residual_omega2=None, residual_shapes=None,
        )

    @property
    def frequencies_hz(self) -> np.ndarray:
        """Natural frequencies [Hz]."""
        return np.sqrt(np.maximum(self.omega2, 0.0)) / (2 * np.pi)

    @property
    def n_modes(self) -> int:
        """Number of modes."""
        return int(self.omega2.size)

    def displacement(self, mode: int) -> np.ndarray:
        """Nodal displacement of mode ``mode`` (0-based), shape (n_nodes, 3)."""
        return self.shapes[:, mode].reshape(-1, 3)


def component_materials(case: Case, component: str) -> dict[str, Constitutive]:
    """Volume group -> material for ``component`` of ``case`` (:mod:`brakefe.fe.components`)."""
    from brakefe.fe.components import component as describe

    return {group: constitutive_for(getattr(case, section))
            for group, section in describe(component).materials.items()}


def rigid_body_modes(nodes: np.ndarray, m: sp.spmatrix) -> np.ndarray:
    """Six M-orthonormal rigid-body vectors (3 translations, 3 rotations about the centroid).

    Parameters
    ----------
    nodes
        Node coordinates (n, 3) [m].
    m
        Mass matrix of size 3 n.

    Returns
    -------
    (3 n, 6) array R with R^T M R = I; rotations are about the principal axes of inertia.
    """
    n = len(nodes)
    r = np.zeros((3 * n, 6))
    for i in range(3):
        r[i::3, i] = 1.0
    mass = float(r[:, 0] @ (m @ r[:, 0]))
    # centroid from the translational mass moments: sum_j M (x_j) / mass
    x = nodes.ravel()
    centre = np.array([(r[:, i] @ (m @ (x * r[:, i]))) / mass for i in range(3)])
    rel = nodes - centre
    for axis in range(3):
        r[:, 3 + axis] = np.cross(np.eye(3)[axis], rel).ravel()
    g = r.T @ (m @ r)
    # translations are M-orthogonal to centroidal rotations; diagonalise the inertia block
    vals, vecs = np.linalg.eigh(g[3:, 3:])
    rot = r[:, 3:] @ vecs / np.sqrt(vals)
    return np.column_stack([r[:, :3] / np.sqrt(mass), rot])


def stiffness_shift(k: sp.spmatrix, m: sp.spmatrix, singular: bool) -> float:
    """The shift sigma [rad^2/s^2] of the factorised K - sigma M: 0, or for a stiffness with a
    null space (a free body) negative, of the order of 1e-7 times the median diagonal ratio
    K_ii / M_ii, so that K - sigma M is positive definite."""
    return -1e-7 * float(np.median(k.diagonal() / m.diagonal())) if singular else 0.0


def solve_modes(
    k: sp.spmatrix,
    m: sp.spmatrix,
    n_modes: int,
    *,
    free: np.ndarray | None = None,
    rigid: np.ndarray | None = None,
    tol: float = 1e-10,
    on_solve: Callable[[int], None] | None = None,
    loads: Sequence[np.ndarray] = (),
    semidefinite: bool = False,
    also: Callable[[spla.LinearOperator, np.ndarray], Any] | None = None,
) -> tuple[np.ndarray, np.ndarray, dict[str, Any]]:
    """Lowest ``n_modes`` eigenpairs of K phi = omega^2 M phi, mass-normalised.

    Parameters
    ----------
    k, m
        Stiffness and mass (full size).
    n_modes
        Number of modes, rigid-body modes included.
    free
        DOFs that are not clamped (default: all). Clamped DOFs are zero in the shapes.
    rigid
        For a free body, its exact rigid-body vectors (M-orthonormal, full size). They are
        returned as the first modes with omega^2 = 0.
    tol
        Relative residual of every Lanczos pair in the shift-inverted operator (1e-10:
        residuals ||K phi - omega^2 M phi|| / ||K phi|| well below 1e-8 after the refinement
        step, and nearly coincident modes of a symmetric body separated to round-off).
    on_solve
        Called with the running count of solved right-hand sides (progress display; a block
        Lanczos run takes about two to five per mode).
    loads
        Groups of load vectors (full size, columns) whose residual-flexibility vectors are
        wanted (see :func:`residual_vectors`); they reuse the factorisation.
    semidefinite
        K may have a null space that ``rigid`` does not give (e.g. an assembly of free bodies
        held by springs): factorise K - sigma M with the same small negative shift as a free
        body. Otherwise sigma = 0 unless ``rigid`` is given.
    also
        ``also(solve, modes)`` is called with the factorisation ((K - sigma M)^-1 on the free
        DOFs) and the modes on the free DOFs before the factorisation is freed; its result is
        ``info["also"]`` (e.g. perturbation corrections that reuse the factorisation).

    Returns
    -------
    omega2 (n_modes,), shapes (ndof, n_modes), and a dict: ``timings`` (stage -> wall time
    [s]), ``solver`` (factorisation used), ``shift`` (sigma [rad^2/s^2]) and, for a free body, ``rigid_frequency_ratio`` (largest computed rigid-body frequency over the first elastic
    one) and ``rigid_subspace_sine`` (sine of the largest angle between the computed and the exact
    rigid-body subspaces). With ``loads``, also ``residual_omega2`` and ``residual_shapes``
    (full size), and ``timings["residual"]``.
    """
    ndof = k.shape[0]
    free = np.arange(ndof) if free is None else np.asarray(free)
    kf = sp.csc_matrix(k[free][:, free])
    mf = sp.csc_matrix(m[free][:, free])
    timings: dict[str, float] = {}
    n_rigid = 0 if rigid is None else rigid.shape[1]
    if n_modes <= n_rigid:
        raise ModalError(f"n_modes = {n_modes}: must exceed the {n_rigid} rigid-body modes")
    sigma = stiffness_shift(kf, mf, rigid is not None or semidefinite)
    diagnostics: dict[str, Any] = {"shift": sigma}
    t0 = time.perf_counter()
    op_inv, diagnostics["solver"] = factorise(kf - sigma * mf)
    timings["factorise"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    result = block_lanczos(kf, mf, op_inv.matmat, sigma, n_modes, tol=tol, on_solve=on_solve)
    diagnostics["n_solves"] = result.n_solves
    timings["lanczos"] = time.perf_counter() - t0
    vals, vecs = result.eigenvalues, result.vectors
    order = np.argsort(vals)[:n_modes]
    vals, vecs = vals[order], vecs[:, order]
    if rigid is not None:
        rf = rigid[free]
        first_elastic = vals[n_rigid]
        ratio = float(np.sqrt(np.abs(vals[:n_rigid]).max() / first_elastic))
        if ratio > RIGID_TOL or first_elastic <= 0:
            raise ModalError(
                f"free body: the {n_rigid} lowest eigenvalues {vals[:n_rigid]} are not rigid-body "
                f"modes (first elastic omega^2 = {first_elastic:.6g})"
            )
        # the computed rigid subspace must be the exact one: largest principal-angle sine
        q_exact = sla.orth(rf)
        q_found = sla.orth(vecs[:, :n_rigid])
        sines = sla.svdvals(q_found - q_exact @ (q_exact.T @ q_found))
        diagnostics["rigid_frequency_ratio"] = ratio
        diagnostics["rigid_subspace_sine"] = float(sines.max())
        vecs = np.column_stack([rf, vecs[:, n_rigid:]])
    # one block inverse-iteration step (one multi-right-hand-side solve), then Rayleigh-Ritz in
    # the span: residuals shrink by (omega_j^2 - sigma) / (omega_n+1^2 - sigma) and the modes
    # become exactly M-orthonormal and K-diagonal
    t0 = time.perf_counter()
    el = op_inv.matmat(mf @ vecs[:, n_rigid:])
    if rigid is not None:
        rv = vecs[:, :n_rigid]
        el = el - rv @ (rv.T @ (mf @ el))
    kr, mr = el.T @ (kf @ el), el.T @ (mf @ el)
    w, q = sla.eigh(0.5 * (kr + kr.T), 0.5 * (mr + mr.T))
    vecs = np.column_stack([vecs[:, :n_rigid], el @ q])
    omega2 = np.concatenate([np.zeros(n_rigid), w])
    timings["refine"] = time.perf_counter() - t0
    shapes = np.zeros((ndof, n_modes))
    shapes[free] = vecs
    if also is not None:
        t0 = time.perf_counter()
        diagnostics["also"] = also(op_inv, vecs)
        timings["also"] = time.perf_counter() - t0
    if loads:
        t0 = time.perf_counter()
        w_res, x_res = residual_vectors(kf, mf, op_inv, vecs, [f[free] for f in loads])
        timings["residual"] = time.perf_counter() - t0
        diagnostics["residual_omega2"] = w_res
        diagnostics["residual_shapes"] = np.zeros((ndof, w_res.size))
        diagnostics["residual_shapes"][free] = x_res
    return omega2, shapes, {"timings": timings, **diagnostics}


def residual_vectors(
    k: sp.spmatrix,
    m: sp.spmatrix,
    solve: spla.LinearOperator,
    modes: np.ndarray,
    loads: Sequence[np.ndarray],
    drop_tol: float = 1e-10,
) -> tuple[np.ndarray, np.ndarray]:
    """Residual-flexibility (modal-truncation augmentation) vectors of a set of loads.

    For each group of loads F, X = solve(F) (a static response, K^-1 F, or (K - sigma M)^-1 F for
    a free body) is made M-orthogonal to ``modes`` and to the earlier groups (twice, for
    round-off), M-orthonormalised with directions of relative weight below ``drop_tol`` dropped
    (dependent loads), and made K-diagonal by a Rayleigh-Ritz step within the group. Groups keep
    a symmetry class apart (e.g. the even and odd loads of a half-turn symmetric drum), so that
    nearly equal Ritz values of the two classes cannot mix.

    Parameters
    ----------
    k, m
        Stiffness and mass on the free DOFs.
    solve
        Applies the inverse of the (shifted) stiffness factorised for the modes.
    modes
        M-orthonormal retained modes on the free DOFs, shape (n_free, n_modes).
    loads
        Groups of load matrices on the free DOFs, each (n_free, n_loads).

    Returns
    -------
    Rayleigh quotients (n_res,) [rad^2/s^2] and the vectors (n_free, n_res), M-orthonormal,
    M-orthogonal to ``modes``, with X^T K X = diag.
    """
    basis = [modes]
    values = []
    for f in loads:
        x = solve.matmat(np.asarray(f, dtype=float))
        for _ in range(2):
            for b in basis:
                x = x - b @ (b.T @ (m @ x))
        g = x.T @ (m @ x)
        e, u = sla.eigh(0.5 * (g + g.T))
        keep = e > drop_tol * e.max()
        x = x @ (u[:, keep] / np.sqrt(e[keep]))
        kr = x.T @ (k @ x)
        w, q = sla.eigh(0.5 * (kr + kr.T))
        x = x @ q
        basis.append(x)
        values.append(w)
    return np.concatenate(values), np.hstack(basis[1:])


def component_modes(
    mesh: ComponentMesh,
    materials: Mapping[str, Constitutive],
    n_modes: int,
    *,
    clamp: str | None = None,
    inputs: Mapping[str, Any] | None = None,
    on_solve: Callable[[int], None] | None = None,
    loads: Sequence[np.ndarray] = (),
) -> ComponentModes:
    """Modes of a component: clamped on the surface group ``clamp``, or free-free if None.

    Parameters
    ----------
    mesh
        The component mesh.
    materials
        Volume group -> material.
    n_modes
        Number of modes (a free body's six rigid-body modes included).
    clamp
        Name of the surface group whose nodes are fixed in all directions; None = free-free.
    inputs
        Canonical inputs to record in the result.
    on_solve
        Called with the running count of Lanczos solves (see :func:`solve_modes`).

    Each stage is logged (INFO) when done.
    loads
        Groups of interface load matrices (3 n_nodes x n each) for residual-flexibility vectors.
    """
    say = _log.info
    t0 = time.perf_counter()
    k, m = assemble(mesh, materials)
    timings = {"assemble": time.perf_counter() - t0}
    say(f"{mesh.name}: assembled K, M ({k.shape[0]} DOFs, {k.nnz} non-zeros) in {timings['assemble']:.1f} s")
    ndof = k.shape[0]
    free = mesh.free_dofs(clamp)
    fixed = np.unique(mesh.surfaces[clamp]) if clamp is not None else np.empty(0, dtype=np.int64)
    rigid = rigid_body_modes(mesh.nodes, m) if clamp is None else None
    omega2, shapes, diagnostics = solve_modes(k, m, n_modes, free=free, rigid=rigid,
                                              on_solve=on_solve, loads=loads)
    res_omega2 = diagnostics.pop("residual_omega2", None)
    res_shapes = diagnostics.pop("residual_shapes", None)
    solve_times = diagnostics.pop("timings")
    timings.update(solve_times)
    say(
        f"{mesh.name}: {n_modes} modes up to {np.sqrt(omega2[-1]) / (2 * np.pi):.0f} Hz in "
        f"{solve_times['factorise'] + solve_times['lanczos']:.1f} s"
    )
    one = np.zeros(ndof)
    one[0::3] = 1.0
    mass = float(one @ (m @ one))
    return ComponentModes(
        mesh=mesh,
        omega2=omega2,
        shapes=shapes,
        mass=mass,
        n_rigid=0 if rigid is None else rigid.shape[1],
        fixed_nodes=fixed,
        inputs=dict(inputs or {}),
        timings=timings,
        diagnostics=diagnostics,
        residual_omega2=res_omega2,
        residual_shapes=res_shapes,
    )


def component_residuals(
    modes: ComponentModes,
    materials: Mapping[str, Constitutive],
    loads: Sequence[np.ndarray],
    *,
    clamp: str | None = None,
) -> tuple[np.ndarray, np.ndarray, float]:
    """Residual-flexibility vectors of ``loads`` for modes computed earlier (e.g. read from the
    cache, the loads of another shoe placement): the same vectors as :func:`component_modes` with
    ``loads`` gives, from one more assembly and factorisation (no eigen-solve).

    Parameters
    ----------
    modes
        The component's modes (on its mesh, clamped on ``clamp`` or free-free).
    materials
        Volume group -> material.
    loads
        Groups of interface load matrices (3 n_nodes x n each).
    clamp
        Name of the clamped surface group; None = free-free (shifted factorisation).

    Returns
    -------
    Rayleigh quotients (n_res,) [rad^2/s^2], the vectors (3 n_nodes, n_res) and the wall time [s].
    """
    t0 = time.perf_counter()
    k, m = assemble(modes.mesh, materials)
    free = modes.mesh.free_dofs(clamp)
    kf, mf = sp.csc_matrix(k[free][:, free]), sp.csc_matrix(m[free][:, free])
    op_inv, _ = factorise(kf - stiffness_shift(kf, mf, clamp is None) * mf)
    w, x = residual_vectors(kf, mf, op_inv, modes.shapes[free], [f[free] for f in loads])
    shapes = np.zeros((k.shape[0], w.size))
    shapes[free] = x
    return w, shapes, time.perf_counter() - t0

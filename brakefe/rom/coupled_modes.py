"""The whole brake's coupled modes and the reduced model on them: the default model's basis
(:mod:`brakefe.rom.reductors.whole_brake`) and the reference for the paper's reduced model.

* :func:`coupled_modes` computes the lowest real modes of the assembled brake
  (:class:`brakefe.fom.system.FullOrderSystem`) at mu = 0 (block Lanczos on each half-turn class)
  and :func:`coupled_mode_model` projects the system on them (the subspace method of commercial
  brake-squeal solvers): the basis already satisfies the stiff lining coupling, which
  free-interface component modes do not, so only the friction matrix is truncated;
* :func:`enriched_modes` gives a Ritz basis for the same brake on another contact grid from the
  nominal modes;
* :func:`shoe_phases`: the shoes' phase of each coupled mode.
"""

from __future__ import annotations

import logging

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp

from brakefe.affine import AffineOperator, Term
from brakefe.fe.eigen import m_orthonormalise
from brakefe.fe.modal import solve_modes
from brakefe.fe.solver import factorise
from brakefe.fom.contact import phase_correlation
from brakefe.fom.system import FullOrderSystem
from brakefe.progress import solves
from brakefe.rom.model import ReducedModel, lining_terms, support_terms
from brakefe.rom.symmetry import COUPLED_CLASS_LABELS

__all__ = ["coupled_modes", "coupled_mode_model", "shoe_phases", "enriched_modes", "REFERENCE_TOL"]

_log = logging.getLogger(__name__)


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
    -1 anti-phase, 0 unknown, per mode; ``n_solves``; ``solvers``: (sign, T, (K - sigma M)^-1)
    per class, the factorisations of the solve, as
    :func:`brakefe.rom.reductors.parametric.class_solvers` gives them).
    """
    say = _log.info
    # the coupled brake may keep zero modes (the shoes' axial slide and spin without backing
    # plate): shift below zero, as for a free body
    k = system.stiffness(0.0)
    if system.split is None:  # one class, 0: the corrections of the whole system's modes
        dk = None if perturbation is None else sp.csr_matrix(perturbation)
        omega2, psi, info = solve_modes(k, system.mass, n_modes, semidefinite=True, tol=REFERENCE_TOL,
                                        also=lambda solve, x: (solve, None if dk is None else solve.matmat(dk @ x)))
        solve, found = info.pop("also")
        corrections = {} if perturbation is None else {0: found}
        return omega2, psi, {**info, "classes": np.zeros(n_modes, dtype=int), "corrections": corrections,
                             "solvers": [(0, None, solve)]}
    parts = []
    corrections = {}
    for (name, t), sign in zip(system.split.blocks(), (1, -1)):
        kc, mc = (sp.csc_matrix(t.T @ (x @ t)) for x in (k, system.mass))
        want = min(n_modes // 2 + 8, kc.shape[0] - 1)
        dk = None if perturbation is None else sp.csr_matrix(t.T @ (perturbation @ t))
        parts.append([name, t, kc, mc, sign, want, None, dk, None])
    del k
    timings = {"factorise": 0.0, "lanczos": 0.0, "refine": 0.0}
    n_solves = 0
    while True:
        for part in parts:
            name, t, kc, mc, sign, want, done, dk, _ = part
            if done is not None and done[0].size >= want:
                continue
            say(f"reference: {want} coupled modes of the {name.replace('_', '-')} class "
                f"({kc.shape[0]} DOFs)")
            task = f"{name.replace('_', '-')} class"
            w, x, info = solve_modes(kc, mc, want, semidefinite=True, tol=REFERENCE_TOL,
                                     also=lambda solve, x, dk=dk: (solve, None if dk is None else solve.matmat(dk @ x)),
                                     on_solve=lambda n, task=task, want=want: solves(task, n, EXPECTED_SOLVES * want))
            part[8], found = info.pop("also")  # the class's factorisation, kept for what follows
            if dk is not None:
                corrections[sign] = found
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
            "corrections": corrections, "solvers": [(p[4], p[1], p[8]) for p in parts]}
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
    by the correlation of the two shoes' radial fields (:func:`brakefe.fom.contact.phase_correlation`, as
    :meth:`brakefe.rom.reduction.Reduction.phases` reads them for a component-mode model); all 0
    unless there are two shoes."""
    if np.unique(system.contact_interface).size != 2:
        return np.zeros(vectors.shape[1], dtype=int)
    return phase_correlation(system.rotor_radial, system.stator_radial, system.grid, vectors)[0]

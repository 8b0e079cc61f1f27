"""The brake as one FE system, without component-mode truncation: the reference for the reduced
model.

The component stiffness and mass matrices (drum clamped at its bolt holes, both shoes free) are
stacked, and the lining, hydraulic and backing-plate springs of :mod:`brakefe.rom.operators` are
assembled on the nodal DOFs:

    M u'' + (K_s + k A1 + mu k B1 + k_h C1 + C0) u = 0.

Two ways to use it:

* :func:`full_order_eigenvalues`: the complex eigenvalues s = -lambda^2 nearest a target
  frequency, by shift-invert Arnoldi on the sparse non-symmetric system -- the truth for a given
  mesh, affordable on coarse meshes;
* :func:`coupled_modes` + :func:`coupled_mode_model`: the Galerkin projection on the lowest real modes of the coupled
  system at mu = 0 (the subspace method of commercial brake-squeal solvers). Its basis already
  satisfies the stiff lining coupling, which free-interface component modes do not, so it
  converges much faster in the number of modes; the friction matrix is the only part it
  truncates. It is a :class:`~brakefe.rom.model.ReducedModel` like any other (omega2 = 0, the
  projected structure in C0), so every analysis applies to it.
"""

from __future__ import annotations

import dataclasses
import json
import os
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from brakefe.fe.elasticity import assemble
from brakefe.fe.mesh import ComponentMesh
from brakefe.fe.modal import component_materials, solve_modes
from brakefe.fe.store import cached, canonical_json, entry_path, get_modes, modal_inputs, modal_key
from brakefe.io import atomic_savez, atomic_write_text
from brakefe.params import Case
from brakefe.rom.contact import ContactGrid, contact_grid, phase_correlation
from brakefe.rom.model import ReducedModel
from brakefe.rom.operators import coupling_operators

__all__ = [
    "FullOrderSystem",
    "full_order_system",
    "coupled_modes",
    "coupled_mode_model",
    "full_order_eigenvalues",
    "shoe_phases",
    "Reference",
    "reference_inputs",
    "reference_model",
]


@dataclass(frozen=True, eq=False)
class FullOrderSystem:
    """Sparse matrices of the whole brake on its free DOFs (drum, shoe 1, shoe 2, ...).

    Attributes
    ----------
    structure, mass
        Block-diagonal component stiffness [N/m] and mass [kg].
    a1, b1
        Lining springs at k = 1 and friction per unit mu [N/m].
    c1, c0
        Hydraulic springs per unit k_h [-] and backing-plate springs [N/m].
    k, k_h
        The case's nominal lining scale and hydraulic stiffness [N/m].
    drum_radial, shoe_radial
        Radial displacement of the drum surface and of each shoe's lining face at the contact
        centroids, per free DOF, shape (M, n_dofs) (for the shoes' phases).
    contact_shoe
        Shoe index of each contact centroid, shape (M,).
    timings
        Wall time [s] of assembly.
    """

    structure: sp.csc_matrix
    mass: sp.csc_matrix
    a1: sp.csc_matrix
    b1: sp.csc_matrix
    c1: sp.csc_matrix
    c0: sp.csc_matrix
    k: float
    k_h: float
    drum_radial: sp.csr_matrix
    shoe_radial: sp.csr_matrix
    contact_shoe: np.ndarray
    timings: dict

    @property
    def n_dofs(self) -> int:
        """Number of free DOFs."""
        return int(self.structure.shape[0])

    def stiffness(self, mu: float, k: float | None = None, k_h: float | None = None) -> sp.csc_matrix:
        """K_s + k A1 + mu k B1 + k_h C1 + C0 (nominal k, k_h if None)."""
        k = self.k if k is None else k
        k_h = self.k_h if k_h is None else k_h
        return sp.csc_matrix(self.structure + k * self.a1 + (mu * k) * self.b1 + k_h * self.c1 + self.c0)


def full_order_system(case: Case, drum: ComponentMesh, shoe: ComponentMesh,
                      grid: ContactGrid | None = None) -> FullOrderSystem:
    """Assemble the whole brake of ``case`` on the given component meshes."""
    t0 = time.perf_counter()
    grid = contact_grid(case) if grid is None else grid
    kd, md = assemble(drum, component_materials(case, "drum"))
    ks, ms = assemble(shoe, component_materials(case, "shoe"))
    n_shoes = len(case.placement.shoe_angles_deg)
    ops = coupling_operators(case, grid, drum, shoe)
    free = np.concatenate([drum.free_dofs("clamp"), kd.shape[0] + np.arange(n_shoes * ks.shape[0])])

    def on_free(a: sp.spmatrix) -> sp.csc_matrix:
        return sp.csc_matrix(sp.csr_matrix(a)[free][:, free])

    kr = sp.diags(ops.stiffness) @ ops.radial
    a1 = ops.radial.T @ kr
    b1 = -(ops.tangential.T @ kr) * (1.0 if case.placement.rotation == "ccw" else -1.0)
    c1 = ops.hydraulic.T @ ops.hydraulic
    c0 = ops.ground.T @ sp.diags(ops.ground_stiffness) @ ops.ground
    nd = kd.shape[0]
    radial = ops.radial.tocsc()
    drum_radial = sp.hstack([radial[:, :nd], sp.csr_matrix((grid.n_elements, radial.shape[1] - nd))])
    return FullOrderSystem(
        structure=on_free(sp.block_diag([kd] + [ks] * n_shoes)),
        mass=on_free(sp.block_diag([md] + [ms] * n_shoes)),
        a1=on_free(a1), b1=on_free(b1), c1=on_free(c1), c0=on_free(c0),
        k=case.analysis.lining_stiffness_scale, k_h=case.supports.hydraulic_stiffness,
        drum_radial=sp.csr_matrix(drum_radial)[:, free],
        shoe_radial=sp.csr_matrix(drum_radial - radial)[:, free],
        contact_shoe=grid.shoe,
        timings={"assemble": time.perf_counter() - t0},
    )


def coupled_modes(system: FullOrderSystem, n_modes: int) -> tuple[np.ndarray, np.ndarray, dict]:
    """The ``n_modes`` lowest real modes of the coupled brake at mu = 0 (nominal k, k_h).

    Returns
    -------
    omega2 (n_modes,) [rad^2/s^2], M-orthonormal modes (n_dofs, n_modes), and solver facts
    (``timings``: factorise, eigsh, refine).
    """
    # the coupled brake may keep zero modes (the shoes' axial slide and spin without backing
    # plate): shift below zero, as for a free body
    return solve_modes(system.stiffness(0.0), system.mass, n_modes, semidefinite=True)


def coupled_mode_model(system: FullOrderSystem, basis: np.ndarray) -> ReducedModel:
    """Galerkin projection of the full system on ``basis`` (M-orthonormal columns, e.g. the
    coupled modes of :func:`coupled_modes` or the first of them).

    The basis is that of the nominal k and k_h; the projected model stays affine in (mu, k, k_h)
    (a Ritz basis, exact at the nominal point for mu = 0). Labels ``("coupled", i)``; omega2 = 0
    and the projected structure is in ``c0``.
    """

    def project(a: sp.spmatrix) -> np.ndarray:
        return basis.T @ (a @ basis)

    structure = project(system.structure + system.c0)
    n = basis.shape[1]
    return ReducedModel(
        omega2=np.zeros(n),
        a1=project(system.a1), b1=project(system.b1), c1=project(system.c1),
        c0=0.5 * (structure + structure.T),
        labels=tuple(("coupled", i + 1) for i in range(n)),
        k=system.k, k_h=system.k_h,
    )


def shoe_phases(system: FullOrderSystem, vectors: np.ndarray) -> np.ndarray:
    """+1 (shoes in phase), -1 (anti-phase) or 0 (mixed) per column of ``vectors`` (n_dofs x n),
    as :func:`brakefe.analysis.compatibility.mode_phases` does for a component-mode model; all 0
    unless there are two shoes."""
    if np.unique(system.contact_shoe).size != 2:
        return np.zeros(vectors.shape[1], dtype=int)
    return phase_correlation(system.drum_radial, system.shoe_radial, system.contact_shoe, vectors)[0]


def full_order_eigenvalues(system: FullOrderSystem, mu: float, target_hz: float, n: int = 12,
                           k: float | None = None, k_h: float | None = None) -> np.ndarray:
    """The ``n`` eigenvalues s of M^-1 K(mu) nearest (2 pi target_hz)^2, by sparse shift-invert
    Arnoldi (s = omega^2 for a stable mode; a merged pair is s, conj(s)). Sorted by Re s."""
    sigma = (2 * np.pi * target_hz) ** 2
    s = spla.eigs(system.stiffness(mu, k, k_h), k=n, M=system.mass, sigma=sigma, which="LM",
                  return_eigenvectors=False, tol=1e-12)
    return s[np.argsort(s.real)]


def reference_inputs(case: Case) -> dict:
    """Everything the coupled-mode reference model of ``case`` depends on (its cache key): both
    components' FE inputs (without their mode counts), the lining springs, placement, supports,
    the nominal k and the number of coupled modes."""
    comps = {}
    for c in ("drum", "shoe"):
        inputs = modal_inputs(case, c)
        inputs.pop("n_modes")
        inputs.pop("residual", None)
        comps[c] = inputs
    return {
        "kind": "coupled-mode reference", **comps,
        "contact": dataclasses.asdict(case.contact), "placement": dataclasses.asdict(case.placement),
        "supports": dataclasses.asdict(case.supports),
        "lining_modulus_r": case.lining_material.youngs_modulus_r,
        "lining_thickness": case.lining.thickness,
        "k": case.analysis.lining_stiffness_scale,
        "n_modes": case.analysis.full_order_modes,
    }


@dataclass(frozen=True, eq=False)
class Reference:
    """The whole brake projected on its coupled modes.

    Attributes
    ----------
    model
        The projected model (nominal k, k_h; affine in mu, k, k_h).
    frequencies_hz
        Coupled (mu = 0) frequencies [Hz], ascending, shape (n,).
    phases
        Shoe phase of each coupled mode (+1 in phase, -1 anti-phase, 0 mixed), shape (n,).
    """

    model: ReducedModel
    frequencies_hz: np.ndarray
    phases: np.ndarray


def _load_reference(path: Path, inputs: dict) -> Reference:
    try:
        with np.load(path, allow_pickle=False) as data:
            d = {k: data[k] for k in data.files}
        if str(d["inputs"]) != canonical_json(inputs) or str(d["key"]) != modal_key(inputs):
            raise ValueError("made from other inputs")
        n = int(inputs["n_modes"])
        model = ReducedModel(np.zeros(n), d["a1"], d["b1"], d["c1"], d["c0"],
                             tuple(("coupled", i + 1) for i in range(n)), float(d["k"]), float(d["k_h"]))
        for name in ("frequencies_hz", "phases"):
            if d[name].shape != (n,):
                raise ValueError(f"{name} has shape {d[name].shape}, expected ({n},)")
        return Reference(model, d["frequencies_hz"], d["phases"])
    except Exception as exc:  # zipfile.BadZipFile, OSError, KeyError, ModelError, ...
        raise ValueError(f"{path}: unusable reference model ({type(exc).__name__}: {exc})") from None


def reference_model(case: Case, *, directory: str | os.PathLike[str] | None = None,
                    progress: Callable[[str], None] | None = None) -> Reference:
    """The whole brake of ``case`` projected on ``case.analysis.full_order_modes`` coupled modes
    (cached like component modes; corrupt entries are rebuilt)."""
    say = progress or (lambda message: None)
    n = case.analysis.full_order_modes
    if n < 1:
        raise ValueError(f"analysis.full_order_modes = {n}: must be >= 1 for a reference model")
    inputs = reference_inputs(case)

    def build() -> Reference:
        drum, shoe = (get_modes(case, c, directory=directory, progress=progress).mesh
                      for c in ("drum", "shoe"))
        system = full_order_system(case, drum, shoe)
        say(f"reference: whole brake assembled, {system.n_dofs} DOFs in "
            f"{system.timings['assemble']:.1f} s; computing {n} coupled modes (the longest stage)")
        omega2, psi, info = coupled_modes(system, n)
        freqs = np.sqrt(np.maximum(omega2, 0.0)) / (2 * np.pi)
        say(f"reference: {n} coupled modes up to {freqs[-1]:.0f} Hz in "
            f"{sum(info['timings'].values()):.0f} s")
        return Reference(coupled_mode_model(system, psi), freqs, shoe_phases(system, psi))

    def save(ref: Reference, path: Path) -> None:
        m = ref.model
        atomic_savez(path, inputs=np.array(canonical_json(inputs)), key=np.array(modal_key(inputs)),
                     a1=m.a1, b1=m.b1, c1=m.c1, c0=m.c0, k=np.array(m.k), k_h=np.array(m.k_h),
                     frequencies_hz=ref.frequencies_hz, phases=ref.phases)
        atomic_write_text(path.with_suffix(".json"), json.dumps(inputs, indent=2, sort_keys=True))

    path = entry_path(directory, "reference", inputs)
    ref, hit = cached(path, lambda p: _load_reference(p, inputs), build, save)
    if hit:
        say(f"reference: {n} coupled modes of the whole brake from cache {path}")
    return ref

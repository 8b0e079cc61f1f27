"""The default model of ``brakefe run``: the whole FE brake projected on its own coupled modes.

The whole brake (:mod:`brakefe.rom.coupled_modes`: drum clamped, both shoes free, every lining,
hydraulic and backing-plate spring on the FE nodes) is solved for its lowest
``analysis.full_order_modes`` real modes at mu = 0, by its two half-turn classes where the brake
is symmetric (:func:`~brakefe.rom.coupled_modes.coupled_modes`). The Galerkin projection on them is
a :class:`~brakefe.rom.model.ReducedModel` like the paper's, in a
:class:`~brakefe.rom.reduction.Reduction` with what the analysis needs beside:

* contact data in coupled coordinates (radial drum and lining displacements at the contact
  centroids), so shoe phases come from the same correlation as for the paper's basis;
* the same brake with the lining on the doubled contact grid, for the contact-mesh check. The
  lining springs of the doubled grid act at other points, to which the nominal coupled modes are
  not adapted, so it gets a basis of its own: Rayleigh-Ritz on the nominal modes and their
  first-order corrections for the doubled grid's stiffness change, computed with the nominal
  factorisations during the coupled-mode solve (:func:`~brakefe.rom.coupled_modes.enriched_modes`;
  validated against its own eigen-solve in the tests), ``NESTED_SHARE`` x N Ritz vectors;
* a reconstruction of any reduced vector on the FE meshes (the coupled modes as float32: pictures
  and VTU files need no more).

Everything is cached under the sha256 of its inputs, like component modes; a corrupt entry is
rebuilt. Measured on the nominal brake (2-core x86_64, 160 x 32 contact grid): ~110 s cold
(meshing, assembly and symmetry check 18-19 s, the two half-size eigen-solves 52 s, projection
4 s, doubled-grid basis 30 s), 0.4-1.9 s from cache.
"""

from __future__ import annotations

import dataclasses
import json
import logging
import os
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from brakefe.affine import AffineOperator, Term, case_values
from brakefe.fe.components import case_components
from brakefe.fe.mesh import mesh_component
from brakefe.fe.store import (
    cached,
    canonical_json,
    entry_path,
    mesh_arrays,
    mesh_from_arrays,
    modal_inputs,
    modal_key,
    read_npz,
    write_entry,
)
from brakefe.fom.assembly import Assembly
from brakefe.fom.brake import brake_assembly, interface_inputs
from brakefe.fom.contact import contact_grid
from brakefe.fom.system import full_order_system, regridded
from brakefe.params import IN_PLACE_REPLACES, Case
from brakefe.rom.coupled_modes import coupled_mode_model, coupled_modes, enriched_modes, shoe_phases
from brakefe.rom.damping import DampingBasis, coupled_damping_basis, damping_terms
from brakefe.rom.model import ReducedModel
from brakefe.rom.reduction import ContactModes, Fields, Reduction, combine, contact_modes, placed_fields

__all__ = ["CoupledReconstruction", "Reference", "reference_inputs", "reference_model", "doubled_case",
           "nested_size", "NESTED_SHARE", "REFERENCE_FORMAT"]

_log = logging.getLogger(__name__)

#: Share of the N coupled modes that the doubled-grid model and the nested-basis check keep.
NESTED_SHARE = 0.75


def nested_size(n: int) -> int:
    """Coupled modes of the nested basis (and of the doubled-grid model) for an N-mode model."""
    return max(8, int(round(NESTED_SHARE * n)))


#: Bump when the content or meaning of a cached reference changes (2: contact data,
#: reconstruction, block Lanczos on the half-turn classes; 3: the model as named affine terms;
#: 4: what the damping terms are made of, :class:`~brakefe.rom.damping.DampingBasis`; 5: parts,
#: meshes and contact rows by the assembly's names; 6: the model's tangential and axial contact
#: rows, for the transient's contact forces; 7: the doubled grid's contact rows in single precision).
REFERENCE_FORMAT = 7


@dataclass(frozen=True, eq=False)
class CoupledReconstruction:
    """Coupled-mode vectors back on the FE meshes.

    Attributes
    ----------
    assembly
        The brake.
    meshes
        The mesh of each component, by component name.
    part_free
        Each part's free DOFs in its mesh, in system order (the rows of ``modes``).
    modes
        Coupled modes on the free DOFs (the parts in order), float32, shape (n_dofs, N).
    """

    assembly: Assembly
    meshes: dict
    part_free: tuple
    modes: np.ndarray

    def fields(self, r: np.ndarray) -> Fields:
        """Physical displacement fields of a reduced (complex) vector ``r``
        (:data:`brakefe.rom.reduction.Fields`)."""
        u = combine(self.modes, np.asarray(r)).reshape(-1)
        edges = np.cumsum([0] + [f.size for f in self.part_free])
        out = []
        for p, free, lo, hi in zip(self.assembly.parts, self.part_free, edges[:-1], edges[1:]):
            field = np.zeros(3 * self.meshes[p.component].n_nodes, dtype=complex)
            field[free] = u[lo:hi]
            out.append(field.reshape(-1, 3))
        return placed_fields(self.assembly, self.meshes, out)


@dataclass(frozen=True, eq=False)
class Reference:
    """The whole brake projected on its coupled modes.

    Attributes
    ----------
    reduction
        The projected model (nominal values; affine in its parameters) with its contact data and
        reconstruction on the FE meshes.
    frequencies_hz
        Coupled (mu = 0) frequencies [Hz], ascending, shape (n,).
    phases
        Shoe phase of each coupled mode (+1 in phase, -1 anti-phase, 0 mixed), shape (n,).
    doubled
        The brake with the lining on the doubled contact grid (2 n_theta x 2 n_z) on its own
        Ritz basis, with contact data (no reconstruction).
    masses
        Component masses [kg].
    timings
        Wall time [s] of the stages that built it (from the cache: those of the build).
    system
        The assembled whole brake it was built from, where it was built in this process (None
        from the cache): what needs the whole brake next need not assemble it again.
    solvers
        With ``system``: the factorisation of each half-turn class at mu = 0 that solved the
        coupled modes ((sign, T, solve) as :func:`brakefe.rom.reductors.parametric.class_solvers`
        gives them), kept for the residuals and studies that follow; None from the cache.
    """

    reduction: Reduction
    frequencies_hz: np.ndarray
    phases: np.ndarray
    doubled: Reduction
    masses: dict
    timings: dict
    system: object = dataclasses.field(default=None, compare=False, repr=False)
    solvers: list | None = dataclasses.field(default=None, compare=False, repr=False)

    @property
    def model(self) -> ReducedModel:
        """The projected model."""
        return self.reduction.model

    def truncated(self, n: int) -> Reduction:
        """The reduction on the first ``n`` coupled modes (a nested sub-basis: the leading block)."""
        return self.reduction.restricted(slice(0, n))


def reference_inputs(case: Case) -> dict:
    """Everything the coupled-mode reference model of ``case`` depends on (its cache key): every
    component's FE inputs (without their mode counts), the lining springs and profile (or the
    pads' and the caliper's sections), placement, supports, the nominal k, the number of coupled
    modes, and the software (:func:`brakefe.fe.store.software`)."""
    comps = {}
    for c in case_components(case):
        inputs = modal_inputs(case, c)
        inputs.pop("n_modes")
        made_by = inputs.pop("software")
        comps[c] = inputs
    return {
        "kind": "coupled-mode reference", "reference_format": REFERENCE_FORMAT, "software": made_by, **comps,
        "contact": dataclasses.asdict(case.contact), "placement": _placement(case),
        "supports": dataclasses.asdict(case.supports),
        **interface_inputs(case),  # what the contact grid and the supports read beside the meshes
        "k": case.analysis.lining_stiffness_scale,
        "n_modes": case.analysis.full_order_modes,
    }


def _placement(case: Case) -> dict:
    """The placement fields the brake reads (shoes in place take their angles and shift from
    their files, so those two fields are left out of the key)."""
    placement = dataclasses.asdict(case.placement)
    if case.shoes_in_place:
        for key in IN_PLACE_REPLACES:
            placement.pop(key)
    return placement


def _reduction(arrays: dict, prefix: str, case: Case, grid, reconstruction=None) -> Reduction:
    """A coupled-mode model of ``case`` with its contact data from the stored arrays named
    ``prefix + key``: the stored terms, and the damping terms of the case (the cache holds what
    they are made of, so that it does not depend on the damping fields)."""
    labels = tuple((str(c), i + 1) for i, c in enumerate(arrays[prefix + "labels"]))
    contact = ContactModes(grid, *(arrays.get(prefix + n) for n in ("rotor_radial", "stator_radial", "tangential",
                                                                    "axial")))
    meta = json.loads(str(arrays[prefix + "terms"]))
    terms = tuple(Term(m["name"], arrays[f"{prefix}term_{m['name']}"], tuple(m["factors"]), m["symmetric"])
                  for m in meta)
    damping = damping_terms(case, DampingBasis.from_arrays(arrays, prefix))
    return Reduction(ReducedModel(AffineOperator(terms), labels, case_values(case),
                                  damping=AffineOperator(damping) if damping else None),
                     contact, reconstruction)


def _model_arrays(model: ReducedModel, system, basis: np.ndarray, prefix: str, sliding: bool = True,
                  rows_dtype=np.float64) -> dict:
    """The arrays of a coupled-mode model for the cache, its tangential and axial contact rows
    only where ``sliding`` (the transient's contact forces; the check models need none), its
    contact rows in ``rows_dtype``."""
    meta = [{"name": t.name, "factors": list(t.factors), "symmetric": t.symmetric} for t in model.operator.terms]
    contact = contact_modes(system, basis)
    rows = ("rotor_radial", "stator_radial", *(("tangential", "axial") if sliding else ()))
    return {prefix + "terms": np.array(json.dumps(meta)),
            **{f"{prefix}term_{t.name}": t.matrix for t in model.operator.terms},
            prefix + "labels": np.array([c for c, _ in model.labels]),
            **{prefix + n: np.asarray(getattr(contact, n), dtype=rows_dtype) for n in rows},
            **coupled_damping_basis(system, basis, model.operator.term("structure").matrix).arrays(prefix)}


def _assemble(case: Case, arrays: dict, modes: np.ndarray, meshes: dict, part_free: tuple) -> Reference:
    """The Reference from its stored arrays (after a build or a cache load)."""
    assembly = brake_assembly(case)
    recon = CoupledReconstruction(assembly, meshes, part_free, modes)
    reduction = _reduction(arrays, "", case, contact_grid(assembly), recon)
    doubled = _reduction(arrays, "doubled_", case, contact_grid(brake_assembly(doubled_case(case))))
    return Reference(reduction, arrays["frequencies_hz"], arrays["phases"], doubled,
                     json.loads(str(arrays["masses"])), json.loads(str(arrays["timings"])))


def doubled_case(case: Case) -> Case:
    """``case`` with the contact grid doubled in both directions."""
    return dataclasses.replace(case, contact=dataclasses.replace(
        case.contact, n_theta=2 * case.contact.n_theta, n_z=2 * case.contact.n_z))


def _load_reference(path: Path, case: Case, inputs: dict) -> Reference:
    d = read_npz(path, "reference model")
    try:
        if str(d["inputs"]) != canonical_json(inputs) or str(d["key"]) != modal_key(inputs):
            raise ValueError("made from other inputs")
        n = int(inputs["n_modes"])
        for name in ("frequencies_hz", "phases", "labels", "rotor_radial", "tangential", "axial", "terms",
                     "doubled_terms", "values",
                     *(f"{p}damping_{f}" for p in ("", "doubled_") for f in DampingBasis.FIELDS)):
            if name not in d:
                raise ValueError(f"no {name!r}")
        for name in ("frequencies_hz", "phases", "labels"):
            if d[name].shape != (n,):
                raise ValueError(f"{name} has shape {d[name].shape}, expected ({n},)")
        assembly = brake_assembly(case)
        meshes = {c: mesh_from_arrays(d, f"{c}_") for c in assembly.components}
        part_free = tuple(np.asarray(d[f"free_{p.name}"]) for p in assembly.parts)
        modes = d["modes"]
        if modes.shape != (sum(f.size for f in part_free), n) or not np.all(np.isfinite(modes)):
            raise ValueError(f"coupled modes have shape {modes.shape}, expected (n_dofs, {n})")
        return _assemble(case, d, modes, meshes, part_free)
    except (KeyError, ValueError) as exc:  # ModelError is a ValueError
        raise ValueError(f"{path}: unusable reference model ({type(exc).__name__}: {exc})") from None


def reference_model(case: Case, *, directory: str | os.PathLike[str] | None = None) -> Reference:
    """The whole brake of ``case`` projected on ``case.analysis.full_order_modes`` coupled modes
    (cached like component modes; corrupt entries are rebuilt)."""
    say = _log.info
    n = case.analysis.full_order_modes
    if n < 1:
        raise ValueError(f"analysis.full_order_modes = {n}: must be >= 1 for a reference model")
    inputs = reference_inputs(case)
    stored: dict = {}

    def build() -> Reference:
        t0 = time.perf_counter()
        meshes = {c: mesh_component(case, c) for c in brake_assembly(case).components}
        t_mesh = time.perf_counter() - t0
        system = full_order_system(case, meshes)
        say(f"reference: whole brake meshed and assembled, {system.n_dofs} DOFs in "
            f"{t_mesh + sum(system.timings.values()):.1f} s; computing {n} coupled modes")
        # the doubled grid's lining, for the first-order corrections of its Ritz basis
        finer = regridded(system, doubled_case(case))
        omega2, psi, info = coupled_modes(system, n,
                                          perturbation=system.k * (finer.a1 - system.a1))
        freqs = np.sqrt(np.maximum(omega2, 0.0)) / (2 * np.pi)
        t_eig = sum(info["timings"].values())
        say(f"reference: {n} coupled modes up to {freqs[-1]:.0f} Hz in {t_eig:.0f} s")
        t0 = time.perf_counter()
        model = coupled_mode_model(system, psi, info["classes"])
        arrays = {
            **_model_arrays(model, system, psi, ""),
            "values": np.array(json.dumps(model.values)),
            "frequencies_hz": freqs,
            "phases": shoe_phases(system, psi),
            "masses": np.array(json.dumps(system.masses)),
            **{f"free_{p.name}": f for p, f in zip(system.assembly.parts, system.part_free)},
        }
        t_project = time.perf_counter() - t0
        t0 = time.perf_counter()
        _, basis, classes = enriched_modes(finer, psi, info["classes"], nested_size(n),
                                           corrections=info.pop("corrections"))
        # the check model's contact rows (the shoe phases of the doubled grid, 98 MB of the nominal
        # reference in float64) in single precision, as a study's (parametric.ROWS)
        arrays.update(_model_arrays(coupled_mode_model(finer, basis, classes), finer, basis, "doubled_",
                                     sliding=False, rows_dtype=np.float32))
        say(f"reference: doubled contact grid on {basis.shape[1]} Ritz vectors in "
            f"{time.perf_counter() - t0:.0f} s")
        timings = {"mesh": t_mesh, **system.timings, **{f"eigen_{k}": v for k, v in info["timings"].items()},
                   "project": t_project, "doubled_grid": time.perf_counter() - t0}
        arrays["timings"] = np.array(json.dumps(timings))
        stored.update(arrays, modes=psi.astype(np.float32),
                      **{k: v for c, m in meshes.items() for k, v in mesh_arrays(m, f"{c}_").items()})
        return dataclasses.replace(_assemble(case, arrays, stored["modes"], meshes, system.part_free), system=system,
                                   solvers=info["solvers"])

    def save(ref: Reference, path: Path) -> None:
        write_entry(path, stored, inputs)

    path = entry_path(directory, "reference", inputs)
    ref, hit = cached(path, lambda p: _load_reference(p, case, inputs), build, save)
    if hit:
        say(f"reference: {n} coupled modes of the whole brake from cache {path}")
    return ref


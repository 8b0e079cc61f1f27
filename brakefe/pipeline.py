"""The whole chain, geometry to squeal report: ``brakefe run``.

mesh -> component modes (cached) -> contact grid and reduced model -> complex eigenvalue analysis
-> checks of every instability (contact mesh doubled, modal cut-off rule) -> compatibility ->
lining-stiffness map -> files: summary.json, reduced_model.npz, stability.csv, per-component
modes, squeal mode shapes (VTU + pictures), figures and report.html.
"""

from __future__ import annotations

import json
import os
import time
from pathlib import Path
from typing import Callable, NamedTuple

import numpy as np

from brakefe import __version__
from brakefe.analysis.compatibility import PHASE_NAMES, mode_phases
from brakefe.analysis.stability import StabilityResult, eigen, stability_analysis, static_order
from brakefe.analysis.sweeps import squeal_propensity, stiffness_sweep
from brakefe.fe.store import get_modes
from brakefe.io import atomic_write_text
from brakefe.params import Case, as_dict, with_overrides
from brakefe.rom.full_order import reference_model
from brakefe.rom.model import ReducedModel, build_reduced_model, model_for_case

__all__ = ["run", "CONTACT_TOL", "CUTOFF_RULE", "BASIS_FREQ_TOL", "BASIS_MU_TOL"]

#: Largest relative change of mu_cr when the contact grid is doubled, for a converged pair.
CONTACT_TOL = 0.05
#: With a richer modal basis (analysis.basis_check_modes) a converged pair must reappear within
#: these relative changes of its squeal frequency and of mu_cr (mode numbers shift as modes are
#: added, so pairs are matched by frequency).
BASIS_FREQ_TOL, BASIS_MU_TOL = 0.05, 0.10
#: A squeal frequency is trusted up to this fraction of the lowest top component frequency
#: (the paper: the cut-off at least twice the squeal frequency).
CUTOFF_RULE = 0.5


def _onset_vector(model: ReducedModel, mu_cr: float, s_pair: complex) -> np.ndarray:
    """Eigenvector of the growing root just above mu_cr (the squeal mode at onset)."""
    s, v = eigen(model.stiffness(mu_cr * (1 + 1e-6) + 1e-9))
    growing = np.flatnonzero(s.imag < 0)  # sigma = -Im sqrt(s) > 0
    pick = growing[np.argmin(np.abs(s[growing] - s_pair))] if growing.size else np.argmin(np.abs(s - s_pair))
    return v[:, pick]


def _pair_phase(phases: np.ndarray | None, modes: tuple[int, int]) -> int:
    """The shoe phase (+1, -1) shared by both modes of a pair, 0 if mixed or unknown."""
    if phases is None:
        return 0
    both = {int(phases[m - 1]) for m in modes}
    return both.pop() if len(both) == 1 else 0


class _Compared(NamedTuple):
    """Another model's instabilities and the shoe phase of each of its static modes."""

    result: StabilityResult
    phases: np.ndarray


def _near(ours, our_phase: int, theirs, their_phase: int) -> bool:
    """Can ``theirs`` be the same instability as ``ours``: squeal frequency within
    BASIS_FREQ_TOL of ours and the same shoe phase where both are known?"""
    return (abs(theirs.frequency_hz - ours.frequency_hz) <= BASIS_FREQ_TOL * ours.frequency_hz
            and our_phase * their_phase >= 0)


def _match(ins, ins_phase: int, other: _Compared | None) -> tuple[bool, dict | None]:
    """Does ``other`` have the instability ``ins`` (:func:`_near`, and mu_cr within
    BASIS_MU_TOL)? True if there is nothing to compare with."""
    if other is None:
        return True, None
    near = [x for x in other.result.instabilities
            if _near(ins, ins_phase, x, _pair_phase(other.phases, x.modes))]
    best = min(near, key=lambda x: abs(x.mu_cr - ins.mu_cr), default=None)
    ok = best is not None and abs(best.mu_cr - ins.mu_cr) <= BASIS_MU_TOL * ins.mu_cr
    return ok, None if best is None else {
        "modes": list(best.modes), "mu_cr": best.mu_cr, "frequency_hz": best.frequency_hz}


def _unmatched(other: _Compared | None, result: StabilityResult, phases: np.ndarray,
               f_max: float) -> list | None:
    """The instabilities of ``other`` below ``f_max`` [Hz] that no instability of ``result`` is
    :func:`_near`."""
    if other is None:
        return None
    return [{**x.as_dict(), "phases": [PHASE_NAMES[int(other.phases[m - 1])] for m in x.modes]}
            for x in other.result.instabilities
            if x.frequency_hz <= f_max and not any(
                _near(y, _pair_phase(phases, y.modes), x, _pair_phase(other.phases, x.modes))
                for y in result.instabilities)]


def _check_instabilities(result: StabilityResult, phases: np.ndarray, refined: StabilityResult,
                         cutoff_hz: float, richer: _Compared | None,
                         reference: _Compared | None) -> list[dict]:
    """Per pair: contact-mesh convergence (doubled grid), the modal cut-off rule and, if given,
    the same instability in a richer component basis and in the whole-brake reference."""
    other = {i.modes: i for i in refined.instabilities}
    rows = []
    for ins in result.instabilities:
        twin = other.get(ins.modes)
        change = abs(twin.mu_cr - ins.mu_cr) / ins.mu_cr if twin else None
        contact_ok = change is not None and change <= CONTACT_TOL
        cutoff_ok = ins.frequency_hz <= CUTOFF_RULE * cutoff_hz
        checks = {
            "contact_mesh_doubled_mu_cr": twin.mu_cr if twin else None,
            "contact_mesh_relative_change": change,
            "below_half_cutoff": bool(cutoff_ok),
        }
        mine = _pair_phase(phases, ins.modes)
        basis_ok, checks["richer_basis"] = _match(ins, mine, richer)
        full_ok, checks["full_order"] = _match(ins, mine, reference)
        rows.append({
            **ins.as_dict(),
            "converged": bool(contact_ok and cutoff_ok and basis_ok and full_ok),
            "checks": checks,
        })
    return rows


def run(case: Case, out: str | os.PathLike[str], *, cache: str | os.PathLike[str] | None = None,
        progress: Callable[[str], None] | None = None,
        on_solve: Callable[[str, int, int], None] | None = None) -> dict:
    """Run the whole pipeline for ``case`` and write the results folder ``out``.

    ``progress`` receives one-line stage messages, ``on_solve`` the Lanczos progress of the
    component modal analyses (see :func:`brakefe.fe.store.get_modes`).

    Returns
    -------
    The summary (also written as ``summary.json``).
    """
    from brakefe.fe.mesh import write_mesh
    from brakefe.output import report
    from brakefe.output.plot import plot_mu_sweep, plot_stiffness_map
    from brakefe.output.render import ShapeRenderer, merge_fields, write_shape_vtu
    from brakefe.output.tables import stability_dict, write_stability_csv
    from brakefe.output.vtu import write_modes_npz, write_modes_vtu

    say = progress or (lambda message: None)
    out = Path(out)
    timings: dict[str, float] = {}

    def stage(name: str, start: float) -> None:
        timings[name] = time.perf_counter() - start
        say(f"{name}: {timings[name]:.1f} s")

    start = time.perf_counter()
    modes = {c: get_modes(case, c, directory=cache, progress=say, on_solve=on_solve)
             for c in ("drum", "shoe")}
    stage("modes", start)
    start = time.perf_counter()
    for name, m in modes.items():
        write_mesh(m.mesh, out / name / "mesh.msh")
        write_modes_npz(m, out / name / "modes.npz")
        write_modes_vtu(m, out / name / "modes.vtu")
    stage("component_files", start)

    start = time.perf_counter()
    model = build_reduced_model(case, modes["drum"], modes["shoe"])
    model.save(out / "reduced_model.npz")
    stage("reduced_model", start)

    start = time.perf_counter()
    a = case.analysis
    mu = np.linspace(a.mu_min, a.mu_max, a.mu_steps)
    result = stability_analysis(model, mu, workers=None)
    stage("cea", start)

    start = time.perf_counter()
    finer = with_overrides(case, [f"contact.n_theta={2 * case.contact.n_theta}",
                                  f"contact.n_z={2 * case.contact.n_z}"])
    refined = stability_analysis(build_reduced_model(finer, modes["drum"], modes["shoe"]), mu,
                                 workers=None)
    cutoff = min(modes["drum"].frequencies_hz[-1], modes["shoe"].frequencies_hz[-1])
    richer = None
    if a.basis_check_modes:
        n = a.basis_check_modes
        rich_case = with_overrides(case, [f"modal.drum_modes={n}", f"modal.shoe_modes={n}"])
        rich_model = model_for_case(rich_case, directory=cache, progress=say, on_solve=on_solve)
        richer = stability_analysis(rich_model, mu, workers=None)
        rich_phase = mode_phases(rich_model, static_order(rich_model)[1])[0]
    reference = ref = None
    if a.full_order_modes:
        ref = reference_model(case, directory=cache, progress=say)
        reference = stability_analysis(ref.model, mu, workers=None)
    phase, _ = mode_phases(model, static_order(model)[1])
    rich_check = None if richer is None else _Compared(richer, rich_phase)
    full_check = None if reference is None else _Compared(reference, ref.phases)
    instabilities = _check_instabilities(result, phase, refined, cutoff, rich_check, full_check)
    for row in instabilities:
        i, j = row["modes"]
        row["phases"] = [PHASE_NAMES[int(phase[i - 1])], PHASE_NAMES[int(phase[j - 1])]]
        row["compatible"] = bool(phase[i - 1] == phase[j - 1] != 0)
    stage("checks", start)

    start = time.perf_counter()
    ks = np.linspace(a.k_sweep_min, a.k_sweep_max, a.k_sweep_steps)
    sweep = stiffness_sweep(model, "lining_stiffness", ks, np.linspace(a.mu_min, a.mu_max, a.sweep_mu_steps))
    stage("lining_stiffness_map", start)

    start = time.perf_counter()
    figures = {
        "frequency_and_growth_vs_mu": plot_mu_sweep(result, out / "figures" / "frequency_and_growth_vs_mu.png"),
        "lining_stiffness_map": plot_stiffness_map(sweep, out / "figures" / "lining_stiffness_map.png"),
    }
    write_stability_csv(result, out / "stability.csv")
    if reference is not None:  # the answer the checks compare with, for a person to look at
        trusted = [x.frequency_hz for x in reference.instabilities
                   if x.frequency_hz <= CUTOFF_RULE * ref.frequencies_hz[-1]]
        band = (0.9 * min(trusted), 1.1 * max(trusted)) if trusted else None
        figures["whole_brake_frequency_and_growth_vs_mu"] = plot_mu_sweep(
            reference, out / "figures" / "whole_brake_frequency_and_growth_vs_mu.png", band)
        write_stability_csv(reference, out / "whole_brake_stability.csv")
    squeal, render_notes = [], set()
    elements = {"drum": modes["drum"].mesh.elements}
    for i in range(len(case.placement.shoe_angles_deg)):
        elements[f"shoe{i + 1}"] = modes["shoe"].mesh.elements
    with ShapeRenderer() as renderer:
        for ins in result.instabilities:
            i, j = ins.modes
            s_pair = (2 * np.pi * ins.frequency_hz) ** 2
            vec = _onset_vector(model, ins.mu_cr, s_pair)
            nodes, conn, disp, part = merge_fields(model.reconstruction.fields(vec), elements)
            stem = f"modes_{i}_{j}"
            vtu = write_shape_vtu(nodes, conn, disp, part, out / "squeal" / f"{stem}.vtu")
            png = out / "squeal" / f"{stem}.png"
            note = renderer.render(nodes, conn, disp, png,
                                   f"modes {i}/{j}: mu_cr = {ins.mu_cr:.4f}, {ins.frequency_hz:.0f} Hz")
            if note:
                render_notes.add(note)
            squeal.append({"modes": [i, j], "vtu": str(vtu.relative_to(out)),
                           "png": None if note else str(png.relative_to(out))})
    stage("outputs", start)

    summary = {
        "version": __version__,
        "case": as_dict(case),
        "components": {
            name: {
                "n_nodes": m.mesh.n_nodes,
                "n_elements": m.mesh.n_elements,
                "n_dofs": 3 * m.mesh.n_nodes,
                "mass_kg": m.mass,
                "frequencies_hz": m.frequencies_hz.tolist(),
                **({"n_rigid_body_modes": m.n_rigid} if name == "shoe" else {}),
            }
            for name, m in modes.items()
        },
        "coupled": {
            "n_modes": model.n,
            "static_frequencies_hz": result.static_frequencies_hz.tolist(),
            "zero_modes": list(result.zero_modes),
            "mode_phases": [PHASE_NAMES[int(p)] for p in phase],
            "contact_elements_per_shoe": [case.contact.n_theta, case.contact.n_z],
        },
        "instabilities": instabilities,
        "mu_cr_min": stability_dict(result)["mu_cr_min"],
        "squeal_propensity": squeal_propensity(result.mu_cr_min, a.mu_max),
        "mu_range": [a.mu_min, a.mu_max],
        "trust": {
            "component_cutoff_hz": cutoff,
            "richer_basis_modes": a.basis_check_modes or None,
            "richer_basis_only": _unmatched(rich_check, result, phase, CUTOFF_RULE * cutoff),
            "full_order_modes": a.full_order_modes or None,
            "full_order_top_frequency_hz": None if ref is None else float(ref.frequencies_hz[-1]),
            "full_order_instabilities": None if reference is None else [
                {**x.as_dict(), "phases": [PHASE_NAMES[int(ref.phases[m - 1])] for m in x.modes]}
                for x in reference.instabilities],
            "full_order_only": None if reference is None else _unmatched(
                full_check, result, phase, CUTOFF_RULE * float(ref.frequencies_hz[-1])),
            "rule": f"converged = mu_cr changes <= {CONTACT_TOL:.0%} with the contact grid doubled, "
                    f"the squeal frequency <= {CUTOFF_RULE} x the lowest top component frequency"
                    + (f", and the pair reappears with {a.basis_check_modes} modes per component "
                       f"within {BASIS_FREQ_TOL:.0%} in frequency and {BASIS_MU_TOL:.0%} in mu_cr"
                       if a.basis_check_modes else "; the modal basis was not checked "
                       "(analysis.basis_check_modes = 0)")
                    + (f", and the pair reappears in the whole FE brake projected on its "
                       f"{a.full_order_modes} coupled modes, within the same tolerances"
                       if a.full_order_modes else "; not checked against the whole FE brake "
                       "(analysis.full_order_modes = 0)")
                    + ("; matched pairs share the shoe phase"
                       if a.basis_check_modes or a.full_order_modes else ""),
        },
        "lining_stiffness_map": {
            "k": ks.tolist(),
            "mu_cr_min": [None if np.isnan(x) else float(x) for x in sweep.mu_cr_min],
            "pairs": sweep.pairs.tolist(),
        },
        "squeal_modes": squeal,
        "renders_skipped": sorted(render_notes) or None,
        "figures": {k: str(Path(v).relative_to(out)) for k, v in figures.items()},
        "timings_s": timings,
    }
    atomic_write_text(out / "summary.json", json.dumps(summary, indent=2) + "\n")
    report.write_report(summary, out)
    return summary

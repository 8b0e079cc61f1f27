"""The whole chain, geometry to squeal report: ``brakefe run``.

model (``analysis.basis``: the whole FE brake on its coupled modes, cached -- the default -- or
the paper's component modes) -> complex eigenvalue analysis -> checks of every instability
(contact mesh doubled; basis: a nested smaller coupled basis, or a richer component basis and the
whole brake; the trust band) -> compatibility -> lining-stiffness map -> files: summary.json,
reduced_model.npz, stability.csv, meshes (and component modes), squeal mode shapes (VTU +
pictures), figures and report.html.

The headline, ``mu_cr_min``, is the smallest mu_cr of the converged instabilities inside the
trust band ``[0, CUTOFF_RULE x f_top]`` (f_top: the highest frequency of the basis; the paper's
cut-off rule); every other instability is listed with its checks and flagged.
"""

from __future__ import annotations

import dataclasses
import json
import os
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, NamedTuple

import numpy as np

from brakefe import __version__
from brakefe.analysis.compatibility import PHASE_NAMES, mode_phases, pair_compatibility
from brakefe.analysis.matching import FREQ_TOL, Compared, find, pair_phase, unmatched
from brakefe.analysis.stability import StabilityResult, eigen, stability_analysis, static_order
from brakefe.analysis.sweeps import squeal_propensity, stiffness_sweep
from brakefe.fe.store import get_modes
from brakefe.io import atomic_write_text, results_folder
from brakefe.params import Case, as_dict
from brakefe.rom.model import ReducedModel, build_reduced_model, model_for_case
from brakefe.rom.whole_brake import NESTED_SHARE, Reference, doubled_case, nested_size, reference_model

__all__ = ["run", "CONTACT_TOL", "CUTOFF_RULE", "BASIS_FREQ_TOL", "BASIS_MU_TOL", "GAP_RULE"]

#: Largest relative change of mu_cr when the contact grid is doubled, for a converged pair.
CONTACT_TOL = 0.05
#: In another basis (nested, richer, the whole brake) a converged pair must reappear
#: (:mod:`brakefe.analysis.matching`: same shoe phase, squeal frequency within BASIS_FREQ_TOL)
#: with mu_cr within BASIS_MU_TOL, relative.
BASIS_FREQ_TOL, BASIS_MU_TOL = FREQ_TOL, 0.10
#: Two merging modes must be further apart (static frequencies, relative to the squeal frequency)
#: than twice the mesh error of the coupled frequencies, else mu_cr measures that error: one joint
#: refinement of the nominal meshes (x 0.8) moved the in-band coupled frequencies by <= 0.12 %, and
#: moved mu_cr of the pairs closer than 0.05 % by 22-127 %, of those >= 0.36 % apart by <= 5.4 %
#: (``brakefe convergence --coupled``, README).
GAP_RULE = 2 * 0.0012
#: The check models (contact grid doubled, nested or richer basis) are tracked on every
#: CHECK_STRIDE-th friction value of the run (nominal: 101 of 501; checks 3.2 -> 1.7 s, the
#: same instabilities and flags, every mu_cr to 1e-11).
CHECK_STRIDE = 5
#: A squeal frequency is trusted up to this fraction of the lowest top component frequency
#: (the paper: the cut-off at least twice the squeal frequency).
CUTOFF_RULE = 0.5


def _onset_vector(model: ReducedModel, mu_cr: float, s_pair: complex) -> np.ndarray:
    """Eigenvector of the growing root just above mu_cr (the squeal mode at onset)."""
    s, v = eigen(model.stiffness(mu_cr * (1 + 1e-6) + 1e-9))
    growing = np.flatnonzero(s.imag < 0)  # sigma = -Im sqrt(s) > 0
    pick = growing[np.argmin(np.abs(s[growing] - s_pair))] if growing.size else np.argmin(np.abs(s - s_pair))
    return v[:, pick]


def _check_instabilities(result: StabilityResult, phases: np.ndarray, doubled: Compared,
                         band_hz: float, others: dict[str, Compared | None]) -> list[dict]:
    """Per pair: contact-mesh convergence (the doubled grid has the pair, mu_cr within
    CONTACT_TOL), the trust band, modes far enough apart for the mesh (GAP_RULE), and the same
    instability in each model of ``others`` (name -> comparison); every match by the one rule of
    :func:`brakefe.analysis.matching.find`."""
    rows = []
    f0 = result.static_frequencies_hz
    for ins in result.instabilities:
        mine = pair_phase(phases, ins.modes)
        contact_ok, twin = find(ins, mine, doubled, CONTACT_TOL)
        change = abs(twin["mu_cr"] - ins.mu_cr) / ins.mu_cr if twin else None
        band_ok = ins.frequency_hz <= band_hz
        gap = abs(f0[ins.modes[1] - 1] - f0[ins.modes[0] - 1])
        gap_ok = gap >= GAP_RULE * ins.frequency_hz
        checks = {
            "contact_mesh_doubled_mu_cr": twin["mu_cr"] if twin else None,
            "contact_mesh_relative_change": change,
            "in_trust_band": bool(band_ok),
            "static_gap_hz": float(gap),
            "resolved_by_mesh": bool(gap_ok),
        }
        ok = contact_ok and band_ok and gap_ok
        for name, compared in others.items():
            found, checks[name] = find(ins, mine, compared, BASIS_MU_TOL)
            ok = ok and found
        rows.append({**ins.as_dict(), "converged": bool(ok), "checks": checks})
    return rows


@dataclass(frozen=True, eq=False)
class ModelStage:
    """The model ``brakefe run`` analyses, and what its checks and outputs need.

    Attributes
    ----------
    basis
        ``"whole_brake"`` or ``"paper"``.
    model
        The reduced model (nominal k, k_h), with contact data and reconstruction.
    doubled
        The model with the lining on the doubled contact grid (paper: the same component modes;
        whole brake: a Ritz basis of its own, ``nested_size(N)`` vectors).
    top_hz
        Highest frequency of the basis [Hz]: the whole brake's highest coupled mode, or the lowest
        top component frequency; the trust band ends at CUTOFF_RULE x top_hz.
    meshes
        Component meshes by name.
    components
        Per component: nodes, elements, DOFs, mass [kg] (and frequencies for component modes).
    component_modes
        The component modes (paper basis), else None.
    reference
        The whole-brake model (the model itself, or the reference the paper's basis is checked
        against), else None.
    """

    basis: str
    model: ReducedModel
    doubled: ReducedModel
    top_hz: float
    meshes: dict
    components: dict
    component_modes: dict | None
    reference: Reference | None

    @property
    def band_hz(self) -> tuple[float, float]:
        """The trust band [Hz]."""
        return 0.0, CUTOFF_RULE * self.top_hz


def _components(meshes: dict, masses: dict, modes: dict | None) -> dict:
    out = {}
    for name, mesh in meshes.items():
        row = {"n_nodes": mesh.n_nodes, "n_elements": mesh.n_elements, "n_dofs": 3 * mesh.n_nodes,
               "mass_kg": float(masses[name])}
        if modes is not None:
            row["frequencies_hz"] = modes[name].frequencies_hz.tolist()
            if name == "shoe":
                row["n_rigid_body_modes"] = modes[name].n_rigid
        out[name] = row
    return out


def model_stage(case: Case, cache: str | os.PathLike[str] | None = None,
                progress: Callable[[str], None] | None = None,
                on_solve: Callable[[str, int, int], None] | None = None) -> ModelStage:
    """Build (or load from the cache) the model of ``case.analysis.basis``."""
    a = case.analysis
    if a.basis == "whole_brake":
        ref = reference_model(case, directory=cache, progress=progress)
        rec = ref.model.reconstruction
        meshes = {"drum": rec.drum_mesh, "shoe": rec.shoe_mesh}
        return ModelStage("whole_brake", ref.model, ref.doubled, float(ref.frequencies_hz[-1]), meshes,
                          _components(meshes, ref.masses, None), None, ref)
    modes = {c: get_modes(case, c, directory=cache, progress=progress, on_solve=on_solve)
             for c in ("drum", "shoe")}
    model = build_reduced_model(case, modes["drum"], modes["shoe"])
    doubled = build_reduced_model(doubled_case(case), modes["drum"], modes["shoe"])
    top = min(modes["drum"].frequencies_hz[-1], modes["shoe"].frequencies_hz[-1])
    ref = reference_model(case, directory=cache, progress=progress) if a.full_order_modes else None
    meshes = {c: m.mesh for c, m in modes.items()}
    return ModelStage("paper", model, doubled, float(top), meshes,
                      _components(meshes, {c: m.mass for c, m in modes.items()}, modes), modes, ref)


def check_grid(mu: np.ndarray) -> np.ndarray:
    """The friction grid of the models an instability is checked against: every CHECK_STRIDE-th
    value of ``mu`` and its end. Their onsets are refined by root finding, so the grid only
    needs to see each interval of flutter; an interval shorter than the coarser step that a
    check model misses makes the check fail (the pair is flagged, never trusted wrongly)."""
    return np.unique(np.concatenate([mu[::CHECK_STRIDE], mu[-1:]]))


def checked_instabilities(case: Case, st: ModelStage, result: StabilityResult, mu: np.ndarray,
                          cache: str | os.PathLike[str] | None = None,
                          progress: Callable[[str], None] | None = None,
                          on_solve: Callable[[str, int, int], None] | None = None,
                          ) -> tuple[list[dict], np.ndarray, dict[str, Compared]]:
    """Every instability of ``result`` (the stability of ``st.model`` over ``mu``) with its checks,
    shoe phases and ``converged`` flag; also the phase of each static mode and the models it was
    compared with (name -> comparison)."""
    a = case.analysis
    model, ref = st.model, st.reference
    grid = check_grid(mu)
    doubled = Compared(stability_analysis(st.doubled, grid, workers=None),
                        mode_phases(st.doubled, static_order(st.doubled)[1])[0])
    phase, _ = mode_phases(model, static_order(model)[1])
    others: dict[str, Compared] = {}
    if st.basis == "whole_brake":
        nested = ref.truncated(nested_size(model.n))
        others["nested_basis"] = Compared(stability_analysis(nested, grid, workers=None),
                                           mode_phases(nested, static_order(nested)[1])[0])
    else:
        if a.basis_check_modes:
            n = a.basis_check_modes
            rich_case = dataclasses.replace(  # the richer basis is not checked in turn
                case, modal=dataclasses.replace(case.modal, drum_modes=n, shoe_modes=n),
                analysis=dataclasses.replace(a, basis_check_modes=0))
            rich_model = model_for_case(rich_case, directory=cache, progress=progress, on_solve=on_solve)
            others["richer_basis"] = Compared(stability_analysis(rich_model, grid, workers=None),
                                               mode_phases(rich_model, static_order(rich_model)[1])[0])
        if ref is not None:
            others["full_order"] = Compared(stability_analysis(ref.model, mu, workers=None), ref.phases)
    rows = _check_instabilities(result, phase, doubled, st.band_hz[1], others)
    for row in rows:
        row.update(pair_compatibility(phase, row["modes"]))
    return rows, phase, others


def headline(instabilities: list[dict]) -> dict | None:
    """The instability that sets mu_cr,min: the converged one (inside the trust band) with the
    smallest mu_cr, or None."""
    return min((r for r in instabilities if r["converged"]), key=lambda r: r["mu_cr"], default=None)


def run(case: Case, out: str | os.PathLike[str], *, cache: str | os.PathLike[str] | None = None,
        progress: Callable[[str], None] | None = None,
        on_solve: Callable[[str, int, int], None] | None = None, full_output: bool = False) -> dict:
    """Run the whole pipeline for ``case`` and write the results folder ``out``.

    ``progress`` receives one-line stage messages, ``on_solve`` the Lanczos progress of the
    component modal analyses (see :func:`brakefe.fe.store.get_modes`).

    By default the folder holds what a person reads and the squeal modes of the converged
    instabilities (VTU in float32); ``full_output`` adds the component modes (paper basis:
    ``drum/``, ``shoe/`` ``modes.npz`` and ``modes.vtu``) and the squeal modes of every
    instability in the trust band, converged or not, in float64.

    The folder is written all-or-nothing (:func:`brakefe.io.results_folder`): an interrupted or
    failed run leaves the folder as it was, a finished one replaces it as a whole.

    Returns
    -------
    The summary (also written as ``summary.json``).
    """
    with results_folder(out, "run", __version__) as tmp:
        return _run_into(case, tmp, cache, progress, on_solve, full_output)


def _run_into(case: Case, out: Path, cache, progress, on_solve, full_output: bool) -> dict:
    from brakefe.fe.mesh import write_mesh
    from brakefe.output import report
    from brakefe.output.plot import plot_mu_sweep, plot_stiffness_map
    from brakefe.output.render import ShapeRenderer, merge_fields, write_shape_vtu
    from brakefe.output.tables import write_stability_csv
    from brakefe.output.vtu import write_modes_npz, write_modes_vtu

    say = progress or (lambda message: None)
    timings: dict[str, float] = {}

    def stage(name: str, start: float) -> None:
        timings[name] = time.perf_counter() - start
        say(f"{name}: {timings[name]:.1f} s")

    a = case.analysis
    start = time.perf_counter()
    st = model_stage(case, cache, say, on_solve)
    model, ref = st.model, st.reference
    stage("model", start)
    start = time.perf_counter()
    for name, mesh in st.meshes.items():
        write_mesh(mesh, out / name / "mesh.msh")
        if st.component_modes is not None and full_output:
            write_modes_npz(st.component_modes[name], out / name / "modes.npz")
            write_modes_vtu(st.component_modes[name], out / name / "modes.vtu")
    stage("model_files", start)

    start = time.perf_counter()
    mu = np.linspace(a.mu_min, a.mu_max, a.mu_steps)
    result = stability_analysis(model, mu, workers=None)
    stage("cea", start)

    start = time.perf_counter()
    instabilities, phase, others = checked_instabilities(case, st, result, mu, cache, say, on_solve)
    band = st.band_hz
    top = headline(instabilities)
    model.save(out / "reduced_model.npz", phases=phase, band_hz=band)
    stage("checks", start)

    start = time.perf_counter()
    ks = np.linspace(a.k_sweep_min, a.k_sweep_max, a.k_sweep_steps)
    sweep = stiffness_sweep(model, "lining_stiffness", ks, np.linspace(a.mu_min, a.mu_max, a.sweep_mu_steps),
                            f_max=band[1], min_gap=GAP_RULE)
    stage("lining_stiffness_map", start)

    start = time.perf_counter()
    figures = {
        "frequency_and_growth_vs_mu": plot_mu_sweep(result, out / "figures" / "frequency_and_growth_vs_mu.png",
                                                    _figure_band(result, band)),
        "lining_stiffness_map": plot_stiffness_map(sweep, out / "figures" / "lining_stiffness_map.png"),
    }
    write_stability_csv(result, out / "stability.csv")
    full = others.get("full_order")
    if full is not None:  # the answer the paper's basis is compared with, for a person to look at
        figures["whole_brake_frequency_and_growth_vs_mu"] = plot_mu_sweep(
            full.result, out / "figures" / "whole_brake_frequency_and_growth_vs_mu.png",
            _figure_band(full.result, (0.0, CUTOFF_RULE * float(ref.frequencies_hz[-1]))))
        write_stability_csv(full.result, out / "whole_brake_stability.csv")
    squeal, render_notes = [], set()
    elements = {"drum": st.meshes["drum"].elements}
    for i in range(len(case.placement.shoe_angles_deg)):
        elements[f"shoe{i + 1}"] = st.meshes["shoe"].elements
    with ShapeRenderer() as renderer:
        for ins, row in zip(result.instabilities, instabilities):
            if not (row["converged"] or (full_output and row["checks"]["in_trust_band"])):
                continue  # not trusted: listed with its checks, not drawn
            i, j = ins.modes
            s_pair = (2 * np.pi * ins.frequency_hz) ** 2
            vec = _onset_vector(model, ins.mu_cr, s_pair)
            nodes, conn, disp, part = merge_fields(model.reconstruction.fields(vec), elements)
            stem = f"modes_{i}_{j}_mu{ins.mu_cr:.4f}"  # a pair may merge more than once
            vtu = write_shape_vtu(nodes, conn, disp, part, out / "squeal" / f"{stem}.vtu",
                                  "float64" if full_output else "float32")
            png, note = None, None
            if row["converged"]:
                png = out / "squeal" / f"{stem}.png"
                note = renderer.render(nodes, conn, disp, png,
                                       f"modes {i}/{j}: mu_cr = {ins.mu_cr:.4f}, {ins.frequency_hz:.0f} Hz")
            if note:
                render_notes.add(note)
            squeal.append({"modes": [i, j], "mu_cr": ins.mu_cr, "converged": row["converged"],
                           "vtu": str(vtu.relative_to(out)),
                           "png": None if note or png is None else str(png.relative_to(out))})
    stage("outputs", start)

    summary = {
        "version": __version__,
        "case": as_dict(case),
        "basis": st.basis,
        "components": st.components,
        "coupled": {
            "n_modes": model.n,
            "static_frequencies_hz": result.static_frequencies_hz.tolist(),
            "zero_modes": list(result.zero_modes),
            "mode_phases": [PHASE_NAMES[int(p)] for p in phase],
            "contact_elements_per_shoe": [case.contact.n_theta, case.contact.n_z],
        },
        "instabilities": instabilities,
        "mu_cr_min": None if top is None else top["mu_cr"],
        "headline": top,
        "squeal_propensity": squeal_propensity(None if top is None else top["mu_cr"], a.mu_max),
        "mu_range": [a.mu_min, a.mu_max],
        "trust": _trust(st, case, others, result, phase, band),
        "lining_stiffness_map": {
            "k": ks.tolist(),
            "mu_cr_min": [None if np.isnan(x) else float(x) for x in sweep.mu_cr_min],
            "pairs": sweep.pairs.tolist(),
            "band_hz": list(band),
        },
        "squeal_modes": squeal,
        "renders_skipped": sorted(render_notes) or None,
        "figures": {k: str(Path(v).relative_to(out)) for k, v in figures.items()},
        "timings_s": timings,
    }
    atomic_write_text(out / "summary.json", json.dumps(summary, indent=2) + "\n")
    report.write_report(summary, out)
    return summary


def _figure_band(result: StabilityResult, band: tuple[float, float]) -> tuple[float, float]:
    """Frequencies shown in a friction-sweep figure: around the unstable pairs inside ``band``."""
    inside = [x.frequency_hz for x in result.instabilities if x.frequency_hz <= band[1]]
    if not inside:
        return band[0], band[1]
    return 0.9 * min(inside), 1.1 * max(inside)


def _trust(st: ModelStage, case: Case, others: dict, result: StabilityResult, phase: np.ndarray,
           band: tuple[float, float]) -> dict:
    """The trust section of summary.json: the band, the rule and what the other models add."""
    a = case.analysis
    rich, full, nested = others.get("richer_basis"), others.get("full_order"), others.get("nested_basis")
    if st.basis == "whole_brake":
        model_text = (f"the whole FE brake projected on its {st.model.n} lowest coupled modes "
                      f"(to {st.top_hz:.0f} Hz)")
        basis_rule = (f"the pair reappears on the first {int(round(NESTED_SHARE * 100))} % of the coupled "
                      f"modes within {BASIS_FREQ_TOL:.0%} in frequency and {BASIS_MU_TOL:.0%} in "
                      "mu_cr, with the same shoe phase")
    else:
        model_text = (f"{case.modal.drum_modes} drum + {len(case.placement.shoe_angles_deg)} x "
                      f"{case.modal.shoe_modes} shoe free-interface modes (the paper's basis)")
        basis_rule = "; ".join(
            ([f"the pair reappears with {a.basis_check_modes} modes per component"] if rich else [])
            + ([f"the pair reappears in the whole FE brake on its {a.full_order_modes} coupled modes"]
               if full else [])) or "the modal basis was not checked"
        if rich or full:
            basis_rule += (f" (within {BASIS_FREQ_TOL:.0%} in frequency and {BASIS_MU_TOL:.0%} in "
                           "mu_cr, with the same shoe phase)")
    return {
        "model": model_text,
        "band_hz": list(band),
        "top_frequency_hz": st.top_hz,
        "rule": f"converged = mu_cr changes <= {CONTACT_TOL:.0%} with the contact grid doubled, "
                f"the squeal frequency lies in the trust band [0, {CUTOFF_RULE} x {st.top_hz:.0f} Hz] "
                f"(the paper's cut-off rule), the two modes are >= {GAP_RULE:.2%} of the squeal "
                "frequency apart at mu = 0 (closer pairs merge at a mu_cr set by the mesh error of "
                f"their frequencies), and {basis_rule}; mu_cr_min is the smallest mu_cr of the "
                "converged instabilities",
        "outside_band": [list(x.modes) for x in result.instabilities if x.frequency_hz > band[1]],
        "nested_basis_modes": None if nested is None else nested_size(st.model.n),
        "richer_basis_modes": (a.basis_check_modes or None) if rich is not None else None,
        "richer_basis_only": unmatched(rich, result, phase, band[1]),
        "full_order_modes": (a.full_order_modes or None) if full is not None else None,
        "full_order_top_frequency_hz": None if full is None else float(st.reference.frequencies_hz[-1]),
        "full_order_instabilities": None if full is None else [
            {**x.as_dict(), "phases": [PHASE_NAMES[int(st.reference.phases[m - 1])] for m in x.modes]}
            for x in full.result.instabilities],
        "full_order_only": None if full is None else unmatched(
            full, result, phase, CUTOFF_RULE * float(st.reference.frequencies_hz[-1])),
    }

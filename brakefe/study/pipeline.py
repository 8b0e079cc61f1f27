"""The whole chain, geometry to squeal report: ``brakefe run``.

A composition of named stages, each with a typed result:

model (:mod:`brakefe.study.stage`: the whole FE brake on its coupled modes, cached -- the
default -- or the paper's component modes) -> stability and checks (:func:`brakefe.study.evaluation.
evaluate`: the complex eigenvalue analysis over the friction range, every instability checked by
the trust rule, the headline) -> for a damped case, the same brake without damping, checked alike (the side-by-side of the report) -> lining
map (mu_cr,min over the lining stiffness, the same rule) -> outputs (figures, tables, squeal mode
shapes) -> summary.json and report.html, written all-or-nothing into the results folder.
"""

from __future__ import annotations

import dataclasses
import json
import logging
import os
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np

from brakefe import __version__
from brakefe.analysis.compatibility import PHASE_NAMES
from brakefe.analysis.design import design_direction
from brakefe.analysis.stability import StabilityResult, eigen
from brakefe.analysis.sweeps import StiffnessSweep, squeal_propensity, stiffness_sweep
from brakefe.atomic import atomic_write_text, results_folder
from brakefe.fe.store import entry_path
from brakefe.fom.brake import brake_assembly, interface_record
from brakefe.params import Case, as_dict
from brakefe.wording import stators
from brakefe.rom.model import ReducedModel
from brakefe.rom.reductors.whole_brake import reference_inputs
from brakefe.study.evaluation import evaluate, study_grid
from brakefe.study.expected import expectation_text, record_seconds
from brakefe.study.full_order import full_order_residuals
from brakefe.study.stage import ModelStage, model_stage
from brakefe.study.trust import CUTOFF_RULE, Checks, headline, study_rule, trust_summary
from brakefe.study.verified import StudyModels, study_models

__all__ = ["run", "LiningMap", "lining_map_stage", "without_damping"]

_log = logging.getLogger(__name__)


@dataclass(frozen=True, eq=False)
class LiningMap:
    """The lining-stiffness map stage: the sweep, the basis it ran on (with its estimated error,
    and measured where verified) and the study's models
    (:class:`brakefe.study.verified.StudyModels`: the design direction's steps follow its
    basis)."""

    sweep: StiffnessSweep
    basis: dict
    study: StudyModels


def lining_map_stage(case: Case, st: ModelStage, cache: str | os.PathLike[str] | None = None,
                     verify: bool = False) -> LiningMap:
    """mu_cr,min over the case's lining-stiffness range, counting what the trust rule counts
    (the trust band, the gap rule), on the models of :func:`brakefe.study.verified.study_models`
    (on the whole brake: its parametric basis, its error estimated at every point and
    controlled; ``verify``: also checked against exact re-solves at the ends and the middle)."""
    a = case.analysis
    ks = np.linspace(a.k_sweep_min, a.k_sweep_max, a.k_sweep_steps)
    mu, rule = study_grid(case), study_rule(st)
    study = study_models(case, [{"k": float(v)} for v in ks], mu=mu, st=st, cache=cache, verify=verify, **rule)
    sweep = stiffness_sweep(None, "lining_stiffness", ks, mu, models=study.models, **rule)
    return LiningMap(sweep, study.basis, study)


def without_damping(case: Case, st: ModelStage, cache: str | os.PathLike[str] | None = None) -> dict:
    """The brake of a damped ``case`` (its model stage ``st``) without its damping, analysed and
    checked as ``brakefe run`` analyses the undamped case (the same models without their damping
    operators, the same checks): its headline and every converged instability, as in
    ``summary.json`` (``without_damping``)."""
    plain = dataclasses.replace(case, damping=type(case.damping)())
    ev = evaluate(plain, st.undamped(), cache)
    return {"mu_cr_min": ev.mu_cr_min, "headline": ev.headline, "converged": ev.converged}


def run(case: Case, out: str | os.PathLike[str], *, cache: str | os.PathLike[str] | None = None,
        full_output: bool = False, verify_map: bool = False) -> dict:
    """Run the whole pipeline for ``case`` and write the results folder ``out``.

    Stage messages and their times are logged (:mod:`brakefe.progress`).

    By default the folder holds what a person reads and the squeal modes of the converged
    instabilities (VTU in float32); ``full_output`` adds the component modes (paper basis:
    ``drum/``, ``shoe/`` ``modes.npz`` and ``modes.vtu``) and the squeal modes of every
    instability in the trust band, converged or not, in float64. ``verify_map``: the
    lining-stiffness map's estimated error also checked against exact re-solves (the whole
    brake's coupled modes solved anew at the ends and the middle of its range).

    The folder is written all-or-nothing (:func:`brakefe.atomic.results_folder`): an interrupted or
    failed run leaves the folder as it was, a finished one replaces it as a whole.

    Returns
    -------
    The summary (also written as ``summary.json``).
    """
    from brakefe.output import report

    say = _log.info
    timings: dict[str, float] = {}

    def timed(name: str, work: Callable[[], object]):
        start = time.perf_counter()
        value = work()
        timings[name] = time.perf_counter() - start
        say(f"{name}: {timings[name]:.1f} s")
        return value

    with results_folder(out, "run", __version__) as tmp:
        model_cached = case.analysis.basis == "whole_brake" and entry_path(
            cache, "reference", reference_inputs(case)).exists()
        say(expectation_text("model", case, cache, cached=model_cached))
        st = timed("model", lambda: model_stage(case, cache))
        if not model_cached and case.analysis.basis == "whole_brake":
            record_seconds("model", case, timings["model"], cache)
        timed("model_files", lambda: _write_model_files(st, tmp, full_output))
        ev = evaluate(case, st, cache)
        for name, seconds in ev.seconds.items():
            timings[name] = seconds
            say(f"{name}: {seconds:.1f} s")
        checks = ev.checks
        plain = timed("without_damping", lambda: without_damping(case, st, cache)) if st.model.damped else None
        dataclasses.replace(st.model, phases=checks.phases, band_hz=st.band_hz).save(tmp / "reduced_model.npz")
        if st.basis == "whole_brake":
            say(expectation_text("full_order_residuals", case, cache))
        residuals, worked = timed("full_order_residuals", lambda: full_order_residuals(
            case, st, [(r["mu_cr"], r["frequency_hz"]) for r in checks.rows], cache))
        if worked:
            record_seconds("full_order_residuals", case, worked, cache)
        checks = dataclasses.replace(checks, rows=[{**row, "checks": {**row["checks"], "full_order_residual": value}}
                                                   for row, value in zip(checks.rows, residuals)])
        if st.basis == "whole_brake" and not verify_map:
            say(expectation_text("lining_stiffness_map", case, cache))
        lining = timed("lining_stiffness_map", lambda: lining_map_stage(case, st, cache, verify_map))
        if lining.basis.get("kind") == "parametric" and not lining.basis["from_cache"] and not verify_map:
            record_seconds("lining_stiffness_map", case, timings["lining_stiffness_map"], cache)
        files = timed("outputs", lambda: _outputs(case, st, ev.result, checks, lining.sweep, tmp, full_output))
        summary = _summary(case, st, ev.result, checks, lining, files, timings, plain)
        atomic_write_text(tmp / "summary.json", json.dumps(summary, indent=2) + "\n")
        report.write_report(summary, tmp)
    return summary


def _write_model_files(st: ModelStage, out: Path, full_output: bool) -> None:
    from brakefe.fe.gmsh_io import write_mesh
    from brakefe.output.vtu import write_modes_npz, write_modes_vtu

    for name, mesh in st.meshes.items():
        write_mesh(mesh, out / name / "mesh.msh")
        if st.component_modes is not None and full_output:
            write_modes_npz(st.component_modes[name], out / name / "modes.npz")
            write_modes_vtu(st.component_modes[name], out / name / "modes.vtu")


def _onset_vector(model: ReducedModel, mu_cr: float, s_pair: complex) -> np.ndarray:
    """Eigenvector of the growing root just above mu_cr (the squeal mode at onset); of the
    damped model's quadratic problem where it has damping."""
    if model.damped:
        from brakefe.analysis.damped import damped_roots

        lam, q = damped_roots(model, mu_cr * (1 + 1e-6) + 1e-9, vectors=True)
        target = 1j * np.sqrt(s_pair)
        growing = np.flatnonzero(lam.real > 0)
        pool = growing if growing.size else np.arange(lam.size)
        return q[:, pool[np.argmin(np.abs(lam[pool] - target))]]
    s, v = eigen(model.stiffness(mu_cr * (1 + 1e-6) + 1e-9))
    growing = np.flatnonzero(s.imag < 0)  # sigma = -Im sqrt(s) > 0
    pick = growing[np.argmin(np.abs(s[growing] - s_pair))] if growing.size else np.argmin(np.abs(s - s_pair))
    return v[:, pick]


def _outputs(case: Case, st: ModelStage, result: StabilityResult, checks: Checks, sweep: StiffnessSweep,
             out: Path, full_output: bool) -> dict:
    """Figures, stability tables, squeal mode shapes and the brake picture; returns
    ``{"figures", "squeal", "render_notes", "brake_picture", "viewer"}`` for the summary."""
    from brakefe.output.plot import plot_mu_sweep, plot_stiffness_map
    from brakefe.output.tables import write_stability_csv

    band = st.band_hz
    figures = {
        "frequency_and_growth_vs_mu": plot_mu_sweep(result, out / "figures" / "frequency_and_growth_vs_mu.png",
                                                    _figure_band(result, band), trust_hz=band[1]),
        "lining_stiffness_map": plot_stiffness_map(sweep, out / "figures" / "lining_stiffness_map.png",
                                                   nominal=case.analysis.lining_stiffness_scale),
    }
    write_stability_csv(result, out / "stability.csv")
    full = checks.others.get("full_order")
    if full is not None:  # the answer the paper's basis is compared with, for a person to look at
        figures["whole_brake_frequency_and_growth_vs_mu"] = plot_mu_sweep(
            full.result, out / "figures" / "whole_brake_frequency_and_growth_vs_mu.png",
            _figure_band(full.result, (0.0, CUTOFF_RULE * float(st.reference.frequencies_hz[-1]))),
            trust_hz=CUTOFF_RULE * float(st.reference.frequencies_hz[-1]))
        write_stability_csv(full.result, out / "whole_brake_stability.csv")
    squeal, notes, brake, viewer = _squeal_shapes(case, st, result, checks.rows, out, full_output)
    figures = {k: str(Path(v).relative_to(out)) for k, v in figures.items()}
    return {"figures": figures, "squeal": squeal, "render_notes": notes, "brake_picture": brake,
            "viewer": viewer}


def _squeal_shapes(case: Case, st: ModelStage, result: StabilityResult, rows: list, out: Path,
                   full_output: bool) -> tuple[list, set, str | None, str | None]:
    """VTU files of the squeal modes at onset, and for the converged ones pictures in two views
    and an animation of one period (:mod:`brakefe.output.views`); also the picture of the brake
    as analysed (``figures/brake.png``) and the 3-D viewer of the converged ones
    (``squeal/viewer.html``, :mod:`brakefe.output.viewer`)."""
    from brakefe.affine import TERM_FACTORS, case_values
    from brakefe.fe.nodal_diameters import nodal_diameters
    from brakefe.fom.spring_rows import component_node_sets, support_geometry
    from brakefe.output.render import merge_fields, write_shape_vtu
    from brakefe.output.viewer import write_viewer
    from brakefe.output.views import DRAWN_SHARE, BrakeViews

    model = st.model
    squeal, notes, shown = [], set(), []
    assembly = brake_assembly(case)
    elements = {p.name: st.meshes[p.component].elements for p in assembly.parts}
    with BrakeViews(elements, assembly.rotors) as views:
        still = st.reduction.fields(np.zeros(model.n))
        grid = st.reduction.contact.grid
        centroids = grid.points
        values = case_values(case)  # the supports that act: a term whose stiffness is zero is not drawn
        supports = [(g.term, g.ends, g.direction) for g in
                    support_geometry(assembly, st.meshes, component_node_sets(case, assembly, st.meshes))
                    if all(values[f] != 0 for f in TERM_FACTORS[g.term])]
        note = views.brake(still, centroids, out / "figures" / "brake.png",
                           f"{assembly.summary()}, {grid.n_elements} contact elements (orange)", supports)
        brake = None if note else "figures/brake.png"
        notes.update([note] if note else [])
        for ins, row in zip(result.instabilities, rows):
            if not (row["converged"] or (full_output and row["checks"]["in_trust_band"])):
                continue  # not trusted: listed with its checks, not drawn
            i, j = ins.modes
            vec = _onset_vector(model, ins.mu_cr, (2 * np.pi * ins.frequency_hz) ** 2)
            fields = st.reduction.fields(vec)
            nodes, conn, disp, part = merge_fields(fields, elements)
            stem = f"modes_{i}_{j}_mu{ins.mu_cr:.4f}"  # a pair may merge more than once
            vtu = write_shape_vtu(nodes, conn, disp, part, out / "squeal" / f"{stem}.vtu",
                                  "float64" if full_output else "float32")
            pictures = {"png": None, "gif": None}
            if row["converged"]:
                shown.append({"label": f"modes {i}/{j}: mu_cr = {ins.mu_cr:.4f}, {ins.frequency_hz:.0f} Hz",
                              "fields": fields})
                paths = {"png": out / "squeal" / f"{stem}.png", "gif": out / "squeal" / f"{stem}.gif"}
                note = views.mode(fields, paths["png"], paths["gif"],
                                  f"modes {i}/{j}: mu_cr = {ins.mu_cr:.4f}, {ins.frequency_hz:.0f} Hz, "
                                  f"{stators(case.brake.kind)} {' / '.join(sorted(set(row['phases'])))}")
                if note:
                    notes.add(note)
                else:
                    pictures = {k: str(v.relative_to(out)) for k, v in paths.items()}
            diameters = {name: list(nodal_diameters(*fields[name])) for name in sorted(assembly.rotors)}
            squeal.append({"modes": [i, j], "mu_cr": ins.mu_cr, "frequency_hz": ins.frequency_hz,
                           "phases": row["phases"], "converged": row["converged"],
                           "nodal_diameters": diameters, "vtu": str(vtu.relative_to(out)), **pictures})
    viewer = None
    if shown:  # every converged squeal mode in one offline 3-D page
        viewer = str(write_viewer(elements, shown, out / "squeal" / "viewer.html", assembly.rotors, DRAWN_SHARE).relative_to(out))
    return squeal, notes, brake, viewer


def _summary(case: Case, st: ModelStage, result: StabilityResult, checks: Checks, lining: LiningMap,
             files: dict, timings: dict, plain: dict | None) -> dict:
    """``summary.json`` (``plain``: :func:`without_damping` of a damped case, else None)."""
    a, sweep = case.analysis, lining.sweep
    top = headline(checks.rows)
    return {
        "version": __version__,
        "case": as_dict(case),
        "interface": interface_record(case),
        "basis": st.basis,
        "components": st.components,
        "coupled": {
            "n_modes": st.model.n,
            "static_frequencies_hz": result.static_frequencies_hz.tolist(),
            "zero_modes": list(result.zero_modes),
            "mode_phases": [PHASE_NAMES[int(p)] for p in checks.phases],
            "contact_elements_per_shoe": [case.contact.n_theta, case.contact.n_z],
        },
        "instabilities": checks.rows,
        "mu_cr_min": None if top is None else top["mu_cr"],
        "headline": top,
        "squeal_propensity": squeal_propensity(None if top is None else top["mu_cr"], a.mu_max),
        "without_damping": plain,
        "design": design_direction(st.model, top, sweep, a.lining_stiffness_scale, a.mu_max, lining.study,
                                   _map_errors(lining.basis, sweep.values.size)),
        "mu_range": [a.mu_min, a.mu_max],
        "trust": trust_summary(st, case, checks, result),
        "lining_stiffness_map": {
            "k": sweep.values.tolist(),
            "mu_cr_min": [None if np.isnan(x) else float(x) for x in sweep.mu_cr_min],
            "pairs": sweep.pairs.tolist(),
            "band_hz": list(st.band_hz),
            "basis": lining.basis,
            "estimated_relative_error": _map_errors(lining.basis, sweep.values.size),
        },
        "squeal_modes": files["squeal"],
        "brake_picture": files["brake_picture"],
        "viewer": files["viewer"],
        "renders_skipped": sorted(files["render_notes"]) or None,
        "figures": files["figures"],
        "timings_s": timings,
    }


def _map_errors(basis: dict, n: int) -> list[float]:
    """The estimated relative error of mu_cr at each map point (0 on an exact basis)."""
    if basis.get("kind") != "parametric":
        return [0.0] * n
    return [e["estimated_relative_error"] for e in basis["estimates"]]


def _figure_band(result: StabilityResult, band: tuple[float, float]) -> tuple[float, float]:
    """Frequencies shown in a friction-sweep figure: around the unstable pairs inside ``band``."""
    inside = [x.frequency_hz for x in result.instabilities if x.frequency_hz <= band[1]]
    if not inside:
        return band[0], band[1]
    return 0.9 * min(inside), 1.1 * max(inside)

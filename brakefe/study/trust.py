"""The trust rule of ``brakefe run``: which instabilities are converged, and the headline.

An instability is converged when its mu_cr changes <= CONTACT_TOL with the contact grid doubled,
its squeal frequency lies in the trust band [0, CUTOFF_RULE x f_top] (the paper's cut-off rule),
its two modes are at least GAP_RULE of the squeal frequency apart at mu = 0, and it reappears in
every other model it is checked against (a nested or richer basis, the whole FE brake) within
BASIS_FREQ_TOL in frequency and BASIS_MU_TOL in mu_cr with the same shoe phase -- every match by
the one rule of :mod:`brakefe.analysis.matching`. The headline, ``mu_cr_min``, is the smallest
mu_cr of the converged instabilities.
"""

from __future__ import annotations

import dataclasses
import functools
import os
from dataclasses import dataclass

import numpy as np

from brakefe.analysis.compatibility import PHASE_NAMES, pair_compatibility
from brakefe.analysis.matching import FREQ_TOL, Compared, find, pair_phase, unmatched
from brakefe.analysis.stability import StabilityResult, stability_analysis, static_order
from brakefe.fe.components import case_components, component
from brakefe.fom.brake import brake_assembly
from brakefe.params import Case
from brakefe.wording import ROTOR, stators
from brakefe.rom.reduction import Reduction
from brakefe.rom.reductors.component_modes import component_reduction
from brakefe.rom.reductors.whole_brake import NESTED_SHARE, nested_size
from brakefe.study.stage import CUTOFF_RULE, ModelStage

__all__ = ["CONTACT_TOL", "BASIS_FREQ_TOL", "BASIS_MU_TOL", "GAP_RULE", "GAP_RULE_SOURCE", "CHECK_STRIDE",
           "CUTOFF_RULE", "Checks", "check_grid", "check_rows", "checked_instabilities", "gap_rule_record",
           "headline", "richer_case", "study_rule", "trust_summary"]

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
#: Where GAP_RULE's number comes from: one brake, one refinement; a brake whose components
#: differ has not had its own mesh error measured (:func:`gap_rule_record`).
GAP_RULE_SOURCE = ("twice the mesh error of the coupled frequencies measured on the nominal drum brake "
                   "(geometry/huang2006.toml, the package defaults: drum mesh 10 mm, shoe mesh 6 mm), whose "
                   "joint refinement x 0.8 moved its in-band coupled frequencies by <= 0.12 % "
                   "(brakefe convergence --coupled --sizes 1,0.8)")
#: The check models (contact grid doubled, nested or richer basis) are tracked on every
#: CHECK_STRIDE-th friction value of the run (nominal: 101 of 501; checks 3.2 -> 1.7 s, the
#: same instabilities and flags, every mu_cr to 1e-11).
CHECK_STRIDE = 5


@dataclass(frozen=True, eq=False)
class Checks:
    """Every instability of a model with its checks.

    Attributes
    ----------
    rows
        One dict per instability (its record, ``converged``, ``checks``, ``phases``,
        ``compatible``), as in ``summary.json``.
    phases
        Shoe phase (+1, -1, 0) of each static mode of the model.
    others
        The models it was compared with (name -> :class:`~brakefe.analysis.matching.Compared`).
    """

    rows: list
    phases: np.ndarray
    others: dict


def check_rows(result: StabilityResult, phases: np.ndarray, doubled: Compared,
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
        change = None
        if twin:  # a damped mode may grow from mu = 0 on (a falling friction law alone)
            diff = abs(twin["mu_cr"] - ins.mu_cr)
            change = diff / ins.mu_cr if ins.mu_cr > 0 else (0.0 if diff == 0 else None)
        band_ok = ins.frequency_hz <= band_hz
        gap = abs(f0[ins.modes[1] - 1] - f0[ins.modes[0] - 1])
        # a single growing mode (damped model) has no pair whose gap the mesh must resolve
        gap_ok = ins.modes[0] == ins.modes[1] or gap >= GAP_RULE * ins.frequency_hz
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


def check_grid(mu: np.ndarray) -> np.ndarray:
    """The friction grid of the models an instability is checked against: every CHECK_STRIDE-th
    value of ``mu`` and its end. Their onsets are refined by root finding, so the grid only
    needs to see each interval of flutter; an interval shorter than the coarser step that a
    check model misses makes the check fail (the pair is flagged, never trusted wrongly)."""
    return np.unique(np.concatenate([mu[::CHECK_STRIDE], mu[-1:]]))


def _compared(reduction: Reduction, mu: np.ndarray) -> Compared:
    """The stability of another model over ``mu``, with the shoe phases of its static modes."""
    model = reduction.model
    return Compared(stability_analysis(model, mu, workers=None), reduction.phases(static_order(model)[1])[0])


def richer_case(case: Case) -> Case:
    """``case`` on the richer basis of its basis check: ``analysis.basis_check_modes`` modes for
    each of its components (the mode-count field of each, :mod:`brakefe.fe.components`: a drum
    brake's drum and shoe modes, a disc brake's disc and pad modes), its own basis check off (the
    richer basis is not checked in turn)."""
    n = case.analysis.basis_check_modes
    counts: dict[str, dict[str, int]] = {}
    for name in case_components(case):
        section, key = component(name).modes_field.split(".")
        counts.setdefault(section, {})[key] = n
    counts.setdefault("analysis", {})["basis_check_modes"] = 0
    return dataclasses.replace(case, **{s: dataclasses.replace(getattr(case, s), **kv) for s, kv in counts.items()})


def checked_instabilities(case: Case, st: ModelStage, result: StabilityResult, mu: np.ndarray,
                          cache: str | os.PathLike[str] | None = None) -> Checks:
    """Every instability of ``result`` (the stability of ``st.model`` over ``mu``) with its checks,
    shoe phases and ``converged`` flag; also the phase of each static mode and the models it was
    compared with."""
    a = case.analysis
    model, ref = st.model, st.reference
    grid = check_grid(mu)
    doubled = _compared(st.doubled, grid)
    phase, _ = st.reduction.phases(static_order(model)[1])
    others: dict[str, Compared] = {}
    if st.basis == "whole_brake":
        others["nested_basis"] = _compared(ref.truncated(nested_size(model.n)), grid)
    else:
        if a.basis_check_modes:
            others["richer_basis"] = _compared(
                component_reduction(richer_case(case), directory=cache), grid)
        if ref is not None:
            others["full_order"] = Compared(stability_analysis(ref.model, mu, workers=None), ref.phases)
    rows = check_rows(result, phase, doubled, st.band_hz[1], others)
    for row in rows:
        row.update(pair_compatibility(phase, row["modes"]))
    return Checks(rows, phase, others)


def _fe_inputs(case: Case, name: str) -> dict:
    """What component ``name``'s FE model of ``case`` is made of (its geometry or file, materials,
    mesh size, boundary condition), its mode count left out: the meshes' error does not depend on
    how many modes are kept."""
    inputs = dict(component(name).fe_inputs(case))
    inputs.pop("n_modes", None)
    return inputs


def _input_name(name: str, key: str) -> str:
    """A key of a component's FE inputs as the case names it: its mesh-size field, its file, or
    its case section."""
    if key == "mesh_size":
        return component(name).size_field
    if key.endswith("_file"):
        return f"{name}.{key.removesuffix('_file')}"
    return key if key == "boundary" else f"[{key}]"


def gap_rule_record(case: Case) -> dict:
    """Where the gap rule's number comes from, and whether it was measured for the brake of
    ``case``: only where its components are those of the nominal drum brake on which it was
    measured (geometry/huang2006.toml: the same geometry, materials and mesh sizes, built, not
    imported; the mode counts may differ). Any other brake -- a changed mesh size or geometry, a
    disc brake, an imported mesh, shoes in place -- applies the nominal drum's number unmeasured.
    ``summary.json``'s ``trust.gap_rule``: ``value``, ``source``, ``measured_for_this_brake``,
    ``differs`` (the component inputs that differ from the measured brake's), ``statement``."""
    nominal = Case()
    names = case_components(case)
    if names != case_components(nominal):
        differs = [f"brake.kind = {case.brake.kind!r}" if case.brake.kind != nominal.brake.kind
                   else f"components {', '.join(names)}"]
    else:
        differs = []
        for name in names:
            mine, theirs = _fe_inputs(case, name), _fe_inputs(nominal, name)
            keys = [k for k in sorted(set(mine) | set(theirs)) if mine.get(k) != theirs.get(k)]
            if keys:
                differs.append(f"{name}: {', '.join(map(functools.partial(_input_name, name), keys))}")
    measured = not differs
    statement = (f"gap rule {GAP_RULE:.2%} of the squeal frequency = {GAP_RULE_SOURCE}; "
                 + ("measured for this brake (its components are the nominal drum brake's)" if measured else
                    "NOT measured for this brake (it differs from the nominal drum brake in "
                    f"{'; '.join(differs)}): the nominal drum's number applied, its own mesh error may be "
                    "larger or smaller"))
    return {"value": GAP_RULE, "source": GAP_RULE_SOURCE, "measured_for_this_brake": measured,
            "differs": differs, "statement": statement}


def study_rule(st: ModelStage) -> dict:
    """What a parameter study counts, as the trust rule counts it: instabilities in the stage's
    trust band (``f_max`` [Hz]) of pairs at least GAP_RULE apart (``min_gap``) -- keyword
    arguments of the sweeps, the maps and :func:`brakefe.study.verified.study_models`."""
    return {"f_max": st.band_hz[1], "min_gap": GAP_RULE}


def headline(instabilities: list[dict]) -> dict | None:
    """The instability that sets mu_cr,min: the converged one (inside the trust band) with the
    smallest mu_cr, or None."""
    return min((r for r in instabilities if r["converged"]), key=lambda r: r["mu_cr"], default=None)


def trust_summary(st: ModelStage, case: Case, checks: Checks, result: StabilityResult) -> dict:
    """The trust section of summary.json: the band, the rule and what the other models add."""
    a = case.analysis
    others, phase, band = checks.others, checks.phases, st.band_hz
    rich, full, nested = others.get("richer_basis"), others.get("full_order"), others.get("nested_basis")
    if st.basis == "whole_brake":
        model_text = (f"the whole FE brake projected on its {st.model.n} lowest coupled modes "
                      f"(to {st.top_hz:.0f} Hz)")
        basis_rule = (f"the pair reappears on the first {int(round(NESTED_SHARE * 100))} % of the coupled "
                      f"modes within {BASIS_FREQ_TOL:.0%} in frequency and {BASIS_MU_TOL:.0%} in "
                      f"mu_cr, with the same phase of the {stators(case.brake.kind)}")
    else:
        rotor, *others = (component(c) for c in case_components(case))
        parts = brake_assembly(case).parts
        model_text = (f"{rotor.n_modes(case)} {rotor.name} + " + " + ".join(
            f"{sum(p.component == c.name for p in parts)} x {c.n_modes(case)} {c.name}" for c in others)
            + " free-interface modes (the paper's basis)")
        basis_rule = "; ".join(
            ([f"the pair reappears with {a.basis_check_modes} modes per component"] if rich else [])
            + ([f"the pair reappears in the whole FE brake on its {a.full_order_modes} coupled modes"]
               if full else [])) or "the modal basis was not checked"
        if rich or full:
            basis_rule += (f" (within {BASIS_FREQ_TOL:.0%} in frequency and {BASIS_MU_TOL:.0%} in "
                           f"mu_cr, with the same phase of the {stators(case.brake.kind)})")
    if st.model.damped:
        d = case.damping
        kind = case.brake.kind
        model_text += (f", damped (modal damping ratio {d.drum_modal_ratio:g} {ROTOR[kind]}, {d.shoe_modal_ratio:g} "
                       f"{stators(kind)}; "
                       f"{d.law_text()}, contact pressure {d.lining_pressure:g} Pa, "
                       f"sliding speed {d.sliding_speed:g} m/s)")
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
        "gap_rule": gap_rule_record(case),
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

"""Studies away from the nominal case, exact or with their error measured and controlled.

A study (a sweep, a map, the run's lining-stiffness map) is a list of points, each a set of case
field values. Its models come from the cheapest source that is exact or whose error is stated:

* fields that no basis depends on (damping, and on the paper's component modes the springs):
  the nominal model with new parameter values -- exact (``"nominal"``);
* on the whole brake, fields that reach its coupled modes (:data:`brakefe.rom.reductors.parametric.
  VARIABLE_FIELDS`): the parametric basis (:mod:`brakefe.rom.reductors.parametric`), whose error
  at every point is estimated from the residuals of the point's Ritz vectors in the full FE space
  (:func:`brakefe.analysis.onset_error.onset_errors`: the change of every counted onset's mu_cr
  from the point's Ritz model to the model on its own coupled modes, with no new eigen-solve)
  and controlled: where the largest estimate times ESTIMATE_FACTOR (the stated bound) exceeds
  ``tol`` (relative, in mu_cr), the
  first-order corrections of that point's Ritz vectors join the basis as a snapshot (one block
  solve with the nominal factorisation), up to MAX_ROUNDS rounds (``"parametric"``); with
  ``verify``, exact re-solves at the ends and the middle of every range state the measured
  difference beside the estimate; with ``exact`` every point is re-solved (``"exact"``);
* any other field (geometry, mesh, a component's material on the paper's basis): a model stage
  of its own per point (``"separate runs"``).

:class:`StudyModels` carries the models and what the result files state: the basis, its size
and snapshots, the estimate at every point and, verified, every check with its measured difference.
"""

from __future__ import annotations

import dataclasses
import json
import logging
import os
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from brakefe.affine import FIELD_PARAMETERS, PARAMETERS, case_values, parameter_name
from brakefe.analysis.matching import closest
from brakefe.analysis.stability import StabilityResult, stability_analysis
from brakefe.fe.store import cached, canonical_json, entry_path, read_npz, software, write_entry
from brakefe.fom.contact import contact_grid
from brakefe.fom.brake import brake_assembly
from brakefe.params import Case, CaseError, check_read, field_value, with_overrides
from brakefe.rom.model import ReducedModel
from brakefe.rom.reductors.parametric import (
    MATERIAL_FIELDS,
    POD_TOL,
    SPRING_FIELDS,
    VARIABLE_FIELDS,
    AffineBrake,
    ProjectedBrake,
    affine_brake,
    exact_reduction,
    parametric_basis,
    piece_coefficients,
    spring_ratio,
)
from brakefe.rom.symmetry import coupled_classes
from brakefe.rom.reductors.whole_brake import reference_inputs, reference_model
from brakefe.study.stage import ModelStage, model_stage

__all__ = ["TOL", "MAX_ROUNDS", "ONSET_MARGIN", "ESTIMATE_FACTOR", "ESTIMATE_FLOOR", "sample_estimates", "StudyModels", "study_models", "study_fields", "field_of", "sweep_parameter",
           "point_case", "compare", "relative_difference", "stage_basis", "parametric_stage"]

_log = logging.getLogger(__name__)

#: Largest estimated relative error of mu_cr,min at a point of a study on the parametric basis
#: before the basis is enriched there (and the largest difference of mu_cr of any counted
#: instability an exact check accepts).
TOL = 1e-3
#: Rounds of estimates (each after an enrichment) before the estimated error is stated as it is.
MAX_ROUNDS = 3
#: The onsets whose error is estimated at a study point: the first (mu_cr,min, what a study
#: reports) and every counted onset within this share of it.
ONSET_MARGIN = 0.01
#: The stated bound of the error: the true relative error of mu_cr,min is within this factor of the
#: residual estimate, and the basis is enriched where that bound exceeds the tolerance. Measured
#: against exact re-solves: the coarse brake (tests/test_parametric.py) true / estimate 0.72-1.28
#: over k 0.8-1.3, 1.26-1.35 over k 0.5-2.0 after its snapshot, 1.01-1.13 over the lining's radial
#: modulus, 0.99-1.04 over k_h; the nominal brake's 26-point k sweep up to 2.68 (k = 1.08;
#: benchmarks/results/parametric_sweep_nominal.json).
ESTIMATE_FACTOR = 3.0
#: Below this relative error of mu_cr,min the estimate says nothing (the nominal brake's robustness
#: study: a sample estimated 9.4e-7 differed from its exact evaluation by 6.8e-6, 7 x;
#: benchmarks/results/parametric_uq_nominal.json): other errors of that size (the cached float32
#: modes the basis starts from, the onsets' root finding) are not the basis'.
ESTIMATE_FLOOR = 1e-5
#: Bump when the content of a cached study basis changes (2: residual estimates, exact checks on
#: request, contact rows in single precision; the code that makes a basis is part of its key,
#: :func:`brakefe.fe.store.software`).
STUDY_FORMAT = 2


def field_of(name: str) -> str:
    """The case field of a study variable given by case field, parameter short name or alias."""
    if "." in name:
        return name
    p = PARAMETERS[parameter_name(name)]
    if p.field is None:
        raise KeyError(f"{name!r} is not a case field")
    return p.field


def sweep_parameter(case: Case, param: str, values: np.ndarray) -> str:
    """The short name of the swept ``param`` (a model parameter by case field, short name or
    alias, ``mu``, or a material field of the whole brake), its ``values`` checked against its
    bounds.

    Raises
    ------
    CaseError
        Naming the parameter and what is allowed, for an unknown parameter, a value out of its
        bounds, or a friction-law slope of another law than the case's.
    """
    if param in VARIABLE_FIELDS:
        name = SPRING_FIELDS.get(param, param)
    else:
        try:
            name = parameter_name(param)
        except KeyError as exc:
            raise CaseError(f"--param {exc.args[0]}; or a material field of the whole brake: "
                            f"{', '.join(MATERIAL_FIELDS)}") from None
    if name != "mu":
        check_read(case, field_of(param), "--param")
    if name == "k" and values.min() <= 0:
        raise CaseError("--values: lining stiffness scale k must be > 0")
    if name in ("mu", "k_h", "k_bz", "k_bt") and values.min() < 0:
        raise CaseError(f"--values: {param} must be >= 0")
    if name in ("zeta_d", "zeta_s") and not (values.min() >= 0 and values.max() < 1):
        raise CaseError(f"--values: {param} (a damping ratio) must lie in [0, 1)")
    law = {"dphi_dv": "linear", "dmu_dv": "absolute_slope"}.get(name)
    if law is not None and case.damping.friction_law != law:
        raise CaseError(f"--param {param}: the slope of damping.friction_law = {law!r}, and the case's "
                        f"law is {case.damping.friction_law!r}; set --set damping.friction_law={law}")
    return name


def point_case(case: Case, point: dict) -> Case:
    """``case`` with the point's field values (case field, parameter name or alias -> value;
    CaseError naming the field if one is not allowed)."""
    return with_overrides(case, [f"{field_of(f)}={v!r}" for f, v in point.items()])


def _counted(model: ReducedModel, mu: np.ndarray, f_max: float | None, min_gap: float | None) -> StabilityResult:
    return stability_analysis(model, mu, workers=1, f_max=f_max, min_gap=min_gap)


def relative_difference(value: float, truth: float) -> float:
    """|value - truth| / |truth|, or the absolute difference where the truth is 0 (an onset at
    mu = 0, a root growing at 0 Hz)."""
    diff = abs(value - truth)
    return diff / abs(truth) if truth != 0 else diff


def compare(approx: StabilityResult, exact: StabilityResult, mu_max: float) -> dict:
    """The differences of two analyses of one point: per instability of either (matched by
    :func:`brakefe.analysis.matching.closest`), the relative change of mu_cr and frequency; one
    that has no match counts as an infinite difference, unless its mu_cr lies within 1 % of the
    end of the range (it may have left it in the other model)."""
    rows, worst = [], 0.0
    for mine, theirs, side in ((exact, approx, "exact"), (approx, exact, "parametric")):
        cands = [(x.frequency_hz, x.mu_cr, 0) for x in theirs.instabilities]
        for x in mine.instabilities:
            i = closest(x.frequency_hz, x.mu_cr, 0, cands)
            if i is None:
                edge = x.mu_cr >= 0.99 * mu_max
                rows.append({"only_in": side, "modes": list(x.modes), "mu_cr": x.mu_cr,
                             "frequency_hz": x.frequency_hz, "at_range_end": bool(edge)})
                worst = worst if edge else np.inf
            elif side == "exact":
                y = theirs.instabilities[i]
                d_mu = relative_difference(y.mu_cr, x.mu_cr)
                d_f = relative_difference(y.frequency_hz, x.frequency_hz)  # 0 Hz: a mode that grows
                # without oscillating (the damped analysis at its edges)
                rows.append({"modes": list(x.modes), "mu_cr": x.mu_cr, "frequency_hz": x.frequency_hz,
                             "mu_cr_relative_difference": float(d_mu),
                             "frequency_relative_difference": float(d_f)})
                worst = max(worst, d_mu)
    first = [r.instabilities[0].mu_cr if r.instabilities else None for r in (approx, exact)]
    d_min = (0.0 if first == [None, None] else np.inf if None in first
             else relative_difference(first[0], first[1]))
    return {"max_mu_cr_relative_difference": float(worst), "mu_cr_min": first[0], "exact_mu_cr_min": first[1],
            "mu_cr_min_relative_difference": float(d_min), "instabilities": rows}


@dataclass(frozen=True, eq=False)
class StudyModels:
    """The models of a study's points and the statement of where they come from.

    Attributes
    ----------
    points
        Case field -> value per point.
    models
        The reduced model of each point.
    top_hz
        Highest frequency of each point's basis [Hz] (its trust band ends at CUTOFF_RULE x it).
    basis
        What the result files state (``kind``, ``fields``, ``size``, ``snapshots``, ``tolerance``,
        ``checks`` with the measured differences, ``max_mu_cr_relative_difference``).
    model_at
        The model at any other values of the study's fields (``{field: value}``, the rest
        nominal) on the same basis, or None (exact and separate runs).
    """

    points: tuple
    models: tuple
    top_hz: tuple
    basis: dict
    model_at: object = field(default=None, repr=False)


def _axes(points: list[dict], fields: list[str]) -> np.ndarray:
    """Point coordinates scaled to [0, 1] per varied field, (n, d)."""
    x = np.array([[p[f] for f in fields] for p in points], dtype=float)
    lo, hi = x.min(axis=0), x.max(axis=0)
    return (x - lo) / np.where(hi > lo, hi - lo, 1.0)


def _first_checks(x: np.ndarray) -> list[int]:
    """The ends of every swept range (the corners of a map) and the middle."""
    targets = [np.array(c, dtype=float) for c in np.ndindex(*([2] * x.shape[1]))] + [np.full(x.shape[1], 0.5)]
    return sorted({int(np.argmin(np.linalg.norm(x - t, axis=1))) for t in targets})


class _Brake:
    """The whole brake of a stage for exact re-solves and enrichment, built when first needed
    (from the cached meshes: assembly only)."""

    def __init__(self, case: Case, st: ModelStage, fields: list[str]):
        self.case, self.st, self.fields = case, st, fields
        self._brake: AffineBrake | None = None

    def get(self) -> AffineBrake:
        if self._brake is None:
            t0 = time.perf_counter()
            self._brake = affine_brake(self.case, self.st.whole_system(self.case), self.fields)
            _log.info(f"study: whole brake assembled for its parametric basis in {time.perf_counter() - t0:.0f} s")
        return self._brake

    def exact(self, case: Case):
        t0 = time.perf_counter()
        out = exact_reduction(self.get(), case, self.case.analysis.full_order_modes)
        _log.info(f"study: exact re-solve in {time.perf_counter() - t0:.0f} s")
        return out




def _nominal_modes(st: ModelStage) -> tuple[np.ndarray, np.ndarray]:
    """The coupled modes of a stage's reference (float32, as cached) and their classes."""
    ref = st.reference
    return ref.reduction.reconstruction.modes, coupled_classes(ref.model)


def study_fields(fields, basis: str) -> tuple[list[str], list[str], list[str]]:
    """The case fields of a study on the model of ``analysis.basis`` = ``basis``, by what they
    reach: the parametric basis (fields of the whole brake's coupled modes), the model only
    (its parameters that no basis depends on: damping; the springs on the paper's component
    modes), or anything else (a model stage of its own per point)."""
    on_basis = [f for f in fields if f in VARIABLE_FIELDS and (basis == "whole_brake" or f not in SPRING_FIELDS)]
    on_model = [f for f in fields if f in FIELD_PARAMETERS and f not in on_basis]
    return on_basis, on_model, [f for f in fields if f not in on_basis and f not in on_model]


def study_models(case: Case, points: list[dict], *, mu: np.ndarray, f_max: float | None = None,
                 min_gap: float | None = None, exact: bool = False, tol: float = TOL,
                 cache: str | os.PathLike[str] | None = None, st: ModelStage | None = None,
                 verify: bool = False) -> StudyModels:
    """The models of a study of ``case`` at ``points`` (case field, parameter name or alias ->
    value each), with the statement of their basis and its estimated error (see the module notes).

    ``mu``, ``f_max``, ``min_gap``: the friction grid and the counting rule of the study (the
    same as its analysis), by which the estimates and checks count instabilities. ``st``: the
    nominal model stage if at hand. ``verify``: on the parametric basis, also re-solve the ends
    and the middle of the ranges exactly and state the measured difference beside the estimate.
    """
    points = [{field_of(k): float(v) for k, v in p.items()} for p in points]
    fields = sorted({f for p in points for f in p})
    cases = [point_case(case, p) for p in points]
    st = model_stage(case, cache) if st is None else st
    basis_fields, _, other = study_fields(fields, st.basis)
    if other or (basis_fields and st.basis != "whole_brake"):
        return _separate_runs(case, points, cases, cache, fields)
    if not basis_fields:
        models = tuple(st.model.with_parameters(**{FIELD_PARAMETERS[f]: v for f, v in p.items()}) for p in points)
        return StudyModels(tuple(points), models, (st.top_hz,) * len(points),
                           {"kind": "nominal", "fields": fields, "size": st.model.n,
                            "statement": "the nominal basis, exact: no varied field enters it"})
    n = case.analysis.full_order_modes
    if exact:
        brake = _Brake(case, st, basis_fields)
        out = [brake.exact(c)[:2] for c in cases]  # not the modes: (n_dofs, N) per point
        return StudyModels(tuple(points), tuple(r[0].model for r in out), tuple(float(r[1][-1]) for r in out),
                           {"kind": "exact", "fields": fields, "size": n,
                            "statement": f"every point re-solved on its own {n} coupled modes"})
    return _parametric(case, st, _Brake(case, st, basis_fields), points, cases, basis_fields, mu, f_max, min_gap,
                       tol, cache, verify)


def _separate_runs(case: Case, points, cases, cache, fields) -> StudyModels:
    stages = [model_stage(c, cache) for c in cases]
    return StudyModels(tuple(points), tuple(s.model for s in stages), tuple(s.top_hz for s in stages),
                       {"kind": "separate runs", "fields": fields, "size": stages[0].model.n,
                        "statement": "every point its own model stage (FE inputs change)"})


def _read_basis(path: Path, inputs: dict, make):
    """``make(arrays)`` of the cached study basis at ``path`` (ValueError, to be rebuilt, if it is
    unreadable, made from other inputs, or lacks an array)."""
    d = read_npz(path, "study basis")
    try:
        if str(d["inputs"]) != canonical_json(inputs):
            raise ValueError("made from other inputs")
        return make(d)
    except (KeyError, ValueError) as exc:
        raise ValueError(f"{path}: unusable study basis ({type(exc).__name__}: {exc})") from None


def _study_inputs(case: Case, points, basis_fields, halves, f_max, min_gap, mu, tol, verify) -> dict:
    return {"kind": "parametric study", "study_format": STUDY_FORMAT, "reference": reference_inputs(case),
            "software": software("study"), "fields": basis_fields, "half_ranges": halves, "points": points,
            "f_max": f_max, "min_gap": min_gap, "mu": [float(mu[0]), float(mu[-1]), int(mu.size)], "tol": tol,
            "pod_tol": POD_TOL, "verify": verify}


def _ritz_model(case: Case, projected: ProjectedBrake, spaces: list, point: Case):
    """The reduction of ``point`` (a case of the study of ``case``) on ``projected``, its
    frequencies [Hz] and its Ritz vectors in the full FE space
    (:class:`brakefe.analysis.onset_error.RitzPoint`)."""
    from brakefe.analysis.onset_error import RitzPoint

    ritz = projected.ritz_at(case, point)
    red, freqs, _ = projected.reduction(case, point, ritz)
    return red, freqs, RitzPoint(tuple(spaces), ritz[0], ritz[1], piece_coefficients(tuple(projected.pieces), case,
                                                                                   point),
                                 spring_ratio(case, point), case_values(point))


def _estimates(case: Case, cases, projected: ProjectedBrake, spaces, mu, f_max, min_gap) -> list[dict]:
    """The analysis of every point on ``projected`` and the estimated error of its mu_cr,min: of
    every counted onset within ONSET_MARGIN of it (:func:`brakefe.analysis.onset_error.
    onset_errors`; any of them may be the exact model's first)."""
    from brakefe.analysis.onset_error import onset_errors

    jobs, out = [], []
    for i, point_case_ in enumerate(cases):
        red, freqs, point = _ritz_model(case, projected, spaces, point_case_)
        result = _counted(red.model, mu, f_max, min_gap)
        first = result.instabilities[0].mu_cr if result.instabilities else None
        near = [x for x in result.instabilities if x.mu_cr <= first * (1 + ONSET_MARGIN)]
        jobs.append((red.model, point, [(x.mu_cr, x.frequency_hz) for x in near]))
        out.append({"index": i, "mu_cr_min": first, "near": near, "point_model": point, "reduced": (red, freqs)})
    for e, changes in zip(out, onset_errors(jobs)):
        e["onsets"] = [{"modes": list(x.modes), "mu_cr": x.mu_cr, "frequency_hz": x.frequency_hz,
                        "estimated_change": d, "estimated_relative_error": relative_difference(x.mu_cr + d, x.mu_cr)}
                       for x, d in zip(e.pop("near"), changes)]
        e["estimated_relative_error"] = max((r["estimated_relative_error"] for r in e["onsets"]), default=0.0)
    return out


def sample_estimates(case: Case, projected: ProjectedBrake, spaces: list, samples: list[tuple[Case, float, float]]
                     ) -> list[float]:
    """The estimated relative error of the headline mu_cr of each sample ``(case, mu_cr,
    frequency_hz)`` of a study of ``case`` on ``projected`` (a robustness study's samples,
    evaluated on it: :func:`brakefe.analysis.onset_error.onset_errors` on the sample's undamped
    model; one block solve per class for all)."""
    from brakefe.analysis.onset_error import onset_errors

    jobs = []
    for point, mu_cr, frequency_hz in samples:
        red, _, ritz_point = _ritz_model(case, projected, spaces, point)
        jobs.append((dataclasses.replace(red.model, damping=None), ritz_point, [(mu_cr, frequency_hz)]))
    return [relative_difference(m + d[0], m) for (_, m, _), d in zip(samples, onset_errors(jobs))]


def _parametric(case, st, brake: _Brake, points, cases, basis_fields, mu, f_max, min_gap, tol,
                cache, verify: bool = False) -> StudyModels:
    say = _log.info
    nominal = {f: field_value(case, f) for f in basis_fields}
    values = {f: [p.get(f, nominal[f]) for p in points] for f in basis_fields}
    halves = {f: max(0.5 * (max(v) - min(v)), 1e-3 * abs(nominal[f]) or 1e-3) for f, v in values.items()}
    inputs = _study_inputs(case, points, basis_fields, halves, f_max, min_gap, mu, tol, verify)
    stored: dict = {}
    n = case.analysis.full_order_modes
    mu = np.asarray(mu, dtype=float)

    def build():
        from brakefe.analysis.onset_error import ritz_corrections

        t0 = time.perf_counter()
        modes, classes = _nominal_modes(st)
        b = brake.get()
        solvers = st.whole_solvers(case)  # the run's full-order residuals may have made them

        def basis(snaps):
            (projected,), facts, spaces = parametric_basis(b, modes, classes, halves, snaps, [(b.system, n, None)],
                                                           solvers=solvers, with_spaces=True)
            return projected.as_cached(), facts, spaces

        snapshots, snapshot_points, rounds = [], [], []
        projected, facts, spaces = basis(snapshots)
        for round_ in range(1, MAX_ROUNDS + 1):
            t1 = time.perf_counter()
            estimates = _estimates(case, cases, projected, spaces, mu, f_max, min_gap)
            worst = max(range(len(points)), key=lambda i: estimates[i]["estimated_relative_error"])
            largest = estimates[worst]["estimated_relative_error"]
            say(f"study: round {round_}, {projected.size} vectors: estimated mu_cr error at most {largest:.1e} "
                f"(at {points[worst]}; {time.perf_counter() - t1:.0f} s)")
            rounds.append({"round": round_, "basis_size": projected.size, "max_estimated_relative_error": largest,
                           "worst_point": points[worst]})
            if ESTIMATE_FACTOR * largest <= tol or round_ == MAX_ROUNDS:  # the stated bound within tol
                break
            # a snapshot where the estimate is largest: its Ritz vectors' first-order corrections
            corrections = ritz_corrections(estimates[worst]["point_model"])
            lifted = np.column_stack([sp_.lift(c) for sp_, c in zip(spaces, corrections)])
            signs = np.concatenate([np.full(c.shape[1], sp_.sign) for sp_, c in zip(spaces, corrections)])
            snapshots.append((lifted, signs))
            snapshot_points.append(points[worst])
            rounds[-1]["enriched_at"] = points[worst]
            projected, facts, spaces = basis(snapshots)
        checks = []
        if verify:  # the estimate against exact re-solves at the ends and the middle of the ranges
            x = _axes([{**nominal, **p} for p in points], basis_fields)
            for i in _first_checks(x):
                red = brake.exact(cases[i])[0]
                diff = compare(_counted(projected.reduction(case, cases[i])[0].model, mu, f_max, min_gap),
                               _counted(red.model, mu, f_max, min_gap), mu[-1])
                checks.append({"point": points[i], "index": i,
                               "estimated_relative_error": estimates[i]["estimated_relative_error"], **diff})
                say(f"study: check at {points[i]}: mu_cr differs by {diff['max_mu_cr_relative_difference']:.2e} "
                    f"(estimated {estimates[i]['estimated_relative_error']:.2e})")
        built.extend(e["reduced"] for e in estimates)
        record = {"estimates": [{k: v for k, v in e.items() if k not in ("point_model", "reduced")}
                                | {"point": points[e["index"]]} for e in estimates],
                  "rounds": rounds, "checks": checks, "snapshots": snapshot_points, "size": projected.size,
                  "directions": facts["directions"], "seconds": time.perf_counter() - t0}
        stored.update(projected.arrays(""), record=np.array(json.dumps(record)))
        return projected, record

    def load(path: Path):
        return _read_basis(path, inputs, lambda d: (ProjectedBrake.from_arrays(d, "", contact_grid(brake_assembly(case))),
                                                    json.loads(str(d["record"]))))

    path = entry_path(cache, "study", inputs)
    built: list = []  # the points' models of the final round (a build made them)
    (projected, record), hit = cached(path, load, build, lambda _, p: write_entry(p, stored, inputs))
    out = built or [projected.reduction(case, c)[:2] for c in cases]
    models, tops = [r[0].model for r in out], [float(r[1][-1]) for r in out]
    estimated = max((e["estimated_relative_error"] for e in record["estimates"]), default=0.0)
    checks = record["checks"]
    measured = max((c["max_mu_cr_relative_difference"] for c in checks), default=None)
    basis = {"kind": "parametric", "fields": basis_fields, "size": record["size"],
             "directions_before_pod": record["directions"], "pod_tol": POD_TOL, "tolerance": tol,
             "snapshots": record["snapshots"], "rounds": record["rounds"], "estimates": record["estimates"],
             "max_estimated_relative_error": estimated, "estimate_factor": ESTIMATE_FACTOR,
             "within_tolerance": bool(ESTIMATE_FACTOR * estimated <= tol),
             "verified": verify, "checks": checks, "max_mu_cr_relative_difference": measured,
             "build_seconds": record["seconds"], "from_cache": hit,
             "statement": (f"the nominal {n} coupled modes enriched with their first-order corrections for "
                           f"{', '.join(basis_fields)}" + (f" and {len(record['snapshots'])} snapshot(s)"
                                                           if record["snapshots"] else "")
                           + f" ({record['size']} vectors); each point on its own {n} lowest Ritz vectors; "
                           f"mu_cr,min within {ESTIMATE_FACTOR * estimated:.1e} of the point's own coupled modes "
                           f"({ESTIMATE_FACTOR:g} x the residual estimate, {estimated:.1e}, which does not resolve "
                           f"errors below {ESTIMATE_FLOOR:g}; tolerance {tol:g})"
                           + ("" if measured is None else
                              f"; exact re-solves at {len(checks)} point(s) differ by at most {measured:.1e}"))}

    def model_at(values: dict):
        return projected.reduction(case, point_case(case, values))[0].model

    return StudyModels(tuple(points), tuple(models), tuple(tops), basis, model_at)


def _stage_inputs(case: Case, halves: dict, snapshots: list) -> dict:
    return {"kind": "parametric stage", "study_format": STUDY_FORMAT, "reference": reference_inputs(case),
            "software": software("study"), "half_ranges": halves, "snapshots": snapshots, "pod_tol": POD_TOL}


def stage_basis(case: Case, st: ModelStage, halves: dict, snapshots: tuple = (),
                cache: str | os.PathLike[str] | None = None, with_spaces: bool = False
                ) -> tuple[ProjectedBrake, ProjectedBrake, bool] | tuple[ProjectedBrake, ProjectedBrake, bool, list]:
    """The parametric basis of a study of ``case`` whose every model stage needs it (a robustness
    study): projected on the nominal contact grid and on the doubled one (the contact check;
    with the first-order corrections of the doubled grid's lining as in
    :func:`brakefe.rom.reductors.whole_brake.reference_model`), cached. ``halves``: case field -> half
    range of the study; ``snapshots``: cases (as ``{field: value}``) whose exact coupled modes
    (their cached reference models) join the basis. Returns both projections and whether they
    came from the cache; ``with_spaces``: also the basis' :class:`~brakefe.rom.reductors.
    parametric.ClassSpace` per class (for the samples' error estimates; made again, without the
    projections, where the basis came from the cache)."""
    from brakefe.fom.system import regridded
    from brakefe.rom.reductors.whole_brake import doubled_case, nested_size

    inputs = _stage_inputs(case, halves, list(snapshots))
    path = entry_path(cache, "stage-basis", inputs)
    stored: dict = {}

    def build():
        t0 = time.perf_counter()
        brake = _Brake(case, st, sorted(halves)).get()
        finer = regridded(brake.system, doubled_case(case))
        modes, classes = _nominal_modes(st)
        snaps = []
        for point in snapshots:
            ref = reference_model(point_case(case, point), directory=cache)
            snaps.append(_nominal_modes(dataclasses.replace(st, reference=ref)))
        n = case.analysis.full_order_modes
        (nominal, doubled), facts, spaces = parametric_basis(
            brake, modes, classes, halves, snaps,
            [(brake.system, n, None), (finer, nested_size(n), brake.system.k * (finer.a1 - brake.system.a1))],
            solvers=st.whole_solvers(case), with_spaces=with_spaces)
        _log.info(f"study: parametric basis of {facts['size']} vectors in {time.perf_counter() - t0:.0f} s")
        stored.update(nominal.arrays(""), **doubled.arrays("doubled_"))
        made.extend(spaces)
        return nominal.as_cached(), doubled.as_cached()

    def load(p: Path):
        return _read_basis(p, inputs, lambda d: (
            ProjectedBrake.from_arrays(d, "", contact_grid(brake_assembly(case))),
            ProjectedBrake.from_arrays(d, "doubled_", contact_grid(brake_assembly(doubled_case(case))))))

    made: list = []
    (nominal, doubled), hit = cached(path, load, build, lambda _, p: write_entry(p, stored, inputs))
    if not with_spaces:
        return nominal, doubled, hit
    if hit:  # the spaces again: the same basis without its projections
        modes, classes = _nominal_modes(st)
        snaps = [_nominal_modes(dataclasses.replace(st, reference=reference_model(point_case(case, point),
                                                                                  directory=cache)))
                 for point in snapshots]
        brake = _Brake(case, st, sorted(halves)).get()
        made = parametric_basis(brake, modes, classes, halves, snaps,
                                [(brake.system, case.analysis.full_order_modes, None)],
                                solvers=st.whole_solvers(case), with_spaces=True)[2]
    return nominal, doubled, hit, made


def parametric_stage(case: Case, st: ModelStage, bases: tuple[ProjectedBrake, ProjectedBrake],
                     point: Case) -> ModelStage:
    """The model stage of ``point`` (a case of the study of ``case``, nominal stage ``st``) on the
    study's parametric basis (:func:`stage_basis`): what :func:`brakefe.study.stage.model_stage`
    gives for it, its coupled modes and those of its doubled contact grid replaced by their Ritz
    approximations, so that the trust rule checks it as ``brakefe run`` would (no reconstruction:
    a study draws no mode shapes)."""
    from brakefe.rom.reductors.whole_brake import Reference

    red, freqs, phases = bases[0].reduction(case, point)
    doubled, _, _ = bases[1].reduction(case, point)
    ref = Reference(red, freqs, phases, doubled, st.reference.masses, {})
    return ModelStage("whole_brake", red, doubled, float(freqs[-1]), st.meshes, st.components, None, ref)

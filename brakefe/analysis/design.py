"""What would help: the design direction a run can compute without any FE work.

Two answers, both on the reduced model, neither a guess:

- the **lining-stiffness map** (the paper's Fig. 9): the lining stiffness in the swept range with
  the largest mu_cr,min (or stable up to mu_max), which may be set by another pair than today's;
- the **onset sensitivities** of the headline pair, d mu_cr / d p for every parameter of the
  model (:func:`brakefe.analysis.sensitivity.onset_derivative`; for a damped model
  :func:`brakefe.analysis.damped.damped_onset_derivative`), turned into the change of mu_cr for
  a step of each parameter that can be made: +-10 % of a non-zero nominal value, else the step
  of :data:`ZERO_STEPS` (e.g. +1 MN/m of a support stiffness that is zero today). Local: valid
  while that pair sets mu_cr,min.
"""

from __future__ import annotations

import numpy as np

from brakefe.affine import PARAMETERS
from brakefe.analysis.damped import damped_onset_derivatives
from brakefe.analysis.sensitivity import family_onset_derivative, onset_derivative
from brakefe.analysis.sweeps import StiffnessSweep
from brakefe.rom.model import ReducedModel

__all__ = ["design_direction", "best_lining_index", "RELATIVE_STEP", "ZERO_STEPS"]

#: Step of a parameter with a non-zero nominal value, as a share of it.
RELATIVE_STEP = 0.1
#: Step of a parameter that is zero today, by its unit: a support stiffness [N/m], a damping
#: ratio or the friction-velocity slope [s/m].
ZERO_STEPS = {"N/m": 1e6, "-": 1e-3, "s/m": 1e-3}


def best_lining_index(sweep: StiffnessSweep, nominal: float) -> int:
    """The point of the lining-stiffness map to advise: the largest mu_cr,min (stable over the
    range counts as best); the point nearest the nominal k unless another is strictly better."""
    values = np.asarray(sweep.values, dtype=float)
    mins = np.asarray(sweep.mu_cr_min, dtype=float)
    score = np.where(np.isfinite(mins), mins, np.inf)  # stable over the range: best
    here = int(np.argmin(np.abs(values - nominal)))
    best = int(np.argmax(score))
    return here if score[best] <= score[here] else best  # a tie is no improvement


def _map(sweep: StiffnessSweep, nominal: float, errors: list[float] | None) -> dict:
    values = np.asarray(sweep.values, dtype=float)
    mins = np.asarray(sweep.mu_cr_min, dtype=float)
    here = int(np.argmin(np.abs(values - nominal)))
    best = best_lining_index(sweep, nominal)
    error = None if errors is None else float(errors[best])
    return {
        "parameter": PARAMETERS["k"].field,
        "nominal": float(values[here]),
        "nominal_mu_cr_min": None if not np.isfinite(mins[here]) else float(mins[here]),
        "best": float(values[best]),
        "best_mu_cr_min": None if not np.isfinite(mins[best]) else float(mins[best]),
        "best_pair": [int(v) for v in sweep.pairs[best]],
        "best_estimated_relative_error": error,
    }


def _step(name: str, nominal: float) -> float:
    """The size of the step of parameter ``name`` from ``nominal`` (its unit)."""
    return RELATIVE_STEP * abs(nominal) if nominal != 0 else ZERO_STEPS[PARAMETERS[name].unit]


def _steps(model: ReducedModel, headline: dict, mu_max: float, family=None) -> list[dict]:
    out = []
    names, mu_cr, f = model.parameters[1:], headline["mu_cr"], headline["frequency_hz"]
    derivatives = (damped_onset_derivatives(model, mu_cr, f, names) if model.damped
                   else {name: onset_derivative(model, mu_cr, f, name) for name in names})
    followed = set()
    if family is not None and family.model_at is not None and not model.damped:
        for name in names:
            field = PARAMETERS[name].field
            if field in family.basis["fields"]:
                nominal = float(model.values[name])
                derivatives[name] = family_onset_derivative(
                    model, lambda v, field=field: family.model_at({field: v}), mu_cr, f, nominal,
                    _step(name, nominal))
                followed.add(name)
    absolute = model.values.get("dmu_dv", 0.0) != 0.0  # the law is stated by its absolute slope
    for name in names:
        nominal = float(model.values[name])
        d = derivatives[name]
        if not np.isfinite(d):  # a root that grows from the start of the range: no boundary to move
            continue
        if (name == "dmu_dv" and not absolute) or (name == "dphi_dv" and absolute):
            continue  # the slope of the other form of the friction law: not a change of this case
        unit = PARAMETERS[name].unit
        step = _step(name, nominal)
        # the direction that raises mu_cr, if the parameter can go that way (stiffnesses and
        # damping ratios >= 0; the friction-velocity slope either way)
        sign = 1.0 if d >= 0 or (unit != "s/m" and nominal - step < 0) else -1.0
        out.append({"parameter": PARAMETERS[name].field or name, "meaning": PARAMETERS[name].meaning,
                    "unit": unit, "nominal": nominal,
                    "d_mu_cr": d, "step": sign * step, "mu_cr_change": d * sign * step,
                    "beyond_range": bool(headline["mu_cr"] + d * sign * step > mu_max),
                    "basis": "parametric" if name in followed else "nominal"})
    return sorted(out, key=lambda r: -r["mu_cr_change"])


def design_direction(model: ReducedModel, headline: dict | None, sweep: StiffnessSweep,
                     nominal_k: float, mu_max: float, family=None, map_errors: list[float] | None = None) -> dict:
    """The design direction of ``summary.json``.

    Parameters
    ----------
    model
        The analysed reduced model (nominal values).
    headline
        The instability that sets mu_cr,min (its ``mu_cr``, ``frequency_hz``), or None.
    sweep
        The lining-stiffness map of the run.
    nominal_k
        The case's lining stiffness scale k.
    mu_max
        The end of the friction range: a step whose linear estimate moves the onset beyond it is
        marked ``beyond_range`` (the estimate says the pair leaves the range, not where it goes).
    family
        The models of a study on the parametric basis (:class:`brakefe.study.verified.
        StudyModels`: the run's lining-stiffness map), or None: the derivative of every
        parameter the study varies (k) follows the basis (:func:`brakefe.analysis.sensitivity.
        family_onset_derivative`: what separate runs at nearby values give; coarse brake, d mu_cr
        / dk: 3.1e-4 of them, the nominal modes 6.4 % off), marked ``"basis": "parametric"``; the
        others are analytic on the nominal basis (``"nominal"``): damping does not enter it, and
        for the supports it is the closer of the two (0.2 % and 0.1 % of separate runs for k_h
        and k_bz; along a basis with their corrections 1.0 % and 0.5 %: they barely move the
        in-band modes, and what the family adds is the turning of the basis' top modes).
    map_errors
        The estimated relative error of mu_cr,min at each point of ``sweep`` (quoted with the
        best point), or None.

    Returns
    -------
    ``{"lining_map": {...}, "steps": [...], "steps_note": str | None}``: the map's best lining
    stiffness and, for the headline pair, each parameter's d mu_cr / d p [1/unit], the step that
    raises mu_cr (``step``, in the parameter's unit) and the change of mu_cr it brings, best first
    (empty without a headline); ``steps_note`` says why there are none for a headline that has
    no linear estimate (a mode unstable without friction).
    """
    steps = [] if headline is None else _steps(model, headline, mu_max, family)
    note = None
    if headline is not None and not steps:
        note = ("the headline mode is unstable without friction (it grows from mu = 0): there is no onset "
                "to move, so no linear estimate" if headline["mu_cr"] == 0 else
                "no linear estimate: the onset's growth rate does not cross zero with mu there")
    return {"lining_map": _map(sweep, nominal_k, map_errors), "steps": steps, "steps_note": note}

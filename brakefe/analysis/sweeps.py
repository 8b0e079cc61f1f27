"""Parameter sweeps of the reduced model that never touch the FE stages (the model is affine in
its parameters, :mod:`brakefe.affine`): any of them, e.g. the lining stiffness k (Eq. 12,
Fig. 9), the hydraulic stiffness k_h (Fig. 12), the backing-plate stiffnesses."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from brakefe.affine import parameter_name
from brakefe.analysis.stability import stability_analysis
from brakefe.parallel import map_jobs
from brakefe.rom.model import ModelError, ReducedModel

__all__ = [
    "StiffnessSweep",
    "stiffness_sweep",
    "StabilityMap",
    "stability_map",
    "map_points",
    "hydraulic_onset",
    "squeal_propensity",
]


@dataclass(frozen=True, eq=False)
class StiffnessSweep:
    """Static frequencies and the stability boundary versus a stiffness parameter.

    Attributes
    ----------
    parameter
        The parameter as given (a short name of :data:`brakefe.affine.PARAMETERS`, its case
        field or an alias: ``"lining_stiffness"`` = k of Eq. 12, ``"hydraulic_stiffness"`` = k_h
        [N/m], ...).
    values
        Parameter values, shape (n,).
    static_frequencies_hz
        Statically coupled frequencies per value, shape (n, N) [Hz].
    mu_cr_min
        Smallest critical mu per value (NaN: stable over the mu range), shape (n,).
    pairs
        The 1-based static mode pair responsible for mu_cr_min (0, 0 if stable), shape (n, 2).
    squeal_hz
        Squeal frequency of that pair at merging [Hz] (NaN if stable), shape (n,).
    """

    parameter: str
    values: np.ndarray
    static_frequencies_hz: np.ndarray
    mu_cr_min: np.ndarray
    pairs: np.ndarray
    squeal_hz: np.ndarray

    def with_point(self, i: int, other: "StiffnessSweep") -> "StiffnessSweep":
        """This sweep with point ``i`` replaced by the one point of ``other`` (e.g. that point
        on another model)."""
        def put(a: np.ndarray, b: np.ndarray) -> np.ndarray:
            out = np.array(a, copy=True)
            out[i] = b[0]
            return out

        return dataclasses.replace(self, **{f: put(getattr(self, f), getattr(other, f)) for f in
                                            ("values", "static_frequencies_hz", "mu_cr_min", "pairs", "squeal_hz")})


def stiffness_sweep(model: ReducedModel | None, parameter: str, values: np.ndarray,
                    mu: np.ndarray, workers: int | None = None,
                    f_max: float | None = None, min_gap: float | None = None,
                    models: Sequence[ReducedModel] | None = None) -> StiffnessSweep:
    """mu_cr,min and the statically coupled frequencies at every value of ``parameter``.

    Parameters
    ----------
    model
        Reduced model; the other parameters stay at their nominal values.
    parameter
        Any parameter of the model but mu, by short name, case field or alias (e.g. ``"k"``,
        ``"analysis.lining_stiffness_scale"``, ``"lining_stiffness"``).
    values
        Parameter values (k > 0; stiffnesses >= 0 [N/m]).
    mu
        Friction grid of each stability analysis (onsets are refined by root finding, so a
        coarse grid only risks missing short-lived instabilities).
    workers
        Processes over which the values are shared (default: one per core; 1 = in-process). Each
        point is a small dense problem run with one BLAS thread, so the cores work in parallel.
    f_max
        Only instabilities with a squeal frequency <= f_max [Hz] count (the model's trust band);
        None: all.
    min_gap
        Only pairs whose static frequencies differ by >= min_gap x the squeal frequency count
        (:data:`brakefe.study.trust.GAP_RULE`); None: all.
    models
        The model of each value, e.g. a study's on a basis of its own per point
        (:func:`brakefe.study.verified.study_models`); then ``model`` is not used and
        ``parameter`` may be any case field. Default: ``model`` with the value set.
    """
    values = np.asarray(values, dtype=float)
    if models is not None:
        if len(models) != values.size:
            raise ModelError(f"{len(models)} models for {values.size} values")
        points = _run_points(list(models), [{}] * values.size, mu, workers, f_max, min_gap)
        freqs, mins, pairs, squeal = zip(*points)
        return StiffnessSweep(parameter, values, np.array(freqs), np.array(mins), np.array(pairs),
                              np.array(squeal))
    try:
        key = parameter_name(parameter)
    except KeyError as exc:
        raise ModelError(str(exc.args[0])) from None
    if key == "mu":
        raise ModelError("sweep the friction coefficient with stability_analysis, not stiffness_sweep")
    for v in (values.min(), values.max()):
        model.with_parameters(**{key: float(v)})  # a parameter of this model, and a valid value
    points = _run_points([model] * values.size, [{key: float(v)} for v in values], mu, workers, f_max, min_gap)
    freqs, mins, pairs, squeal = zip(*points)
    return StiffnessSweep(parameter, values, np.array(freqs), np.array(mins), np.array(pairs),
                          np.array(squeal))


def _run_points(models: list[ReducedModel], params: list[dict], mu: np.ndarray, workers: int | None,
                f_max: float | None = None, min_gap: float | None = None) -> list[tuple]:
    return map_jobs(_sweep_point, [(model, kw, np.asarray(mu, dtype=float), f_max, min_gap)
                                   for model, kw in zip(models, params)], workers)


def _sweep_point(job: tuple) -> tuple[np.ndarray, float, tuple[int, int], float]:
    model, kw, mu, f_max, min_gap = job
    res = stability_analysis(model, mu, parameters=kw, first_only=True, f_max=f_max, min_gap=min_gap)
    if not res.instabilities:  # every one reported passes f_max and min_gap
        return res.static_frequencies_hz, np.nan, (0, 0), np.nan
    first = res.instabilities[0]
    return res.static_frequencies_hz, first.mu_cr, first.modes, first.frequency_hz


@dataclass(frozen=True, eq=False)
class StabilityMap:
    """mu_cr,min over a grid of lining stiffness k (rows) and hydraulic stiffness k_h (columns).

    Attributes
    ----------
    k, k_h
        Grid axes (k of Eq. 12; k_h [N/m]).
    mu_cr_min
        Shape (len(k), len(k_h)); NaN where stable over the mu range.
    pairs
        Responsible 1-based static mode pair per point, shape (len(k), len(k_h), 2).
    squeal_hz
        Squeal frequency of that pair at merging [Hz] (NaN if stable), shape (len(k), len(k_h)).
    """

    k: np.ndarray
    k_h: np.ndarray
    mu_cr_min: np.ndarray
    pairs: np.ndarray
    squeal_hz: np.ndarray


def stability_map(model: ReducedModel | None, k: np.ndarray, k_h: np.ndarray, mu: np.ndarray,
                  workers: int | None = None, f_max: float | None = None,
                  min_gap: float | None = None, models: Sequence[ReducedModel] | None = None) -> StabilityMap:
    """The two-parameter stability map mu_cr,min(k, k_h), points shared over the cores (only
    instabilities that pass ``f_max`` and ``min_gap`` count, as in :func:`stiffness_sweep`);
    ``models``: the model of each point (k-major, as :func:`map_points` orders them), else
    ``model`` with the values set."""
    k, k_h = np.asarray(k, dtype=float), np.asarray(k_h, dtype=float)
    params = map_points(k, k_h)
    if models is None:
        points = _run_points([model] * len(params), params, mu, workers, f_max, min_gap)
    elif len(models) != len(params):
        raise ModelError(f"{len(models)} models for {len(params)} map points")
    else:
        points = _run_points(list(models), [{}] * len(params), mu, workers, f_max, min_gap)
    mins = np.array([p[1] for p in points]).reshape(k.size, k_h.size)
    pairs = np.array([p[2] for p in points]).reshape(k.size, k_h.size, 2)
    squeal = np.array([p[3] for p in points]).reshape(k.size, k_h.size)
    return StabilityMap(k, k_h, mins, pairs, squeal)


def map_points(k: np.ndarray, k_h: np.ndarray) -> list[dict]:
    """The points of a k x k_h map, k-major: ``{"k": ..., "k_h": ...}`` each."""
    return [{"k": float(a), "k_h": float(b)} for a in k for b in k_h]


def hydraulic_onset(model: ReducedModel, k_h: np.ndarray, mu: np.ndarray, rel_tol: float = 0.05,
                    workers: int | None = None, f_max: float | None = None,
                    min_gap: float | None = None) -> float | None:
    """The smallest k_h [N/m] of ``k_h`` (ascending, from 0) at which the stability
    characteristics start to change: mu_cr,min moves by more than ``rel_tol`` from its k_h = 0
    value, or the instability responsible for it is another one (its squeal frequency moves by
    more than ``rel_tol``), or stability appears or is lost. None if they do not change over the
    range (paper, section 3.3: about 1e6 N/m for its brake).

    The responsible instability is followed by its squeal frequency, not by mode numbers: the
    static order of the modes can change with k_h while the same pair stays responsible.
    ``f_max`` and ``min_gap`` count instabilities as in :func:`stiffness_sweep`.
    """
    k_h = np.concatenate([[0.0], np.sort(np.asarray(k_h, dtype=float))])
    sweep = stiffness_sweep(model, "hydraulic_stiffness", k_h, mu, workers, f_max, min_gap)
    m0, f0 = sweep.mu_cr_min[0], sweep.squeal_hz[0]
    for value, m, f in zip(sweep.values[1:], sweep.mu_cr_min[1:], sweep.squeal_hz[1:]):
        if np.isnan(m) != np.isnan(m0) or (not np.isnan(m) and (
                abs(m - m0) > rel_tol * m0 or abs(f - f0) > rel_tol * f0)):
            return float(value)
    return None


def squeal_propensity(mu_cr_min: float | None, mu_max: float) -> float:
    """One number to minimise: 1 - mu_cr,min / mu_max, in [0, 1]; 0 when stable up to mu_max.

    It grows as the stability boundary moves to lower friction (the brake squeals earlier).
    """
    if mu_cr_min is None or np.isnan(mu_cr_min) or mu_cr_min >= mu_max:
        return 0.0
    return float(1.0 - max(mu_cr_min, 0.0) / mu_max)

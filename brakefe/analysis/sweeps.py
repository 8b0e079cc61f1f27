"""Parameter sweeps of the reduced model that never touch the FE stages (the model is affine in
its parameters): lining stiffness k (Eq. 12, Fig. 9) and hydraulic stiffness k_h (Fig. 12)."""

from __future__ import annotations

import os
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, replace
from multiprocessing import get_context

import numpy as np

from brakefe.analysis.stability import stability_analysis, static_order
from brakefe.rom.model import ReducedModel

__all__ = ["StiffnessSweep", "stiffness_sweep"]


@dataclass(frozen=True, eq=False)
class StiffnessSweep:
    """Static frequencies and the stability boundary versus a stiffness parameter.

    Attributes
    ----------
    parameter
        ``"lining_stiffness"`` (k of Eq. 12, dimensionless) or ``"hydraulic_stiffness"`` [N/m].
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


def stiffness_sweep(model: ReducedModel, parameter: str, values: np.ndarray,
                    mu: np.ndarray, workers: int | None = None) -> StiffnessSweep:
    """mu_cr,min and the statically coupled frequencies at every value of ``parameter``.

    Parameters
    ----------
    model
        Reduced model; the other parameter stays at its nominal value.
    parameter
        ``"lining_stiffness"`` or ``"hydraulic_stiffness"``.
    values
        Parameter values (k > 0, or k_h >= 0 [N/m]).
    mu
        Friction grid of each stability analysis (onsets are refined by root finding, so a
        coarse grid only risks missing short-lived instabilities).
    workers
        Processes over which the values are shared (default: one per core; 1 = in-process). Each
        point is a small dense problem run with one BLAS thread, so the cores work in parallel.
    """
    if parameter not in ("lining_stiffness", "hydraulic_stiffness"):
        raise ValueError(f"parameter = {parameter!r}: must be 'lining_stiffness' or 'hydraulic_stiffness'")
    values = np.asarray(values, dtype=float)
    lean = replace(model, reconstruction=None, contact=None)  # small to send to workers
    jobs = [(lean, parameter, float(v), np.asarray(mu, dtype=float)) for v in values]
    workers = min(os.cpu_count() or 1, len(jobs)) if workers is None else workers
    if workers > 1 and len(jobs) > 1:
        with ProcessPoolExecutor(max_workers=workers, mp_context=get_context("fork")) as pool:
            points = list(pool.map(_sweep_point, jobs))
    else:
        points = [_sweep_point(job) for job in jobs]
    freqs, mins, pairs, squeal = zip(*points)
    return StiffnessSweep(parameter, values, np.array(freqs), np.array(mins), np.array(pairs),
                          np.array(squeal))


def _sweep_point(job: tuple) -> tuple[np.ndarray, float, tuple[int, int], float]:
    model, parameter, value, mu = job
    kw = {"k": value} if parameter == "lining_stiffness" else {"k_h": value}
    s0, _ = static_order(model, **kw)
    freqs = np.sqrt(np.maximum(s0.real, 0.0)) / (2 * np.pi)
    res = stability_analysis(model, mu, **kw)
    if not res.instabilities:
        return freqs, np.nan, (0, 0), np.nan
    first = res.instabilities[0]
    return freqs, first.mu_cr, first.modes, first.frequency_hz

"""Parameter sweeps of the reduced model that never touch the FE stages (the model is affine in
its parameters): lining stiffness k (Eq. 12, Fig. 9) and hydraulic stiffness k_h (Fig. 12)."""

from __future__ import annotations

from dataclasses import dataclass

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
                    mu: np.ndarray) -> StiffnessSweep:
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
    """
    if parameter not in ("lining_stiffness", "hydraulic_stiffness"):
        raise ValueError(f"parameter = {parameter!r}: must be 'lining_stiffness' or 'hydraulic_stiffness'")
    values = np.asarray(values, dtype=float)
    freqs, mins, pairs, squeal = [], [], [], []
    for v in values:
        kw = {"k": v} if parameter == "lining_stiffness" else {"k_h": v}
        s0, _ = static_order(model, **kw)
        freqs.append(np.sqrt(np.maximum(s0.real, 0.0)) / (2 * np.pi))
        res = stability_analysis(model, mu, **kw)
        if res.instabilities:
            first = res.instabilities[0]
            mins.append(first.mu_cr)
            pairs.append(first.modes)
            squeal.append(first.frequency_hz)
        else:
            mins.append(np.nan)
            pairs.append((0, 0))
            squeal.append(np.nan)
    return StiffnessSweep(parameter, values, np.array(freqs), np.array(mins), np.array(pairs),
                          np.array(squeal))

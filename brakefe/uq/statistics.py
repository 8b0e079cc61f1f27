"""What a robustness study concludes from its sample records.

A sample is unstable when ``brakefe run`` would report a converged instability for it (its
mu_cr_min exists, up to ``analysis.mu_max``). Over the samples that could be evaluated
(status ``ok``):

* ``probability_unstable`` with its 95 % Wilson score interval (well-behaved at 0 and 1 and for
  small N, unlike the normal approximation);
* quantiles of mu_cr_min, a stable sample counting as above mu_max (None where a quantile lies
  among the stable ones);
* the probability that the headline squeal falls in each frequency band;
* per varied field, Spearman's rank correlation with mu_cr_min (stable samples ranked above
  every unstable one): distribution-free, monotone effects only, one number per field, and
  affordable at any N. Sobol indices would need N (d + 2) structured samples and SALib; a study
  that needs interactions can be run as such later.
"""

from __future__ import annotations

import math

import numpy as np
from scipy import stats

__all__ = ["wilson_interval", "running_probability", "summarise", "band_probabilities", "rank_sensitivity",
           "QUANTILES"]

#: Quantiles of mu_cr_min reported.
QUANTILES = (0.05, 0.25, 0.5, 0.75, 0.95)


def wilson_interval(k: int, n: int, z: float = 1.959963984540054) -> tuple[float, float]:
    """The Wilson score interval of a proportion k / n (95 % by default); (0, 1) for n = 0."""
    if n == 0:
        return 0.0, 1.0
    p = k / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return max(0.0, centre - half), min(1.0, centre + half)


def running_probability(unstable) -> np.ndarray:
    """The running estimate of P(unstable) over the first n samples, n = 1.., with its 95 %
    Wilson interval: (n, 3) rows of (estimate, low, high); ``unstable`` per sample in order."""
    k = np.cumsum(np.asarray(unstable, dtype=bool))
    n = np.arange(1, k.size + 1)
    return np.array([(a / b, *wilson_interval(int(a), int(b))) for a, b in zip(k, n)]).reshape(-1, 3)


def summarise(records: list[dict], fields: list[str], band_edges_hz: np.ndarray) -> dict:
    """The statistics of ``records`` (sample records, any order) for the varied ``fields``.

    Parameters
    ----------
    records
        Sample records (:func:`brakefe.uq.sample.evaluate`).
    fields
        The varied fields (``section.key``), in order.
    band_edges_hz
        Edges [Hz] of the frequency bands of the squeal probability.
    """
    ok = sorted((r for r in records if r["status"] == "ok"), key=lambda r: r["sample"])
    n = len(ok)
    mu = np.array([np.inf if r["mu_cr_min"] is None else r["mu_cr_min"] for r in ok])
    unstable = np.isfinite(mu)
    k = int(unstable.sum())
    lo, hi = wilson_interval(k, n)
    quantiles = {}
    for q in QUANTILES:
        v = float(np.quantile(mu, q, method="inverted_cdf")) if n else math.inf
        quantiles[f"{q:g}"] = v if math.isfinite(v) else None
    freqs = np.array([r["frequency_hz"] for r in ok if r["mu_cr_min"] is not None], dtype=float)
    sensitivity, top = rank_sensitivity(ok, fields, mu)  # a stable sample (inf) ranks above every unstable one
    return {
        "n_evaluated": n,
        "n_unstable": k,
        "probability_unstable": (k / n) if n else None,
        "probability_unstable_95ci": [lo, hi],
        "mu_cr_min_quantiles": quantiles,
        "squeal_probability_by_band": band_probabilities(freqs, n, band_edges_hz),
        "sensitivity": sensitivity,
        "most_influential_field": top,
    }


def band_probabilities(frequencies_hz: np.ndarray, n: int, band_edges_hz: np.ndarray) -> list[dict]:
    """The fraction of ``n`` samples whose squeal frequency (``frequencies_hz``, of the unstable
    ones) falls in each band [Hz) between consecutive edges."""
    return [{"band_hz": [float(a), float(b)],
             "probability": (int(((frequencies_hz >= a) & (frequencies_hz < b)).sum()) / n) if n else None}
            for a, b in zip(band_edges_hz[:-1], band_edges_hz[1:])]


def rank_sensitivity(ok: list[dict], fields: list[str], y: np.ndarray) -> tuple[dict, str | None]:
    """Spearman's rank correlation of each varied field's values in the records ``ok`` (sorted
    by sample) with ``y`` (one value per record), and the field of the largest |rho| (None if no
    field has ranks to correlate)."""
    sensitivity = {}
    for f in fields:
        x = np.array([r["values"][f] for r in ok])
        if len(ok) < 3 or np.unique(x).size < 2 or np.unique(y).size < 2:  # no ranks to correlate
            sensitivity[f] = {"spearman_rho": None, "p_value": None}
            continue
        rho, p = stats.spearmanr(x, y)
        sensitivity[f] = {"spearman_rho": float(rho), "p_value": float(p)}
    ranked = [f for f in fields if sensitivity[f]["spearman_rho"] is not None]
    return sensitivity, max(ranked, key=lambda f: abs(sensitivity[f]["spearman_rho"]), default=None)

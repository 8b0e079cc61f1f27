"""The sample values of a study, reproducible from the seed alone.

``mc``: sample i's probabilities come from its own stream, ``numpy.random.default_rng([seed, i])``,
so sample i is the same whatever the number of samples, the workers or the order of evaluation,
and a study extends to more samples with the same sequence. ``lhs``: a Latin hypercube of all N
samples at once (``scipy.stats.qmc.LatinHypercube``, seeded), stratified in every field; its
samples depend on N, so an LHS study extends only by a new study.
"""

from __future__ import annotations

import numpy as np
from scipy.stats import qmc

__all__ = ["probabilities", "METHODS"]

METHODS = ("mc", "lhs")


def probabilities(n_samples: int, n_fields: int, seed: int, method: str = "mc") -> np.ndarray:
    """Probabilities u in (0, 1) of each sample and varied field, shape (n_samples, n_fields)."""
    if method == "mc":
        u = np.array([np.random.default_rng([seed, i]).random(n_fields) for i in range(n_samples)])
        u = u.reshape(n_samples, n_fields)
    elif method == "lhs":
        u = qmc.LatinHypercube(d=n_fields, seed=seed).random(n_samples)
    else:
        raise ValueError(f"method {method!r}: expected one of {METHODS}")
    return np.clip(u, 1e-12, 1 - 1e-12)  # the inverse normal is finite

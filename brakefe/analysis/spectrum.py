"""What the undamped and the damped complex eigenvalue analyses share: the record of an interval
of instability, the statically coupled order of the modes, the dense eigen-solve, and the
tolerances by which an eigenvalue is complex, zero, or a step is halved. Both
:mod:`brakefe.analysis.stability` and :mod:`brakefe.analysis.damped` build on it, so neither
imports the other's internals."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np
import scipy.linalg as sla

from brakefe.rom.model import ReducedModel

__all__ = ["COMPLEX_TOL", "ZERO_TOL", "MAX_SUBDIVISIONS", "Instability", "Spectrum", "roots", "eigen", "static_order"]

#: |Im s| / |s| above which an eigenvalue counts as complex (merged).
COMPLEX_TOL = 1e-7
#: Static eigenvalues below this fraction of the largest count as zero (rigid) modes [-].
ZERO_TOL = 1e-9
#: Halvings of a friction step at most, where the tracking looks ambiguous.
MAX_SUBDIVISIONS = 10


@dataclass(frozen=True)
class Instability:
    """One interval of flutter: a pair of modes merged from ``mu_cr`` to ``mu_end``.

    Attributes
    ----------
    modes
        The 1-based static mode numbers of the pair (ascending).
    mu_cr
        Onset: the friction coefficient at which the pair merges.
    frequency_hz
        Frequency of the pair at merging [Hz].
    mu_end
        The friction coefficient at which the pair splits again (restabilises, or its modes
        merge with others), None if still merged at the end of the friction range.
    onset_refined
        True if mu_cr was found by root finding (to ~1e-12); False: it is the first grid value at
        which the pair is merged, the onset lies within one grid step below it.
    end_refined
        The same for mu_end (True when mu_end is None).
    """

    modes: tuple[int, int]
    mu_cr: float
    frequency_hz: float
    mu_end: float | None = None
    onset_refined: bool = True
    end_refined: bool = True

    def as_dict(self) -> dict:
        """JSON-ready: ``{"modes": [i, j], "mu_cr", "frequency_hz", "mu_end", "onset_refined",
        "end_refined"}``."""
        return {"modes": list(self.modes), "mu_cr": self.mu_cr, "frequency_hz": self.frequency_hz,
                "mu_end": self.mu_end, "onset_refined": self.onset_refined,
                "end_refined": self.end_refined}


@runtime_checkable
class Spectrum(Protocol):
    """What every stability result offers, undamped (:class:`brakefe.analysis.stability.
    StabilityResult`) or damped (:class:`brakefe.analysis.damped.DampedStabilityResult`): the
    checks, tables, figures and the report read only these."""

    mu: np.ndarray
    static_frequencies_hz: np.ndarray
    zero_modes: tuple[int, ...]
    instabilities: tuple[Instability, ...]

    @property
    def frequencies_hz(self) -> np.ndarray:
        """Frequencies [Hz] per mu and tracked root, shape (n_mu, n)."""

    @property
    def growth_rates(self) -> np.ndarray:
        """Growth rates sigma [1/s] per mu and tracked root (> 0 unstable)."""

    @property
    def damping_ratios(self) -> np.ndarray:
        """Damping ratios [-] per mu and tracked root (negative = unstable)."""

    @property
    def mu_cr_min(self) -> float | None:
        """Smallest onset, None if stable over the range."""


def roots(s: np.ndarray) -> np.ndarray:
    """lambda = i sqrt(s) with Re sqrt(s) >= 0 (frequency >= 0)."""
    return 1j * np.sqrt(np.asarray(s, dtype=complex))


def eigen(k: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Eigenvalues and right eigenvectors (unit 2-norm columns) of a dense real K.

    LAPACK ``geev`` directly: it already returns unit vectors, and skipping ``scipy.linalg.eig``'s
    checks and copies saves 15 % on a 75 x 75 matrix.
    """
    geev = sla.get_lapack_funcs("geev", (k,))  # 0.4 us: no need to cache
    wr, wi, _, vr, info = geev(k, compute_vl=0, compute_vr=1)
    if info != 0:
        raise np.linalg.LinAlgError(f"geev did not converge (info = {info})")
    s = wr + 1j * wi
    v = vr.astype(complex)
    j = np.flatnonzero(wi > 0)  # first column of each conjugate pair: v = vr[j] +- i vr[j + 1]
    v[:, j] += 1j * vr[:, j + 1]
    v[:, j + 1] = v[:, j].conj()
    return s, v


def static_order(model: ReducedModel):
    """Statically coupled eigenvalues (ascending) and eigenvectors at mu = 0 (symmetric K)."""
    k0 = model.stiffness(0.0)
    s, v = sla.eigh(0.5 * (k0 + k0.T))
    return s.astype(complex), v.astype(complex)

"""Mesh-convergence study of component frequencies under h-refinement."""

from __future__ import annotations

import os
from dataclasses import dataclass
from typing import Sequence

import numpy as np
from scipy.optimize import brentq

from brakefe.fe.components import component as describe
from brakefe.params import Case, CaseError

__all__ = ["ConvergenceStudy", "convergence_study", "observed_rate"]


@dataclass(frozen=True, eq=False)
class ConvergenceStudy:
    """Frequencies of one component at several mesh sizes.

    Attributes
    ----------
    component
        ``"drum"`` or ``"shoe"``.
    sizes
        Target element sizes [m], coarse to fine.
    n_dofs
        Number of DOFs per size.
    frequencies_hz
        Shape (n_sizes, n_modes) [Hz], rigid-body modes included.
    """

    component: str
    sizes: np.ndarray
    n_dofs: np.ndarray
    frequencies_hz: np.ndarray

    @property
    def relative_change(self) -> np.ndarray:
        """|f(h_i) - f(h_{i+1})| / f(h_{i+1}), shape (n_sizes - 1, n_modes); NaN for rigid modes."""
        f = self.frequencies_hz
        with np.errstate(invalid="ignore", divide="ignore"):
            out = np.abs(f[:-1] - f[1:]) / f[1:]
        out[:, f[-1] <= 0] = np.nan
        return out

    @property
    def effective_sizes(self) -> np.ndarray:
        """Mean element size measured from the mesh, h ~ n_dofs^(-1/3), scaled to the coarsest
        target size [m]. Unstructured meshes do not follow their target size exactly."""
        return self.sizes[0] * (self.n_dofs / self.n_dofs[0]) ** (-1.0 / 3.0)

    @property
    def observed_rate(self) -> np.ndarray:
        """Observed convergence order p of each frequency (f - f_exact ~ h^p, h the effective
        size) from the three finest meshes; NaN where it cannot be estimated (fewer than three
        sizes, rigid modes, non-monotone changes)."""
        if len(self.sizes) < 3:
            return np.full(self.frequencies_hz.shape[1], np.nan)
        h = self.effective_sizes[-3:]
        return np.array([observed_rate(h, f) for f in self.frequencies_hz[-3:].T])

    def table(self) -> str:
        """CSV: one row per mode, frequencies per size, relative changes, observed rate."""
        sizes = [f"{h * 1e3:g}mm" for h in self.sizes]
        head = ["mode", *[f"f_{s}_hz" for s in sizes],
                *[f"change_{a}_to_{b}" for a, b in zip(sizes[:-1], sizes[1:])], "observed_rate"]
        rows = [",".join(head)]
        change, rate = self.relative_change, self.observed_rate
        for j in range(self.frequencies_hz.shape[1]):
            cells = [str(j + 1), *[f"{f:.6f}" for f in self.frequencies_hz[:, j]],
                     *[f"{c:.3e}" for c in change[:, j]], f"{rate[j]:.3f}"]
            rows.append(",".join(cells))
        return "\n".join(rows) + "\n"


def observed_rate(h: Sequence[float], f: Sequence[float]) -> float:
    """Order p with f(h) = f0 + C h^p through three points (h decreasing); NaN if undefined."""
    h1, h2, h3 = h
    f1, f2, f3 = f
    if min(f) <= 0 or (f1 - f2) * (f2 - f3) <= 0:
        return float("nan")
    target = (f1 - f2) / (f2 - f3)

    def g(p: float) -> float:
        return (h1**p - h2**p) / (h2**p - h3**p) - target

    try:
        return float(brentq(g, 0.05, 20.0))
    except ValueError:
        return float("nan")


def convergence_study(
    case: Case,
    component: str,
    sizes: Sequence[float],
    *,
    directory: str | os.PathLike[str] | None = None,
) -> ConvergenceStudy:
    """Component frequencies at each mesh size (modes are cached per size).

    Parameters
    ----------
    case
        The case; its mesh size for ``component`` is replaced by each of ``sizes``.
    component
        ``"drum"`` or ``"shoe"``.
    sizes
        At least two target element sizes [m]; sorted coarse to fine.
    """
    from brakefe.fe.store import get_modes

    sizes = sorted((float(s) for s in sizes), reverse=True)
    if len(sizes) < 2 or min(sizes) <= 0 or len(set(sizes)) != len(sizes):
        raise CaseError(f"--sizes {sizes}: need at least two distinct positive sizes [m]")
    freqs, dofs = [], []
    for h in sizes:
        sized = describe(component).sized(case, h)
        modes = get_modes(sized, component, directory=directory)
        freqs.append(modes.frequencies_hz)
        dofs.append(modes.shapes.shape[0])
    return ConvergenceStudy(component, np.array(sizes), np.array(dofs), np.array(freqs))

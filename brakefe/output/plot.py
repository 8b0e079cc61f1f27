"""Figures (matplotlib, Agg backend), written atomically as PNG."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from brakefe.fe.convergence import ConvergenceStudy
from brakefe.io import atomic_path

__all__ = ["plot_convergence"]


def _figure(nrows: int = 1, ncols: int = 1, **kwargs):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt.subplots(nrows, ncols, **kwargs)


def _save(fig, path: str | os.PathLike[str]) -> Path:
    import matplotlib.pyplot as plt

    path = Path(path)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=120, format="png")
    plt.close(fig)
    return path


def plot_convergence(study: ConvergenceStudy, path: str | os.PathLike[str]) -> Path:
    """Relative frequency change per refinement step, per mode, on a log scale."""
    fig, ax = _figure(figsize=(8, 4.5), constrained_layout=True)
    modes = np.arange(1, study.frequencies_hz.shape[1] + 1)
    for i, change in enumerate(study.relative_change):
        ax.semilogy(modes, change, "o-", ms=3,
                    label=f"{study.sizes[i] * 1e3:g} -> {study.sizes[i + 1] * 1e3:g} mm")
    ax.axhline(5e-3, color="k", ls="--", lw=0.8, label="0.5 %")
    ax.set_xlabel("mode number")
    ax.set_ylabel("relative frequency change")
    ax.set_title(f"{study.component}: mesh convergence")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    return _save(fig, path)

"""Tables a person reads: stability JSON and text, written atomically."""

from __future__ import annotations

import json
import os
from pathlib import Path

from brakefe.analysis.stability import StabilityResult
from brakefe.io import atomic_write_text

__all__ = ["stability_dict", "stability_text", "write_stability_json"]


def stability_dict(result: StabilityResult) -> dict:
    """``{"instabilities": [{"modes", "mu_cr", "frequency_hz"}], "mu_cr_min", ...}``."""
    return {
        "mu_range": [float(result.mu.min()), float(result.mu.max())],
        "n_mu": int(result.mu.size),
        "n_modes": int(result.static_frequencies_hz.size),
        "zero_modes": list(result.zero_modes),
        "instabilities": [i.as_dict() for i in result.instabilities],
        "mu_cr_min": result.mu_cr_min,
    }


def stability_text(result: StabilityResult) -> str:
    """A readable table of the merging pairs."""
    lines = [
        f"{result.static_frequencies_hz.size} modes, mu in [{result.mu.min():g}, {result.mu.max():g}] "
        f"({result.mu.size} values); zero modes {list(result.zero_modes) or 'none'}",
    ]
    if not result.instabilities:
        lines.append("stable: no merging pair in this friction range")
        return "\n".join(lines) + "\n"
    f0 = result.static_frequencies_hz
    lines.append(f"{'modes':>9} {'f_i(mu=0) [Hz]':>15} {'f_j(mu=0) [Hz]':>15} {'mu_cr':>10} {'f_squeal [Hz]':>14}")
    for ins in result.instabilities:
        i, j = ins.modes
        lines.append(f"{i:>4}/{j:<4} {f0[i - 1]:15.1f} {f0[j - 1]:15.1f} {ins.mu_cr:10.6f} {ins.frequency_hz:14.1f}")
    lines.append(f"mu_cr,min = {result.mu_cr_min:.6f}")
    return "\n".join(lines) + "\n"


def write_stability_json(result: StabilityResult, path: str | os.PathLike[str]) -> Path:
    """Write :func:`stability_dict` as JSON, atomically."""
    path = Path(path)
    atomic_write_text(path, json.dumps(stability_dict(result), indent=2) + "\n")
    return path

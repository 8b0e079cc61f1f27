"""Tables a person reads: stability JSON and text, written atomically."""

from __future__ import annotations

import json
import math
import os
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from brakefe.analysis.compatibility import pair_compatibility
from brakefe.analysis.stability import StabilityResult
from brakefe.analysis.sweeps import squeal_propensity
from brakefe.atomic import atomic_write_text

if TYPE_CHECKING:
    from brakefe.analysis.sweeps import StabilityMap, StiffnessSweep

__all__ = [
    "stability_dict",
    "stability_text",
    "onset_text",
    "end_text",
    "write_stability_json",
    "write_stability_csv",
    "write_sweep_csv",
    "write_map_csv",
    "sweep_record",
    "map_record",
    "write_complex_modes_csv",
    "complex_modes_text",
    "write_quadratic_sweep_json",
]


def stability_dict(result: StabilityResult, phases=None) -> dict:
    """``{"instabilities": [{"modes", "mu_cr", "frequency_hz", "mu_end", "onset_refined",
    "end_refined"[, "phases", "compatible"]}], "mu_cr_min", ...}`` (the shoe phases and
    compatibility of each pair when ``phases``, the phase of each static mode, is given)."""
    rows = [i.as_dict() for i in result.instabilities]
    if phases is not None:
        rows = [{**r, **pair_compatibility(phases, r["modes"])} for r in rows]
    return {
        "mu_range": [float(result.mu.min()), float(result.mu.max())],
        "n_mu": int(result.mu.size),
        "n_modes": int(result.static_frequencies_hz.size),
        "zero_modes": list(result.zero_modes),
        "instabilities": rows,
        "mu_cr_min": result.mu_cr_min,
    }


def stability_text(result: StabilityResult, phases=None) -> str:
    """A readable table of the merging pairs (with their shoe phases if ``phases`` is given)."""
    lines = [
        f"{result.static_frequencies_hz.size} modes, mu in [{result.mu.min():g}, {result.mu.max():g}] "
        f"({result.mu.size} values); zero modes {list(result.zero_modes) or 'none'}",
    ]
    if not result.instabilities:
        lines.append("stable: no merging pair in this friction range")
        return "\n".join(lines) + "\n"
    f0 = result.static_frequencies_hz
    lines.append(f"{'modes':>9} {'f_i(mu=0) [Hz]':>15} {'f_j(mu=0) [Hz]':>15} {'mu_cr':>10} "
                 f"{'mu_end':>10} {'f_squeal [Hz]':>14}" + ("  shoes" if phases is not None else ""))
    for ins in result.instabilities:
        i, j = ins.modes
        row = ins.as_dict()
        shoes = ""
        if phases is not None:
            pc = pair_compatibility(phases, ins.modes)
            shoes = "  " + (pc["phases"][0] if pc["compatible"] else "incompatible: " + " / ".join(pc["phases"]))
        lines.append(f"{pair_text(ins.modes):>9} {f0[i - 1]:15.1f} {f0[j - 1]:15.1f} {onset_text(row):>10} "
                     f"{end_text(row):>10} {ins.frequency_hz:14.1f}{shoes}")
    lines.append(f"mu_cr,min = {result.mu_cr_min:.6f}" + (" (unstable without friction)" if result.mu_cr_min == 0 else ""))
    if not all(x.onset_refined and x.end_refined for x in result.instabilities):
        lines.append("(<= x: not refined by root finding; the boundary lies within one friction step "
                     "below the grid value x)")
    lines.append("mu_end: where the pair splits again ('-': still merged at the end of the range)")
    return "\n".join(lines) + "\n"


def onset_text(row: dict, digits: int = 6) -> str:
    """mu_cr of an instability record (:meth:`Instability.as_dict`), ``<=x`` if it is an
    unrefined grid value, ``0 (unstable without friction)`` for a mode that grows at mu = 0."""
    if row["mu_cr"] == 0:
        return "0 (unstable without friction)"
    value = f"{row['mu_cr']:.{digits}f}"
    return value if row["onset_refined"] else f"<={value}"


def pair_text(modes) -> str:
    """``"40/41"`` for a pair of modes, ``"27"`` for a mode that grows on its own (27, 27)."""
    a, b = modes
    return f"{a}" if a == b else f"{a}/{b}"


def modes_text(modes) -> str:
    """``"modes 40/41"`` for a pair, ``"mode 27"`` for a mode that grows on its own."""
    return f"{'mode' if modes[0] == modes[1] else 'modes'} {pair_text(modes)}"


def end_text(row: dict, digits: int = 6) -> str:
    """mu_end of an instability record, ``-`` if still merged at the end of the range, ``<=x``
    if it is an unrefined grid value."""
    if row["mu_end"] is None:
        return "-"
    value = f"{row['mu_end']:.{digits}f}"
    return value if row["end_refined"] else f"<={value}"


def write_stability_json(result: StabilityResult, path: str | os.PathLike[str], phases=None) -> Path:
    """Write :func:`stability_dict` as JSON, atomically."""
    path = Path(path)
    atomic_write_text(path, json.dumps(stability_dict(result, phases), indent=2) + "\n")
    return path


def write_stability_csv(result: StabilityResult, path: str | os.PathLike[str]) -> Path:
    """mu and, per tracked mode, frequency [Hz] and growth rate [1/s], as CSV (atomic); for a
    damped analysis (:class:`brakefe.analysis.damped.DampedStabilityResult`, whose tracked roots
    are named by their static modes) also the damping ratio of each."""
    f, g = result.frequencies_hz, result.growth_rates
    names = getattr(result, "modes", range(1, f.shape[1] + 1))
    damped = hasattr(result, "modes")
    head = (["mu"] + [f"f{j}_hz" for j in names] + [f"sigma{j}_per_s" for j in names]
            + ([f"zeta{j}" for j in names] if damped else []))
    lines = [
        "# tracked complex eigenvalues lambda = sigma + i omega of mode j (1-based, ascending at "
        "mu = 0); f = omega / 2 pi [Hz], sigma [1/s] (> 0 unstable)"
        + ("; zeta = -sigma / |lambda| (< 0 unstable)" if damped else ""),
        ",".join(head),
    ]
    z = result.damping_ratios if damped else None
    for i, mu in enumerate(result.mu):
        lines.append(",".join([f"{mu:.6g}"] + [f"{x:.6f}" for x in f[i]] + [f"{x:.6e}" for x in g[i]]
                              + ([f"{x:.6e}" for x in z[i]] if damped else [])))
    atomic_write_text(path, "\n".join(lines) + "\n")
    return Path(path)


def write_sweep_csv(sweep: "StiffnessSweep", path: str | os.PathLike[str]) -> Path:
    """One row per parameter value: mu_cr,min, responsible pair, squeal and static frequencies."""
    n = sweep.static_frequencies_hz.shape[1]
    lines = [
        f"# {sweep.parameter} sweep; mu_cr_min empty where stable over the mu range; frequencies [Hz]",
        ",".join([sweep.parameter, "mu_cr_min", "mode_i", "mode_j", "squeal_hz"]
                 + [f"f{j + 1}_static_hz" for j in range(n)]),
    ]
    for v, m, (i, j), fs, f0 in zip(sweep.values, sweep.mu_cr_min, sweep.pairs, sweep.squeal_hz,
                                    sweep.static_frequencies_hz):
        cells = [f"{v:.6g}", "" if m != m else f"{m:.6f}", str(i), str(j), "" if fs != fs else f"{fs:.2f}"]
        lines.append(",".join(cells + [f"{x:.4f}" for x in f0]))
    atomic_write_text(path, "\n".join(lines) + "\n")
    return Path(path)


def _nan_none(values) -> list:
    """Floats, None where NaN (JSON has no NaN)."""
    return [None if v != v else float(v) for v in values]


def sweep_record(sweep: "StiffnessSweep", basis: dict) -> dict:
    """A parameter sweep as JSON (``sweep_PARAM.json``): values, mu_cr,min (None where stable),
    the responsible pairs, squeal frequencies [Hz] and the basis of its models
    (:class:`brakefe.study.verified.StudyModels`)."""
    return {"parameter": sweep.parameter, "values": sweep.values.tolist(), "mu_cr_min": _nan_none(sweep.mu_cr_min),
            "pairs": sweep.pairs.tolist(), "squeal_hz": _nan_none(sweep.squeal_hz), "basis": basis}


def map_record(smap: "StabilityMap", basis: dict, mu_range: tuple[float, float]) -> dict:
    """A stability map as JSON (``stability_map.json``): the axes, mu_cr,min (None where stable
    over ``mu_range``), pairs, squeal frequencies [Hz], squeal propensity, the most stable point
    and the basis of its models."""
    best = np.unravel_index(np.argmax(np.nan_to_num(smap.mu_cr_min, nan=np.inf)), smap.mu_cr_min.shape)
    top = smap.mu_cr_min[best]
    return {
        "k": smap.k.tolist(), "k_h": smap.k_h.tolist(),
        "mu_cr_min": [_nan_none(row) for row in smap.mu_cr_min],
        "pairs": smap.pairs.tolist(),
        "squeal_hz": [_nan_none(row) for row in smap.squeal_hz],
        "squeal_propensity": [[squeal_propensity(m, mu_range[1]) for m in row] for row in smap.mu_cr_min],
        "most_stable": {"k": float(smap.k[best[0]]), "k_h": float(smap.k_h[best[1]]),
                        "mu_cr_min": None if np.isnan(top) else float(top)},
        "mu_range": list(mu_range),
        "basis": basis,
    }


def write_map_csv(smap: "StabilityMap", path: str | os.PathLike[str]) -> Path:
    """One row per (k, k_h): mu_cr,min (empty where stable), the responsible pair, squeal Hz."""
    lines = ["# stability map; mu_cr_min empty where stable over the mu range",
             "k,k_h_n_per_m,mu_cr_min,mode_i,mode_j,squeal_hz"]
    for a, row_m, row_p, row_f in zip(smap.k, smap.mu_cr_min, smap.pairs, smap.squeal_hz):
        for b, m, (i, j), f in zip(smap.k_h, row_m, row_p, row_f):
            lines.append(f"{a:.6g},{b:.6g},{'' if m != m else f'{m:.6f}'},{i},{j},"
                         f"{'' if f != f else f'{f:.2f}'}")
    atomic_write_text(path, "\n".join(lines) + "\n")
    return Path(path)


_COMPLEX_HEAD = ("mu", "frequency_hz", "real_part_per_s", "damping_ratio")


def write_complex_modes_csv(rows: list[dict], path: str | os.PathLike[str]) -> Path:
    """The complex-mode table (:func:`brakefe.analysis.damped.complex_modes`) as CSV (atomic)."""
    lines = ["# unstable complex modes lambda = sigma + i omega: frequency omega / 2 pi [Hz], real part "
             "sigma [1/s] (> 0 unstable), damping ratio -sigma / |lambda| (< 0 unstable)",
             ",".join(_COMPLEX_HEAD)]
    lines += [f"{r['mu']:.6g},{r['frequency_hz']:.6f},{r['real_part_per_s']:.6e},{r['damping_ratio']:.6e}"
              for r in rows]
    atomic_write_text(path, "\n".join(lines) + "\n")
    return Path(path)


def complex_modes_text(rows: list[dict]) -> str:
    """The complex-mode table as text, one row per unstable mode and friction value."""
    if not rows:
        return "no unstable complex mode at the friction values asked for\n"
    lines = [f"{'mu':>8} {'frequency [Hz]':>15} {'real part [1/s]':>16} {'damping ratio':>14}"]
    lines += [f"{r['mu']:8.4f} {r['frequency_hz']:15.2f} {r['real_part_per_s']:16.4f} {r['damping_ratio']:14.3e}"
              for r in rows]
    return "\n".join(lines) + "\n"


def write_quadratic_roots_csv(found: list, path: str | os.PathLike[str]) -> Path:
    """The eigenvalues of a foreign model at each set of parameter values
    (:class:`brakefe.analysis.quadratic.QuadraticRoots`) as CSV (atomic): the parameters (sorted
    by name), ``frequency_hz``, ``real_part`` [1/s], ``damping_ratio``, ``unstable`` (1: growing
    beyond round-off, :attr:`~brakefe.analysis.quadratic.QuadraticRoots.unstable`), ``residual``,
    and where every set has them (the dense solver) each eigenvalue's sensitivities
    ``d_real_part_d_<p>`` [1/s per unit of p] and ``d_frequency_hz_d_<p>`` [Hz per unit of p]."""
    names = sorted(found[0].values) if found else []
    slopes = names if found and all(r.sensitivities for r in found) else []
    lines = [",".join([*names, "frequency_hz", "real_part", "damping_ratio", "unstable", "residual",
                       *(f"d_{q}_d_{p}" for p in slopes for q in ("real_part", "frequency_hz"))])]
    for roots in found:
        for i, (lam, f, zeta, grows, res) in enumerate(zip(roots.eigenvalues, roots.frequencies_hz,
                                                           roots.damping_ratios, roots.unstable, roots.residuals)):
            d = [roots.sensitivities[p][i] for p in slopes]
            lines.append(",".join([*(repr(roots.values[p]) for p in names), repr(float(f)), repr(float(lam.real)),
                                   repr(float(zeta) + 0.0), "1" if grows else "0", f"{res:.3e}",
                                   *(repr(float(v)) for g in d for v in (g.real, g.imag / (2 * math.pi)))]))
    atomic_write_text(path, "\n".join(lines) + "\n")
    return Path(path)


def write_quadratic_sweep_json(sweep, reduction, model_record: dict, path: str | os.PathLike[str]) -> dict:
    """``stability.json`` of a foreign model's sweep along a parameter
    (:class:`brakefe.analysis.quadratic_sweep.QuadraticSweep`, atomic): every onset and end of
    instability (the parameter's value, refined, and the frequency there), the number of unstable
    eigenvalues at each value, the model (``model_record``) and, on a reduced model, the
    reduction with its measured error (``reduction``: a
    :class:`~brakefe.analysis.quadratic_sweep.ReducedForeign`, or None for the full model).
    Returns the record written (the report's input: not read back from the file)."""
    import json

    data = {"model": model_record, **sweep.record(),
            "reduction": None if reduction is None else reduction.record()}
    atomic_write_text(path, json.dumps(data, indent=2) + "\n")
    return data


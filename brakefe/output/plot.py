"""Figures (matplotlib's object API on an Agg canvas, no pyplot), written atomically as PNG."""

from __future__ import annotations

import os
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from brakefe.fe.modal_convergence import ConvergenceStudy
from brakefe.atomic import atomic_path

if TYPE_CHECKING:
    from brakefe.analysis.quadratic_sweep import QuadraticSweep
    from brakefe.analysis.stability import StabilityResult
    from brakefe.analysis.transient import TransientSummary
    from brakefe.fom.contact import ContactGrid
    from brakefe.analysis.sweeps import StabilityMap, StiffnessSweep

__all__ = ["PALETTE", "plot_convergence", "plot_mu_sweep", "plot_stiffness_map", "plot_stability_map", "plot_uq",
           "plot_transient", "plot_quadratic_sweep"]


def _figure(nrows: int = 1, ncols: int = 1, figsize=(8, 6), sharex: bool = False):
    """A figure of its own (matplotlib's object API, Agg canvas): no pyplot, so no global
    backend or figure state of the caller's session is touched."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=figsize, layout="constrained")
    FigureCanvasAgg(fig)
    return fig, fig.subplots(nrows, ncols, sharex=sharex)


def _save(fig, path: str | os.PathLike[str]) -> Path:
    path = Path(path)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=120, format="png")
    return path


def plot_convergence(study: ConvergenceStudy, path: str | os.PathLike[str]) -> Path:
    """Relative frequency change per refinement step, per mode, on a log scale."""
    fig, ax = _figure(figsize=(8, 4.5))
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


#: Colour-blind-safe colours (Okabe & Ito) for the unstable pairs; stable modes are grey.
PALETTE = ("#0072b2", "#d55e00", "#009e73", "#cc79a7", "#e69f00", "#56b4e9", "#000000", "#f0e442")
_STABLE = "0.75"


def plot_mu_sweep(result: "StabilityResult", path: str | os.PathLike[str],
                  band_hz: tuple[float, float] | None = None, trust_hz: float | None = None) -> Path:
    """Frequencies and growth rates of the tracked modes versus mu (the paper's Fig. 6): the
    modes of each merging pair in a colour of their own, labelled at the merging point, the
    stable modes grey, frequencies above ``trust_hz`` [Hz] (the trust band's top) shaded; for a
    damped analysis also the damping ratios. ``band_hz`` limits the modes shown (default: around
    the unstable pairs)."""
    f, sigma, mu = result.frequencies_hz, result.growth_rates, result.mu
    f0 = result.static_frequencies_hz
    if band_hz is None:
        if result.instabilities:
            fs = [i.frequency_hz for i in result.instabilities]
            band_hz = (0.9 * min(fs), 1.1 * max(fs))
        else:
            band_hz = (f0[f0 > 0].min(), f0.max())
    # the static mode (1-based) of each column: all of them in order, or a damped analysis's named roots
    names = np.asarray(getattr(result, "modes", np.arange(1, f.shape[1] + 1)))
    damped = hasattr(result, "modes")
    show = np.flatnonzero((f0[names - 1] >= band_hz[0]) & (f0[names - 1] <= band_hz[1]))
    shown = [ins for ins in result.instabilities if band_hz[0] <= ins.frequency_hz <= band_hz[1]]
    colour = {}
    for n, ins in enumerate(shown):
        for m in ins.modes:
            colour.setdefault(m, PALETTE[n % len(PALETTE)])
    fig, axes = _figure(3 if damped else 2, 1, figsize=(8, 9.5 if damped else 7), sharex=True)
    ax1, ax2 = axes[0], axes[1]
    for j in sorted(show, key=lambda j: names[j] in colour):  # stable first, the pairs on top
        c, w = (colour[names[j]], 1.6) if names[j] in colour else (_STABLE, 0.8)
        ax1.plot(mu, f[:, j], color=c, lw=w)
        ax2.plot(mu, sigma[:, j], color=c, lw=w)
        if damped:
            axes[2].plot(mu, result.damping_ratios[:, j], color=c, lw=w)
    for ins in shown:
        c = colour[ins.modes[0]]
        ax1.plot(ins.mu_cr, ins.frequency_hz, "o", color=c, mec="k", ms=5)
        ax1.annotate(f"{ins.modes[0]}/{ins.modes[1]}", (ins.mu_cr, ins.frequency_hz), color=c,
                     textcoords="offset points", xytext=(4, 4), fontsize=8, fontweight="bold")
        if ins.mu_end is not None:  # where the pair splits again
            ax2.axvline(ins.mu_end, color=c, ls=":", lw=0.8)
    if trust_hz is not None and trust_hz < ax1.get_ylim()[1]:
        top = ax1.get_ylim()[1]
        ax1.axhspan(trust_hz, top, color="0.9", zorder=0, label="above the trust band")
        ax1.set_ylim(top=top)
        ax1.legend(loc="upper left", fontsize=8)
    ax1.set_ylabel("frequency [Hz]")
    ax2.set_ylabel("growth rate sigma [1/s] (> 0 unstable)")
    if damped:
        axes[2].set_ylabel("damping ratio zeta (< 0 unstable)")
        axes[2].axhline(0.0, color="k", lw=0.6)
    axes[-1].set_xlabel("friction coefficient mu")
    ax1.set_title("complex eigenvalues versus friction: unstable modes in colour (dotted: stable again)"
                  + (", damped model" if damped else ""))
    for ax in axes:
        ax.grid(True, alpha=0.3)
    return _save(fig, path)


def plot_stiffness_map(sweep: "StiffnessSweep", path: str | os.PathLike[str],
                       band_hz: tuple[float, float] | None = None, nominal: float | None = None) -> Path:
    """Statically coupled frequencies and mu_cr,min versus a stiffness (the paper's Figs. 9, 12),
    with the ``nominal`` value (dashed) and the most stable value of the range (star) marked."""
    x = sweep.values
    fig, (ax1, ax2) = _figure(2, 1, figsize=(8, 7), sharex=True)
    f = sweep.static_frequencies_hz
    if band_hz is None:
        ok = np.isfinite(sweep.squeal_hz)
        band_hz = ((0.8 * np.nanmin(sweep.squeal_hz), 1.2 * np.nanmax(sweep.squeal_hz))
                   if ok.any() else (f[0][f[0] > 0].min(), f[0].max()))
    show = np.flatnonzero((f[0] >= band_hz[0]) & (f[0] <= band_hz[1]))
    for j in show:
        ax1.plot(x, f[:, j], color=_STABLE, lw=1)
    ax1.set_ylabel("statically coupled frequency [Hz]")
    ax2.plot(x, sweep.mu_cr_min, ".-", color=PALETTE[0])
    for xi, m, (i, j) in zip(x, sweep.mu_cr_min, sweep.pairs):
        if np.isfinite(m):
            ax2.annotate(f"{i}/{j}", (xi, m), textcoords="offset points", xytext=(0, 5),
                         fontsize=7, ha="center")
    score = np.where(np.isfinite(sweep.mu_cr_min), sweep.mu_cr_min, np.inf)
    best = int(np.argmax(score))
    if np.isfinite(score[best]):
        ax2.plot(x[best], sweep.mu_cr_min[best], "*", color=PALETTE[1], ms=14, mec="k",
                 label=f"most stable: {x[best]:g}, mu_cr,min = {sweep.mu_cr_min[best]:.3f}")
    else:
        ax2.axvline(x[best], color=PALETTE[1], lw=2, label=f"stable up to mu_max at {x[best]:g}")
    if nominal is not None:
        for ax in (ax1, ax2):
            ax.axvline(nominal, color="k", ls="--", lw=1, label="nominal" if ax is ax2 else None)
    ax2.legend(loc="best", fontsize=8)
    ax2.set_ylabel("mu_cr,min (higher: more stable)")
    label = "lining stiffness k (Eq. 12)" if sweep.parameter == "lining_stiffness" else "k_h [N/m]"
    ax2.set_xlabel(label)
    ax1.set_title("stability map")
    for ax in (ax1, ax2):
        ax.grid(True, alpha=0.3)
    return _save(fig, path)


def plot_stability_map(smap: "StabilityMap", path: str | os.PathLike[str],
                       nominal: tuple[float, float] | None = None) -> Path:
    """mu_cr,min over lining stiffness k x hydraulic stiffness k_h, stable points crossed, the
    responsible pair written at each point of a coarse map, the ``nominal`` point (k_h, k) and
    the most stable point of the map marked."""
    fig, ax = _figure(figsize=(8, 6))
    kh, k = np.meshgrid(smap.k_h, smap.k)
    mesh = ax.pcolormesh(kh, k, np.ma.masked_invalid(smap.mu_cr_min), shading="nearest",
                         cmap="viridis_r")
    fig.colorbar(mesh, ax=ax, label="mu_cr,min")
    stable = ~np.isfinite(smap.mu_cr_min)
    if stable.any():
        ax.scatter(kh[stable], k[stable], marker="x", color="0.4", label="stable up to mu_max")
    if smap.mu_cr_min.size <= 200:
        for (a, b), (i, j) in zip(zip(kh.ravel(), k.ravel()), smap.pairs.reshape(-1, 2)):
            if i:
                ax.annotate(f"{i}/{j}", (a, b), fontsize=6, ha="center", va="center", color="w")
    score = np.where(np.isfinite(smap.mu_cr_min), smap.mu_cr_min, np.inf)
    best = np.unravel_index(int(np.argmax(score)), score.shape)
    ax.plot(kh[best], k[best], "*", color=PALETTE[1], ms=16, mec="k", label="most stable")
    if nominal is not None:
        ax.plot(*nominal, "o", color="w", mec="k", ms=9, label="nominal")
    ax.legend(loc="upper right", fontsize=8)
    ax.set_xlabel("hydraulic stiffness k_h [N/m]")
    ax.set_ylabel("lining stiffness k (Eq. 12)")
    ax.set_title("stability map: smallest critical friction coefficient")
    return _save(fig, path)


def plot_uq(records: list[dict], fields: list[str], stats: dict, running: np.ndarray,
            folder: str | os.PathLike[str]) -> dict:
    """The figures of a robustness study (:mod:`brakefe.uq`) in ``folder``: the histogram of
    mu_cr,min (stable samples counted apart), squeal frequency against mu_cr,min coloured by the
    most influential field, and the running estimate of P(unstable) with its 95 % interval
    (``running``: (n, 3) rows of estimate, low, high over the evaluated samples in order,
    :func:`brakefe.uq.statistics.running_probability`)."""
    folder = Path(folder)
    ok = sorted((r for r in records if r["status"] == "ok"), key=lambda r: r["sample"])
    mu = np.array([np.nan if r["mu_cr_min"] is None else r["mu_cr_min"] for r in ok], dtype=float)
    out = {}
    fig, ax = _figure(figsize=(7, 4.5))
    finite = mu[np.isfinite(mu)]
    if finite.size:
        ax.hist(finite, bins=max(5, min(30, finite.size // 3)), color=PALETTE[0])
    ax.set_xlabel("mu_cr,min (converged)")
    ax.set_ylabel("samples")
    ax.set_title(f"{finite.size} of {len(ok)} samples unstable; {len(ok) - finite.size} stable up to mu_max")
    out["mu_cr_min_histogram"] = _save(fig, folder / "mu_cr_min_histogram.png")
    fig, ax = _figure(figsize=(7, 4.5))
    top = stats["most_influential_field"] or (fields[0] if fields else None)
    unstable = [r for r in ok if r["mu_cr_min"] is not None]
    if unstable and top is not None:
        sc = ax.scatter([r["mu_cr_min"] for r in unstable], [r["frequency_hz"] for r in unstable],
                        c=[r["values"][top] for r in unstable], cmap="viridis", s=18)
        fig.colorbar(sc, ax=ax, label=top)
    ax.set_xlabel("mu_cr,min")
    ax.set_ylabel("squeal frequency [Hz]")
    out["frequency_vs_mu_cr"] = _save(fig, folder / "frequency_vs_mu_cr.png")
    out["probability_convergence"] = _probability_convergence(running, folder / "probability_convergence.png")
    return out


def _probability_convergence(running: np.ndarray, path: Path) -> Path:
    """The running estimate of P(unstable) with its 95 % interval over the samples."""
    fig, ax = _figure(figsize=(7, 4.5))
    if len(running):
        n = np.arange(1, len(running) + 1)
        ax.fill_between(n, running[:, 1], running[:, 2], color=PALETTE[0], alpha=0.25, label="95 % interval")
        ax.plot(n, running[:, 0], color=PALETTE[0], label="P(unstable)")
        ax.legend()
    ax.set_xlabel("samples")
    ax.set_ylabel("P(unstable)")
    ax.set_ylim(0, 1)
    return _save(fig, path)


def plot_foreign_uq(ok: list[dict], parameter: str, running: np.ndarray, folder: str | os.PathLike[str]) -> dict:
    """The figures of a foreign model's robustness study (:mod:`brakefe.uq.foreign`) in
    ``folder``: each evaluated sample's largest real part in the band [1/s] against ``parameter``
    (coloured by that root's frequency, zero drawn), and the running estimate of P(unstable)."""
    folder = Path(folder)
    fig, ax = _figure(figsize=(7, 4.5))
    rated = [r for r in ok if r["growth_rate"] is not None]
    if rated:
        sc = ax.scatter([r["values"][parameter] for r in rated], [r["growth_rate"] for r in rated],
                        c=[r["frequency_hz"] for r in rated], cmap="viridis", s=18)
        fig.colorbar(sc, ax=ax, label="frequency of that root [Hz]")
    ax.axhline(0.0, color="k", lw=0.8)
    ax.set_xlabel(parameter)
    ax.set_ylabel("largest real part in the band [1/s]")
    return {"growth_vs_parameter": _save(fig, folder / "growth_vs_parameter.png"),
            "probability_convergence": _probability_convergence(running, folder / "probability_convergence.png")}


#: A transient's state in words (:class:`brakefe.analysis.transient.TransientSummary`).
STATE_WORDS = {"decays": "decays", "limit_cycle": "limit cycle",
               "irregular": "saturated by contact loss, irregular (several roots share the motion)",
               "grows": "still growing at the end"}


def _side_by_side(theta: np.ndarray, interface: np.ndarray) -> tuple[np.ndarray, bool]:
    """Angles [deg] of contact elements, each interface's unwrapped about its mean direction (a
    shoe at 180 deg is not cut in two) and moved clear of the ones before it by 10 deg where they
    overlap (a disc's two pads sit at one angle); and whether any was moved."""
    out, right, moved = np.degrees(theta), None, False
    for f in np.unique(interface):
        mine = interface == f
        centre = np.angle(np.exp(1j * theta[mine]).sum())
        out[mine] = np.degrees(centre + np.angle(np.exp(1j * (theta[mine] - centre))))
        if right is not None and out[mine].min() < right:
            out[mine] += right + 10.0 - out[mine].min()
            moved = True
        right = out[mine].max() if right is None else max(right, out[mine].max())
    return out, moved


def plot_transient(summary: "TransientSummary", grid: "ContactGrid", path: str | os.PathLike[str]) -> Path:
    """A transient at one mu in three panels: the RMS opening's envelope (relative to lift-off)
    against time with the CEA's fastest growth rate drawn from its start; the spectrum of the
    most-opening element over the last quarter with the CEA's unstable frequencies marked; the
    fraction of that time each contact element is open, on the friction surfaces (angle about
    the brake axis, axial position)."""
    fig, (ax1, ax2, ax3) = _figure(3, 1, figsize=(8, 11))
    t, env = summary.envelope_time, summary.envelope
    ax1.semilogy(t, env, color=PALETTE[0], lw=1.4, label="RMS opening / lift-off opening")
    if summary.modes and env.size:
        fastest = max(summary.modes, key=lambda m: m["cea_growth_rate"])
        ax1.semilogy(t, env[0] * np.exp(fastest["cea_growth_rate"] * (t - t[0])), color=PALETTE[1], ls="--",
                     lw=1.0, label=f"CEA growth {fastest['cea_growth_rate']:.1f} 1/s "
                                   f"({fastest['frequency_hz']:.0f} Hz)")
        ax1.set_ylim(0.3 * env.min(), 3 * max(env.max(), 1.0))
    ax1.axhline(1.0, color="k", lw=0.6, ls=":")
    ax1.set_xlabel("time [s]")
    ax1.set_ylabel("opening / lift-off opening")
    ax1.set_title(f"mu = {summary.mu:g}: {STATE_WORDS[summary.state]}")
    ax1.legend(fontsize=8, loc="lower right")
    ax2.semilogy(summary.spectrum_hz[1:], np.maximum(summary.spectrum[1:], 1e-300), color=PALETTE[0], lw=1.0)
    for n, m in enumerate(summary.modes):
        ax2.axvline(m["frequency_hz"], color=PALETTE[(n + 1) % len(PALETTE)], ls="--", lw=0.9,
                    label=f"CEA {m['frequency_hz']:.0f} Hz")
    if summary.modes:
        ax2.set_xlim(0, 2 * max(m["frequency_hz"] for m in summary.modes))
        ax2.legend(fontsize=8)
    ax2.set_xlabel("frequency [Hz]")
    ax2.set_ylabel("opening amplitude [m]")
    ax2.set_title(f"spectrum over the last quarter: dominant {summary.dominant_frequency_hz:.0f} Hz")
    angle, moved = _side_by_side(grid.theta, grid.interface)
    axial = np.abs(grid.normal[:, 2]).max() > 0.5  # a disc's pads: the elements by radius, else along the axis
    art = ax3.scatter(angle, 1e3 * (grid.radius if axial else grid.points[:, 2]), c=summary.open_fraction, s=6,
                      marker="s", cmap="viridis", vmin=0.0, vmax=max(float(summary.open_fraction.max()), 1e-3))
    fig.colorbar(art, ax=ax3, label="fraction of time open")
    ax3.set_xlabel("angle about the brake axis [deg]" + (" (interfaces side by side)" if moved else ""))
    ax3.set_ylabel("radius [mm]" if axial else "axial position [mm]")
    ax3.set_title("contact elements open over the last quarter")
    for ax in (ax1, ax2, ax3):
        ax.grid(True, alpha=0.3)
    return _save(fig, path)


def plot_quadratic_sweep(sweep: "QuadraticSweep", path: str | os.PathLike[str], title: str = "") -> Path:
    """A foreign model's eigenvalues along its parameter: frequency and real part of each tracked
    branch, growing stretches in red, onsets and ends marked."""
    import math

    fig, (top, bottom) = _figure(2, 1, figsize=(8, 7), sharex=True)
    p = sweep.values
    for b in range(sweep.branches.shape[1]):
        lam = sweep.branches[:, b]
        f, re = lam.imag / (2 * math.pi), lam.real
        top.plot(p, f, color="0.6", lw=0.8)
        bottom.plot(p, re, color="0.6", lw=0.8)
        growing = np.where(re > 0, f, np.nan)
        top.plot(p, growing, color="tab:red", lw=1.6)
        bottom.plot(p, np.where(re > 0, re, np.nan), color="tab:red", lw=1.6)
    for c in sweep.crossings:
        top.plot([c.value], [c.frequency_hz], "v" if c.kind == "onset" else "^", color="k", ms=6)
        bottom.axvline(c.value, color="k", lw=0.5, ls=":")
    bottom.axhline(0.0, color="k", lw=0.6)
    top.set_ylabel("frequency [Hz]")
    bottom.set_ylabel("real part [1/s]")
    bottom.set_xlabel(sweep.parameter)
    top.set_title(title or f"eigenvalues in {sweep.band_hz[0]:g}-{sweep.band_hz[1]:g} Hz along {sweep.parameter} "
                           f"({sum(c.kind == 'onset' for c in sweep.crossings)} onsets; red: growing)")
    return _save(fig, path)


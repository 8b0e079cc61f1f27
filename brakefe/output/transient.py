"""What ``brakefe transient`` writes: per friction value a compact history and a figure, then
``transient.json`` and ``transient.html`` (written atomically)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from brakefe.atomic import atomic_savez, atomic_write_text
from brakefe.output.plot import plot_transient
from brakefe.output.report import write_transient_report

if TYPE_CHECKING:
    from brakefe.analysis.transient import Transient, TransientSummary
    from brakefe.rom.reduction import ContactModes

__all__ = ["write_transient"]


def write_transient(found: list[tuple["Transient", "TransientSummary"]], contact: "ContactModes", settings: dict,
                    out: Path) -> dict:
    """Write the transients ``found`` (one per mu) of the brake with contact rows ``contact`` into
    the folder ``out``: ``history_mu<mu>.npz`` (time [s], the modal coordinates and velocities in
    float32, the opening [m] and the rotor's radial velocity [m/s] at the element that opens most),
    ``transient_mu<mu>.png``, ``transient.json`` (``settings`` and one record per mu) and
    ``transient.html``. Returns the JSON's content."""
    records = []
    for run, summary in found:
        tag = f"mu{summary.mu:.4f}"
        n = run.states.shape[0] // 2
        e = summary.loudest
        opening = (contact.rotor_radial[e] - contact.stator_radial[e]) @ run.states[:n]
        atomic_savez(out / f"history_{tag}.npz", time=run.time, q=run.states[:n].astype(np.float32),
                     qdot=run.states[n:].astype(np.float32), loudest_element=np.array(e),
                     opening_at_loudest=opening, rotor_velocity_at_loudest=contact.rotor_radial[e] @ run.states[n:])
        plot_transient(summary, contact.grid, out / f"transient_{tag}.png")
        records.append({**summary.record(), "integrator": run.stats, "history": f"history_{tag}.npz",
                        "figure": f"transient_{tag}.png"})
    data = {"settings": settings, "results": records}
    atomic_write_text(out / "transient.json", json.dumps(data, indent=2) + "\n")
    write_transient_report(data, out)
    return data

"""Mesh convergence of the instabilities: the whole-brake model with drum and shoe meshes refined
together (``brakefe convergence --coupled``).

At every level the mesh sizes of both components are the case's times a scale factor, the model
is built (cached) and analysed exactly as by ``brakefe run`` (every check included). The pairs of
the first level are followed through the others by the matching rule of every check
(:mod:`brakefe.analysis.matching`: shoe phase, squeal frequency, closest mu_cr) -- mode numbers
change with the mesh.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from brakefe.analysis.matching import closest, record_phase
from brakefe.fe.components import case_components, check_mesh_sizes, component
from brakefe.params import Case, CaseError
from brakefe.study.evaluation import evaluate

__all__ = ["CoupledConvergence", "coupled_convergence"]

_log = logging.getLogger(__name__)


@dataclass(frozen=True, eq=False)
class CoupledConvergence:
    """Instabilities of the whole-brake model at several joint mesh refinements.

    Attributes
    ----------
    scales
        Mesh-size factors, coarse to fine (1 = the case's sizes).
    mesh_sizes
        Element sizes [m] of the brake's components (rotor, stator) per level.
    n_dofs
        Free DOFs of the whole brake per level.
    levels
        The checked instabilities of each level (rows as in ``summary.json``).
    followed
        One row per pair of the first level that is converged there: its modes and phase, and per
        level the matching instability (``None`` where there is none): ``modes``, ``mu_cr``,
        ``frequency_hz``, ``converged``.
    """

    scales: np.ndarray
    mesh_sizes: list
    n_dofs: list
    levels: list
    followed: list

    def table(self) -> str:
        """CSV: pair and phase, then mu_cr, frequency [Hz] and converged flag per level."""
        head = ["pair", "phase"]
        for s in self.scales:
            head += [f"mu_cr@{s:g}", f"frequency_hz@{s:g}", f"converged@{s:g}"]
        lines = [",".join(head)]
        for row in self.followed:
            cells = [f"{row['modes'][0]}/{row['modes'][1]}", row["phase"]]
            for m in row["levels"]:
                cells += ["", "", ""] if m is None else [f"{m['mu_cr']:.6g}", f"{m['frequency_hz']:.2f}",
                                                         str(m["converged"]).lower()]
            lines.append(",".join(cells))
        return "\n".join(lines) + "\n"

    def largest_changes(self) -> list[tuple[float | None, float | None]]:
        """Per followed pair: the largest relative change of mu_cr and of the frequency between
        consecutive levels (None if the pair is missing at some level, or if its mu_cr moves away
        from 0, where a relative change has no meaning: a mode unstable without friction)."""
        out = []
        for row in self.followed:
            ms = row["levels"]
            if any(m is None for m in ms):
                out.append((None, None))
                continue
            mu = np.array([m["mu_cr"] for m in ms])
            f = np.array([m["frequency_hz"] for m in ms])
            dmu = np.abs(np.diff(mu))
            if np.any((mu[:-1] == 0) & (dmu > 0)):
                out.append((None, float(np.max(np.abs(np.diff(f)) / f[:-1]))))
                continue
            rel = np.divide(dmu, mu[:-1], out=np.zeros_like(dmu), where=mu[:-1] > 0)
            out.append((float(np.max(rel)), float(np.max(np.abs(np.diff(f)) / f[:-1]))))
        return out


def coupled_convergence(case: Case, scales: Sequence[float], *, cache=None) -> CoupledConvergence:
    """The instabilities of ``case``'s whole-brake model at mesh sizes ``scale x`` the case's."""
    if case.analysis.basis != "whole_brake":
        raise CaseError("convergence --coupled: analysis.basis must be 'whole_brake'")
    scales = np.asarray(scales, dtype=float)
    if scales.size < 2 or np.any(scales <= 0) or np.any(np.diff(scales) >= 0):
        raise CaseError(f"--sizes {scales.tolist()}: give >= 2 positive mesh-size factors, decreasing "
                        "(coarse to fine), e.g. 1,0.8")
    say = _log.info
    cases = []
    for s in scales:  # every component's mesh size times s
        level = case
        for c in map(component, case_components(case)):
            level = c.sized(level, float(c.size(case) * s))
        cases.append(level)
    for level in cases:  # every level refused before any work
        check_mesh_sizes(level)
    sizes, dofs, levels = [], [], []
    for s, level in zip(scales, cases):
        say(f"convergence: mesh sizes x {s:g} (" + ", ".join(
            f"{c} {component(c).size(level) * 1e3:.2f} mm" for c in case_components(case)) + ")")
        ev = evaluate(level, cache=cache)
        sizes.append(tuple(component(c).size(level) for c in case_components(case)))
        dofs.append(int(ev.stage.reduction.reconstruction.modes.shape[0]))
        levels.append(ev.checks.rows)
    followed = []
    for row in (r for r in levels[0] if r["converged"]):
        phase = row["phases"][0]
        matches = []
        for rows in levels:
            i = closest(row["frequency_hz"], row["mu_cr"], record_phase(row),
                        [(r["frequency_hz"], r["mu_cr"], record_phase(r)) for r in rows])
            matches.append(None if i is None else {k: rows[i][k] for k in ("modes", "mu_cr", "frequency_hz",
                                                                          "converged")})
        followed.append({"modes": row["modes"], "phase": phase, "levels": matches})
    return CoupledConvergence(scales, sizes, dofs, levels, followed)

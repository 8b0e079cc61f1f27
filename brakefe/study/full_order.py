"""Every instability of a run held against the whole FE brake: its full-order residual.

The squeal mode of each instability of the model on the whole brake's coupled modes, expanded on
the FE DOFs, and its root are put into the full non-symmetric problem (K(mu) - s M) u at the
onset (:func:`brakefe.analysis.onset_error.squeal_mode_residual`: the residual in the energy's
dual norm, relative): small where the whole brake has that root, large where the reduction made
one up. The residuals are cached beside the model (keyed on its inputs, the instabilities and
the code), so a warm run assembles nothing.
"""

from __future__ import annotations

import os
import time

import numpy as np
import scipy.sparse as sp

from brakefe.analysis.onset_error import squeal_mode_residual
from brakefe.fe.store import cached, canonical_json, entry_path, read_npz, software, write_entry
from brakefe.params import Case
from brakefe.rom.reductors.whole_brake import reference_inputs
from brakefe.study.stage import ModelStage

__all__ = ["full_order_residuals"]


def full_order_residuals(case: Case, st: ModelStage, instabilities: list[tuple[float, float]],
                         cache: str | os.PathLike[str] | None = None) -> tuple[list[float | None], float]:
    """The relative full-order residual [-] of the squeal mode of each ``(mu_cr, frequency_hz)``
    of the undamped model of ``st`` (the whole brake's coupled modes; None on the paper's basis,
    whose fields are on the component meshes: its instabilities are checked against the whole
    brake's model instead), and the seconds it took (0 from the cache)."""
    if st.basis != "whole_brake" or not instabilities:
        return [None] * len(instabilities), 0.0
    inputs = {"kind": "full-order residuals", "reference": reference_inputs(case), "software": software("study"),
              "instabilities": [[float(m), float(f)] for m, f in instabilities]}
    t0 = time.perf_counter()

    def build() -> np.ndarray:
        system = st.whole_system(case)
        modes = st.reference.reduction.reconstruction.modes
        solve = _ClassSolve(st.whole_solvers(case))
        model = st.undamped().model
        k0, friction = system.stiffness(0.0), sp.csr_matrix(system.k * system.b1)
        return np.array([squeal_mode_residual(model, modes, k0, friction, system.mass, solve, m, f)
                         for m, f in instabilities])

    def load(path):
        d = read_npz(path, "full-order residuals")
        if str(d.get("inputs")) != canonical_json(inputs) or d["residuals"].shape != (len(instabilities),):
            raise ValueError(f"{path}: made from other inputs")
        return d["residuals"]

    values, hit = cached(entry_path(cache, "residuals", inputs), load, build,
                         lambda v, p: write_entry(p, {"residuals": v}, inputs))
    return [float(v) for v in values], 0.0 if hit else time.perf_counter() - t0


class _ClassSolve:
    """(K0 - sigma M)^-1 on the free DOFs from the factorisation of each half-turn class
    (:meth:`brakefe.study.stage.ModelStage.whole_solvers`)."""

    def __init__(self, solvers: list):
        self.solvers = solvers

    def matmat(self, b: np.ndarray) -> np.ndarray:
        out = np.zeros_like(b)
        for _, t, solve in self.solvers:
            out += solve.matmat(b) if t is None else t @ solve.matmat(t.T @ b)
        return out

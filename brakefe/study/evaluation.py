"""The one evaluation of a case: model stage -> stability -> every instability checked -> headline.

``brakefe run``, the comparison of a damped brake without its damping, every robustness sample
and every level of the coupled mesh-convergence study evaluate their case here, so the number
each reports is the number ``brakefe run`` would report for that case.
"""

from __future__ import annotations

import os
import time
from dataclasses import dataclass, field

import numpy as np

from brakefe.analysis.stability import StabilityResult, stability_analysis
from brakefe.params import Case
from brakefe.study.stage import ModelStage, model_stage
from brakefe.study.trust import Checks, checked_instabilities, headline

__all__ = ["Evaluation", "evaluate", "friction_grid", "study_grid"]

def friction_grid(case: Case) -> np.ndarray:
    """The friction coefficients [-] at which a case is analysed (``analysis.mu_min``,
    ``mu_max``, ``mu_steps``)."""
    a = case.analysis
    return np.linspace(a.mu_min, a.mu_max, a.mu_steps)


def study_grid(case: Case) -> np.ndarray:
    """The friction coefficients [-] of each point of a parameter study (``analysis.mu_min``,
    ``mu_max``, ``sweep_mu_steps``: coarser than a run's, every onset refined by root finding)."""
    a = case.analysis
    return np.linspace(a.mu_min, a.mu_max, a.sweep_mu_steps)


@dataclass(frozen=True, eq=False)
class Evaluation:
    """A case evaluated as ``brakefe run`` evaluates it.

    Attributes
    ----------
    case
        The case.
    stage
        Its model stage (:class:`brakefe.study.stage.ModelStage`).
    mu
        The friction grid [-] of the analysis.
    result
        The tracked spectrum over ``mu`` (:class:`brakefe.analysis.stability.StabilityResult`).
    checks
        Every instability with its checks (:class:`brakefe.study.trust.Checks`).
    seconds
        Wall time [s] of the stages run here: ``model`` (if the stage was made here), ``cea``,
        ``checks``.
    """

    case: Case
    stage: ModelStage
    mu: np.ndarray
    result: StabilityResult
    checks: Checks
    seconds: dict = field(default_factory=dict)

    @property
    def headline(self) -> dict | None:
        """The converged instability of smallest mu_cr (its ``summary.json`` row), or None."""
        return headline(self.checks.rows)

    @property
    def mu_cr_min(self) -> float | None:
        """mu_cr [-] of the headline, or None if no instability is converged."""
        top = self.headline
        return None if top is None else top["mu_cr"]

    @property
    def converged(self) -> list[dict]:
        """The rows of the converged instabilities."""
        return [r for r in self.checks.rows if r["converged"]]


def evaluate(case: Case, stage: ModelStage | None = None, cache: str | os.PathLike[str] | None = None,
             *, workers: int | None = None) -> Evaluation:
    """Evaluate ``case``: its model stage (``stage`` if given, made from the case and the cache
    otherwise), the complex eigenvalue analysis over its friction range, every instability
    checked by the trust rule (:func:`brakefe.study.trust.checked_instabilities`).

    Parameters
    ----------
    case
        The case.
    stage
        Its model stage, if the caller has it (a run writes the stage's files before the
        analysis; a robustness sample makes its stage on the study's basis).
    cache
        Cache folder of the component modes and models (None: the default).
    workers
        Threads of the friction sweep (None: all cores; 1 inside a worker process).
    """
    seconds: dict[str, float] = {}

    def timed(name: str, work):
        start = time.perf_counter()
        value = work()
        seconds[name] = time.perf_counter() - start
        return value

    if stage is None:
        stage = timed("model", lambda: model_stage(case, cache))
    mu = friction_grid(case)
    result = timed("cea", lambda: stability_analysis(stage.model, mu, workers=workers))
    checks = timed("checks", lambda: checked_instabilities(case, stage, result, mu, cache))
    return Evaluation(case, stage, mu, result, checks, seconds)

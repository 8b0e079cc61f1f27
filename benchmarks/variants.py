"""Variants of a case evaluated as ``brakefe run`` evaluates one (the studies of the lining's and
the pad's profiles, the pad's modulus, the meshes): each variant's headline and its converged
instabilities, printed as they come."""

from __future__ import annotations

import json
import os
import platform
import time

from brakefe.params import Case, with_overrides
from brakefe.study.evaluation import evaluate
from brakefe.study.stage import model_stage


def machine() -> str:
    """The machine the figures are made on, in words."""
    return f"{platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}"


def evaluate_variants(base: Case, variants: list[tuple[str, list[str]]]) -> list[dict]:
    """``(name, overrides)`` of ``base`` each evaluated (:func:`brakefe.study.evaluation.evaluate`,
    every instability checked): its headline mu_cr,min, pair, squeal frequency [Hz] and phases,
    its converged instabilities and the seconds it took."""
    rows = []
    for name, overrides in variants:
        case = with_overrides(base, overrides)
        t0 = time.perf_counter()
        result = evaluate(case, model_stage(case))
        top = result.headline or {}
        rows.append({"variant": name, "overrides": overrides, "mu_cr_min": top.get("mu_cr"),
                     "modes": top.get("modes"), "frequency_hz": top.get("frequency_hz"), "phases": top.get("phases"),
                     "converged": [{k: r[k] for k in ("modes", "mu_cr", "frequency_hz")} for r in result.converged],
                     "seconds": time.perf_counter() - t0})
        print(json.dumps(rows[-1]), flush=True)
    return rows

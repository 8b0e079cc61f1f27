"""How long the long stages of a run are expected to take: said on the console as each starts.

Each stage's last measured wall time on this machine is kept beside the cache
(``stage_seconds.json``) with the size of the work it did: the brake's elements (estimated from the
case, :func:`brakefe.fe.components.estimated_elements`, over every part) times its coupled modes.
A stage is expected to take that time scaled by the ratio of sizes to the power SCALING (the
coarse test brake, 55 x less work than the nominal one, took 9-10 x less time in each stage:
fixed costs and dense work weigh more on small brakes); before any measurement on this machine,
from the nominal brake's own figures (:data:`NOMINAL`, measured on this project's machine kind). A stage whose
result is in the cache takes a few seconds instead; the message says which it expects where it
can tell (the whole-brake model).
"""

from __future__ import annotations

import json
import os
from pathlib import Path

from brakefe.atomic import atomic_write_text
from brakefe.fe.components import estimated_elements
from brakefe.fe.store import cache_dir
from brakefe.fom.brake import brake_assembly
from brakefe.params import Case

__all__ = ["NOMINAL", "SCALING", "expected_seconds", "expectation_text", "record_seconds", "work_size"]

#: The nominal drum brake's cold stages [s] and its work size (:func:`work_size`): 2026-12-24,
#: AMD EPYC x86_64, 2 cores, idle (README, "Run time of the nominal case").
NOMINAL = {"size": 45_424.3 * 200, "model": 68.2, "full_order_residuals": 8.1, "lining_stiffness_map": 65.2}
#: Exponent of the size ratio in an expectation (see the module notes).
SCALING = 0.6
#: The file of the last measurements, in the cache folder.
FILE = "stage_seconds.json"


def work_size(case: Case) -> float:
    """The size of a run's FE work: the estimated elements of every part times the coupled modes."""
    parts = brake_assembly(case).parts
    return sum(estimated_elements(case, p.component) for p in parts) * case.analysis.full_order_modes


def _history(cache: str | os.PathLike[str] | None) -> dict:
    path = (Path(cache) if cache is not None else cache_dir()) / FILE
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return {}


def expected_seconds(stage: str, case: Case, cache: str | os.PathLike[str] | None = None) -> tuple[float, str] | None:
    """The expected wall time [s] of ``stage`` of a cold run of ``case`` and where the figure comes
    from, or None for a stage with no figure."""
    size = work_size(case)
    last = _history(cache).get(stage)
    if last and last.get("size"):
        return last["seconds"] * (size / last["size"]) ** SCALING, "the last run on this machine"
    if stage in NOMINAL:
        return NOMINAL[stage] * (size / NOMINAL["size"]) ** SCALING, "the nominal brake's figure on a 2-core machine"
    return None


def expectation_text(stage: str, case: Case, cache: str | os.PathLike[str] | None = None,
                     cached: bool = False) -> str:
    """The console's words at the start of ``stage`` (empty without a figure)."""
    if cached:
        return f"{stage}: from the cache, a few seconds"
    found = expected_seconds(stage, case, cache)
    if found is None:
        return ""
    seconds, source = found
    return f"{stage}: expected about {seconds:.0f} s ({source}; less where its result is cached)"


def record_seconds(stage: str, case: Case, seconds: float, cache: str | os.PathLike[str] | None = None) -> None:
    """Keep ``seconds`` of a stage that did its work (not loaded from the cache) for the next
    expectation; a cache folder that cannot be written is left as it is."""
    folder = Path(cache) if cache is not None else cache_dir()
    history = _history(cache)
    history[stage] = {"size": work_size(case), "seconds": float(seconds)}
    try:
        folder.mkdir(parents=True, exist_ok=True)
        atomic_write_text(folder / FILE, json.dumps(history, indent=2) + "\n")
    except OSError:
        pass

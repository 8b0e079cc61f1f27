"""One sample of a robustness study, evaluated as ``brakefe run`` evaluates its case.

A sample is the base case with its varied fields set (``section.key=value``). In a study whose
fields reach only the whole brake's stiffness (springs, moduli: :data:`brakefe.rom.reductors.parametric.
VARIABLE_FIELDS`) and damping, its model stage is made on the study's parametric basis
(:func:`brakefe.study.verified.parametric_stage`; the study checks it against exact samples).
Otherwise its model comes
from :func:`brakefe.study.stage.model_stage`, so FE work happens only where the sampled fields
reach a component or the whole brake (the cache serves the rest), except that a sample whose
varied fields are all model parameters (:data:`brakefe.affine.PARAMETERS`: k, support
stiffnesses, damping) and leave the whole-brake model's inputs unchanged takes the base stage
with those values (:meth:`~brakefe.study.stage.ModelStage.with_parameters`): one small
eigen-analysis, and equal to a new stage because none of its bases depends on them. Then the
case is evaluated on that stage by :func:`brakefe.study.evaluation.evaluate`, as ``brakefe run``
evaluates it: its headline mu_cr,min is the number ``brakefe run`` would report.

A sample whose case is invalid, or whose evaluation fails, is a record with its reason.
"""

from __future__ import annotations

import functools
import hashlib
import json
import time
import traceback
from dataclasses import dataclass

from threadpoolctl import threadpool_limits

from brakefe.affine import FIELD_PARAMETERS
from brakefe.errors import BrakefeError
from brakefe.fe.store import software
from brakefe.fe.components import check_mesh_sizes
from brakefe.parallel import in_process
from brakefe.params import Case, CaseError, loads_case, with_overrides
from brakefe.rom.model import ModelError
from brakefe.rom.reductors.whole_brake import reference_inputs
from brakefe.study.stage import ModelStage, model_stage
from brakefe.study.verified import parametric_stage, stage_basis

__all__ = ["Sample", "evaluate", "memory_estimate", "BYTES_PER_ELEMENT"]

#: Peak memory of a sample per estimated element of its meshes (drum + shoe) [bytes]: the nominal
#: whole brake (30,300 estimated elements) peaks at 4.5 GB cold (README, run time table).
BYTES_PER_ELEMENT = 150e3
#: Memory of a sample besides (interpreter, libraries, a cached model) [bytes].
BASE_BYTES = 0.5e9



@dataclass(frozen=True)
class Sample:
    """One sample: its number, the base case (TOML text) and its field values.

    Every task evaluates with one BLAS thread whatever the cluster: multi-threaded BLAS and
    PARDISO may sum in another order, and a sample's digits must not depend on the workers.

    Attributes
    ----------
    index
        0-based sample number in the study's sequence.
    base
        The base case as TOML (:func:`brakefe.params.dumps_case`).
    values
        ``section.key`` -> value of every varied field.
    cache
        Cache folder of the workers (None: their default).
    basis
        The study's parametric basis (JSON: ``halves``, case field -> half range, and
        ``snapshots``, :func:`brakefe.study.verified.stage_basis`) on which the sample's model
        stage is made, or ``""``: a model stage of its own (an exact re-solve).
    """

    index: int
    base: str
    values: tuple[tuple[str, float], ...]
    cache: str | None = None
    basis: str = ""

    @functools.cached_property
    def key(self) -> str:
        """Content hash of what the result depends on (base case, values, basis, and the code and
        libraries that evaluate it, :func:`brakefe.fe.store.software`): the Dask task key and the
        name of the record, so a finished sample is never computed twice, and a sample made by
        other code never resumed."""
        what = {"base": self.base, "values": self.values, "software": software("uq")}
        if self.basis:
            what["basis"] = self.basis
        return hashlib.sha256(json.dumps(what, sort_keys=True).encode()).hexdigest()[:32]

    def case(self) -> Case:
        """The sample's case (CaseError, naming the field, if a value is not allowed)."""
        return with_overrides(loads_case(self.base, "the study's base case"),
                              [f"{k}={v!r}" for k, v in self.values])

    def record(self, status: str, top: dict | None = None, seconds: float | None = None) -> dict:
        """Its record: ``sample``, ``key``, ``values``, ``mu_cr_min``, ``frequency_hz`` and
        ``modes`` of the headline instability ``top`` (None if none), ``status``, and the wall
        time [s] its evaluation took in its worker (``seconds``; None where it was refused)."""
        return {"sample": self.index, "key": self.key, "values": dict(self.values),
                "mu_cr_min": None if top is None else top["mu_cr"],
                "frequency_hz": None if top is None else top["frequency_hz"],
                "modes": None if top is None else top["modes"], "status": status, "seconds": seconds}


def memory_estimate(case: Case) -> float:
    """Peak memory [bytes] a sample of ``case`` may need (an FE solve of its meshes), for the
    Dask scheduler (:func:`brakefe.uq.engine.run_tasks`)."""
    from brakefe.fe.components import case_components, estimated_elements

    return BASE_BYTES + BYTES_PER_ELEMENT * sum(estimated_elements(case, c) for c in case_components(case))


@functools.lru_cache(maxsize=4)
def _base_stage(base: str, cache: str | None) -> tuple[Case, ModelStage]:
    case = loads_case(base, "the study's base case")
    return case, model_stage(case, cache)


@functools.lru_cache(maxsize=2)
def _stage_bases(base: str, basis: str, cache: str | None):
    case, st = _base_stage(base, cache)
    spec = json.loads(basis)
    return stage_basis(case, st, spec["halves"], tuple(spec["snapshots"]), cache)[:2]


def _stage(case: Case, sample: Sample) -> ModelStage:
    """The sample's model stage: on the study's parametric basis if it has one; the base stage
    with new parameter values where that equals a new stage (see the module notes); else a
    stage of its own."""
    if sample.basis:
        base_case, st = _base_stage(sample.base, sample.cache)
        return parametric_stage(base_case, st, _stage_bases(sample.base, sample.basis, sample.cache), case)
    names = [FIELD_PARAMETERS.get(f) for f, _ in sample.values]
    if all(names):
        base_case, st = _base_stage(sample.base, sample.cache)
        same_fe = (st.reference is None and case.analysis.basis == "paper") or (
            reference_inputs(case) == reference_inputs(base_case))
        if same_fe:
            try:
                return st.with_parameters(**{n: v for n, (_, v) in zip(names, sample.values)})
            except ModelError:  # a parameter the base model lacks (a damping term that is zero there)
                pass
    return model_stage(case, sample.cache)


def evaluate(sample: Sample) -> dict:
    """The record of one sample (:meth:`Sample.record`): status ``"ok"``, or ``"invalid: ..."``
    with the error naming the field for an invalid case, or ``"failed: ..."`` with the error and
    where it arose."""
    from brakefe.study.evaluation import evaluate

    start = time.perf_counter()
    try:
        case = sample.case()
        check_mesh_sizes(case)
        with threadpool_limits(limits=1), in_process():
            top = evaluate(case, _stage(case, sample), sample.cache).headline
        return sample.record("ok", top, time.perf_counter() - start)
    except (CaseError, BrakefeError) as exc:
        return sample.record(f"invalid: {exc}")
    except Exception as exc:  # noqa: BLE001 -- a failed sample is a result, the study goes on
        last = traceback.extract_tb(exc.__traceback__)[-1]
        return sample.record(f"failed: {type(exc).__name__}: {exc} ({last.filename}:{last.lineno})",
                             seconds=time.perf_counter() - start)

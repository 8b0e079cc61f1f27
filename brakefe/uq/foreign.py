"""Robustness studies of a model from another FE code: ``brakefe uq MODEL.toml --vary NAME=DIST``.

A sample is the model at its parameter values, the varied ones drawn (:mod:`brakefe.uq.
sampling`, :mod:`brakefe.uq.distributions`; a varied name is one of the model file's
parameters) and the others nominal; it is unstable when an eigenvalue in the band has a positive
real part (:func:`brakefe.analysis.quadratic.quadratic_roots`). Its record keeps the largest
real part in the band (``growth_rate`` [1/s]), the frequency of that root and of the most
unstable one, and the roots in the band.

On the full model each sample is one sparse (or dense) solve. With ``reduce="pod"`` the study
first solves the full model at ``snapshots`` points of a Latin hypercube over the varied
parameters' 0.1-99.9 % quantile box (the nominal values for the others) and evaluates every
sample on the POD of their eigenvectors in the band (:func:`brakefe.analysis.quadratic_sweep.
pod_at`): a small dense problem. Its error is stated, not assumed: :data:`~brakefe.uq.study.
CHECKS_PER_ROUND` samples (those farthest apart and from the middle) are also evaluated on the
full model, and ``uq.json`` gives their eigenvalue error (the relative metric of
:mod:`brakefe.analysis.quadratic_sweep`) and whether their verdicts agree.

The folder is a study folder like a case's (:mod:`brakefe.uq.study`): records written as they
finish, ``--resume``, ``samples.csv``, ``uq.json``, figures and ``uq.html`` (verdict first), each
written atomically. Samples run as Dask tasks (:func:`brakefe.uq.engine.run_tasks`); the reduced
model travels with each task, the full model is read once per worker process.
"""

from __future__ import annotations

import functools
import hashlib
import json
import os
import time
import traceback
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy.stats import qmc
from threadpoolctl import threadpool_limits

from brakefe import __version__
from brakefe.atomic import atomic_write_text
from brakefe.analysis.quadratic import QuadraticRoots
from brakefe.errors import BrakefeError
from brakefe.fe.store import software
from brakefe.fom.foreign import ForeignModel, ForeignModelError, load_foreign_model
from brakefe.uq.distributions import Distribution
from brakefe.uq.sampling import probabilities
from brakefe.uq.statistics import band_probabilities, rank_sensitivity, running_probability, wilson_interval
from brakefe.uq.study import (BAND_WIDTH_HZ, CHECKS_PER_ROUND, evaluate_samples, open_study_folder, spread,
                              status_kind, write_page)

__all__ = ["ForeignSample", "ForeignStudy", "evaluate_foreign", "run_foreign_study", "REDUCTIONS"]

#: How the samples' model is made: the full model, or a POD of its eigenvectors at snapshots.
REDUCTIONS = ("full", "pod")
#: Quantiles of the largest real part reported.
QUANTILES = (0.05, 0.25, 0.5, 0.75, 0.95)
#: What to read from each figure of ``uq.html``.
CAPTIONS = {
    "growth_vs_parameter": "How far from stability each sample is: the largest real part of an eigenvalue in "
                           "the band (above zero: it grows, the model squeals) against the most influential "
                           "parameter, coloured by that root's frequency.",
    "probability_convergence": "Whether N is enough: the running estimate of P(unstable) with its 95 % interval.",
}


@dataclass(frozen=True)
class ForeignSample:
    """One sample of a foreign model's study.

    Attributes
    ----------
    index
        0-based sample number in the study's sequence.
    model
        The model file (absolute path).
    digest
        sha256 of the model file and every matrix file it names (:func:`model_digest`).
    values
        (parameter, value) of every varied parameter.
    band
        The frequency band [Hz] of the eigenvalues judged.
    reduced
        The study's reduced model, or None: the full model.
    reduction
        An identifier of ``reduced`` (part of the key; "" for the full model).
    """

    index: int
    model: str
    digest: str
    values: tuple[tuple[str, float], ...]
    band: tuple[float, float]
    reduced: ForeignModel | None = field(default=None, compare=False, repr=False)
    reduction: str = ""

    @functools.cached_property
    def key(self) -> str:
        """Content hash of what the result depends on (and the code and libraries that evaluate it,
        :func:`brakefe.fe.store.software`): the Dask task key and the record's name."""
        what = {"model": self.digest, "values": self.values, "band": self.band, "reduction": self.reduction,
                "software": software("uq")}
        return hashlib.sha256(json.dumps(what, sort_keys=True).encode()).hexdigest()[:32]

    def record(self, status: str, roots: QuadraticRoots | None = None, seconds: float | None = None) -> dict:
        """Its record: ``sample``, ``key``, ``values``, ``on`` (full / reduced), ``status``, and
        from its eigenvalues in the band (``roots``): ``unstable`` (any growing beyond
        round-off, :attr:`~brakefe.analysis.quadratic.QuadraticRoots.unstable`),
        ``unstable_count``, ``growth_rate`` (the largest real part [1/s]) and ``frequency_hz``
        (of that root), ``roots`` ([real, imag] [1/s]); ``seconds`` of its evaluation."""
        lam = np.zeros(0, complex) if roots is None else roots.eigenvalues
        top = int(np.argmax(lam.real)) if lam.size else None
        return {"sample": self.index, "key": self.key, "values": dict(self.values),
                "on": "full" if self.reduced is None else "reduced", "status": status,
                "unstable": None if roots is None else bool(np.any(roots.unstable)),
                "unstable_count": None if roots is None else int(np.sum(roots.unstable)),
                "growth_rate": None if top is None else float(lam[top].real),
                "frequency_hz": None if top is None else float(lam[top].imag / (2 * np.pi)),
                "roots": [[float(v.real), float(v.imag)] for v in lam], "seconds": seconds}


def model_digest(model: ForeignModel) -> str:
    """sha256 of a model file's bytes and of every matrix file it names (sorted by path)."""
    path = Path(model.path)
    files = sorted({path.resolve(), *(t.source.resolve() for s in ("mass", "damping", "stiffness")
                                      for t in getattr(model, s))})
    h = hashlib.sha256()
    for f in files:
        h.update(str(f.name).encode())
        h.update(f.read_bytes())
    return h.hexdigest()


@functools.lru_cache(maxsize=2)
def _full_model(path: str, digest: str) -> ForeignModel:
    """The model file read once per process (``digest``: a changed file is read again)."""
    return load_foreign_model(path)


def evaluate_foreign(sample: ForeignSample) -> dict:
    """The record of one sample (:meth:`ForeignSample.record`): status ``"ok"``, ``"invalid:
    ..."`` (the model refuses its values), or ``"failed: ..."`` with the error and where."""
    from brakefe.analysis.quadratic import quadratic_roots

    start = time.perf_counter()
    try:
        with threadpool_limits(limits=1):
            model = sample.reduced if sample.reduced is not None else _full_model(sample.model, sample.digest)
            roots = quadratic_roots(model, model.values(**dict(sample.values)), sample.band, with_sensitivities=False)
        return sample.record("ok", roots, time.perf_counter() - start)
    except BrakefeError as exc:
        return sample.record(f"invalid: {exc}")
    except Exception as exc:  # noqa: BLE001 -- a failed sample is a result, the study goes on
        last = traceback.extract_tb(exc.__traceback__)[-1]
        return sample.record(f"failed: {type(exc).__name__}: {exc} ({last.filename}:{last.lineno})",
                             seconds=time.perf_counter() - start)


@dataclass(frozen=True)
class ForeignStudy:
    """What a foreign model's study samples.

    Attributes
    ----------
    model
        The model file.
    vary
        The varied parameters (``Distribution.field`` a parameter's name).
    n_samples, seed, method
        As for a case's study (:class:`brakefe.uq.study.Study`).
    band
        The frequency band [Hz] of the eigenvalues judged.
    reduce
        ``"full"`` or ``"pod"`` (module docstring).
    snapshots
        POD: the full solves its basis is made of.
    tol
        POD: relative singular value kept.
    """

    model: Path
    vary: tuple[Distribution, ...]
    n_samples: int
    seed: int
    band: tuple[float, float]
    method: str = "mc"
    reduce: str = "full"
    snapshots: int = 6
    tol: float = 1e-10

    def draws(self) -> list[tuple[tuple[str, float], ...]]:
        """The varied values of every sample, in sequence order."""
        u = probabilities(self.n_samples, len(self.vary), self.seed, self.method)
        return [tuple((d.field, float(d.value(u[i, j]))) for j, d in enumerate(self.vary))
                for i in range(self.n_samples)]

    def snapshot_points(self) -> list[dict]:
        """POD: a Latin hypercube of :attr:`snapshots` points over the varied parameters'
        0.1-99.9 % quantiles (seeded by the study's seed)."""
        u = qmc.LatinHypercube(d=len(self.vary), seed=self.seed + 1).random(self.snapshots)
        lo = np.array([float(d.value(0.001)) for d in self.vary])
        hi = np.array([float(d.value(0.999)) for d in self.vary])
        return [{d.field: float(v) for d, v in zip(self.vary, lo + (hi - lo) * row)} for row in u]


def _check_study(study: ForeignStudy, model: ForeignModel) -> None:
    unknown = [d.field for d in study.vary if d.field not in model.parameters]
    if unknown:
        raise ForeignModelError(f"--vary {unknown}: not parameters of {study.model} (its parameters: "
                                f"{sorted(model.parameters)})")
    names = [d.field for d in study.vary]
    if len(set(names)) != len(names):
        raise ForeignModelError(f"--vary: each parameter once, got {names}")
    if study.reduce not in REDUCTIONS:
        raise ForeignModelError(f"reduction {study.reduce!r}: one of {REDUCTIONS}")
    if study.reduce == "pod" and study.snapshots < 2:
        raise ForeignModelError(f"--snapshots {study.snapshots}: a POD needs at least 2")


def run_foreign_study(study: ForeignStudy, out: str | os.PathLike[str], *, workers: int | None = None,
                      scheduler: str | None = None, resume: bool = False) -> dict:
    """Run ``study`` into the folder ``out`` (module docstring); returns ``uq.json``'s content.

    Raises
    ------
    ForeignModelError
        A varied name that is not a parameter of the model, one varied twice, an unknown
        reduction (before any solve).
    """
    model = load_foreign_model(study.model)
    _check_study(study, model)
    out, store, records = open_study_folder(out, resume)
    start = time.perf_counter()
    digest = model_digest(model)
    path = str(Path(study.model).resolve())
    full = [ForeignSample(i, path, digest, v, study.band) for i, v in enumerate(study.draws())]
    reduction = {"kind": "full", "statement": f"every sample on the full model ({model.n} DOFs)"}
    samples, twins = full, []
    if study.reduce == "pod":
        from brakefe.analysis.quadratic_sweep import pod_at

        t0 = time.perf_counter()
        pod = pod_at(model, study.band, [model.values(**p) for p in study.snapshot_points()], study.tol)
        built = time.perf_counter() - t0
        tag = hashlib.sha256(pod.basis.tobytes()).hexdigest()[:16]
        samples = [ForeignSample(s.index, path, digest, s.values, study.band, pod.model, f"pod-{tag}") for s in full]
        picks = spread(samples, [], CHECKS_PER_ROUND)
        twins = [full[i] for i in picks]
        reduction = {"kind": "pod", "dimension": int(pod.basis.shape[1]), "full_dimension": model.n,
                     "snapshots": list(pod.snapshot_values), "tolerance": study.tol, "basis_seconds": built}
    evaluate_samples(samples + twins, records, store, workers, scheduler, task=evaluate_foreign, memory=None)
    if twins:
        reduction.update(_checks(samples, twins, records, model.n, reduction["dimension"]))
    ordered = [records[s.key] for s in samples]
    return _write(study, out, ordered, reduction, time.perf_counter() - start, workers, scheduler)


def _checks(samples: list[ForeignSample], twins: list[ForeignSample], records: dict, n: int, dimension: int) -> dict:
    """The reduced model against the full one at the checked samples (``uq.json``'s ``basis``)."""
    from brakefe.analysis.quadratic_sweep import eigenvalue_error

    checks = []
    for twin in twins:
        mine, truth = records[samples[twin.index].key], records[twin.key]
        if status_kind(mine["status"]) != "ok" or status_kind(truth["status"]) != "ok":
            checks.append({"sample": twin.index, "status": [mine["status"], truth["status"]]})
            continue
        lam, lam_r = (np.array([complex(*r) for r in rec["roots"]]) for rec in (truth, mine))
        checks.append({"sample": twin.index, "values": mine["values"], "eigenvalue_error": eigenvalue_error(lam, lam_r),
                       "unstable": mine["unstable"], "full_unstable": truth["unstable"],
                       "growth_rate": mine["growth_rate"], "full_growth_rate": truth["growth_rate"],
                       "seconds": mine["seconds"], "full_seconds": truth["seconds"]})
    errors = [c["eigenvalue_error"] for c in checks if "eigenvalue_error" in c]
    agree = all(c["unstable"] == c["full_unstable"] for c in checks if "eigenvalue_error" in c)
    worst = max(errors, default=None)
    statement = (f"every sample on a POD of {dimension} vectors from the "
                 f"full model's eigenvectors in the band at the snapshots; "
                 + ("no check could be evaluated" if worst is None else
                    f"{len(errors)} sample(s) also solved on the full model ({n} DOFs): eigenvalue error "
                    f"{worst:.1e}, verdicts {'agree' if agree else 'DIFFER'}"))
    return {"checks": checks, "max_eigenvalue_error": worst, "verdicts_agree": agree, "statement": statement}


def _finite(value: float) -> float | None:
    """A number for JSON: None for a sample without a root in the band (-inf)."""
    return float(value) if np.isfinite(value) else None


def _write(study: ForeignStudy, out: Path, records: list[dict], reduction: dict, wall: float,
           workers: int | None, scheduler: str | None) -> dict:
    import csv
    import io

    fields = [d.field for d in study.vary]
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(["sample", *fields, "unstable", "growth_rate", "frequency_hz", "status"])
    for r in records:
        w.writerow([r["sample"], *(repr(r["values"][f]) for f in fields),
                    "" if r["unstable"] is None else int(r["unstable"]),
                    "" if r["growth_rate"] is None else repr(r["growth_rate"]),
                    "" if r["frequency_hz"] is None else repr(r["frequency_hz"]), r["status"]])
    atomic_write_text(out / "samples.csv", buf.getvalue())
    ok = sorted((r for r in records if r["status"] == "ok"), key=lambda r: r["sample"])
    n = len(ok)
    k = sum(bool(r["unstable"]) for r in ok)
    growth = np.array([-np.inf if r["growth_rate"] is None else r["growth_rate"] for r in ok])
    sensitivity, top = rank_sensitivity(ok, fields, growth)
    edges = np.arange(study.band[0], study.band[1] + BAND_WIDTH_HZ, BAND_WIDTH_HZ)
    freqs = np.array([r["frequency_hz"] for r in ok if r["unstable"]], dtype=float)
    summary = {
        "version": __version__, "model": str(study.model), "band_hz": list(study.band),
        "vary": [d.text for d in study.vary], "method": study.method, "seed": study.seed,
        "n_samples": len(records), "n_evaluated": n,
        "n_failed": sum(status_kind(r["status"]) == "failed" for r in records),
        "n_invalid": sum(status_kind(r["status"]) == "invalid" for r in records),
        "failed": [{"sample": r["sample"], "status": r["status"]} for r in records if r["status"] != "ok"],
        "n_unstable": k, "probability_unstable": (k / n) if n else None,
        "probability_unstable_95ci": list(wilson_interval(k, n)),
        "growth_rate_quantiles": {f"{q:g}": _finite(np.quantile(growth, q, method="inverted_cdf")) if n else None
                                  for q in QUANTILES},
        "squeal_probability_by_band": band_probabilities(freqs, n, edges),
        "sensitivity": sensitivity, "most_influential_field": top, "study_basis": reduction,
        "engine": {"scheduler": scheduler or "local", "workers": workers, "wall_time_s": wall},
    }
    from brakefe.output.plot import plot_foreign_uq

    running = running_probability([bool(r["unstable"]) for r in ok])
    summary["figures"] = {key: str(Path(v).relative_to(out))
                          for key, v in plot_foreign_uq(ok, top or fields[0], running, out / "figures").items()}
    atomic_write_text(out / "uq.json", json.dumps(summary, indent=2) + "\n")
    p, (lo, hi) = summary["probability_unstable"], summary["probability_unstable_95ci"]
    head = ("no sample could be evaluated" if p is None else
            f"P(unstable) = {p:.3f} (95 % interval {lo:.3f}-{hi:.3f}) over {n} samples")
    rho = None if top is None else sensitivity[top]["spearman_rho"]
    rows = [("model", f"{study.model}, eigenvalues in {study.band[0]:g}-{study.band[1]:g} Hz"),
            ("varied", "; ".join(summary["vary"])),
            ("samples", f"{len(records)} ({study.method}, seed {study.seed}), {summary['n_invalid']} invalid, "
                        f"{summary['n_failed']} failed"),
            ("largest real part, quantiles [1/s]", ", ".join(f"{q}: {v:.4g}" for q, v in
                                                              summary["growth_rate_quantiles"].items() if v is not None)),
            ("most influential", "-" if top is None else f"{top} (Spearman rho {rho:+.2f} with the largest real part)"),
            ("squeal by band", ", ".join(f"{b['band_hz'][0]:g}-{b['band_hz'][1]:g} Hz: {b['probability']:.3f}"
                                         for b in summary["squeal_probability_by_band"] if b["probability"]) or "-"),
            ("model of the samples", reduction["statement"])]
    write_page(out, head, rows, summary["figures"], CAPTIONS, summary["failed"])
    return summary

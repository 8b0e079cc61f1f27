"""A robustness study folder (``brakefe uq``): the samples, their records, and what they show.

The folder is a working folder, marked as the ``uq`` command's: each finished sample's record is
written at once, atomically, to ``samples/<key>.json`` (its content hash, :attr:`~brakefe.uq.
sample.Sample.key`), so ``--resume`` reuses every finished sample of the same base case and
values and a study extends to more samples with the same sequence (``mc``). Reused are the
samples that were evaluated and those invalid by their own input (they would be refused
again); a sample that failed for another reason (a worker, the cluster, the machine) is retried.
A new study without ``--resume`` starts from no records. A study whose first
:data:`STOP_AFTER` evaluated samples all fail for one reason stops there (:class:`StudyStopped`):
the reason is the infrastructure's, and every further sample would meet it too. When every sample is done: ``samples.csv`` (one row per
sample in sequence order, identical whatever the workers or the cluster), ``uq.json``, the
figures and ``uq.html``, each written atomically.
"""

from __future__ import annotations

import csv
import dataclasses
import html
import io
import json
import logging
import os
import shutil
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from brakefe import __version__
from brakefe.atomic import MARKER, atomic_write_text, check_results_folder
from brakefe.params import Case, dumps_case
from brakefe.uq.distributions import Distribution
from brakefe.uq.engine import cluster_client, run_tasks
from brakefe.uq.sample import Sample
from brakefe.uq.sampling import probabilities
from brakefe.uq.statistics import running_probability, summarise

__all__ = ["Study", "StudyStopped", "run_study", "BAND_WIDTH_HZ", "STOP_AFTER", "CHECKS_PER_ROUND"]

_log = logging.getLogger(__name__)

#: A study stops when its first this many evaluated samples failed for the same reason.
STOP_AFTER = 3
#: Samples of a study on the parametric basis that are also evaluated exactly, per round.
CHECKS_PER_ROUND = 2


class StudyStopped(RuntimeError):
    """The first :data:`STOP_AFTER` samples failed alike; the message gives the reason. Their
    records are kept, and ``--resume`` retries them."""


def status_kind(status: str) -> str:
    """``"ok"``, ``"invalid"`` (the sample's own input) or ``"failed"`` (anything else)."""
    return status.split(":", 1)[0]


#: Width [Hz] of the frequency bands of the squeal probability.
BAND_WIDTH_HZ = 1000.0

#: What to read from each figure of ``uq.html``.
CAPTIONS = {
    "mu_cr_min_histogram": "How the critical friction scatters: the converged mu_cr,min of every unstable "
                           "sample (stable samples are counted in the title). Mass at low mu_cr means squeal "
                           "at ordinary friction levels.",
    "frequency_vs_mu_cr": "Which squeal, and how early: each unstable sample's squeal frequency against its "
                          "mu_cr,min, coloured by the most influential field. Separate clusters are different "
                          "mode pairs taking over as the field changes.",
    "probability_convergence": "Whether N is enough: the running estimate of P(unstable) with its 95 % "
                               "interval. A band still wide at the right end asks for more samples "
                               "(--resume extends the study).",
}


@dataclass(frozen=True)
class Study:
    """What a study samples.

    Attributes
    ----------
    base
        The base case (every sample is it with the varied fields set).
    vary
        The varied fields and their distributions.
    n_samples
        Number of samples N.
    seed
        Seed of the sample sequence.
    method
        ``"mc"`` or ``"lhs"`` (:mod:`brakefe.uq.sampling`).
    exact
        Every sample on a model stage of its own (its coupled modes re-solved), never on the
        study's parametric basis.
    verify
        On the parametric basis, CHECKS_PER_ROUND samples a round also evaluated exactly, their
        measured difference stated beside the estimate.
    """

    base: Case
    vary: tuple[Distribution, ...]
    n_samples: int
    seed: int
    method: str = "mc"
    exact: bool = False
    verify: bool = False

    def samples(self, cache: str | None = None, basis: str = "") -> list[Sample]:
        """The N samples, in sequence order (on the parametric basis ``basis``, if given:
        :attr:`brakefe.uq.sample.Sample.basis`)."""
        u = probabilities(self.n_samples, len(self.vary), self.seed, self.method)
        text = dumps_case(self.base)
        return [Sample(i, text, tuple((d.field, float(d.value(u[i, j]))) for j, d in enumerate(self.vary)), cache,
                       basis)
                for i in range(self.n_samples)]

    def half_ranges(self) -> dict | None:
        """Case field -> half range (the 0.1 % to 99.9 % quantiles) of every varied field that
        reaches the whole brake's coupled modes, if the study runs on a parametric basis: the
        whole-brake model, not ``exact``, every field either such a field or a damping parameter,
        and at least one of the first kind. Else None."""
        from brakefe.study.verified import study_fields

        if self.exact or self.base.analysis.basis != "whole_brake":
            return None
        on_basis, _, other = study_fields([d.field for d in self.vary], "whole_brake")
        if other:  # on the whole brake, what is neither on the basis nor damping
            return None
        halves = {d.field: 0.5 * abs(float(d.value(0.999)) - float(d.value(0.001)))
                  for d in self.vary if d.field in on_basis}
        return halves or None


def read_records(folder: Path) -> dict[str, dict]:
    """The finished records in ``folder`` by key (unreadable ones are ignored: recomputed)."""
    out = {}
    for path in folder.glob("*.json"):
        try:
            record = json.loads(path.read_text(encoding="utf-8"))
            if record.get("key") == path.stem:
                out[path.stem] = record
        except (OSError, ValueError):
            continue
    return out


def open_study_folder(out: str | os.PathLike[str], resume: bool) -> tuple[Path, Path, dict[str, dict]]:
    """The study folder ``out`` (checked as the ``uq`` command's, marked), its record store
    ``samples/`` (emptied unless ``resume``) and the finished records in it by key."""
    out = check_results_folder(out, "uq")
    store = out / "samples"
    if store.exists() and not resume:
        shutil.rmtree(store)
    store.mkdir(parents=True, exist_ok=True)
    atomic_write_text(out / MARKER, json.dumps({"command": "uq", "version": __version__}) + "\n")
    return out, store, read_records(store)


def run_study(study: Study, out: str | os.PathLike[str], *, workers: int | None = None,
              scheduler: str | None = None, resume: bool = False, cache: str | None = None) -> dict:
    """Run ``study`` into the folder ``out`` on a local cluster of ``workers`` processes or the
    Dask cluster at ``scheduler``; returns ``uq.json``'s content.

    A study on the parametric basis (:meth:`Study.half_ranges`) builds the basis once, here, and
    estimates the error of every sample's mu_cr,min from its residuals in the full FE space
    (:func:`brakefe.study.verified.sample_estimates`: no eigen-solve of the whole brake); where an
    estimate times :data:`brakefe.study.verified.ESTIMATE_FACTOR` exceeds
    :data:`brakefe.study.verified.TOL`, that sample's exact modes join the basis as
    a snapshot and every sample is evaluated again on it, up to
    :data:`brakefe.study.verified.MAX_ROUNDS` rounds. With ``study.verify``, CHECKS_PER_ROUND
    samples a round (the draws farthest from each other and from the middle) are also evaluated
    exactly. ``uq.json`` states the basis, every estimate and every check (``basis``)."""
    out, store, records = open_study_folder(out, resume)
    before = {k: status_kind(r["status"]) for k, r in records.items()}
    start = time.perf_counter()
    halves = study.half_ranges()
    if halves is None:
        samples = study.samples(cache)
        evaluate_samples(samples, records, store, workers, scheduler)
        basis = {"kind": "exact" if study.exact else "separate runs",
                 "statement": "every sample on a model stage of its own"}
    else:
        samples, basis = _on_parametric_basis(study, halves, records, store, workers, scheduler, cache)
    wall = time.perf_counter() - start
    found = [before[s.key] for s in samples if s.key in before]
    resumed = {"reused": found.count("ok"), "reused_invalid": found.count("invalid"), "retried": found.count("failed")}
    ordered = [records[s.key] for s in samples]
    return _write_results(study, out, ordered, resumed, wall, workers, scheduler, basis)


def evaluate_samples(samples: list, records: dict, store: Path, workers: int | None,
              scheduler: str | None, **task) -> None:
    """Evaluate the samples without a usable record (none, or failed) into ``records`` and the
    store (each record written as it arrives); the first STOP_AFTER failing alike stop it.
    ``task``: :func:`~brakefe.uq.engine.run_tasks`' ``task`` and ``memory`` (default: a case's)."""
    todo = [s for s in samples if s.key not in records or status_kind(records[s.key]["status"]) == "failed"]
    _log.info(f"uq: {len(samples)} samples, {len(samples) - len(todo)} reused, {len(todo)} to evaluate")
    if not todo:
        return
    evaluated: list[str] = []

    def keep(record: dict) -> None:
        atomic_write_text(store / f"{record['key']}.json", json.dumps(record) + "\n")
        records[record["key"]] = record
        _log.info(f"uq: sample {record['sample']} {record['status'][:60]} ({len(evaluated) + 1}/{len(todo)})")
        if status_kind(record["status"]) != "invalid":
            evaluated.append(record["status"])
        if len(evaluated) == STOP_AFTER and all(status_kind(e) == "failed" for e in evaluated) \
                and len(set(evaluated)) == 1 and len(todo) > STOP_AFTER:
            raise StudyStopped(f"the first {STOP_AFTER} samples evaluated all {evaluated[0]}; "
                               f"study stopped ({len(todo) - STOP_AFTER} samples not run); "
                               "fix the cause and rerun with --resume")

    with cluster_client(workers, scheduler) as client:
        run_tasks(client, todo, keep, **task)


def spread(samples: list[Sample], taken: list[int], n: int) -> list[int]:
    """``n`` more samples, each the farthest (in the varied fields scaled to their range) from the
    middle and from those already ``taken``."""
    x = np.array([[v for _, v in s.values] for s in samples], dtype=float)
    lo, hi = x.min(axis=0), x.max(axis=0)
    x = (x - lo) / np.where(hi > lo, hi - lo, 1.0)
    anchors = [np.full(x.shape[1], 0.5)] + [x[i] for i in taken]
    out: list[int] = []
    for _ in range(min(n, len(samples) - len(taken))):
        d = np.min([np.linalg.norm(x - a, axis=1) for a in anchors], axis=0)
        d[taken + out] = -1.0
        pick = int(np.argmax(d))
        out.append(pick)
        anchors.append(x[pick])
    return out


def _difference(approx: dict, exact: dict) -> float:
    """Relative difference of two records' mu_cr,min (0 if both stable, inf if one only is)."""
    from brakefe.study.verified import relative_difference

    a, e = approx["mu_cr_min"], exact["mu_cr_min"]
    if a is None or e is None:
        return 0.0 if a is None and e is None else float("inf")
    return relative_difference(a, e)


def _on_parametric_basis(study: Study, halves: dict, records: dict, store: Path, workers, scheduler,
                         cache: str | None) -> tuple[list[Sample], dict]:
    """The samples on the study's parametric basis, their errors estimated and the basis enriched
    (see :func:`run_study`); returns them and the statement of the basis for ``uq.json``."""
    from brakefe.study.stage import model_stage
    from brakefe.study.verified import ESTIMATE_FACTOR, ESTIMATE_FLOOR, MAX_ROUNDS, TOL, sample_estimates, stage_basis

    st = model_stage(study.base, cache)
    snapshots: list[dict] = []
    checks: list[dict] = []
    rounds: list[dict] = []
    taken: list[int] = []
    basis_s = estimate_s = 0.0
    for round_ in range(1, MAX_ROUNDS + 1):
        t0 = time.perf_counter()
        nominal, _, _, spaces = stage_basis(study.base, st, halves, tuple(snapshots), cache, with_spaces=True)
        basis_s += time.perf_counter() - t0  # once, before the workers
        basis_text = json.dumps({"halves": halves, "snapshots": snapshots}, sort_keys=True)
        samples = study.samples(cache, basis_text)
        picks = spread(samples, taken, CHECKS_PER_ROUND) if study.verify else []
        taken += picks
        twins = [dataclasses.replace(samples[i], basis="") for i in picks]
        evaluate_samples(samples + twins, records, store, workers, scheduler)
        t0 = time.perf_counter()
        todo = [s for s in samples if records[s.key].get("mu_cr_min") is not None
                and "estimated_relative_error" not in records[s.key]]
        found = sample_estimates(study.base, nominal, spaces, [(s.case(), records[s.key]["mu_cr_min"],
                                                               records[s.key]["frequency_hz"]) for s in todo])
        for s, e in zip(todo, found):  # kept with the record: a resumed study estimates nothing again
            records[s.key] = {**records[s.key], "estimated_relative_error": e}
            atomic_write_text(store / f"{s.key}.json", json.dumps(records[s.key]) + "\n")
        estimate_s += time.perf_counter() - t0
        estimates = {s.index: records[s.key]["estimated_relative_error"] for s in samples
                     if status_kind(records[s.key]["status"]) == "ok" and "estimated_relative_error" in records[s.key]}
        worst = max(estimates, key=estimates.get, default=None)
        rounds.append({"round": round_, "basis_size": nominal.size,
                       "max_estimated_relative_error": None if worst is None else estimates[worst]})
        for i, twin in zip(picks, twins):
            mine, truth = records[samples[i].key], records[twin.key]
            if status_kind(mine["status"]) != "ok" or status_kind(truth["status"]) != "ok":
                checks.append({"sample": i, "round": round_, "status": [mine["status"], truth["status"]]})
                continue
            checks.append({"sample": i, "round": round_, "values": mine["values"], "basis_size": nominal.size,
                           "mu_cr_min": mine["mu_cr_min"], "exact_mu_cr_min": truth["mu_cr_min"],
                           "frequency_hz": mine["frequency_hz"], "exact_frequency_hz": truth["frequency_hz"],
                           "estimated_relative_error": estimates.get(i, 0.0), "mu_cr_relative_difference":
                           _difference(mine, truth)})
        if worst is None or ESTIMATE_FACTOR * estimates[worst] <= TOL or round_ == MAX_ROUNDS:
            break
        snapshots.append(dict(samples[worst].values))
        rounds[-1]["enriched_at"] = snapshots[-1]
    n = study.base.analysis.full_order_modes
    largest = rounds[-1]["max_estimated_relative_error"]
    measured = [c["mu_cr_relative_difference"] for c in checks if c["round"] == round_ and "mu_cr_relative_difference" in c]
    on_basis = [records[s.key]["seconds"] for s in samples if records[s.key].get("seconds") is not None
                and status_kind(records[s.key]["status"]) == "ok"]
    exact = [records[dataclasses.replace(samples[c["sample"]], basis="").key].get("seconds") for c in checks
             if "mu_cr_relative_difference" in c]
    basis = {"kind": "parametric", "fields": sorted(halves), "half_ranges": halves, "size": nominal.size,
             "snapshots": snapshots, "tolerance": TOL, "rounds": rounds,
             "estimates": [{"sample": s.index, "estimated_relative_error": records[s.key].get("estimated_relative_error")}
                           for s in samples], "max_estimated_relative_error": largest,
             "estimate_factor": ESTIMATE_FACTOR,
             "within_tolerance": largest is None or ESTIMATE_FACTOR * largest <= TOL, "verified": study.verify,
             "checks": checks,
             "max_mu_cr_relative_difference": max(measured, default=None),
             "seconds": {"basis": basis_s, "estimates": estimate_s, "rounds": round_,
                         "per_sample_median": float(np.median(on_basis)) if on_basis else None,
                         "per_check_median": float(np.median([x for x in exact if x is not None]))
                         if any(x is not None for x in exact) else None},
             "statement": (f"the nominal {n} coupled modes enriched with their first-order corrections for "
                           f"{', '.join(sorted(halves))}" + (f" and {len(snapshots)} snapshot(s)" if snapshots else "")
                           + f" ({nominal.size} vectors); each sample on its own {n} lowest Ritz vectors and checked "
                           "by the trust rule; " + ("no sample has an instability whose error to estimate" if largest is None else
                                                    f"mu_cr,min within {ESTIMATE_FACTOR * largest:.1e} of the samples' "
                                                    f"own coupled modes ({ESTIMATE_FACTOR:g} x the residual estimate, "
                                                    f"{largest:.1e}, which does not resolve errors below "
                                                    f"{ESTIMATE_FLOOR:g}; tolerance {TOL:g})")
                           + ("" if not measured else f"; {len(measured)} sample(s) also re-solved exactly: within "
                                                      f"{max(measured):.1e}"))}
    return samples, basis


def _write_results(study: Study, out: Path, records: list[dict], resumed: dict, wall: float,
                   workers: int | None, scheduler: str | None, basis: dict) -> dict:
    fields = [d.field for d in study.vary]
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(["sample", *fields, "mu_cr_min", "frequency_hz", "status"])
    for r in records:
        w.writerow([r["sample"], *(repr(r["values"][f]) for f in fields),
                    "" if r["mu_cr_min"] is None else repr(r["mu_cr_min"]),
                    "" if r["frequency_hz"] is None else repr(r["frequency_hz"]), r["status"]])
    atomic_write_text(out / "samples.csv", buf.getvalue())
    top_hz = max([r["frequency_hz"] for r in records if r["frequency_hz"]] + [BAND_WIDTH_HZ])
    edges = np.arange(0.0, np.ceil(top_hz / BAND_WIDTH_HZ) * BAND_WIDTH_HZ + 1.0, BAND_WIDTH_HZ)
    stats = summarise(records, fields, edges)
    summary = {
        "version": __version__,
        "vary": [d.text for d in study.vary], "method": study.method, "seed": study.seed,
        "n_samples": len(records), "reused": resumed["reused"] + resumed["reused_invalid"],
        "resumed": resumed,
        "n_failed": sum(status_kind(r["status"]) == "failed" for r in records),
        "n_invalid": sum(status_kind(r["status"]) == "invalid" for r in records),
        "failed": [{"sample": r["sample"], "status": r["status"]} for r in records if r["status"] != "ok"],
        "mu_max": study.base.analysis.mu_max, "basis": study.base.analysis.basis, "study_basis": basis,
        **stats,
        "engine": {"scheduler": scheduler or "local", "workers": workers, "wall_time_s": wall},
        "figures": _figures(records, fields, stats, out),
    }
    atomic_write_text(out / "uq.json", json.dumps(summary, indent=2) + "\n")
    _page(summary, out)
    return summary


def _figures(records: list[dict], fields: list[str], stats: dict, out: Path) -> dict:
    from brakefe.output.plot import plot_uq

    ok = sorted((r for r in records if r["status"] == "ok"), key=lambda r: r["sample"])
    running = running_probability([r["mu_cr_min"] is not None for r in ok])
    return {k: str(Path(v).relative_to(out))
            for k, v in plot_uq(records, fields, stats, running, out / "figures").items()}


def _page(summary: dict, out: Path) -> None:
    """``uq.html``: the verdict of the study first, then its figures (embedded) and failures."""
    p, (lo, hi) = summary["probability_unstable"], summary["probability_unstable_95ci"]
    top = summary["most_influential_field"]
    rho = None if top is None else summary["sensitivity"][top]["spearman_rho"]
    head = ("no sample could be evaluated" if p is None else
            f"P(unstable) = {p:.3f} (95 % interval {lo:.3f}-{hi:.3f}) over {summary['n_evaluated']} samples")
    rows = [("varied", "; ".join(summary["vary"])),
            ("samples", f"{summary['n_samples']} ({summary['method']}, seed {summary['seed']}), "
                        f"{summary['reused']} reused, {summary['n_invalid']} invalid, {summary['n_failed']} failed"),
            ("mu_cr,min quantiles", ", ".join(f"{q}: {'> mu_max' if v is None else f'{v:.4f}'}"
                                              for q, v in summary["mu_cr_min_quantiles"].items())),
            ("most influential", "-" if top is None else f"{top} (Spearman rho {rho:+.2f} with mu_cr,min)"),
            ("squeal by band", ", ".join(f"{int(b['band_hz'][0])}-{int(b['band_hz'][1])} Hz: {b['probability']:.3f}"
                                         for b in summary["squeal_probability_by_band"] if b["probability"])),
            ("model", f"{summary['basis']} basis, each sample checked by the trust rule of brakefe run"),
            ("basis of the samples", summary["study_basis"]["statement"])]
    write_page(out, head, rows, summary["figures"], CAPTIONS, summary["failed"])


def write_page(out: Path, head: str, rows: list[tuple[str, str]], figures: dict, captions: dict,
               failed: list[dict]) -> None:
    """``uq.html`` in ``out``: the verdict ``head`` and its table ``rows`` first, then the
    ``figures`` (name -> PNG path relative to ``out``, embedded, with their ``captions``) and the
    samples not evaluated (``failed``: records with ``sample`` and ``status``)."""
    import base64

    body = "".join(f"<tr><th>{html.escape(k)}</th><td>{html.escape(v)}</td></tr>" for k, v in rows)
    imgs = "".join(
        f'<figure><img alt="{html.escape(k)}" src="data:image/png;base64,'
        f'{base64.b64encode((out / v).read_bytes()).decode()}">'
        f'<figcaption>{html.escape(captions.get(k, k))}</figcaption></figure>'
        for k, v in figures.items())
    lost = "".join(f"<li>sample {f['sample']}: {html.escape(f['status'])}</li>" for f in failed)
    page = ("<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'><title>brakefe robustness study</title>"
            "<style>body{font-family:sans-serif;max-width:70em}th{text-align:left;padding-right:1em}"
            "img{max-width:100%}</style></head><body><h1>Robustness study</h1>"
            f"<section id='verdict'><h2>{html.escape(head)}</h2><table>{body}</table></section>{imgs}"
            + (f"<h2>Samples not evaluated</h2><ul>{lost}</ul>" if lost else "") + "</body></html>")
    atomic_write_text(out / "uq.html", page)

"""Speed and accuracy of the parametric basis (:mod:`brakefe.study.verified`) on the default
model, against an exact re-solve at every point (not only the checked ones).

Run:  python benchmarks/parametric_studies.py sweep [--coarse]     # the paper's Fig. 9: k 0.8-1.3, 26 points
      python benchmarks/parametric_studies.py map [--coarse] [--k 11] [--kh 13] [--workers 2] [--exact-only]
      python benchmarks/parametric_studies.py uq [--coarse] [--samples 12]  # lining moduli, 10 % scatter
      python benchmarks/parametric_studies.py uq-marginal [--coarse]  # after uq: per sample on its cached basis

For every point: mu_cr,min on the nominal coupled modes (what the studies used before), on the
parametric basis, and on the point's own coupled modes (exact); the relative differences; the
cost per point of each. The nominal case by default (the whole-brake reference from the cache, built
once in ~110-210 s); ``--coarse``: drum 0.03 m, shoe 0.02 m, 40 x 8 contact grid, 120 modes.
Results as JSON in ``benchmarks/results/``.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from brakefe.analysis.sweeps import map_points, stability_map, stiffness_sweep
from brakefe.params import Case, with_overrides
from brakefe.study.evaluation import study_grid
from brakefe.study.stage import model_stage
from brakefe.study.trust import study_rule
from brakefe.study.verified import ESTIMATE_FACTOR, study_models
from result_file import provenance, write_result

COARSE = ["mesh.drum_size=0.03", "mesh.shoe_size=0.02", "contact.n_theta=40", "contact.n_z=8",
          "analysis.full_order_modes=120"]


def _rel(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """|a / b - 1|, 0 where both are stable (NaN), inf where one only is."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    out = np.where(np.isnan(a) & np.isnan(b), 0.0, np.abs(a / b - 1))
    return np.where(np.isnan(a) ^ np.isnan(b), np.inf, out)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("study", choices=("sweep", "map", "uq", "uq-marginal"))
    parser.add_argument("--samples", type=int, default=12, help="uq: samples (seed 1, 2 workers)")
    parser.add_argument("--coarse", action="store_true")
    parser.add_argument("--k", type=int, default=11, help="map: k values (0.8-1.3)")
    parser.add_argument("--kh", type=int, default=13, help="map: k_h values (0-3e6 N/m)")
    parser.add_argument("--workers", type=int, default=1,
                        help="processes for the exact re-solves (one BLAS thread each)")
    parser.add_argument("--exact-only", action="store_true",
                        help="sweep/map: only the exact re-solves, into their resumable store")
    args = parser.parse_args()
    case = with_overrides(Case(), COARSE) if args.coarse else Case()
    if args.study == "uq":
        return _uq(case, args)
    if args.study == "uq-marginal":
        return _uq_marginal(case, args)
    st = model_stage(case)
    mu, rule = study_grid(case), study_rule(st)
    if args.study == "sweep":
        values = np.linspace(0.8, 1.3, 26)
        points = [{"k": float(v)} for v in values]

        def analyse(models=None):
            s = stiffness_sweep(None if models else st.model, "lining_stiffness", values, mu, models=models, **rule)
            return s.mu_cr_min
    else:
        k, k_h = np.linspace(0.8, 1.3, args.k), np.linspace(0.0, 3e6, args.kh)
        points = map_points(k, k_h)
        values = np.array([[p["k"], p["k_h"]] for p in points])

        def analyse(models=None):
            m = stability_map(None if models else st.model, k, k_h, mu, models=models, **rule)
            return m.mu_cr_min.ravel()
    store = Path(__file__).parent / "results" / f"parametric_{args.study}_{'coarse' if args.coarse else 'nominal'}_exact"
    if args.exact_only:
        _exact_values(case, args.study, points, mu, rule, args.workers, store)
        return
    t0 = time.perf_counter()
    nominal = analyse()
    t_nominal = time.perf_counter() - t0
    t0 = time.perf_counter()
    par_study = study_models(case, points, mu=mu, st=st, **rule)
    t_basis = time.perf_counter() - t0
    t0 = time.perf_counter()
    parametric = analyse(par_study.models)
    t_par = time.perf_counter() - t0
    exact, exact_seconds = _exact_values(case, args.study, points, mu, rule, args.workers, store)
    t_exact = float(np.sum(exact_seconds))
    e_par, e_nom = _rel(parametric, exact), _rel(nominal, exact)
    n = len(points)
    out = {
        "case": "coarse" if args.coarse else "nominal", "study": args.study, "points": n,
        "basis": {k: v for k, v in par_study.basis.items() if k != "estimates"},
        "max_relative_difference": {"parametric": float(e_par.max()), "nominal_basis": float(e_nom.max())},
        "points_within_1e-3": int((e_par <= 1e-3).sum()),
        "seconds": {"nominal_basis": t_nominal, "parametric_basis_and_estimates": t_basis,
                    "parametric_points": t_par, "exact_all_summed_over_workers": t_exact},
        "seconds_per_point": {"parametric": (t_basis + t_par) / n, "exact_per_worker": t_exact / n},
        "rows": [{"point": p, "mu_cr_min": {"nominal_basis": None if np.isnan(x) else float(x),
                                             "parametric": None if np.isnan(y) else float(y),
                                             "exact": None if np.isnan(z) else float(z)},
                  "difference": {"parametric": float(dp), "nominal_basis": float(dn)},
                  "estimated_relative_error": e["estimated_relative_error"]}
                 for p, x, y, z, dp, dn, e in zip(points, nominal, parametric, exact, e_par, e_nom,
                                                  par_study.basis["estimates"])],
    }
    # the residual estimate against the truth at every point: the factor by which it is below
    out["estimate_vs_exact"] = {
        "largest_true_over_estimate": float(max((r["difference"]["parametric"] / max(r["estimated_relative_error"], 1e-12)
                                                 for r in out["rows"] if r["difference"]["parametric"] > 1e-7),
                                                default=0.0)),
        "stated_factor": ESTIMATE_FACTOR}
    path = write_result(Path(__file__).parent / "results" / f"parametric_{args.study}_{out['case']}.json", out)
    for r in out["rows"]:
        m = r["mu_cr_min"]
        print(r["point"], m, f"par {r['difference']['parametric']:.2e} (estimated {r['estimated_relative_error']:.2e}) "
                             f"nominal {r['difference']['nominal_basis']:.2e}")
    print(json.dumps({k: out[k] for k in ("max_relative_difference", "points_within_1e-3", "seconds",
                                          "seconds_per_point", "estimate_vs_exact")}, indent=2))
    print(f"basis: {par_study.basis['statement']}")
    print(f"wrote {path}")


_WORKER: dict = {}


def _exact_setup(case: Case, fields: list) -> None:
    """A worker's whole brake, assembled once (from the cached meshes) for all its points."""
    from threadpoolctl import threadpool_limits

    from brakefe.fom.system import full_order_system
    from brakefe.rom.reductors.parametric import affine_brake

    _WORKER["blas"] = threadpool_limits(limits=1)
    rec = model_stage(case).reference.reduction.reconstruction
    system = full_order_system(case, rec.meshes)
    _WORKER["brake"] = affine_brake(case, system, fields)


def _exact_point(case: Case, study: str, point: dict, mu: np.ndarray, rule: dict, path: Path) -> dict:
    """mu_cr,min of ``point`` on its own coupled modes (its exact re-solve), as the study counts
    it; written to ``path`` (the resumable store) and returned."""
    from brakefe.atomic import atomic_write_text
    from brakefe.rom.reductors.parametric import exact_reduction
    from brakefe.study.verified import point_case

    t0 = time.perf_counter()
    model = exact_reduction(_WORKER["brake"], point_case(case, point), case.analysis.full_order_modes)[0].model
    if study == "sweep":
        value = stiffness_sweep(None, "lining_stiffness", np.array([point["k"]]), mu, workers=1, models=[model],
                                **rule).mu_cr_min[0]
    else:
        value = stability_map(None, np.array([point["k"]]), np.array([point["k_h"]]), mu, workers=1,
                              models=[model], **rule).mu_cr_min[0, 0]
    row = {"point": point, "mu_cr_min": None if np.isnan(value) else float(value), "seconds": time.perf_counter() - t0}
    atomic_write_text(path, json.dumps(row) + "\n")
    print(f"exact {point}: {row['mu_cr_min']} in {row['seconds']:.0f} s", flush=True)
    return row


def _exact_values(case: Case, study: str, points: list[dict], mu: np.ndarray, rule: dict, workers: int,
                  store: Path) -> tuple[np.ndarray, list]:
    """Every point's mu_cr,min on its own coupled modes and the seconds each took in its worker:
    the points not yet in ``store`` (one JSON file per point, so an interrupted run resumes) are
    re-solved over ``workers`` processes, each assembling the whole brake once."""
    import hashlib
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    from brakefe.study.verified import field_of

    store.mkdir(parents=True, exist_ok=True)
    paths = [store / (hashlib.sha256(json.dumps(p, sort_keys=True).encode()).hexdigest()[:16] + ".json")
             for p in points]
    todo = [(p, path) for p, path in zip(points, paths) if not path.exists()]
    print(f"exact: {len(points) - len(todo)} of {len(points)} points in {store}, {len(todo)} to re-solve", flush=True)
    if todo:
        fields = sorted({field_of(f) for p in points for f in p})
        with ProcessPoolExecutor(max(1, workers), mp_context=multiprocessing.get_context("spawn"),
                                 initializer=_exact_setup, initargs=(case, fields)) as pool:
            for f in [pool.submit(_exact_point, case, study, p, mu, rule, path) for p, path in todo]:
                f.result()
    rows = [json.loads(path.read_text()) for path in paths]
    return (np.array([np.nan if r["mu_cr_min"] is None else r["mu_cr_min"] for r in rows]),
            [r["seconds"] for r in rows])


def _lining_moduli() -> tuple:
    from brakefe.uq.distributions import parse_vary

    return tuple(parse_vary(t) for t in ("lining_material.youngs_modulus_r=normal:2.1e8:2.1e7",
                                         "lining_material.youngs_modulus_theta=normal:6e9:6e8"))


def _uq_marginal(case: Case, args, n: int = 3) -> None:
    """What one more sample costs on the study's basis once it is built and cached: the first
    ``n`` samples of the ``uq`` run evaluated again in this process (one BLAS thread, as in a
    worker) on its final basis, read from the cache; the first also loads the basis. Their
    mu_cr,min equal the study's. Added to the ``uq`` results file as ``marginal``."""
    from brakefe.uq import sample as uq_sample
    from brakefe.uq.study import Study

    path = Path(__file__).parent / "results" / f"parametric_uq_{'coarse' if args.coarse else 'nominal'}.json"
    out = json.loads(path.read_text())
    basis = out["parametric"]["basis"]
    text = json.dumps({"halves": basis["half_ranges"], "snapshots": basis["snapshots"]}, sort_keys=True)
    samples = Study(case, _lining_moduli(), out["samples"], 1, "mc", False).samples(None, text)[:n]
    rows = []
    for s in samples:
        t0 = time.perf_counter()
        record = uq_sample.evaluate(s)
        rows.append({"sample": s.index, "seconds": time.perf_counter() - t0, "mu_cr_min": record["mu_cr_min"],
                     "study_mu_cr_min": out["parametric"]["mu_cr_min"][s.index]})
        print(rows[-1])
    out["marginal"] = {"samples": rows, "first_s": rows[0]["seconds"],
                       "next_median_s": float(np.median([r["seconds"] for r in rows[1:]])),
                       **provenance()}  # added later than the file's figures: its own date, machine, commit
    path.write_text(json.dumps(out, indent=2) + "\n")
    print(json.dumps(out["marginal"], indent=2))


def _uq(case: Case, args) -> None:
    """The robustness study of the README (both lining moduli, 10 % normal scatter) on the
    parametric basis and with --exact, the same samples, 2 workers each."""
    import tempfile

    from brakefe.uq.study import Study, run_study

    vary = _lining_moduli()
    out = {"case": "coarse" if args.coarse else "nominal", "samples": args.samples, "workers": 2}
    with tempfile.TemporaryDirectory() as tmp:
        for name, exact in (("parametric", False), ("exact", True)):
            t0 = time.perf_counter()
            s = run_study(Study(case, vary, args.samples, 1, "mc", exact), Path(tmp) / name, workers=2)
            wall = time.perf_counter() - t0
            out[name] = {"wall_s": wall, "seconds_per_sample_per_worker": 2 * wall / args.samples,
                         "probability_unstable": s["probability_unstable"],
                         "probability_unstable_95ci": s["probability_unstable_95ci"],
                         "mu_cr_min_quantiles": s["mu_cr_min_quantiles"],
                         "basis": {k: v for k, v in s["study_basis"].items() if k != "checks"},
                         "checks": s["study_basis"].get("checks")}
            rows = (Path(tmp) / name / "samples.csv").read_text().splitlines()[1:]
            out[name]["mu_cr_min"] = [None if r.split(",")[3] == "" else float(r.split(",")[3]) for r in rows]
    pairs = [(a, b) for a, b in zip(out["parametric"]["mu_cr_min"], out["exact"]["mu_cr_min"]) if a and b]
    out["max_sample_relative_difference"] = max((abs(a / b - 1) for a, b in pairs), default=None)
    # each sample's residual estimate against its exact evaluation
    estimates = {e["sample"]: e["estimated_relative_error"] for e in out["parametric"]["basis"].get("estimates", [])}
    rows = [{"sample": i, "estimated": estimates.get(i), "true": abs(a / b - 1)}
            for i, (a, b) in enumerate(zip(out["parametric"]["mu_cr_min"], out["exact"]["mu_cr_min"])) if a and b]
    out["estimate_vs_exact"] = {"rows": rows, "largest_true_over_estimate": max(
        (r["true"] / max(r["estimated"], 1e-12) for r in rows if r["estimated"] is not None and r["true"] > 1e-7),
        default=None)}
    path = write_result(Path(__file__).parent / "results" / f"parametric_uq_{out['case']}.json", out)
    print(json.dumps({k: v for k, v in out.items() if k not in ("parametric", "exact")}, indent=2))
    for name in ("parametric", "exact"):
        o = out[name]
        print(name, f"{o['wall_s']:.0f} s, {o['seconds_per_sample_per_worker']:.1f} s/sample/worker, "
              f"P = {o['probability_unstable']} {o['probability_unstable_95ci']}, q = {o['mu_cr_min_quantiles']}")
    print(f"wrote {path}")


if __name__ == "__main__":
    main()

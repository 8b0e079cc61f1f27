"""Robustness studies on Dask: the sample sequence, the statistics, and coarse studies on a local
cluster and on a separately started scheduler and worker (one coarse whole brake, from cache)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from conftest import descendants, interruptible, source_env

from brakefe.cli import main
from brakefe.params import CaseError, with_overrides
from brakefe.uq.distributions import parse_vary
from brakefe.uq.sampling import probabilities
from brakefe.uq.statistics import summarise, wilson_interval

BASE = ["--set", "mesh.drum_size=0.03", "--set", "mesh.shoe_size=0.02", "--set", "contact.n_theta=24",
        "--set", "contact.n_z=4", "--set", "analysis.full_order_modes=60", "--set", "analysis.mu_steps=51"]
#: A damping ratio sampled partly below zero: those samples are invalid cases, the rest reuse
#: the cached whole brake (its inputs do not include the damping).
VARY = ["--vary", "damping.shoe_modal_ratio=uniform:-0.003:0.01", "--vary", "damping.drum_modal_ratio=uniform:0:0.01"]


def test_distributions_map_probabilities_and_bad_fields_are_named():
    u = np.array([0.1587, 0.5])
    np.testing.assert_allclose(parse_vary("analysis.lining_stiffness_scale=uniform:0.8:1.2").value(u),
                               [0.8 + 0.4 * 0.1587, 1.0])
    np.testing.assert_allclose(parse_vary("lining_material.youngs_modulus_r=normal:2e8:1e7").value(u),
                               [2e8 - 1e7, 2e8], rtol=1e-4)
    np.testing.assert_allclose(parse_vary("supports.hydraulic_stiffness=lognormal:1e6:0.5").value(u),
                               [1e6 * np.exp(-0.5), 1e6], rtol=1e-4)
    for text, message in (("lining.thickness=uniform:2:1", "need LOW < HIGH"),
                          ("lining.thick=normal:1:1", "unknown key lining.thick"),
                          ("contact.n_theta=uniform:1:2", "not a real-valued field"),
                          ("lining.thickness=beta:1:2", "DIST must be one of uniform:LOW:HIGH"),
                          ("lining.thickness=lognormal:0:1", "MEDIAN and SIGMA_LN must be > 0")):
        with pytest.raises(CaseError, match=message):
            parse_vary(text)


def test_monte_carlo_samples_do_not_depend_on_how_many_and_lhs_is_stratified():
    np.testing.assert_array_equal(probabilities(5, 3, 7), probabilities(9, 3, 7)[:5])
    u = probabilities(10, 2, 7, "lhs")
    for j in range(2):  # one sample in each tenth of every field
        assert sorted(np.floor(u[:, j] * 10).astype(int)) == list(range(10))


def test_statistics_of_records_by_hand():
    recs = [{"sample": i, "status": "ok", "values": {"x": float(i)}, "mu_cr_min": m, "frequency_hz": f}
            for i, (m, f) in enumerate([(0.1, 1500.0), (0.2, 2500.0), (None, None), (0.3, 2600.0)])]
    recs.append({"sample": 4, "status": "invalid: x", "values": {"x": 9.0}, "mu_cr_min": None, "frequency_hz": None})
    s = summarise(recs, ["x"], np.array([0.0, 1000.0, 2000.0, 3000.0]))
    assert s["n_evaluated"] == 4 and s["probability_unstable"] == 0.75
    assert s["probability_unstable_95ci"] == list(wilson_interval(3, 4))
    assert [b["probability"] for b in s["squeal_probability_by_band"]] == [0.0, 0.25, 0.5]
    assert s["mu_cr_min_quantiles"]["0.5"] == 0.2 and s["mu_cr_min_quantiles"]["0.95"] is None
    # ranks of mu (stable highest): 1, 2, 4, 3 against x = 0, 1, 2, 3
    assert s["sensitivity"]["x"]["spearman_rho"] == pytest.approx(0.8)
    lo, hi = wilson_interval(0, 10)
    assert lo == 0.0 and hi == pytest.approx(0.2775, abs=1e-4)


@pytest.fixture(scope="module")
def cache(tmp_path_factory):
    return tmp_path_factory.mktemp("uq_cache")


def _study(out, cache, monkeypatch, *extra, samples=6):
    monkeypatch.setenv("BRAKEFE_CACHE_DIR", str(cache))
    return main(["uq", *BASE, *VARY, "--samples", str(samples), "--seed", "3", *extra, "--out", str(out)])


@pytest.mark.slow
def test_the_study_page_reads_in_chromium(tmp_path, cache, monkeypatch, chromium, report_checker):
    """uq.html in headless Chromium: its three figures load and are laid out, the console stays
    clean."""
    assert _study(tmp_path / "uq", cache, monkeypatch, "--workers", "1", samples=3) == 0
    result = report_checker.check(tmp_path / "uq" / "uq.html", chromium=chromium)
    assert result.problems == [] and result.images == 3


@pytest.mark.slow
def test_a_study_is_the_same_on_one_or_two_workers_resumes_and_records_failures(tmp_path, cache, monkeypatch):
    assert _study(tmp_path / "one", cache, monkeypatch, "--workers", "1") == 0
    assert _study(tmp_path / "two", cache, monkeypatch, "--workers", "2", "--strict") == 1  # failed samples
    one = (tmp_path / "one" / "samples.csv").read_text()
    assert one == (tmp_path / "two" / "samples.csv").read_text()
    s = json.loads((tmp_path / "one" / "uq.json").read_text())
    values = [float(line.split(",")[1]) for line in one.splitlines()[1:]]
    assert s["n_samples"] == 6 and s["reused"] == 0
    assert s["n_invalid"] == sum(v < 0 for v in values) >= 1 and s["n_failed"] == 0
    for f in s["failed"]:
        assert f["status"].startswith("invalid: damping.shoe_modal_ratio = -") and "must lie in [0, 1)" in f["status"]
    assert any(line.endswith(",ok") for line in one.splitlines())
    for name in ("mu_cr_min_histogram", "frequency_vs_mu_cr", "probability_convergence"):
        assert (tmp_path / "one" / s["figures"][name]).stat().st_size > 1000
    page = (tmp_path / "one" / "uq.html").read_text()
    assert "P(unstable)" in page and page.count('src="data:image/png;base64,') == 3
    # resume and extend: the first six reused, the same sequence
    assert _study(tmp_path / "one", cache, monkeypatch, "--workers", "1", "--resume", samples=8) == 0
    again = json.loads((tmp_path / "one" / "uq.json").read_text())
    assert again["reused"] == 6 and again["n_samples"] == 8
    assert again["resumed"] == {"reused": 6 - s["n_invalid"], "reused_invalid": s["n_invalid"], "retried": 0}
    assert (tmp_path / "one" / "samples.csv").read_text().splitlines()[:7] == one.splitlines()


@pytest.mark.slow
def test_one_sample_is_what_a_plain_run_reports(tmp_path, cache, monkeypatch):
    assert _study(tmp_path / "uq", cache, monkeypatch, "--workers", "1", samples=3) == 0
    rows = [line.split(",") for line in (tmp_path / "uq" / "samples.csv").read_text().splitlines()[1:]]
    row = next(r for r in rows if r[-1] == "ok")
    assert main(["run", *BASE, "--set", f"damping.shoe_modal_ratio={row[1]}", "--set",
                 f"damping.drum_modal_ratio={row[2]}", "--set", "analysis.k_sweep_steps=2",
                 "--set", "analysis.sweep_mu_steps=11", "--out", str(tmp_path / "run")]) == 0
    s = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert (row[3] == "" and s["mu_cr_min"] is None) or float(row[3]) == s["mu_cr_min"]


def test_affine_samples_reuse_the_base_stage_exactly():
    """A sample varying only model parameters, on a basis that does not depend on them (the
    paper's component modes), is the base stage with its values: equal to a stage of its own."""
    from conftest import ROM_CASE as CASE
    from conftest import rom_modes as _modes

    from brakefe.rom.reductors.component_modes import reduce_components
    from brakefe.uq import sample as uq_sample

    case = with_overrides(CASE, ["analysis.basis=paper", "analysis.full_order_modes=0"])
    drum, shoe = _modes("drum", 20), _modes("shoe", 20)
    base = reduce_components(case, {"drum": drum, "shoe": shoe}).model
    moved = with_overrides(case, ["analysis.lining_stiffness_scale=1.15", "supports.hydraulic_stiffness=2e6"])
    fast = base.with_parameters(k=1.15, k_h=2e6)
    own = reduce_components(moved, {"drum": drum, "shoe": shoe}).model
    for mu in (0.0, 0.3):
        np.testing.assert_allclose(fast.stiffness(mu), own.stiffness(mu), rtol=0,
                                   atol=1e-9 * np.abs(own.stiffness(mu)).max())
    assert set(uq_sample.FIELD_PARAMETERS) >= {"analysis.lining_stiffness_scale", "supports.hydraulic_stiffness"}


#: A worker "preload" that breaks every evaluation the way a broken node would (not the sample's fault).
BROKEN_NODE = """
import brakefe.uq.sample as sample

def _stage(case, s):
    raise RuntimeError("scratch disk /scratch is not mounted")

sample._stage = _stage
"""


@pytest.mark.slow
def test_a_study_on_default_dask_workers_stops_on_a_broken_node_and_resumes(tmp_path, cache, monkeypatch, capsys):
    """``dask scheduler`` and ``dask worker`` started as Dask documents them, with no settings of
    ours (daemonic workers under their nanny, a cold cache in the workers' home): first on a
    broken node, whose first samples all fail alike, so the study stops early (exit 1, the
    reason in one line; invalid samples recorded); then on a sound worker, ``--resume`` retries
    the failed samples, keeps the invalid ones, and the study equals a local cluster's."""
    dask = os.path.join(os.path.dirname(sys.executable), "dask")
    if not os.path.exists(dask):
        pytest.skip("no dask command beside this Python")
    home = tmp_path / "home"  # the workers' own default cache: $XDG_CACHE_HOME/brakefe, cold
    env = source_env({k: v for k, v in os.environ.items() if not k.startswith(("BRAKEFE_", "DASK_"))})
    env["XDG_CACHE_HOME"] = str(home)
    file = tmp_path / "scheduler.json"
    (tmp_path / "broken_node.py").write_text(BROKEN_NODE)
    quiet = {"env": env, "stdout": subprocess.DEVNULL, "stderr": subprocess.DEVNULL}
    procs = [subprocess.Popen([dask, "scheduler", "--scheduler-file", str(file), "--port", "0",
                               "--dashboard-address", "127.0.0.1:0"], **quiet)]

    def worker(*extra):
        procs.append(subprocess.Popen([dask, "worker", "--scheduler-file", str(file), "--nworkers", "1",
                                       "--nthreads", "1", *extra], **quiet))
        return procs[-1]

    try:
        for _ in range(300):
            if file.exists() and file.stat().st_size:
                break
            time.sleep(0.1)
        address = json.loads(file.read_text())["address"]
        monkeypatch.delenv("BRAKEFE_CACHE_DIR", raising=False)
        broken = worker("--preload", str(tmp_path / "broken_node.py"))
        remote = ["uq", *BASE, *VARY, "--samples", "8", "--seed", "3", "--scheduler", address,
                  "--out", str(tmp_path / "remote")]
        assert main(remote) == 1
        err = capsys.readouterr().err.strip().splitlines()[-1]
        assert err.startswith("brakefe: error: the first 3 samples evaluated all failed: RuntimeError: "
                              "scratch disk /scratch is not mounted") and "--resume" in err
        kept = [json.loads(p.read_text())["status"] for p in (tmp_path / "remote" / "samples").glob("*.json")]
        assert sum(k.startswith("failed: RuntimeError: scratch disk") for k in kept) == 3
        invalid = sum(k.startswith("invalid: ") for k in kept)
        assert not (tmp_path / "remote" / "uq.json").exists()
        broken.terminate()
        broken.wait(timeout=30)
        worker()
        assert main([*remote, "--resume"]) == 0
        s = json.loads((tmp_path / "remote" / "uq.json").read_text())
        assert s["resumed"] == {"reused": 0, "reused_invalid": invalid, "retried": 3}
        assert s["n_failed"] == 0 and s["engine"]["scheduler"] == address
        assert list((home / "brakefe").glob("reference-*.npz"))  # meshed and solved in the worker
        monkeypatch.setenv("BRAKEFE_CACHE_DIR", str(home / "brakefe"))
        assert main(["uq", *BASE, *VARY, "--samples", "8", "--seed", "3", "--workers", "1",
                     "--out", str(tmp_path / "local")]) == 0
        assert ((tmp_path / "remote" / "samples.csv").read_text()
                == (tmp_path / "local" / "samples.csv").read_text())
    finally:
        for p in procs:
            p.terminate()
        for p in procs:
            p.wait(timeout=30)


def test_bad_study_input_is_refused(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    for argv, message in ((["--vary", "lining.thickness=uniform:2:1", "--samples", "3"], "need LOW < HIGH"),
                          (["--vary", "lining.thickness=uniform:1:2", "--samples", "0"],
                           "expected a whole number >= 1"),
                          (["--vary", "lining.thickness=uniform:1:2", "--vary", "lining.thickness=normal:1:1",
                            "--samples", "2"], "each field once")):
        assert main(["uq", *argv]) == 2
        assert message in capsys.readouterr().err
    assert sorted(tmp_path.iterdir()) == []


def test_local_workers_declare_their_memory_and_a_task_asks_for_what_its_meshes_need():
    from brakefe.params import Case
    from brakefe.uq.engine import cluster_client
    from brakefe.uq.sample import memory_estimate

    nominal = memory_estimate(Case())
    assert 4e9 < nominal < 6e9  # the nominal whole brake peaks at 4.5 GB
    assert memory_estimate(with_overrides(Case(), ["mesh.drum_size=0.03", "mesh.shoe_size=0.02"])) < 0.2 * nominal
    with cluster_client(workers=1, memory="3GB") as client:
        held = [w["resources"] for w in client.scheduler_info()["workers"].values()]
    assert held == [{"memory": 3e9}]


def test_a_sample_whose_evaluation_fails_is_a_record_with_its_reason(monkeypatch):
    """An FE stage that fails (here: made to) gives status ``failed`` with the error and where it
    arose; the study's other samples are unaffected (their records are their own tasks)."""
    from brakefe.params import Case, dumps_case
    from brakefe.uq import sample as uq_sample

    def broken(case, cache=None):
        raise RuntimeError("factorisation ran out of memory")

    monkeypatch.setattr(uq_sample, "model_stage", broken)
    s = uq_sample.Sample(0, dumps_case(Case()), (("lining_material.youngs_modulus_r", 2.0e8),))
    record = uq_sample.evaluate(s)
    assert record["status"].startswith("failed: RuntimeError: factorisation ran out of memory (")
    assert record["mu_cr_min"] is None and record["key"] == s.key


@pytest.mark.slow
def test_ctrl_c_cancels_the_study_and_keeps_the_finished_samples(tmp_path, cache):
    """SIGINT to ``brakefe uq`` once two samples are on disk: it stops (exit 130), its local
    cluster with it (no worker process outlives it), and every sample finished before is on disk
    for --resume. Bound by events, not by wall time: a busy machine only makes each step slower."""
    import signal

    env = source_env({**os.environ, "BRAKEFE_CACHE_DIR": str(cache)})
    out = tmp_path / "uq"
    proc = subprocess.Popen([sys.executable, "-m", "brakefe", "uq", *BASE, *VARY, "--samples", "40", "--seed", "5",
                             "--workers", "1", "--out", str(out)], env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, preexec_fn=interruptible)
    try:
        while len(list((out / "samples").glob("*.json"))) < 2 and proc.poll() is None:
            time.sleep(0.1)
        assert proc.poll() is None, proc.stderr.read()
        workers = descendants(proc.pid)
        assert workers  # the local cluster's processes
        proc.send_signal(signal.SIGINT)
        proc.wait(timeout=600)
    finally:
        proc.kill()
    assert proc.returncode == 130
    for _ in range(600):  # the workers are stopped with the cluster (reaped by init if orphaned)
        if not [w for w in workers if Path(f"/proc/{w}").exists()]:
            break
        time.sleep(0.1)
    assert not [w for w in workers if Path(f"/proc/{w}").exists()]
    done = len(list((out / "samples").glob("*.json")))
    assert 2 <= done < 40 and not (out / "samples.csv").exists()


@pytest.mark.slow
def test_a_study_of_the_lining_moduli_runs_on_the_parametric_basis_and_checks_it(tmp_path, cache, monkeypatch):
    """Both lining moduli scattered: the samples run on the parametric basis (built once), the
    error of every sample's mu_cr,min estimated from its residuals (no exact re-solve); with
    --verify two of them are also evaluated on stages of their own and confirm the estimate (the
    true error within ESTIMATE_FACTOR x the estimate, within the tolerance); --exact evaluates
    every sample on a stage of its own, with the same statistics within that tolerance."""
    from brakefe.study.verified import ESTIMATE_FACTOR, TOL

    monkeypatch.setenv("BRAKEFE_CACHE_DIR", str(cache))
    vary = ["--vary", "lining_material.youngs_modulus_r=normal:2.1e8:2.1e7",
            "--vary", "lining_material.youngs_modulus_theta=normal:6e9:6e8"]
    # the coarse whole brake of the parametric tests: every sample squeals (BASE's 24 x 4 grid and
    # 60 modes has no converged instability, so nothing whose error to estimate)
    base = [*BASE, "--set", "contact.n_theta=40", "--set", "contact.n_z=8", "--set", "analysis.full_order_modes=120"]
    runs = {}
    for name, extra in (("parametric", []), ("verified", ["--verify"]), ("exact", ["--exact"])):
        assert main(["uq", *base, *vary, "--samples", "4", "--seed", "1", "--workers", "1", *extra,
                     "--out", str(tmp_path / name)]) == 0
        runs[name] = json.loads((tmp_path / name / "uq.json").read_text())
    b = runs["parametric"]["study_basis"]
    assert b["kind"] == "parametric" and b["size"] > 120 and b["checks"] == []
    # where a sample's bound exceeds the tolerance (measured: the draw farthest out, E_r = 1.64e8,
    # 2 sigma low) its modes join the basis and every sample is evaluated again, under it
    assert len(b["rounds"]) == len(b["snapshots"]) + 1 == b["seconds"]["rounds"] <= 3
    assert all(ESTIMATE_FACTOR * r["max_estimated_relative_error"] > TOL for r in b["rounds"][:-1])
    assert b["within_tolerance"] and ESTIMATE_FACTOR * b["max_estimated_relative_error"] <= TOL
    assert b["seconds"]["per_sample_median"] > 0
    assert len(b["estimates"]) == 4 and all(e["estimated_relative_error"] is not None for e in b["estimates"])
    v = runs["verified"]["study_basis"]
    assert len(v["checks"]) == 2 * len(v["rounds"]) and v["seconds"]["per_check_median"] > 0  # two a round
    for c in v["checks"]:
        assert c["mu_cr_min"] is not None and c["exact_mu_cr_min"] is not None
        assert c["mu_cr_relative_difference"] <= TOL
        assert c["mu_cr_relative_difference"] <= ESTIMATE_FACTOR * c["estimated_relative_error"] + 1e-7, c
    assert runs["exact"]["study_basis"]["kind"] == "exact"
    rows = {n: [r.split(",")[3] for r in (tmp_path / n / "samples.csv").read_text().splitlines()[1:]] for n in runs}
    for a, e in zip(rows["parametric"], rows["exact"]):
        assert (a == "") == (e == "")
        if a:
            assert abs(float(a) / float(e) - 1) <= TOL
    assert runs["parametric"]["probability_unstable"] == runs["exact"]["probability_unstable"]


def test_the_running_probability_is_the_wilson_estimate_of_each_prefix():
    """Row n of the running estimate is k/n of the first n samples with the Wilson interval of
    (k, n) -- the figure's band, computed by the study, not by the plot."""
    from brakefe.uq.statistics import running_probability

    rows = running_probability([True, False, True, True])
    np.testing.assert_allclose(rows[:, 0], [1.0, 0.5, 2 / 3, 0.75])
    for n, (k, row) in enumerate(zip((1, 1, 2, 3), rows), start=1):
        np.testing.assert_allclose(row[1:], wilson_interval(k, n))
    assert running_probability([]).shape == (0, 3)

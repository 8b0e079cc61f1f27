"""Robustness studies of a model file (``brakefe uq MODEL.toml``): each sample's verdict and
largest real part against an independent eigen-solve (numpy on the companion matrix), the POD
study against the full one with its stated error, and bad input refused before any solve.
"""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import numpy as np
from conftest import example_module

from brakefe.cli import main

BAND = (0.0, 160.0)


CHAIN = example_module("examples/foreign_chain/chain.py")


def _largest_real_part(n: int, mu: float) -> float:
    """The largest real part of an eigenvalue of [[0, I], [-K - mu B, -C]] (M = I) in the band."""
    mats = {k: v.toarray() for k, v in CHAIN.chain_matrices(n).items()}
    a = np.block([[np.zeros((n, n)), np.eye(n)], [-(mats["K"] + mu * mats["B"]), -mats["C"]]])
    lam = np.linalg.eigvals(a)
    f = lam.imag / (2 * math.pi)
    return float(lam[(f >= BAND[0]) & (f <= BAND[1])].real.max())


def _rows(folder: Path) -> list[dict]:
    with open(folder / "samples.csv", newline="") as f:
        return list(csv.DictReader(f))


def test_a_model_files_study_judges_each_sample_by_its_eigenvalues(tmp_path):
    """mu ~ uniform(0, 3) on the 40-DOF chain, 16 samples, on the full model and on a POD of six
    snapshots: every sample's largest real part in the band is numpy's (1e-8 of the largest
    |lambda|), its verdict the sign of it, P(unstable) the share of unstable samples; on the POD
    every verdict is the full study's, the largest real parts agree to 1e-6 and the stated error
    of the two checked samples is below 1e-6."""
    model = CHAIN.write_chain(tmp_path / "chain", 40)
    common = ["uq", str(model), "--vary", "mu=uniform:0:3", "--samples", "16", "--band", "0:160", "--workers", "1"]
    assert main([*common, "--out", str(tmp_path / "full")]) == 0
    assert main([*common, "--reduce", "pod", "--out", str(tmp_path / "pod")]) == 0
    full, pod = _rows(tmp_path / "full"), _rows(tmp_path / "pod")
    scale = 2 * math.pi * 160
    truth = np.array([_largest_real_part(40, float(r["mu"])) for r in full])
    growth = np.array([float(r["growth_rate"]) for r in full])
    np.testing.assert_allclose(growth, truth, rtol=0, atol=1e-8 * scale)
    unstable = np.array([r["unstable"] == "1" for r in full])
    assert np.array_equal(unstable, truth > 0) and 0 < unstable.sum() < unstable.size
    summary = json.loads((tmp_path / "full" / "uq.json").read_text())
    assert summary["probability_unstable"] == unstable.mean()
    lo, hi = summary["probability_unstable_95ci"]
    assert lo < unstable.mean() < hi
    assert summary["study_basis"]["kind"] == "full"
    assert [r["mu"] for r in pod] == [r["mu"] for r in full]
    assert [r["unstable"] for r in pod] == [r["unstable"] for r in full]
    np.testing.assert_allclose([float(r["growth_rate"]) for r in pod], growth, rtol=0, atol=1e-6 * scale)
    basis = json.loads((tmp_path / "pod" / "uq.json").read_text())["study_basis"]
    assert basis["kind"] == "pod" and len(basis["checks"]) == 2 and basis["verdicts_agree"]
    assert basis["max_eigenvalue_error"] < 1e-6 and basis["dimension"] < 40
    page = (tmp_path / "pod" / "uq.html").read_text()
    assert page.index("P(unstable)") < page.index("<figure")  # the verdict first


def test_a_model_files_study_refuses_bad_input_before_any_solve(tmp_path, capsys):
    """An unknown parameter, a varied name twice, no band, a case's option: exit 2, naming it,
    nothing written."""
    model = CHAIN.write_chain(tmp_path / "chain", 12)
    out = tmp_path / "out"
    base = ["uq", str(model), "--samples", "4", "--band", "0:160", "--out", str(out)]
    assert main([*base, "--vary", "speed=uniform:0:1"]) == 2
    assert "speed" in capsys.readouterr().err
    assert main([*base, "--vary", "mu=uniform:0:1", "--vary", "mu=normal:0.3:0.1"]) == 2
    assert main(["uq", str(model), "--samples", "4", "--vary", "mu=uniform:0:1", "--out", str(out)]) == 2
    assert "--band" in capsys.readouterr().err
    assert main([*base, "--vary", "mu=uniform:1:0"]) == 2
    assert main([*base, "--vary", "mu=uniform:0:1", "--set", "mesh.drum_size=0.01"]) == 2
    assert not out.exists()

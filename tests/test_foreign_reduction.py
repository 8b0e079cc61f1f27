"""Foreign models along a parameter: the eigenvalues tracked, onsets refined, and the modal and POD
reductions with their measured error.

Independent truths: the first-order companion matrix of the quadratic, formed here and solved by
numpy (the onsets), the full model's eigenvalues (the reductions), and the convergence of the POD
with its snapshots.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
import scipy.sparse as sp
from conftest import example_module

from brakefe.analysis.quadratic import quadratic_roots
from brakefe.analysis.quadratic_sweep import eigenvalue_error, growth, reduce_foreign, sweep_quadratic
from brakefe.fom.foreign import Coefficient, ForeignModel, ForeignModelError, MatrixTerm

BAND = (0.0, 160.0)


#: The example's chain: n unit masses, a circulatory coupling whose lowest modes flutter with mu.
CHAIN = example_module("examples/foreign_chain/chain.py")
_matrices = CHAIN.chain_matrices


def _model(n: int) -> ForeignModel:
    mats = _matrices(n)

    def term(name, coefficient="1"):
        return MatrixTerm(name, sp.csr_matrix(mats[name]), Coefficient(coefficient), Path(f"{name}.mtx"))

    return ForeignModel({"mu": 0.3}, (term("M"),), (term("C"),), (term("K"), term("B", "mu")), Path("chain.toml"))


def _companion_roots(n: int, mu: float) -> np.ndarray:
    """The eigenvalues of [[0, I], [-K - mu B, -C]] (M = I), by numpy, in the band."""
    mats = {k: v.toarray() for k, v in _matrices(n).items()}
    a = np.block([[np.zeros((n, n)), np.eye(n)], [-(mats["K"] + mu * mats["B"]), -mats["C"]]])
    lam = np.linalg.eigvals(a)
    f = lam.imag / (2 * math.pi)
    return lam[(f >= BAND[0]) & (f <= BAND[1])]


def test_pod_converges_with_its_snapshots_and_the_modal_basis_does_not():
    """The POD basis' eigenvalue error (the relative metric, at the midpoints between snapshots)
    falls with the snapshots to < 1e-9 at five; the classical modal basis of the same dimension
    stays > 1e-4 (the non-symmetric problem's eigenvectors are not near its real modes); at a
    value of mu neither the snapshots nor the checks saw, the POD model's eigenvalues in the band
    are the full model's within 1e-6, and its basis holds their eigenvectors (subspace angle)."""
    m = _model(80)
    pods = [reduce_foreign(m, "pod", BAND, "mu", (0.0, 1.0), snapshots=k) for k in (2, 3, 5)]
    errors = [p.error for p in pods]
    assert errors[0] > errors[1] > errors[2] and errors[2] < 1e-9, errors
    assert all(c.subspace_angle < 1e-5 for c in pods[2].checks)
    dim = pods[2].basis.shape[1]
    assert dim < m.n
    modal = reduce_foreign(m, "modal", BAND, "mu", (0.0, 1.0), modes=dim)
    assert modal.error > 1e-4 > 1e5 * errors[2]
    at = m.values(mu=0.37)
    full = quadratic_roots(m, at, BAND).eigenvalues
    assert full.size >= 5
    assert eigenvalue_error(full, quadratic_roots(pods[2].model, at).eigenvalues) < 1e-6
    # the coefficient functions are kept: the same terms, r x r
    assert [t.name for t in pods[2].model.stiffness] == ["K", "B"]
    assert pods[2].model.stiffness[1].coefficient.text == "mu" and pods[2].model.n == dim


def test_the_sweep_refines_every_onset_and_the_reduced_model_finds_the_same():
    """Along mu the full model's onsets are refined: just below each the branch's root (numpy's,
    on the companion matrix) is not growing, just above it is, and the frequency there is that
    root's; the POD-reduced model's sweep finds the same onsets to 1e-8."""
    n = 60
    m = _model(n)
    values = np.linspace(0.0, 1.0, 11)
    full = sweep_quadratic(m, "mu", values, BAND)
    onsets = [c for c in full.crossings if c.kind == "onset"]
    assert len(onsets) >= 2
    for c in onsets:
        below, above = (_companion_roots(n, c.value + d) for d in (-1e-6, 1e-6))
        near = [r[np.argmin(np.abs(r.imag / (2 * math.pi) - c.frequency_hz))] for r in (below, above)]
        assert growth(near[0]) < 0 < growth(near[1])
        assert near[1].imag / (2 * math.pi) == pytest.approx(c.frequency_hz, rel=1e-6)
    record = full.record()
    assert record["unstable_at_each_value"][0] == 0 and max(record["unstable_at_each_value"]) >= 2
    red = reduce_foreign(m, "pod", BAND, "mu", (0.0, 1.0), snapshots=5)
    reduced = sweep_quadratic(red.model, "mu", values, BAND)
    assert [c.kind for c in reduced.crossings] == [c.kind for c in full.crossings]
    np.testing.assert_allclose([c.value for c in reduced.crossings], [c.value for c in full.crossings], rtol=1e-8)


def test_a_sweep_by_the_sparse_walk_holds_roots_neutral_to_its_own_tolerance(monkeypatch):
    """The chain swept with the sparse walk (the dense limit lowered below its size): the sweep
    takes the walk's neutral tolerance (1e-6 |lambda|, not QZ's 1e-9) and finds the dense sweep's
    onsets and ends; an onset is where the growth leaves the neutral band, so the walk's come
    later by the band's width over the growth's slope (measured 1.9e-5 relative; < 1e-4)."""
    from brakefe.analysis import quadratic
    from brakefe.analysis.quadratic import NEUTRAL_TOL, SPARSE_NEUTRAL_TOL

    m = _model(60)
    values = np.linspace(0.0, 1.0, 6)
    dense = sweep_quadratic(m, "mu", values, BAND)
    monkeypatch.setattr(quadratic, "DENSE_LIMIT", 50)
    walked = sweep_quadratic(m, "mu", values, BAND)
    assert dense.neutral == NEUTRAL_TOL and walked.neutral == SPARSE_NEUTRAL_TOL
    assert [c.kind for c in walked.crossings] == [c.kind for c in dense.crossings] and dense.crossings
    for w, d in zip(walked.crossings, dense.crossings):
        assert (w.value >= d.value) == (w.kind == "onset") and w.value == pytest.approx(d.value, rel=1e-4)


def test_a_neutral_gyroscopic_rotor_has_no_onset():
    """An undamped rotor's roots are imaginary up to round-off at every speed: the sweep finds no
    onset (a real part of 1e-13 is not growth)."""
    eye, j = sp.eye(2, format="csr"), sp.csr_matrix(np.array([[0.0, -1.0], [1.0, 0.0]]))
    m = ForeignModel({"omega": 50.0}, (MatrixTerm("M", eye, Coefficient("1"), Path("eye")),),
                     (MatrixTerm("G", j, Coefficient("2 * omega"), Path("j")),),
                     (MatrixTerm("K", eye, Coefficient("4e6 - omega**2"), Path("eye")),), Path("rotor.toml"))
    sweep = sweep_quadratic(m, "omega", np.linspace(0.0, 1500.0, 16), (0.0, 1000.0))
    assert sweep.crossings == () and not any(sweep.record()["unstable_at_each_value"])


def test_the_cea_command_sweeps_a_reduced_model(tmp_path, capsys):
    """``brakefe cea MODEL.toml --sweep mu=0:1:11 --reduce pod``: stability.json with the onsets of
    the full model's sweep (to 1e-8), the reduction and its measured error, the figure; bad sweeps
    are refused with exit 2 and nothing written."""
    from brakefe.cli import main

    path = CHAIN.write_chain(tmp_path, 60)
    out = tmp_path / "out"
    assert main(["cea", str(path), "--sweep", "mu=0:1:11", "--reduce", "pod", "--snapshots", "5",
                 "--band", "0:160", "--out", str(out)]) == 0
    data = json.loads((out / "stability.json").read_text())
    full = sweep_quadratic(_model(60), "mu", np.linspace(0.0, 1.0, 11), BAND)
    assert [c["kind"] for c in data["crossings"]] == [c.kind for c in full.crossings]
    np.testing.assert_allclose([c["mu"] for c in data["crossings"]], [c.value for c in full.crossings], rtol=1e-8)
    assert data["reduction"]["kind"] == "pod" and data["reduction"]["error"] < 1e-9
    assert data["reduction"]["dimension"] < data["model"]["dofs"] == 60
    assert (out / "stability.png").stat().st_size > 10_000
    page = (out / "report.html").read_text()
    first = min(full.crossings, key=lambda c: c.value)
    assert page.index("<div class='verdict'>") < page.index("pod basis of")  # the verdict first
    assert f"the first at <b>mu = {first.value:.6g}</b>" in page and "<img" in page
    printed = capsys.readouterr().out
    assert "pod basis:" in printed and "onset of instability at mu = " in printed
    for bad in (["--sweep", "mu=1:0:5"], ["--sweep", "speed=0:1:3"], ["--reduce", "pod"],
                ["--sweep", "mu=0:1:3", "--reduce", "pod", "--snapshots", "1"]):
        target = tmp_path / "bad"
        assert main(["cea", str(path), *bad, "--band", "0:160", "--out", str(target)]) == 2
        assert not target.exists()


def test_a_pod_needs_a_span_and_two_snapshots():
    m = _model(20)
    with pytest.raises(ForeignModelError, match="at least two snapshots"):
        reduce_foreign(m, "pod", BAND, "mu", (0.0, 1.0), snapshots=1)
    with pytest.raises(ForeignModelError, match="no parameter 'speed'"):
        reduce_foreign(m, "pod", BAND, "speed", (0.0, 1.0))
    with pytest.raises(ForeignModelError, match="one of"):
        reduce_foreign(m, "qr", BAND)


def test_the_sparse_modal_basis_spans_the_dense_one(monkeypatch):
    """Above the dense limit the real modes come from shift-invert Lanczos: the same subspace as
    the dense symmetric solver's (largest principal angle < 1e-8)."""
    import scipy.linalg as sla

    from brakefe.rom.reductors import projection

    m = _model(120)
    dense = projection.modal_basis(m, 12)
    monkeypatch.setattr(projection, "MODAL_DENSE_LIMIT", 50)
    sparse = projection.modal_basis(m, 12)
    assert np.max(sla.subspace_angles(dense, sparse)) < 1e-8
    np.testing.assert_allclose(sparse.T @ sparse, np.eye(12), atol=1e-12)


def test_the_eigenvalue_sensitivities_are_the_slopes_of_the_eigenvalues():
    """d lambda / d p of the dense solver (left and right eigenvectors, the terms' coefficient
    derivatives by the complex step) against central differences of the eigenvalues themselves,
    for a parameter in the friction stiffness (mu) and one in the mass and the damping through
    sqrt and exp (s): 1e-6 of the largest slope, every eigenvalue of the 40-DOF chain."""
    mats = _matrices(40)

    def term(name, coefficient="1"):
        return MatrixTerm(name, sp.csr_matrix(mats[name]), Coefficient(coefficient), Path(f"{name}.mtx"))

    model = ForeignModel({"mu": 0.3, "s": 0.5}, (term("M", "1 + 0.1 * sqrt(s)"),), (term("C", "exp(-s)"),),
                         (term("K"), term("B", "mu")), Path("chain.toml"))
    roots = quadratic_roots(model)
    assert roots.eigenvalues.size == 40 and set(roots.sensitivities) == {"mu", "s"}
    for p, h in (("mu", 1e-5), ("s", 1e-5)):
        up, down = (quadratic_roots(model, model.values(**{p: model.parameters[p] + d})).eigenvalues
                    for d in (h, -h))
        lam = roots.eigenvalues[:, None]
        slope = (up[np.argmin(np.abs(up - lam), axis=1)] - down[np.argmin(np.abs(down - lam), axis=1)]) / (2 * h)
        exact = roots.sensitivities[p]
        assert np.abs(exact).max() > 1.0
        assert np.abs(slope - exact).max() < 1e-6 * np.abs(exact).max(), (p, np.abs(slope - exact).max())

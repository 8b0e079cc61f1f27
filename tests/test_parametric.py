"""Studies away from the nominal case on the whole brake: the parametric basis and its error control
(coarse whole brake, 42k DOFs, 120 coupled modes).

Independent truths: the structural stiffness assembled as a whole (the affine pieces must sum to
it) and by finite differences (the derivatives of the corrections); the nominal model (the
parametric model at the nominal case); separate runs -- a new whole-brake reference of the
changed case: meshing, assembly, its own eigen-solve -- for the exact path; the exact path at
every point for the parametric one.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from conftest import WHOLE_BRAKE, whole_brake_system

from brakefe.analysis.stability import stability_analysis
from brakefe.fom.system import full_order_system
from brakefe.params import with_overrides
from brakefe.rom.reductors.parametric import affine_brake, parametric_basis
from brakefe.study.stage import model_stage
from brakefe.study.trust import GAP_RULE
from brakefe.study.verified import ESTIMATE_FACTOR, TOL, _counted, compare, field_of, point_case, study_models

CASE = WHOLE_BRAKE
MU = np.linspace(0.0, 0.5, 51)


_system = whole_brake_system  # built once per session (conftest)


@pytest.fixture(scope="module")
def stage(whole_brake_cache):
    return model_stage(CASE, whole_brake_cache)


def _rule(st) -> dict:
    return {"mu": MU, "f_max": st.band_hz[1], "min_gap": GAP_RULE}


def test_the_affine_pieces_are_the_whole_brake_and_their_derivatives_exact():
    """The pieces sum to the assembled stiffness at the nominal case; at another lining and shoe
    material they sum to that case's assembly; the derivative of a lining modulus (its region and
    the springs) is the central difference of the assembled system."""
    system = _system()
    fields = ["shoe_material.youngs_modulus", "lining_material.youngs_modulus_r", "lining_material.shear_modulus_rz"]
    brake = affine_brake(CASE, system, fields)
    assert {"drum", "shoe.steel"} <= set(brake.pieces) and sum(n.startswith("shoe.lining.") for n in brake.pieces) == 9
    assert "rest" not in brake.pieces  # the drum's block and the shoes' groups cover the brake
    assert set(affine_brake(CASE, system, ["analysis.lining_stiffness_scale"]).pieces) == {"drum", "rest"}
    scale = abs(system.structure).max()
    assert abs(brake.structure(CASE) - system.structure).max() < 1e-12 * scale
    moved = with_overrides(CASE, ["shoe_material.youngs_modulus=1.9e11", "lining_material.youngs_modulus_r=2.5e8",
                                  "lining_material.shear_modulus_rz=4e8"])
    other = full_order_system(moved, system.meshes)
    assert abs(brake.structure(moved) - other.structure).max() < 1e-12 * scale
    assert abs(brake.system_at(moved).a1 - other.a1).max() < 1e-12 * abs(other.a1).max()
    # the derivative of the region's stiffness (D = S^-1 of the moduli) and the springs: a central
    # difference of the affine system, which equals the assembly (above)
    h = 1e5
    up, down = (with_overrides(CASE, [f"lining_material.youngs_modulus_r={2.1e8 + s * h!r}"]) for s in (1, -1))
    fd = ((brake.structure(up) + brake.system_at(up).a1) - (brake.structure(down) + brake.system_at(down).a1)) / (2 * h)
    assert abs(brake.derivative("lining_material.youngs_modulus_r") - fd).max() < 1e-6 * abs(fd).max()
    with pytest.raises(ValueError, match="lining.thickness"):
        affine_brake(CASE, system, ["lining.thickness"])


def test_the_parametric_model_at_the_nominal_case_is_the_nominal_model(stage):
    """On the enriched basis (the cached float32 modes refined, their corrections for k and a
    lining modulus), the nominal case's Ritz model is the nominal coupled-mode model: the same
    spectrum with friction and the same instabilities (the nominal modes lie in the basis)."""
    from brakefe.study.verified import _nominal_modes

    brake = affine_brake(CASE, _system(), ["analysis.lining_stiffness_scale", "lining_material.youngs_modulus_r"])
    modes, classes = _nominal_modes(stage)
    (projected,), facts, _ = parametric_basis(brake, modes, classes, {"analysis.lining_stiffness_scale": 0.25,
                                                                   "lining_material.youngs_modulus_r": 3e7},
                                           [], [(brake.system, stage.model.n, None)])
    n = stage.model.n
    assert n < facts["directions"] <= 2 * n and n < projected.size <= n + facts["directions"]
    reduction, freqs, phases = projected.reduction(CASE, CASE)
    nominal = reduction.model
    np.testing.assert_allclose(freqs, stage.reference.frequencies_hz, rtol=1e-8, atol=1e-2)  # zero modes
    clear = stage.reference.phases != 0
    np.testing.assert_array_equal(phases[clear], stage.reference.phases[clear])
    for mu in (0.0, 0.3):
        a, b = (np.sort_complex(np.linalg.eigvals(m.stiffness(mu))) for m in (nominal, stage.model))
        assert np.abs(a - b).max() < 1e-8 * np.abs(b).max()
    d = compare(_counted(nominal, MU, stage.band_hz[1], GAP_RULE), _counted(stage.model, MU, stage.band_hz[1],
                                                                              GAP_RULE), MU[-1])
    assert d["instabilities"] and d["max_mu_cr_relative_difference"] < 1e-7


def _merged_classes(result, mu: float, modes: tuple[int, int]) -> tuple[frozenset, ...]:
    """The modes of a pair, each as the set of modes it has merged with below ``mu`` (transitively)."""
    classes = {m: {m} for i in result.instabilities for m in i.modes}
    for i in sorted(result.instabilities, key=lambda i: i.mu_cr):
        if i.mu_cr >= mu:
            break
        joined = classes[i.modes[0]] | classes[i.modes[1]]
        for m in joined:
            classes[m] = joined
    return tuple(sorted((frozenset(classes.get(m, {m})) for m in modes), key=min))


@pytest.mark.slow
def test_exact_points_equal_separate_runs(stage, whole_brake_cache):
    """--exact (the coupled modes re-solved on the affine system) is a separate run: a new
    reference of the changed case (meshing, assembly with the new material, its own solve)."""
    for point in ({"lining_material.youngs_modulus_r": 1.8e8}, {"supports.backing_plate_stiffness_z": 1e6}):
        exact = study_models(CASE, [point], st=stage, exact=True, **_rule(stage))
        assert exact.basis["kind"] == "exact"
        separate = model_stage(point_case(CASE, point), whole_brake_cache).model
        a, b = (stability_analysis(m, MU) for m in (exact.models[0], separate))
        assert len(a.instabilities) == len(b.instabilities) >= 2
        for x, y in zip(a.instabilities, b.instabilities):
            # a mode's number after it has merged with another and split again is either's: modes
            # of a pair merged at a lower mu are one (measured: 33/34 merge at 0.013, and the pair at
            # 0.259 is 31/33 in one solve, 31/34 in the other, single-threaded BLAS)
            assert _merged_classes(a, x.mu_cr, x.modes) == _merged_classes(b, y.mu_cr, y.modes)
            # two solves of the same eigenproblem, equal to the coupled modes' accuracy (REFERENCE_TOL:
            # omega^2 to ~2.4e-9, brakefe.rom.coupled_modes), not to round-off: measured 8.6e-11
            # (lining) and 0 (a spring) with threaded BLAS, 1.07e-9 single-threaded
            assert abs(x.mu_cr / y.mu_cr - 1) < 1e-8
            assert abs(x.frequency_hz / y.frequency_hz - 1) < 1e-8


def _true_errors(study, points, stage) -> list[dict]:
    """The study's points against their exact re-solves (:func:`compare`)."""
    exact = study_models(CASE, points, st=stage, exact=True, **_rule(stage))
    return [compare(_counted(a, MU, stage.band_hz[1], GAP_RULE), _counted(b, MU, stage.band_hz[1], GAP_RULE), MU[-1])
            for a, b in zip(study.models, exact.models)]


@pytest.mark.slow
@pytest.mark.parametrize("field, values", [
    ("k", np.linspace(0.8, 1.3, 5)),
    ("k_h", np.linspace(0.0, 2e6, 5)),
    ("k_bz", np.linspace(0.0, 2e6, 5)),
    ("lining_material.youngs_modulus_r", np.linspace(1.8e8, 2.4e8, 5)),
])
def test_sweeps_of_each_kind_state_an_error_the_exact_re_solves_confirm(stage, whole_brake_cache, field, values):
    """At every point the residual estimate of the error of mu_cr,min (no eigen-solve of the
    whole brake) is confirmed by the point re-solved exactly (which equals a separate run, above):
    the true error within ESTIMATE_FACTOR x the estimate (measured: 0.72-1.28 x), and within
    TOL as the study states; the nominal coupled modes are several per cent off (the lining
    stiffness)."""
    points = [{field: float(v)} for v in values]
    study = study_models(CASE, points, st=stage, cache=whole_brake_cache, **_rule(stage))
    b = study.basis
    assert b["kind"] == "parametric" and b["size"] > stage.model.n and b["within_tolerance"]
    assert not b["checks"] and b["max_mu_cr_relative_difference"] is None  # no re-solve unless verified
    assert [e["point"] for e in b["estimates"]] == [{field_of(field): float(v)} for v in values]
    for e, d in zip(b["estimates"], _true_errors(study, points, stage)):
        assert d["exact_mu_cr_min"] is not None
        true = d["mu_cr_min_relative_difference"]
        assert true <= ESTIMATE_FACTOR * e["estimated_relative_error"] + 1e-7, (e["point"], true, e)
        assert true <= TOL
    again = study_models(CASE, points, st=stage, cache=whole_brake_cache, **_rule(stage))
    assert again.basis["from_cache"] and again.basis["estimates"] == b["estimates"]
    np.testing.assert_array_equal(again.models[1].operator.term("friction").matrix,
                                  study.models[1].operator.term("friction").matrix)
    if field == "k":  # the nominal modes at k = 0.925 (the error this basis removes)
        exact = study_models(CASE, points[1:2], st=stage, exact=True, **_rule(stage))
        stale = _counted(stage.model.with_parameters(k=float(values[1])), MU, stage.band_hz[1], GAP_RULE)
        d = compare(stale, _counted(exact.models[0], MU, stage.band_hz[1], GAP_RULE), MU[-1])
        assert abs(d["mu_cr_min"] / d["exact_mu_cr_min"] - 1) > 0.02  # measured 2.7 %


@pytest.mark.slow
def test_a_wide_range_is_enriched_where_its_estimate_fails_and_verified(stage, whole_brake_cache):
    """k from 0.5 to 2.0: the first-order corrections alone miss the ends by more than TOL, by the
    estimate's bound; a snapshot (the first-order corrections of the worst point's Ritz vectors, one block
    solve) joins the basis and the estimate falls below TOL; ``verify`` re-solves the ends and the
    middle exactly and they confirm it (true error within ESTIMATE_FACTOR x the estimate)."""
    points = [{"k": float(v)} for v in np.linspace(0.5, 2.0, 16)]
    study = study_models(CASE, points, st=stage, cache=whole_brake_cache, verify=True, **_rule(stage))
    b = study.basis
    assert ESTIMATE_FACTOR * b["rounds"][0]["max_estimated_relative_error"] > TOL and b["snapshots"]
    assert len(b["rounds"]) == len(b["snapshots"]) + 1 and b["size"] > b["rounds"][0]["basis_size"]
    assert b["within_tolerance"] and ESTIMATE_FACTOR * b["max_estimated_relative_error"] <= TOL
    assert [c["index"] for c in b["checks"]] == [0, 7, 15]  # the ends and the middle
    for c in b["checks"]:
        assert c["mu_cr_min_relative_difference"] <= ESTIMATE_FACTOR * c["estimated_relative_error"] + 1e-7, c
        assert c["mu_cr_min_relative_difference"] <= TOL
    assert b["max_mu_cr_relative_difference"] == max(c["max_mu_cr_relative_difference"] for c in b["checks"])


@pytest.mark.slow
def test_the_design_steps_follow_the_coupled_modes(stage, whole_brake_cache):
    """d mu_cr / dk of the headline pair along the parametric basis against central differences of
    separate runs (exact re-solves at k = 0.99, 1.01): within 1e-3 (measured 3.1e-4), where the
    nominal basis (the analytic derivative on the nominal modes) is 6.4 % off."""
    from brakefe.analysis.sensitivity import family_onset_derivative, onset_derivative

    x = _counted(stage.model, MU, stage.band_hz[1], GAP_RULE).instabilities[0]
    study = study_models(CASE, [{"k": 0.9}, {"k": 1.1}], st=stage, cache=whole_brake_cache, **_rule(stage))
    family = family_onset_derivative(stage.model, lambda v: study.model_at({"analysis.lining_stiffness_scale": v}),
                                     x.mu_cr, x.frequency_hz, 1.0, 0.1)
    exact = study_models(CASE, [{"k": 0.99}, {"k": 1.01}], st=stage, exact=True, **_rule(stage))

    def onset(model):
        found = _counted(model, MU, None, None).instabilities
        return min(found, key=lambda y: abs(y.frequency_hz / x.frequency_hz - 1) + abs(y.mu_cr - x.mu_cr)).mu_cr

    fd = (onset(exact.models[1]) - onset(exact.models[0])) / 0.02
    assert family == pytest.approx(fd, rel=1e-3)
    assert abs(onset_derivative(stage.model, x.mu_cr, x.frequency_hz, "k") / fd - 1) > 0.03  # measured 6.4 %


@pytest.mark.slow
def test_the_sweep_command_states_its_basis(tmp_path, capsys, monkeypatch, whole_brake_cache):
    """``brakefe sweep`` on a lining modulus: the basis and its checks in the JSON and on the
    console; ``--exact`` states an exact basis and agrees within the stated tolerance."""
    from brakefe.cli import main
    from brakefe.fe.store import CacheWarning

    monkeypatch.setenv("BRAKEFE_CACHE_DIR", str(whole_brake_cache))
    base = ["sweep", "--set", "mesh.drum_size=0.03", "--set", "mesh.shoe_size=0.02", "--set", "contact.n_theta=40",
            "--set", "contact.n_z=8", "--set", "analysis.full_order_modes=120", "--set", "analysis.sweep_mu_steps=51",
            "--param", "lining_material.youngs_modulus_r", "--values", "1.9e8:2.3e8:3"]
    assert main([*base, "--out", str(tmp_path / "p")]) == 0
    assert "basis (parametric): the nominal 120 coupled modes enriched" in capsys.readouterr().out
    entry = max(whole_brake_cache.glob("study-*.npz"), key=lambda p: p.stat().st_mtime)
    entry.write_bytes(entry.read_bytes()[:2000])  # a corrupt study basis is rebuilt, the same
    with pytest.warns(CacheWarning, match="rebuilding corrupt cache entry"):
        assert main([*base, "--out", str(tmp_path / "p2")]) == 0
    np.testing.assert_allclose(
        json.loads((tmp_path / "p2" / "sweep_lining_material.youngs_modulus_r.json").read_text())["mu_cr_min"],
        json.loads((tmp_path / "p" / "sweep_lining_material.youngs_modulus_r.json").read_text())["mu_cr_min"],
        rtol=1e-9)
    assert main([*base, "--exact", "--out", str(tmp_path / "e")]) == 0
    p, e = (json.loads((tmp_path / n / "sweep_lining_material.youngs_modulus_r.json").read_text()) for n in "pe")
    assert p["basis"]["kind"] == "parametric" and len(p["basis"]["estimates"]) == 3 and not p["basis"]["checks"]
    assert e["basis"]["kind"] == "exact"
    np.testing.assert_allclose(p["mu_cr_min"], e["mu_cr_min"], rtol=TOL)
    assert main(["sweep", "--param", "lining.thickness", "--values", "0.004:0.006:3",
                 "--out", str(tmp_path / "x")]) == 2
    assert "--param" in capsys.readouterr().err


def test_a_sweep_of_a_field_no_basis_depends_on_is_exact(whole_brake_cache):
    """A damping ratio does not enter the coupled modes (the reference's inputs have no damping
    field): the nominal basis is exact for it, and the study says so, without any re-solve."""
    damped = with_overrides(CASE, ["damping.drum_modal_ratio=0.01"])
    st = model_stage(damped, whole_brake_cache)
    study = study_models(damped, [{"zeta_d": 0.0}, {"zeta_d": 0.02}], st=st, **_rule(st))
    assert study.basis["kind"] == "nominal" and study.model_at is None
    for model, zeta in zip(study.models, (0.0, 0.02)):
        expected = st.model.with_parameters(zeta_d=zeta)
        assert model.values == expected.values
        np.testing.assert_array_equal(model.damping_matrix(0.2), expected.damping_matrix(0.2))


def test_a_check_compares_a_root_that_grows_at_zero_frequency():
    """The damped analysis at its edges reports a root growing without oscillating (0 Hz, from
    mu = 0): a check compares it by absolute differences instead of dividing by zero, and an
    instability only one model has counts as an infinite difference."""
    from brakefe.analysis.spectrum import Instability
    from brakefe.analysis.stability import StabilityResult

    def result(*found):
        return StabilityResult(MU, np.zeros((MU.size, 2)), np.zeros(2), (), tuple(found))

    still = Instability((1, 1), 0.0, 0.0)
    d = compare(result(still), result(still), MU[-1])
    assert d["max_mu_cr_relative_difference"] == 0.0 and d["instabilities"][0]["frequency_relative_difference"] == 0
    moved = compare(result(Instability((1, 1), 0.01, 0.0)), result(still), MU[-1])
    assert moved["max_mu_cr_relative_difference"] == pytest.approx(0.01)
    pair = Instability((3, 4), 0.2, 2500.0)
    assert compare(result(still), result(still, pair), MU[-1])["max_mu_cr_relative_difference"] == np.inf

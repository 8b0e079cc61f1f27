"""Tracking through crossing, veering and merging; veering vs crossing; eigenvalue derivatives."""

from __future__ import annotations

import numpy as np
import pytest

from brakefe.analysis.sensitivity import (
    classify_near_approaches,
    eigenvalue_derivatives,
    eigenvector_sensitivity,
)
from brakefe.analysis.stability import stability_analysis
from brakefe.rom.model import ReducedModel


def _model(omega2, a1, b1, c0=None, c1=None):
    n = len(omega2)
    z = np.zeros((n, n))
    return ReducedModel.from_matrices(np.asarray(omega2, float), np.asarray(a1, float), np.asarray(b1, float),
                        z if c1 is None else c1, z if c0 is None else c0,
                        tuple(("q", i + 1) for i in range(n)))


def test_tracking_keeps_labels_through_crossing_veering_and_merging():
    w = np.array([1.0, 1.2, 2.0, 2.6, 3.5, 4.1]) * 1e7
    b = np.zeros((6, 6))
    b[0, 1], b[1, 0] = 5e6, -5e6  # 1/2: skew coupling -> merging at mu = 0.2
    b[2, 2], b[3, 3] = 2e7, -2e7  # 3/4: uncoupled, cross at mu = 0.15
    b[4, 4], b[5, 5] = 2e7, -2e7  # 5/6: symmetric coupling -> veering near mu = 0.15
    b[4, 5] = b[5, 4] = 5e5
    model = _model(w, np.zeros((6, 6)), b)
    mu = np.linspace(0, 0.4, 401)
    res = stability_analysis(model, mu)
    s = res.eigenvalues
    # crossing: each branch keeps its own straight line through the crossing
    np.testing.assert_allclose(s[:, 2].real, w[2] + mu * 2e7, rtol=1e-9)
    np.testing.assert_allclose(s[:, 3].real, w[3] - mu * 2e7, rtol=1e-9)
    # veering: the branches never exchange, mode 5 stays below mode 6; the coupling is mu * 5e5,
    # so the minimum gap is 2 |c| = 2 * 0.15 * 5e5 at mu = 0.15 (a grid point)
    assert np.all(s[:, 4].real < s[:, 5].real)
    assert (s[:, 5].real - s[:, 4].real).min() == pytest.approx(2 * 0.15 * 5e5, rel=1e-6)
    # merging: 1/2 at the closed-form mu_cr, nothing else
    d = (w[1] - w[0]) / 2
    mu_exact = d / 5e6  # ((w1 - w2)/2)^2 - (5e6 mu)^2 = 0
    assert [i.modes for i in res.instabilities] == [(1, 2)]
    assert res.instabilities[0].mu_cr == pytest.approx(mu_exact, rel=1e-6)


def _pair(c):
    """K(k) = [[2e7 + c, c], [c, 1e7 + c + 2e7 k]]: diagonals meet at k = 0.5, min gap 2|c|."""
    return _model([2e7, 1e7], np.diag([0.0, 2e7]), np.zeros((2, 2)),
                  c0=np.array([[c, c], [c, c]]))


def test_symmetric_two_by_two_veers_with_gap_two_c_and_uncoupled_crosses():
    ks = np.linspace(0.2, 0.8, 31)
    veer = classify_near_approaches(_pair(4e5), ks)
    assert len(veer) == 1 and veer[0].kind == "veering"
    assert veer[0].k == pytest.approx(0.5, abs=1e-6)
    s_mean = 2e7 + 4e5
    gap_hz = (np.sqrt(s_mean + 4e5) - np.sqrt(s_mean - 4e5)) / (2 * np.pi)
    assert veer[0].gap_hz == pytest.approx(gap_hz, rel=1e-6)
    cross = classify_near_approaches(_pair(0.0), ks)
    assert len(cross) == 1 and cross[0].kind == "crossing" and cross[0].gap_hz < 1e-3


def test_eigenfunction_sensitivity_as_in_figs_10_and_11():
    ks = np.linspace(0.3, 0.7, 81)
    srr, srs = eigenvector_sensitivity(_pair(4e5), ks, 1, 2)
    # veering: S_rr dips continuously (no single-step exchange), S_rs rises and falls
    assert srr.min() > 0.9 and srr.max() == pytest.approx(1.0, abs=1e-3)
    assert 0.05 < srs.max() < 0.45
    srr, srs = eigenvector_sensitivity(_pair(0.0), ks, 1, 2)
    # crossing: exchange in one step, S_rr 1 -> 0 and S_rs 0 -> 1 there, exact elsewhere
    jump = int(np.argmin(srr))
    assert srr[jump] < 1e-12 and srs[jump] == pytest.approx(1.0, abs=1e-12)
    assert np.all(np.delete(srr, jump) > 1 - 1e-12)


@pytest.mark.parametrize("parameter", ["mu", "lining_stiffness", "hydraulic_stiffness"])
def test_eigenvalue_derivatives_match_central_differences(parameter):
    rng = np.random.default_rng(3)
    n = 6
    w = np.sort(rng.uniform(1e6, 4e7, n))
    g = rng.normal(size=(n, n)) * 1e3
    a1 = g @ g.T
    b1 = rng.normal(size=(n, n)) * 3e5
    h = rng.normal(size=(2, n)) * 1e-1
    c1 = h.T @ h
    model = _model(w, a1, b1, c1=c1).with_parameters(k=1.1, k_h=2e5)
    p0 = {"mu": 0.05, "lining_stiffness": 1.1, "hydraulic_stiffness": 2e5}[parameter]
    step = 1e-5 * max(abs(p0), 1.0)

    def eig_at(p):
        kw = {"mu": 0.05, "k": 1.1, "k_h": 2e5}
        kw[{"mu": "mu", "lining_stiffness": "k", "hydraulic_stiffness": "k_h"}[parameter]] = p
        return np.linalg.eigvals(model.stiffness(kw["mu"], kw["k"], kw["k_h"]))

    s, ds = eigenvalue_derivatives(model, parameter, 0.05, 1.1, 2e5)
    plus, minus = eig_at(p0 + step), eig_at(p0 - step)
    order = [np.argmin(np.abs(plus - x)) for x in s], [np.argmin(np.abs(minus - x)) for x in s]
    fd = (plus[order[0]] - minus[order[1]]) / (2 * step)
    np.testing.assert_allclose(ds, fd, rtol=1e-6, atol=1e-6 * np.abs(ds).max())


def test_parallel_stiffness_sweep_equals_serial():
    from brakefe.analysis.sweeps import stiffness_sweep

    rng = np.random.default_rng(5)
    n = 8
    w = np.sort(rng.uniform(1e6, 2e7, n))
    g = rng.normal(size=(n, n)) * 1e3
    b1 = rng.normal(size=(n, n)) * 4e6  # strong enough friction for 0-3 merging pairs per point
    model = _model(w, g @ g.T, b1)
    ks = np.linspace(0.5, 1.5, 6)
    mu = np.linspace(0, 1, 41)
    serial = stiffness_sweep(model, "lining_stiffness", ks, mu, workers=1)
    parallel = stiffness_sweep(model, "lining_stiffness", ks, mu, workers=2)
    np.testing.assert_array_equal(serial.pairs, parallel.pairs)
    np.testing.assert_allclose(serial.mu_cr_min, parallel.mu_cr_min, rtol=1e-12, equal_nan=True)
    np.testing.assert_allclose(serial.static_frequencies_hz, parallel.static_frequencies_hz, rtol=1e-12)
    full = [stability_analysis(model, mu, k=k).instabilities for k in ks]
    assert sum(len(f) >= 2 for f in full) >= 3  # the shortcut below has pairs to leave out
    # the sweep refines only the candidates for the first onset: same mu_cr,min as a full analysis
    for found, m_min, pair in zip(full, serial.mu_cr_min, serial.pairs):
        if not found:
            assert np.isnan(m_min)
            continue
        assert m_min == pytest.approx(found[0].mu_cr, rel=1e-12) and tuple(pair) == found[0].modes
    # with a trust band: the earliest pair merging below f_max, as the full analysis filtered
    f_max = float(np.median([x.frequency_hz for f in full for x in f]))
    banded = stiffness_sweep(model, "lining_stiffness", ks, mu, workers=1, f_max=f_max)
    for found, m_min, pair in zip(full, banded.mu_cr_min, banded.pairs):
        inside = [x for x in found if x.frequency_hz <= f_max]
        if not inside:
            assert np.isnan(m_min)
            continue
        assert m_min == pytest.approx(inside[0].mu_cr, rel=1e-12) and tuple(pair) == inside[0].modes
    assert np.isfinite(banded.mu_cr_min).sum() >= 3
    assert not np.array_equal(banded.pairs, serial.pairs)  # the band changed the answer somewhere


def _hydraulic_pair():
    """Two modes whose separation grows with k_h (C1 stiffens mode 2 only)."""
    c1 = np.diag([0.0, 2.0])
    b1 = np.array([[0.0, 4e5], [-4e5, 0.0]])
    return _model([1.0e7, 1.05e7], np.zeros((2, 2)), b1, c1=c1)


def test_two_parameter_map_and_hydraulic_onset_match_closed_form():
    from brakefe.analysis.sweeps import hydraulic_onset, stability_map

    model = _hydraulic_pair()
    mu = np.linspace(0, 2.0, 201)
    khs = np.array([0.0, 1e4, 1e5, 5e5])
    smap = stability_map(model, np.array([1.0]), khs, mu)
    # closed form: K = [[w1, mu b], [-mu b, w2 + 2 k_h]], merge when (w2 + 2 k_h - w1) / 2 = mu b
    exact = (1.05e7 + 2 * khs - 1.0e7) / 2 / 4e5
    np.testing.assert_allclose(smap.mu_cr_min[0], exact, rtol=1e-6)
    # mu_cr grows by 5 % when 2 k_h = 0.05 (w2 - w1), i.e. k_h = 1.25e4 N/m
    grid = np.linspace(1e3, 1e5, 100)
    onset = hydraulic_onset(model, grid, mu)
    assert onset == pytest.approx(grid[np.argmax(2 * grid > 0.05 * 5e5)], rel=1e-12)


def test_hydraulic_onset_follows_the_instability_not_the_mode_numbers():
    """k_h stiffens only mode 1, which takes no part in the merging pair: it climbs past the pair
    (whose static numbers go from 2/3 to 1/2) while mu_cr stays exactly the same, so the stability
    characteristics never change -- a reordering of pair numbers is not an onset."""
    from brakefe.analysis.sweeps import hydraulic_onset, stiffness_sweep

    b1 = np.zeros((3, 3))
    b1[1, 2], b1[2, 1] = 4e5, -4e5
    model = _model([0.5e7, 1.0e7, 1.05e7], np.zeros((3, 3)), b1, c1=np.diag([1.0, 0.0, 0.0]))
    mu = np.linspace(0, 2.0, 101)
    grid = np.linspace(1e6, 1e7, 10)
    sweep = stiffness_sweep(model, "hydraulic_stiffness", np.r_[0.0, grid], mu, workers=1)
    assert tuple(sweep.pairs[0]) == (2, 3) and tuple(sweep.pairs[-1]) == (1, 2)
    np.testing.assert_allclose(sweep.mu_cr_min, 0.5e6 / 2 / 4e5, rtol=1e-9)
    assert hydraulic_onset(model, grid, mu, workers=1) is None


def test_squeal_propensity():
    from brakefe.analysis.sweeps import squeal_propensity

    assert squeal_propensity(None, 0.5) == 0.0
    assert squeal_propensity(0.6, 0.5) == 0.0
    assert squeal_propensity(0.1, 0.5) == pytest.approx(0.8)


def test_stiffness_sweep_leaves_out_nearly_coincident_pairs():
    """With min_gap, a pair whose static frequencies are closer than min_gap x its squeal frequency
    never sets mu_cr,min: the map counts what the run's trust rule counts."""
    from brakefe.analysis.sweeps import stiffness_sweep

    rng = np.random.default_rng(5)
    n = 8
    w = np.sort(rng.uniform(1e6, 2e7, n))
    g = rng.normal(size=(n, n)) * 1e3
    model = _model(w, g @ g.T, rng.normal(size=(n, n)) * 4e6)
    ks, mu = np.linspace(0.5, 1.5, 6), np.linspace(0, 1, 41)
    full = [stability_analysis(model, mu, k=k) for k in ks]
    gaps = [abs(r.static_frequencies_hz[x.modes[1] - 1] - r.static_frequencies_hz[x.modes[0] - 1]) / x.frequency_hz
            for r in full for x in r.instabilities]
    min_gap = float(np.median(gaps))
    swept = stiffness_sweep(model, "lining_stiffness", ks, mu, workers=1, min_gap=min_gap)
    for r, m_min, pair in zip(full, swept.mu_cr_min, swept.pairs):
        f0 = r.static_frequencies_hz
        ok = [x for x in r.instabilities if abs(f0[x.modes[1] - 1] - f0[x.modes[0] - 1]) >= min_gap * x.frequency_hz]
        if not ok:
            assert np.isnan(m_min)
            continue
        assert m_min == pytest.approx(ok[0].mu_cr, rel=1e-12) and tuple(pair) == ok[0].modes
    assert np.isfinite(swept.mu_cr_min).sum() >= 2


def test_any_affine_case_parameter_sweeps_without_fe_work_and_equals_a_separate_model():
    """The backing-plate stiffness is a term of the model: a sweep over it gives at each point
    exactly the model a separate case with that value builds (same component modes), and the
    same mu_cr,min; the case field, short name and alias address the same parameter."""
    from conftest import ROM_CASE as CASE, rom_modes as _modes

    from brakefe.analysis.sweeps import stiffness_sweep
    from brakefe.params import with_overrides
    from brakefe.rom.reductors.component_modes import reduce_components

    case, drum, shoe = CASE, _modes("drum", 20), _modes("shoe", 20)
    model = reduce_components(case, {"drum": drum, "shoe": shoe}).model
    mu = np.linspace(0, 0.6, 61)
    values = np.array([0.0, 2e6, 2e7])
    sweep = stiffness_sweep(model, "supports.backing_plate_stiffness_theta", values, mu, workers=1)
    again = stiffness_sweep(model, "k_bt", values, mu, workers=1)
    np.testing.assert_array_equal(sweep.mu_cr_min, again.mu_cr_min)
    assert np.isfinite(sweep.mu_cr_min).all() and len(set(sweep.mu_cr_min)) == 3  # it matters
    for v, m_min in zip(values, sweep.mu_cr_min):
        separate = reduce_components(with_overrides(case, [f"supports.backing_plate_stiffness_theta={float(v)!r}"]), {"drum": drum, "shoe": shoe}).model
        np.testing.assert_allclose(model.with_parameters(k_bt=v).stiffness(0.3), separate.stiffness(0.3),
                                   rtol=1e-12, atol=1e-9 * np.abs(separate.stiffness(0.3)).max())
        assert m_min == pytest.approx(stability_analysis(separate, mu).mu_cr_min, rel=1e-9)


def test_onset_derivative_equals_finite_differences_of_the_onsets():
    """d mu_cr / d p from left and right eigenvectors at the merging point against central
    differences of refined onsets of separate analyses (measured 2026-12-15: within 1.6e-4 for k,
    4e-3 for k_h on a coarse model with k_h = 1 MN/m)."""
    from conftest import rom_model as _model

    from brakefe.analysis.sensitivity import onset_derivative

    model = _model(overrides=("supports.hydraulic_stiffness=1e6",))
    mu = np.linspace(0, 0.6, 121)
    base = stability_analysis(model, mu)
    assert len(base.instabilities) >= 3
    for x in base.instabilities[:3]:
        for name, h, tol in (("k", 1e-4, 2e-3), ("k_h", 1e2, 1e-2)):
            def onset(value):
                res = stability_analysis(model, mu, parameters={name: value})
                return min(res.instabilities, key=lambda y: abs(y.frequency_hz / x.frequency_hz - 1)
                           + abs(y.mu_cr - x.mu_cr)).mu_cr

            v0 = model.values[name]
            fd = (onset(v0 + h) - onset(v0 - h)) / (2 * h)
            assert onset_derivative(model, x.mu_cr, x.frequency_hz, name) == pytest.approx(fd, rel=tol)


def test_the_family_derivative_of_a_fixed_basis_is_the_analytic_one():
    """Along a family whose basis does not change with p (the model with its value set), the
    finite-difference form of the onset derivative (central, and second-order forward from a
    zero stiffness) is the analytic one."""
    from conftest import rom_model as _model

    from brakefe.analysis.sensitivity import family_onset_derivative, onset_derivative

    for overrides in (("supports.hydraulic_stiffness=1e6",), ()):
        model = _model(overrides=overrides)
        x = stability_analysis(model, np.linspace(0, 0.6, 121)).instabilities[0]
        for name, step in (("k", 0.1), ("k_h", 1e6)):
            nominal = model.values[name]
            d = family_onset_derivative(model, lambda v: model.with_parameters(**{name: v}), x.mu_cr,
                                        x.frequency_hz, nominal, step)
            assert d == pytest.approx(onset_derivative(model, x.mu_cr, x.frequency_hz, name), rel=1e-5, abs=1e-12)

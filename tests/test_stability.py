"""Complex eigenvalue analysis against closed forms: two-mode coupling (Hoffmann et al. 2002)."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import interchangeable, random_model

from brakefe.analysis.stability import roots, stability_analysis
from brakefe.rom.model import ModelError, ReducedModel, load_model


def _two_mode(omega2, a1, b1, c0=None):
    z = np.zeros((2, 2))
    return ReducedModel.from_matrices(np.asarray(omega2, float), np.asarray(a1, float), np.asarray(b1, float), z,
                        z if c0 is None else c0, (("q", 1), ("q", 2)))


def _closed_form(model):
    """Roots of D(mu) = ((K11 - K22)/2)^2 + K12 K21 (quadratic in mu) and the merge frequency."""
    k0 = model.stiffness(0.0)
    b = model.b1
    # K(mu) = k0 + mu b
    d0 = (k0[0, 0] - k0[1, 1]) / 2
    d1 = (b[0, 0] - b[1, 1]) / 2
    coeff = [d1**2 + b[0, 1] * b[1, 0], 2 * d0 * d1 + k0[0, 1] * b[1, 0] + b[0, 1] * k0[1, 0],
             d0**2 + k0[0, 1] * k0[1, 0]]
    r = np.roots(coeff)
    r = np.sort(r[np.isreal(r)].real)
    def freq(mu):
        k = k0 + mu * b
        return np.sqrt((k[0, 0] + k[1, 1]) / 2) / (2 * np.pi)
    return r, freq


def test_hoffmann_two_dof_mode_coupling():
    """Hoffmann, Fischer, Gaul & Hahn (2002): mass on two inclined springs on a moving belt;
    written here in the same modal form, K = [[k11, k12 + mu kc], [k21 - mu kc', k22]]."""
    w1, w2 = (2 * np.pi * 1000) ** 2, (2 * np.pi * 1100) ** 2
    a1 = np.array([[2.0e6, 1.0e6], [1.0e6, 2.0e6]])
    b1 = np.array([[0.0, 3.0e6], [-2.0e6, 0.0]])
    model = _two_mode([w1, w2], a1, b1)
    r, freq = _closed_form(model)
    mu_exact = r[r > 0].min()
    res = stability_analysis(model, np.linspace(0, 3 * mu_exact, 301))
    assert len(res.instabilities) == 1
    ins = res.instabilities[0]
    assert ins.modes == (1, 2)
    assert ins.mu_cr == pytest.approx(mu_exact, rel=1e-6)
    assert ins.frequency_hz == pytest.approx(freq(mu_exact), rel=1e-6)
    # above mu_cr: one root with positive real part; below: all purely imaginary
    sig = res.growth_rates
    above = res.mu > mu_exact * 1.01
    assert np.all(sig[above].max(axis=1) > 0)
    assert np.allclose(sig[res.mu < mu_exact * 0.99], 0, atol=1e-6 * np.sqrt(w2))


#: Seeds of 0..19 whose pair merges for some mu of either sign (the others never merge: nothing
#: to compare).
MERGING_SEEDS = [0, 2, 4, 5, 7, 9, 11, 15, 19]


@pytest.mark.parametrize("seed", MERGING_SEEDS)
def test_random_two_mode_systems_match_discriminant(seed):
    rng = np.random.default_rng(seed)
    w = (2 * np.pi * rng.uniform(500, 3000, 2)) ** 2
    g = rng.normal(size=(2, 2)) * np.sqrt(w.mean()) * 0.3
    a1 = g @ g.T
    b1 = rng.normal(size=(2, 2)) * w.mean() * 0.5
    model = _two_mode(w, a1, b1)
    r, freq = _closed_form(model)
    positive = r[r > 0]
    negative = r[r < 0]
    assert positive.size + negative.size > 0, "a seed whose pair never merges tests nothing"
    for sign, roots_ in ((1, positive), (-1, negative)):
        m = model if sign == 1 else _two_mode(w, a1, -b1)  # reversed rotation: mu -> -mu
        if roots_.size == 0:
            continue
        # the onset is the root where D goes from + to - with increasing |mu|
        mu_exact = np.abs(roots_).min()
        res = stability_analysis(m, np.linspace(0, 1.5 * mu_exact, 151))
        assert res.instabilities, (seed, sign)
        ins = res.instabilities[0]
        assert ins.mu_cr == pytest.approx(mu_exact, rel=1e-6)
        assert ins.frequency_hz == pytest.approx(freq(sign * mu_exact), rel=1e-6)


def test_reverse_rotation_gives_the_negative_root():
    w = np.array([(2 * np.pi * 800) ** 2, (2 * np.pi * 850) ** 2])
    a1 = np.array([[1e6, 5e5], [5e5, 1e6]])
    b1 = np.array([[1e6, 4e6], [-3e6, -1e6]])
    r, _ = _closed_form(_two_mode(w, a1, b1))
    res = stability_analysis(_two_mode(w, a1, -b1), np.linspace(0, 2 * np.abs(r).max(), 401))
    assert min(i.mu_cr for i in res.instabilities) == pytest.approx(-r[r < 0].max(), rel=1e-6)


def test_zero_modes_are_filtered_and_roots_convention():
    w = np.array([0.0, (2 * np.pi * 100) ** 2, (2 * np.pi * 120) ** 2])
    a1 = np.zeros((3, 3))
    a1[1:, 1:] = [[1e5, 3e4], [3e4, 1e5]]
    b1 = np.zeros((3, 3))
    b1[1:, 1:] = [[0, 8e5], [-8e5, 0]]
    b1[0, 1] = 1e5  # friction loads the zero mode but nothing restrains it
    z = np.zeros((3, 3))
    model = ReducedModel.from_matrices(w, a1, b1, z, z, tuple(("q", i + 1) for i in range(3)))
    res = stability_analysis(model, np.linspace(0, 1, 101))
    assert res.zero_modes == (1,)
    assert all(1 not in i.modes for i in res.instabilities)
    lam = roots(np.array([4.0 + 0j]))
    assert lam[0] == pytest.approx(2j)


def test_model_validation_errors(tmp_path):
    z = np.zeros((2, 2))
    with pytest.raises(ModelError, match="a1: must be symmetric"):
        _two_mode([1.0, 2.0], [[1.0, 2.0], [0.0, 1.0]], z)
    with pytest.raises(ModelError, match="positive semi-definite"):
        _two_mode([1.0, 2.0], [[-1.0, 0.0], [0.0, 1.0]], z)
    with pytest.raises(ModelError, match="NaN or inf"):
        _two_mode([1.0, 2.0], z, [[np.nan, 0], [0, 0]])
    with pytest.raises(ModelError, match="shape"):
        _two_mode([1.0, 2.0], np.zeros((3, 3)), z)
    with pytest.raises(ModelError, match="negative stiffness"):
        _two_mode([-1.0, 2.0], z, z)
    np.savez(tmp_path / "m.npz", omega2=[1.0, 2.0], A=z)
    with pytest.raises(ModelError, match=r"missing array\(s\) \['B', 'C'\]"):
        load_model(tmp_path / "m.npz")


def test_save_load_round_trip(tmp_path):
    model = _two_mode([1e6, 2e6], [[1e5, 1e4], [1e4, 1e5]], [[0, 1e5], [-1e5, 0]]).with_parameters(k=1.2)
    back = load_model(model.save(tmp_path / "m.npz"))
    np.testing.assert_array_equal(back.stiffness(0.3), model.stiffness(0.3))
    with np.load(tmp_path / "m.npz") as d:
        np.testing.assert_allclose(d["A"], 1.2 * model.a1)
        k = np.diag(d["omega2"]) + d["A"] + 0.3 * d["B"] + d["C"]
    np.testing.assert_allclose(k, model.stiffness(0.3))


def test_the_model_carries_its_phases_and_trust_band(tmp_path):
    """What its analysis needs travels with the model: saved, loaded, checked; a change of the
    nominal values drops the phases (they belong to the nominal static modes)."""
    import dataclasses

    model = _two_mode([1e6, 2e6], [[1e5, 1e4], [1e4, 1e5]], [[0, 1e5], [-1e5, 0]])
    tagged = dataclasses.replace(model, phases=[1, -1], band_hz=(0.0, 300.0))
    back = load_model(tagged.save(tmp_path / "m.npz"))
    assert back.phases.tolist() == [1, -1] and back.band_hz == (0.0, 300.0)
    assert back.with_parameters(k=1.1).phases is None
    assert back.with_parameters(k=1.0).phases.tolist() == [1, -1]
    assert load_model(model.save(tmp_path / "plain.npz")).phases is None
    with pytest.raises(ModelError, match="phases: expected 2 values"):
        dataclasses.replace(model, phases=[1, 2])
    with pytest.raises(ModelError, match="band_hz"):
        dataclasses.replace(model, band_hz=(10.0, 5.0))


def test_cea_command(tmp_path, capsys):
    import json

    from brakefe.cli import main

    w1, w2 = (2 * np.pi * 1000) ** 2, (2 * np.pi * 1100) ** 2
    model = _two_mode([w1, w2], [[2e6, 1e6], [1e6, 2e6]], [[0, 3e6], [-2e6, 0]])
    r, freq = _closed_form(model)
    path = tmp_path / "two.npz"
    np.savez(path, omega2=model.omega2, A=model.a1, B=model.b1, C=model.C)  # a foreign file
    assert main(["cea", str(path), "--mu", "0:20:201", "--out", str(tmp_path / "out")]) == 0
    out = capsys.readouterr().out
    assert "mu_cr,min" in out
    data = json.loads((tmp_path / "out" / "stability.json").read_text())
    assert data["instabilities"][0]["modes"] == [1, 2]
    assert data["mu_cr_min"] == pytest.approx(r[r > 0].min(), rel=1e-6)
    assert main(["cea", str(tmp_path / "missing.npz")]) == 2
    assert "unreadable reduced model" in capsys.readouterr().err
    assert main(["cea", str(path), "--mu", "0:1"]) == 2


def test_pair_that_restabilises_reports_both_ends_in_closed_form():
    """K = diag(w1, w2) + mu [[4 s, s], [-s, 0]]: D(mu) = (d0 + 2 s mu)^2 - s^2 mu^2 with
    d0 = (w1 - w2) / 2, zero at mu = -d0 / (3 s) (merge) and -d0 / s (split): 0.1 and 0.3."""
    w1, w2 = (2 * np.pi * 1000) ** 2, (2 * np.pi * 1100) ** 2
    s = -(w1 - w2) / 2 / 0.3
    model = _two_mode([w1, w2], np.zeros((2, 2)), [[4 * s, s], [-s, 0.0]])
    res = stability_analysis(model, np.linspace(0, 0.5, 51))
    assert len(res.instabilities) == 1
    ins = res.instabilities[0]
    assert ins.mu_cr == pytest.approx(0.1, rel=1e-9)
    assert ins.mu_end == pytest.approx(0.3, rel=1e-9)
    assert ins.onset_refined and ins.end_refined
    k = np.diag([w1, w2]) + 0.1 * model.b1
    assert ins.frequency_hz == pytest.approx(np.sqrt(np.trace(k) / 2) / (2 * np.pi), rel=1e-7)
    assert np.all(res.growth_rates[res.mu > 0.31] == pytest.approx(0.0, abs=1e-6 * np.sqrt(w2)))
    # still merged at the end of a shorter range: no end
    assert stability_analysis(model, np.linspace(0, 0.2, 21)).instabilities[0].mu_end is None


def _doublet(coupling, onset, s=(2 * np.pi * 11700) ** 2):
    """A rotor's nearly degenerate doublet weakly coupled by friction, as the nominal disc brake's
    modes 89/90 at 11.7 kHz: K = diag(s - g, s + g) + mu [[0, c], [-c, 0]], c = coupling x s,
    g = onset x c; D(mu) = g^2 - c^2 mu^2, zero at mu = onset."""
    c = coupling * s
    g = onset * c
    return _two_mode([s - g, s + g], np.zeros((2, 2)), [[0.0, c], [-c, 0.0]])


@pytest.mark.parametrize("coupling, onset", [
    (5.4e-5, 0.0135),     # mid-step: |D| < 1e-13 s^2 at both grid values (was 0.013, "refined")
    (5.4e-5, 0.0139),     # near the merged grid value (was 0.014, "refined")
    (5.4e-5, 0.0129999),  # just below a grid value, merged there below COMPLEX_TOL (was 0.013)
    (1.5e-6, 0.0125),     # so flat it passes COMPLEX_TOL ~55 steps later (was 0.067)
    (5.4e-5, 0.0),        # an exact doublet, merged from mu = 0 on (was 0.001)
])
def test_a_flat_discriminant_onset_is_its_root_not_a_grid_value(coupling, onset):
    """A pair whose discriminant is flat (a doublet split by 1e-6, weakly coupled) stays below
    any small |D| a whole friction step from its onset: an onset marked refined is the root of D
    (closed form, to 1e-6 of the step: D's round-off
    sets its root to ~1e-8 of the step), never the grid value at either end of its step."""
    res = stability_analysis(_doublet(coupling, onset), np.linspace(0, 0.5, 501))
    assert len(res.instabilities) == 1
    ins = res.instabilities[0]
    assert ins.onset_refined
    assert ins.mu_cr == pytest.approx(onset, abs=1e-6 * 1e-3)
    assert ins.frequency_hz == pytest.approx(11700.0, rel=1e-9)


@pytest.mark.parametrize("split", [1e-5, 1e-6, 3e-7])
def test_a_flat_pair_that_restabilises_ends_at_its_root(split):
    """K = diag(s - g, s + g) + mu [[2a, c], [-c, -2a]], D = (2 a mu - g)^2 - c^2 mu^2, g = split x s:
    merged from g / (2a + c) = 0.1 to g / (2a - c) = 0.3, both grid values of a 0.01 grid; the
    flatter the pair, the smaller |D| about them (at 3e-7 the onset was the next grid value,
    0.11, "refined"; at 1e-5 D is zero at 0.3 to the last bit, an end on the grid point)."""
    s = (2 * np.pi * 11700) ** 2
    g = split * s
    a, c = g * (10 + 10 / 3) / 4, g * (10 - 10 / 3) / 2
    model = _two_mode([s - g, s + g], np.zeros((2, 2)), [[2 * a, c], [-c, -2 * a]])
    res = stability_analysis(model, np.linspace(0, 0.5, 51))
    assert len(res.instabilities) == 1
    ins = res.instabilities[0]
    assert ins.onset_refined and ins.end_refined
    assert ins.mu_cr == pytest.approx(0.1, abs=1e-6 * 0.01)
    assert ins.mu_end == pytest.approx(0.3, abs=1e-6 * 0.01)


def _count_transitions(model, mu):
    """Independent of any tracking: where the number of complex eigenvalues of K(mu) changes,
    by a fine scan and bisection on that count."""
    def count(m):
        s = np.linalg.eigvals(model.stiffness(m))
        return int(np.sum(np.abs(s.imag) > 1e-7 * np.abs(s)))

    c = np.array([count(m) for m in mu])
    out = []
    for i in np.flatnonzero(np.diff(c)):
        a, b = mu[i], mu[i + 1]
        while b - a > 1e-13:
            m = 0.5 * (a + b)
            a, b = (m, b) if count(m) == c[i] else (a, m)
        out.append(0.5 * (a + b))
    return np.array(out)


@pytest.mark.parametrize("n, seed, expected", [
    (3, 57, [((2, 3), True), ((1, 3), False)]),          # mode 3 merges twice, with 2 then 1
    (6, 135, [((1, 2), True), ((1, 2), False), ((4, 5), True), ((5, 6), False), ((3, 4), False)]),
    (6, 152, [((3, 4), True), ((2, 3), True), ((3, 4), False)]),  # 3/4 merges again
    (6, 155, [((2, 3), True), ((4, 5), True), ((2, 5), False)]),  # 2/5 from two split pairs
])
def test_every_onset_and_restabilisation_against_an_independent_count(n, seed, expected):
    """Random models whose spectra merge, split and merge again (seeds found by a search): each
    onset and end equals a change of the number of complex eigenvalues, found without tracking,
    to 1e-7; on a grid 4x coarser the same events (the same pairs, up to the labels of modes that
    split from one pair: :func:`interchangeable`)."""
    model = random_model(n, seed)
    truth = _count_transitions(model, np.linspace(0, 1, 4001))
    for steps in (51, 201):
        res = stability_analysis(model, np.linspace(0, 1, steps))
        assert len(res.instabilities) == len(expected), steps
        for i, (x, (modes, ends)) in enumerate(zip(res.instabilities, expected)):
            same = interchangeable(res.instabilities[:i], x.mu_cr)
            assert {same(m) for m in x.modes} == {same(m) for m in modes}, (steps, x)
            assert (x.mu_end is not None) == ends, (steps, x)
        ends = sorted([x.mu_cr for x in res.instabilities]
                      + [x.mu_end for x in res.instabilities if x.mu_end is not None])
        np.testing.assert_allclose(ends, truth, rtol=1e-7)
        assert all(x.onset_refined and x.end_refined for x in res.instabilities)
        assert res.mu_cr_min == min(x.mu_cr for x in res.instabilities)

"""Damping and velocity-dependent friction: the friction-law matrices against a hand calculation,
the damped complex eigenvalue analysis against closed forms and the Routh-Hurwitz conditions."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from brakefe.affine import AffineOperator, Term, case_values
from brakefe.analysis.damped import damped_roots, damped_stability
from brakefe.analysis.stability import stability_analysis
from brakefe.fom.coupling import Gaps
from brakefe.rom.damping import (
    DampingBasis,
    component_damping,
    coupled_damping_basis,
    damping_terms,
    friction_damping,
    modal_damping,
)
from brakefe.rom.model import ModelError, ReducedModel, load_model


def _damped(model: ReducedModel, *terms: Term) -> ReducedModel:
    values = dict(model.values)
    for t in terms:
        for f in t.factors:
            values.setdefault(f, 1.0)
    return dataclasses.replace(model, damping=AffineOperator(terms), values=values)


def test_friction_damping_of_one_element_by_hand():
    """One contact element, two coordinates: g_t = (a, b), g_z = (c, d), N0 = p A_n:
    slope term N0 g_t g_t^T [N] and slip term (N0 / V) g_z g_z^T [N s/m]."""
    a, b, c, d, n0, v = 0.3, -0.7, 0.2, 0.5, 150.0, 8.0
    gaps = Gaps(np.zeros((1, 2)), np.array([[a, b]]), np.array([1e6]), np.array([[c, d]]))
    slope, slip = friction_damping(gaps, np.array([n0]), v)
    np.testing.assert_allclose(slope, n0 * np.array([[a * a, a * b], [a * b, b * b]]), rtol=1e-15)
    np.testing.assert_allclose(slip, n0 / v * np.array([[c * c, c * d], [c * d, d * d]]), rtol=1e-15)


def _one_mode(omega: float) -> ReducedModel:
    z = np.zeros((1, 1))
    return ReducedModel.from_matrices([omega ** 2], z, z, z, z, (("q", 1),))


def test_one_mode_absolute_friction_slope_in_closed_form():
    """The absolute slope (the earlier law): q'' + (2 zeta omega + dmu_dv s0 + mu d1) q' +
    omega^2 q = 0 is unstable while the damping is negative, from mu = 0 -- a brake without
    friction -- to mu_end = -(2 zeta omega + dmu_dv s0) / d1 exactly; the roots are
    -c/2 +- i sqrt(omega^2 - c^2/4)."""
    omega, zeta, s0, d1, slope = 2 * np.pi * 1000, 0.002, 40.0, 200.0, -2.0
    model = _damped(_one_mode(omega), Term("drum_damping", np.array([[2 * omega]]), ("zeta_d",)),
                    Term("velocity_slope_absolute", np.array([[s0]]), ("dmu_dv",)),
                    Term("slip", np.array([[d1]]), ("mu",)))
    model = model.with_parameters(zeta_d=zeta, dmu_dv=slope)
    c0 = 2 * zeta * omega + slope * s0
    assert c0 < 0
    res = damped_stability(model, np.linspace(0, 0.5, 51))
    (x,) = res.instabilities
    assert x.mu_cr == 0.0 and x.modes == (1, 1)
    assert x.mu_end == pytest.approx(-c0 / d1, rel=1e-10) and x.end_refined
    mu = 0.1
    c = c0 + mu * d1
    lam = damped_roots(model, mu)
    np.testing.assert_allclose(np.sort_complex(lam), np.sort_complex(
        [-c / 2 - 1j * np.sqrt(omega ** 2 - c ** 2 / 4), -c / 2 + 1j * np.sqrt(omega ** 2 - c ** 2 / 4)]),
        rtol=1e-12)
    # a falling law weaker than the modal damping: stable everywhere
    assert damped_stability(model.with_parameters(dmu_dv=-0.5 * 2 * zeta * omega / s0),
                            np.linspace(0, 0.5, 51)).instabilities == ()


def test_one_mode_friction_law_scaled_by_mu_in_closed_form():
    """mu(v) = mu phi(v): q'' + (2 zeta omega + mu (phi' s0 + d1)) q' + omega^2 q = 0. Without
    friction the mode decays at its modal ratio whatever the slope; a law falling faster than
    the slip damping grows from mu_cr = 2 zeta omega / -(phi' s0 + d1) exactly, with the roots
    -c/2 +- i sqrt(omega^2 - c^2/4); a weaker one never."""
    omega, zeta, s0, d1, slope = 2 * np.pi * 1000, 0.002, 40.0, 200.0, -20.0
    model = _damped(_one_mode(omega), Term("drum_damping", np.array([[2 * omega]]), ("zeta_d",)),
                    Term("velocity_slope", np.array([[s0]]), ("mu", "dphi_dv")),
                    Term("slip", np.array([[d1]]), ("mu",)))
    model = model.with_parameters(zeta_d=zeta, dphi_dv=slope)
    per_mu = slope * s0 + d1
    assert per_mu < 0
    lam0 = damped_roots(model, 0.0)
    np.testing.assert_allclose(lam0.real, -zeta * omega, rtol=1e-12)
    res = damped_stability(model, np.linspace(0, 0.5, 51))
    (x,) = res.instabilities
    assert x.modes == (1, 1) and x.onset_refined and x.mu_end is None
    assert x.mu_cr == pytest.approx(2 * zeta * omega / -per_mu, rel=1e-10)
    mu = 0.3
    c = 2 * zeta * omega + mu * per_mu
    np.testing.assert_allclose(np.sort_complex(damped_roots(model, mu)), np.sort_complex(
        [-c / 2 - 1j * np.sqrt(omega ** 2 - c ** 2 / 4), -c / 2 + 1j * np.sqrt(omega ** 2 - c ** 2 / 4)]),
        rtol=1e-12)
    assert damped_stability(model.with_parameters(dphi_dv=-d1 / s0 * 0.9), np.linspace(0, 0.5, 51)).instabilities == ()


def test_damping_terms_of_one_element_by_hand():
    """damping_terms on a two-coordinate basis (drum coordinate 1, shoe coordinate 2) with one
    contact element of area A: D(mu) = diag(2 zeta_d w1, 2 zeta_s w2) + mu (phi'(V) p A g_t g_t^T
    + (p / V) A g_z g_z^T) for the linear and the Stribeck law, whose phi'(V) is the derivative of
    mu(v) / mu(V) (central difference); the absolute slope adds dmu_dv p A g_t g_t^T at every mu."""
    from brakefe.params import Case, with_overrides

    w1, w2, area, (a, b), (c, d) = 2 * np.pi * 900.0, 2 * np.pi * 1500.0, 2e-4, (0.3, -0.7), (0.2, 0.5)
    gt, gz = np.array([a, b]), np.array([c, d])
    basis = DampingBasis(np.diag([1.0, 0.0]), np.diag([w1 ** 2, 0.0]), np.diag([0.0, 1.0]), np.diag([0.0, w2 ** 2]),
                         area * np.outer(gt, gt), area * np.outer(gz, gz))
    common = ["damping.drum_modal_ratio=0.01", "damping.shoe_modal_ratio=0.02", "damping.lining_pressure=4e5",
              "damping.sliding_speed=6"]
    p, v = 4e5, 6.0
    modal = np.diag([2 * 0.01 * w1, 2 * 0.02 * w2])
    for law, slope in ((["damping.friction_slope_per_mu=-0.03"], -0.03),
                       (["damping.friction_law=stribeck", "damping.static_to_kinetic_ratio=1.4",
                         "damping.stribeck_speed=2.5", "damping.stribeck_exponent=2"], None),
                       (["damping.friction_law=absolute_slope", "damping.friction_velocity_slope=-0.004"], 0.0)):
        case = with_overrides(Case(), common + law)
        if slope is None:  # Stribeck: phi'(V) by a central difference of mu(v) / mu(V)
            h = 1e-5
            slope = (case.damping.phi(v + h) - case.damping.phi(v - h)) / (2 * h)
            assert case.damping.phi(v) == 1.0 and slope < 0
        assert case.damping.slope_per_mu() == pytest.approx(slope, rel=1e-8, abs=0)
        z = np.zeros((2, 2))
        model = _damped(ReducedModel.from_matrices([w1 ** 2, w2 ** 2], z, z, z, z, (("drum", 1), ("shoe", 1))),
                        *damping_terms(case, basis))
        model = model.with_parameters(**{k: x for k, x in case_values(case).items() if k in model.values})
        absolute = case.damping.friction_velocity_slope
        for mu in (0.0, 0.35):
            by_hand = (modal + (mu * slope + absolute) * p * area * np.outer(gt, gt)
                       + mu * (p / v) * area * np.outer(gz, gz))
            np.testing.assert_allclose(model.damping_matrix(mu), by_hand, rtol=1e-12, atol=1e-12 * abs(by_hand).max())


def _two_dof(w1: float, w2: float, beta: float) -> ReducedModel:
    """K(mu) = [[w1, mu beta], [-mu beta, w2]]: the pair merges at mu = |w1 - w2| / (2 beta)."""
    z = np.zeros((2, 2))
    return ReducedModel.from_matrices([w1, w2], z, np.array([[0.0, beta], [-beta, 0.0]]), z, z,
                                      (("q", 1), ("q", 2)))


def _routh_hurwitz_mu_cr(w1, w2, beta, c1, c2) -> float:
    """The smallest mu at which the quartic det(l^2 + l C + K) loses Hurwitz stability, by
    bisection on the Routh-Hurwitz conditions (independent of any eigen-solver)."""
    def stable(mu: float) -> bool:
        a3, a2 = c1 + c2, w1 + w2 + c1 * c2
        a1, a0 = c1 * w2 + c2 * w1, w1 * w2 + (mu * beta) ** 2
        return a3 > 0 and a1 > 0 and a0 > 0 and a3 * a2 > a1 and a1 * (a3 * a2 - a1) > a3 ** 2 * a0

    lo, hi = 0.0, 10.0
    assert stable(lo) and not stable(hi)
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if stable(mid) else (lo, mid)
    return hi


@pytest.mark.parametrize("c1, c2", [(20.0, 20.0), (5.0, 40.0), (2.0, 0.02), (0.5, 0.05)])
def test_two_dof_onset_is_the_routh_hurwitz_boundary(c1, c2):
    w1, w2, beta = (2 * np.pi * 100) ** 2, (2 * np.pi * 110) ** 2, 4e5
    model = _damped(_two_dof(w1, w2, beta), Term("damping", np.diag([c1, c2])))
    res = damped_stability(model, np.linspace(0, 2.0, 201))
    assert res.instabilities
    assert res.mu_cr_min == pytest.approx(_routh_hurwitz_mu_cr(w1, w2, beta, c1, c2), rel=1e-8)


def test_both_analyses_answer_as_one_spectrum():
    """stability_analysis of a damped model is its damped analysis; undamped or damped, the result
    is a Spectrum (what checks, tables and figures read), with one mu_cr_min."""
    from brakefe.analysis.damped import DampedStabilityResult
    from brakefe.analysis.spectrum import Spectrum
    from brakefe.analysis.stability import StabilityResult

    w1, w2, beta = (2 * np.pi * 100) ** 2, (2 * np.pi * 110) ** 2, 4e5
    mu = np.linspace(0, 2.0, 201)
    plain = stability_analysis(_two_dof(w1, w2, beta), mu)
    damped = stability_analysis(_damped(_two_dof(w1, w2, beta), Term("damping", np.diag([20.0, 20.0]))), mu)
    assert isinstance(plain, StabilityResult) and isinstance(damped, DampedStabilityResult)
    for r in (plain, damped):
        assert isinstance(r, Spectrum)
        assert r.frequencies_hz.shape == r.growth_rates.shape == r.damping_ratios.shape == (mu.size, 2)
    assert plain.mu_cr_min < damped.mu_cr_min  # damping on both coordinates raises the onset


def test_damping_on_one_coordinate_only_lowers_the_critical_friction():
    """The destabilisation paradox: undamped, the pair merges at |w1 - w2| / (2 beta) = 0.1036;
    a small damping concentrated on the first coordinate lowers mu_cr to 0.0205 (Routh-Hurwitz:
    c = (0.5, 0.005)), the same damping on both raises it (0.1088 for c = (20, 20)). With no
    damping at all on the second coordinate the brake would be unstable at any friction (the
    quartic's last Hurwitz determinant is -c1^2 mu^2 beta^2)."""
    w1, w2, beta = (2 * np.pi * 100) ** 2, (2 * np.pi * 110) ** 2, 4e5
    undamped = stability_analysis(_two_dof(w1, w2, beta), np.linspace(0, 2.0, 201)).mu_cr_min
    assert undamped == pytest.approx(abs(w1 - w2) / (2 * beta), rel=1e-9)
    one = damped_stability(_damped(_two_dof(w1, w2, beta), Term("damping", np.diag([0.5, 0.005]))),
                           np.linspace(0, 2.0, 201)).mu_cr_min
    both = damped_stability(_damped(_two_dof(w1, w2, beta), Term("damping", np.diag([20.0, 20.0]))),
                            np.linspace(0, 2.0, 201)).mu_cr_min
    assert one == pytest.approx(_routh_hurwitz_mu_cr(w1, w2, beta, 0.5, 0.005), rel=1e-8)
    assert one < 0.25 * undamped < undamped < both


@pytest.mark.parametrize("n, seed", [(3, 57), (6, 135), (6, 152), (6, 155)])
def test_without_damping_the_damped_analysis_is_the_undamped_one(n, seed):
    """D = 0: every interval of flutter of the undamped analysis -- onset, end, frequency and pair
    -- from the damped one (the models of test_stability that merge, split and merge again;
    after a pair splits its two modes are interchangeable, the same rule as there)."""
    from conftest import interchangeable as _interchangeable
    from conftest import random_model as _random_model

    model = _random_model(n, seed)
    mu = np.linspace(0, 1.0, 201)
    ref = stability_analysis(model, mu)
    got = damped_stability(_damped(model, Term("damping", np.zeros((n, n)))), mu)
    assert len(ref.instabilities) == len(got.instabilities) >= 2
    for x, y in zip(ref.instabilities, got.instabilities):
        same = _interchangeable(ref.instabilities, x.mu_cr)
        assert {same(m) for m in x.modes} == {same(m) for m in y.modes}
        assert y.mu_cr == pytest.approx(x.mu_cr, rel=1e-7)
        assert (y.mu_end is None) == (x.mu_end is None)
        if x.mu_end is not None:
            assert y.mu_end == pytest.approx(x.mu_end, rel=1e-7)
        assert y.frequency_hz == pytest.approx(x.frequency_hz, rel=1e-6)
        assert y.onset_refined and y.end_refined


def _growing_counts(model: ReducedModel, mu: np.ndarray) -> np.ndarray:
    """At each friction value of ``mu``, the roots of det(l^2 I + l C + K) = 0 in the upper
    half-plane that grow (Re l > 1e-9 |l|), from companion matrices of the test's own (all
    values in one batched eigenvalue call): no tracking, no code of the analysis."""
    n = model.n
    a = np.zeros((len(mu), 2 * n, 2 * n))
    a[:, :n, n:] = np.eye(n)
    a[:, n:, :n] = [-model.stiffness(m) for m in mu]
    a[:, n:, n:] = [-model.damping_matrix(m) for m in mu]
    lam = np.linalg.eigvals(a)
    return np.sum((lam.imag > 0) & (lam.real > 1e-9 * np.abs(lam)), axis=1)


def _counted_boundaries(model: ReducedModel, points: int = 4001) -> list[tuple[float, int]]:
    """Every change of :func:`_growing_counts` over mu in [0, 1] (+1 onset, -1 end), on a grid
    finer than any stable gap searched for, then bisected to 1e-13."""
    mu = np.linspace(0.0, 1.0, points)
    c = _growing_counts(model, mu)
    out = []
    for i in np.flatnonzero(np.diff(c)):
        lo, hi = mu[i], mu[i + 1]
        while hi - lo > 1e-13:
            m = 0.5 * (lo + hi)
            lo, hi = (m, hi) if _growing_counts(model, [m])[0] == c[i] else (lo, m)
        out.append((0.5 * (lo + hi), int(np.sign(c[i + 1] - c[i]))))
    return out


#: Random models (test_stability's) in which a merged pair splits and another merges within a
#: stable gap narrower than 1e-3 in mu (found by scanning seeds 0-1500 with the count above), and
#: the 1.5e-3 gap that an AMD EPYC machine's round-off once turned into an onset inside the gap.
NARROW_GAPS = [(4, 358), (5, 616), (6, 155), (6, 919), (7, 466), (7, 751), (7, 1436), (6, 135)]
#: Models and friction grids on which the analysis before its boundaries were verified put an
#: onset or an end inside a stable gap on this project's machine (x86_64; gaps 1e-3 to 3e-3).
MISPLACED = [(7, 751, 161), (7, 826, 173), (7, 1450, 137), (7, 743, 161), (6, 1209, 161), (7, 532, 173),
             (7, 536, 301), (7, 716, 301), (7, 978, 301)]
GAP_CASES = ([(n, seed, 0.0, 201) for n, seed in NARROW_GAPS] + [(n, seed, 2e-3, 201) for n, seed in NARROW_GAPS]
             + [(n, seed, 0.0, steps) for n, seed, steps in MISPLACED])


@pytest.mark.parametrize("n, seed, damping, steps", GAP_CASES)
def test_boundaries_in_narrow_stable_gaps_are_those_of_an_independent_count(n, seed, damping, steps):
    """Every onset and end the damped analysis reports is a change of the number of growing roots
    counted independently on a fine grid, and every such change is reported: a pair that splits
    and a next one that merges within one friction step (gaps down to 3.5e-4) put no onset inside
    the stable gap, undamped or with 0.2 % modal damping, on grids that used to misplace one."""
    from conftest import random_model as _random_model

    rng = np.random.default_rng(seed)
    d = np.diag(rng.uniform(0.5, 1.5, n)) * damping * 2 * np.pi * 1000
    model = _damped(_random_model(n, seed), Term("damping", d))
    counted = _counted_boundaries(model)
    if damping == 0 and (n, seed) in NARROW_GAPS[:-1]:
        gaps = [b[0] - a[0] for a, b in zip(counted, counted[1:]) if a[1] < 0 < b[1]]
        assert min(gaps) < 1e-3
    found = damped_stability(model, np.linspace(0.0, 1.0, steps), workers=1)
    reported = sorted([(x.mu_cr, 1) for x in found.instabilities if x.mu_cr > 0]
                      + [(x.mu_end, -1) for x in found.instabilities if x.mu_end is not None])
    assert [k for _, k in reported] == [k for _, k in counted]
    # undamped, the count flips within round-off of a merge; damped, it flips where sigma reaches
    # 1e-9 |lambda|, the analysis reports sigma = 0: 1e-9 |lambda| / (d sigma / d mu) apart
    np.testing.assert_allclose([v for v, _ in reported], [v for v, _ in counted], rtol=0,
                               atol=1e-9 if damping == 0 else 1e-6)
    assert all(x.onset_refined and x.end_refined for x in found.instabilities)


def test_positive_definite_damping_at_zero_friction_decays_every_mode():
    rng = np.random.default_rng(5)
    n = 5
    g = rng.standard_normal((n, n))
    model = _damped(_two_dof(1e5, 2e5, 1e4), Term("damping", np.diag([3.0, 1.0])))
    assert (damped_roots(model, 0.0).real < 0).all()
    w = np.sort(rng.uniform(1e5, 4e6, n))
    z = np.zeros((n, n))
    big = ReducedModel.from_matrices(w, z, z, z, z, tuple(("q", i + 1) for i in range(n)))
    assert (damped_roots(_damped(big, Term("damping", g @ g.T + 0.1 * np.eye(n))), 0.0).real < 0).all()


def test_damped_model_is_saved_and_read(tmp_path):
    """reduced_model.npz carries the damping terms and D, D1; a file with only D and D1 (another
    writer) is read as damping D + mu D1; a non-symmetric damping matrix is refused."""
    model = _damped(_two_dof(1e5, 2e5, 1e4), Term("damping", np.diag([3.0, 1.0])),
                    Term("slip", np.diag([0.5, 0.25]), ("mu",)))
    back = load_model(model.save(tmp_path / "m.npz"))
    np.testing.assert_array_equal(back.damping_matrix(0.3), model.damping_matrix(0.3))
    with np.load(tmp_path / "m.npz") as d:
        np.testing.assert_allclose(d["D"], np.diag([3.0, 1.0]))
        np.testing.assert_allclose(d["D1"], np.diag([0.5, 0.25]))
        arrays = {k: d[k] for k in ("omega2", "A", "B", "C", "D", "D1")}
    np.savez(tmp_path / "foreign.npz", **arrays)
    np.testing.assert_allclose(load_model(tmp_path / "foreign.npz").damping_matrix(0.3),
                               model.damping_matrix(0.3))
    with pytest.raises(ModelError, match="must be symmetric"):
        _damped(_two_dof(1e5, 2e5, 1e4), Term("damping", np.array([[1.0, 2.0], [0.0, 1.0]])))


def test_cea_reads_a_damped_model_and_tabulates_its_unstable_modes(tmp_path, capsys):
    """brakefe cea on a file with D: the damped onset (Routh-Hurwitz), stability.csv with the damping
    ratios, and the commercial-style table of the unstable modes at the friction values asked for."""
    import json

    from brakefe.cli import main

    w1, w2, beta, c = (2 * np.pi * 100) ** 2, (2 * np.pi * 110) ** 2, 4e5, (5.0, 40.0)
    model = _damped(_two_dof(w1, w2, beta), Term("damping", np.diag(c)))
    path = model.save(tmp_path / "damped.npz")
    out = tmp_path / "out"
    assert main(["cea", str(path), "--mu", "0:2:201", "--at", "0.05,0.5", "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert printed.startswith("damped model")
    data = json.loads((out / "stability.json").read_text())
    assert data["mu_cr_min"] == pytest.approx(_routh_hurwitz_mu_cr(w1, w2, beta, *c), rel=1e-8)
    head = (out / "stability.csv").read_text().splitlines()[1].split(",")
    assert head == ["mu", "f1_hz", "f2_hz", "sigma1_per_s", "sigma2_per_s", "zeta1", "zeta2"]
    rows = (out / "complex_modes.csv").read_text().splitlines()[2:]
    assert len(rows) == 1  # stable at mu = 0.05 (below 0.0689), one growing mode at 0.5
    mu, f, sigma, zeta = (float(v) for v in rows[0].split(","))
    lam = damped_roots(model, 0.5)
    top = lam[np.argmax(lam.real)]
    assert mu == 0.5 and f == pytest.approx(top.imag / (2 * np.pi), rel=1e-6)
    assert sigma == pytest.approx(top.real, rel=1e-6) and zeta == pytest.approx(-top.real / abs(top), rel=1e-6)
    assert main(["cea", str(path), "--at", "-1"]) == 2


def test_damped_brake_model_split_by_the_half_turn_equals_the_whole():
    """A damped component-mode model of the (half-turn symmetric) coarse brake: its damping
    commutes with the rotation, and the two blocks give the onsets of the whole model."""
    from conftest import ROM_CASE as CASE
    from conftest import rom_modes as _modes

    from brakefe.params import with_overrides
    from brakefe.rom.reductors.component_modes import reduce_components
    from brakefe.rom.symmetry import half_turn_blocks

    case = with_overrides(CASE, ["damping.drum_modal_ratio=0.002", "damping.shoe_modal_ratio=0.001",
                                 "damping.friction_slope_per_mu=-0.1", "damping.lining_pressure=3e5",
                                 "damping.sliding_speed=5"])
    model = reduce_components(case, {"drum": _modes("drum", 20), "shoe": _modes("shoe", 20)}).model
    assert model.damped and half_turn_blocks(model) is not None
    whole = dataclasses.replace(model, labels=tuple(("q", i + 1) for i in range(model.n)))
    assert half_turn_blocks(whole) is None
    mu = np.linspace(0, 0.6, 61)
    split, ref = damped_stability(model, mu, workers=1), damped_stability(whole, mu, workers=1)
    assert ref.instabilities
    np.testing.assert_allclose(sorted(x.mu_cr for x in split.instabilities),
                               sorted(x.mu_cr for x in ref.instabilities), rtol=1e-7, atol=1e-12)
    np.testing.assert_allclose(sorted(x.frequency_hz for x in split.instabilities),
                               sorted(x.frequency_hz for x in ref.instabilities), rtol=1e-7)
    # the friction damping is what the case asks for: zeta and the slope sweep without FE work
    assert set(model.damping.parameters) == {"zeta_d", "zeta_s", "dphi_dv", "dmu_dv", "mu"}
    assert model.with_parameters(dphi_dv=0.0).damping_matrix(0.3).trace() > model.damping_matrix(0.3).trace()
    np.testing.assert_array_equal(model.with_parameters(dphi_dv=0.0).damping_matrix(0.0), model.damping_matrix(0.0))


def test_damping_parameters_sweep_like_any_affine_parameter():
    """The friction law's slope (per unit mu, and the absolute one) and a modal damping ratio
    sweep without FE work: each point's mu_cr,min equals a separate damped analysis of the model
    built with that value."""
    from conftest import ROM_CASE as CASE
    from conftest import rom_modes as _modes

    from brakefe.analysis.sweeps import stiffness_sweep
    from brakefe.params import with_overrides
    from brakefe.rom.reductors.component_modes import reduce_components

    damped = ["damping.drum_modal_ratio=0.002", "damping.shoe_modal_ratio=0.002", "damping.lining_pressure=3e5",
              "damping.sliding_speed=5"]
    drum, shoe = _modes("drum", 20), _modes("shoe", 20)
    mu = np.linspace(0, 0.6, 61)
    for law, field, values in ((["damping.friction_slope_per_mu=-0.005"], "damping.friction_slope_per_mu",
                                [-0.05, -0.005, 0.0]),
                               (["damping.friction_law=absolute_slope", "damping.friction_velocity_slope=-0.001"],
                                "damping.friction_velocity_slope", [-0.01, -0.001, 0.0]),
                               (["damping.friction_slope_per_mu=-0.005"], "damping.drum_modal_ratio",
                                [0.0, 0.002, 0.01])):
        base = damped + law
        model = reduce_components(with_overrides(CASE, base), {"drum": drum, "shoe": shoe}).model
        sweep = stiffness_sweep(model, field, np.array(values), mu, workers=1)
        for v, found in zip(values, sweep.mu_cr_min):
            separate = reduce_components(with_overrides(CASE, [*base, f"{field}={v!r}"]), {"drum": drum, "shoe": shoe}).model
            expected = stability_analysis(separate, mu, first_only=True).mu_cr_min
            assert (np.isnan(found) and expected is None) or found == pytest.approx(expected, rel=1e-9, abs=1e-12)


def _rh_closed_form(w1, w2, beta, c1, c2) -> float:
    """The Routh-Hurwitz boundary of the two-DOF quartic in closed form: a1 (a3 a2 - a1) =
    a3^2 a0 solved for a0 = w1 w2 + (mu beta)^2."""
    a3, a2, a1 = c1 + c2, w1 + w2 + c1 * c2, c1 * w2 + c2 * w1
    return np.sqrt(a1 * (a3 * a2 - a1) / a3 ** 2 - w1 * w2) / beta


def test_damped_root_derivatives_equal_finite_differences():
    """d lambda / d p from left and right vectors of the quadratic problem, for mu, both modal
    ratios, the friction-velocity slope and the lining stiffness of a damped brake model,
    against central differences (roots well apart from their neighbours)."""
    from conftest import ROM_CASE as CASE
    from conftest import rom_modes as _modes

    from brakefe.analysis.damped import root_derivatives
    from brakefe.params import with_overrides
    from brakefe.rom.reductors.component_modes import reduce_components

    case = with_overrides(CASE, DAMPED)
    model = reduce_components(case, {"drum": _modes("drum", 20), "shoe": _modes("shoe", 20)}).model
    mu = 0.3
    for name in ("mu", "zeta_d", "zeta_s", "dphi_dv", "k"):
        lam, d = root_derivatives(model, name, mu)
        v = mu if name == "mu" else model.values[name]
        h = 1e-4 * abs(v)

        def at(x):
            return damped_roots(model, x) if name == "mu" else damped_roots(model.with_parameters(**{name: x}), mu)

        up, down = at(v + h), at(v - h)
        gap = np.array([np.sort(np.abs(lam - x))[1] for x in lam])
        ok = (gap > 0.01 * np.abs(lam)) & (np.abs(lam) > 1.0)
        assert ok.sum() > 20
        fd = np.array([(up[np.argmin(np.abs(up - x))] - down[np.argmin(np.abs(down - x))]) / (2 * h)
                       for x in lam[ok]])
        np.testing.assert_allclose(d[ok], fd, rtol=1e-4, atol=1e-6 * np.abs(fd).max(), err_msg=name)


@pytest.mark.parametrize("c1, c2", [(5.0, 40.0), (0.5, 0.05)])
def test_damped_onset_derivative_is_that_of_the_routh_hurwitz_boundary(c1, c2):
    """d mu_cr / d zeta of the two-DOF model's damping on each coordinate, analytic (left and
    right vectors at the onset) against the closed-form boundary differentiated."""
    from brakefe.analysis.damped import damped_onset_derivative

    w1, w2, beta = (2 * np.pi * 100) ** 2, (2 * np.pi * 110) ** 2, 4e5
    model = _damped(_two_dof(w1, w2, beta), Term("drum_damping", np.diag([c1, 0.0]), ("zeta_d",)),
                    Term("shoe_damping", np.diag([0.0, c2]), ("zeta_s",)))
    res = damped_stability(model, np.linspace(0, 2.0, 201))
    onset = res.instabilities[0]
    assert onset.mu_cr == pytest.approx(_rh_closed_form(w1, w2, beta, c1, c2), rel=1e-8)
    for name, (e1, e2) in (("zeta_d", (1.0, 0.0)), ("zeta_s", (0.0, 1.0))):
        h = 1e-6
        fd = (_rh_closed_form(w1, w2, beta, c1 * (1 + e1 * h), c2 * (1 + e2 * h))
              - _rh_closed_form(w1, w2, beta, c1 * (1 - e1 * h), c2 * (1 - e2 * h))) / (2 * h)
        assert damped_onset_derivative(model, onset.mu_cr, onset.frequency_hz, name) == pytest.approx(fd, rel=1e-5)


def test_component_damping_is_modal_damping_on_component_modes_and_follows_the_basis():
    """On coordinates that are a component's own modes (unit mass block, diagonal stiffness,
    rigid-body modes included) the Ritz form is diag(2 omega) on that block and zero elsewhere;
    in any other basis Q of the same space it is Q^T D Q (round-off of the rigid-body modes)."""
    rng = np.random.default_rng(3)
    w2 = np.concatenate([[0.0, 0.0], rng.uniform(1e6, 1e9, 8)])
    n = 16
    mass, stiffness, expected = (np.zeros((n, n)) for _ in range(3))
    mass[:10, :10], stiffness[:10, :10] = np.eye(10), np.diag(w2)
    expected[:10, :10] = modal_damping(w2)
    np.testing.assert_array_equal(component_damping(mass, stiffness), expected)
    q, _ = np.linalg.qr(rng.standard_normal((n, n)))
    np.testing.assert_allclose(component_damping(q.T @ mass @ q, q.T @ stiffness @ q), q.T @ expected @ q,
                               rtol=0, atol=1e-7 * np.abs(expected).max())


DAMPED = ["damping.drum_modal_ratio=0.01", "damping.shoe_modal_ratio=0.004",
          "damping.friction_slope_per_mu=-0.005", "damping.lining_pressure=5e5", "damping.sliding_speed=8"]


def test_whole_brake_damping_on_component_modes_is_the_papers():
    """The whole brake's damping (FE blocks of mass and stiffness, friction rows on the FE DOFs)
    on a basis of the component modes equals the paper's damping on those modes (modal
    damping, friction gaps projected component by component): one definition, two code paths."""
    from conftest import FULL_ORDER as CASE
    from conftest import full_order_brake as _system
    from conftest import full_order_component as _component

    from brakefe.fom.spring_rows import brake_operators
    from brakefe.params import with_overrides

    case = with_overrides(CASE, DAMPED)
    system = _system()
    modes = {"drum": _component("drum", 16), "shoe": _component("shoe", 16)}
    parts = system.assembly.parts
    sizes = [modes[p.component].n_modes for p in parts]
    basis = np.zeros((system.n_dofs, sum(sizes)))
    for i, (p, lo) in enumerate(zip(parts, np.cumsum([0] + sizes[:-1]))):
        basis[system.part_dofs(i), lo:lo + sizes[i]] = modes[p.component].shapes[system.part_free[i]]
    fe = damping_terms(case, coupled_damping_basis(system, basis))
    ops = brake_operators(case, {c: m.mesh for c, m in modes.items()})
    gaps, _ = ops.project({c: m.shapes for c, m in modes.items()})
    w2 = np.concatenate([modes[p.component].omega2 for p in parts])
    drum = np.concatenate([np.full(n, p.component == "drum") for p, n in zip(parts, sizes)])
    paper = damping_terms(case, DampingBasis.of_component_modes(w2, drum, gaps, system.contact_area))
    assert [t.name for t in fe] == [t.name for t in paper] == ["drum_damping", "shoe_damping", "velocity_slope",
                                                               "velocity_slope_absolute", "slip"]
    for a, b in zip(fe, paper):
        assert a.factors == b.factors
        np.testing.assert_allclose(a.matrix, b.matrix, rtol=0, atol=1e-6 * np.abs(b.matrix).max(), err_msg=a.name)


def test_damped_whole_brake_model_decays_at_zero_friction_within_its_ratios():
    """The whole brake on its coupled modes with modal damping only: at mu = 0 every elastic
    root decays with a damping ratio between 0 and the largest component ratio (the lining
    springs are not damped), and the drum's ratio alone reaches the modes where the drum moves."""
    from conftest import FULL_ORDER as CASE
    from conftest import full_order_brake as _system
    from conftest import full_order_coupled as _coupled

    from brakefe.params import with_overrides

    system = _system()
    omega2, psi, _ = _coupled()
    db = coupled_damping_basis(system, psi)
    drum = system.part_dofs(0)
    share = np.einsum("ij,ji->i", psi[drum].T, system.mass[drum, drum] @ psi[drum])
    for ratios, top in (((0.01, 0.004), 0.01), ((0.01, 0.0), 0.01)):
        case = with_overrides(CASE, [f"damping.drum_modal_ratio={ratios[0]}",
                                     f"damping.shoe_modal_ratio={ratios[1]}"])
        terms = damping_terms(case, db)
        d = sum(t.coefficient(case_values(case)) * t.matrix for t in terms if "mu" not in t.factors)
        z = np.zeros((psi.shape[1],) * 2)
        model = dataclasses.replace(
            ReducedModel.from_matrices(omega2, z, z, z, z, tuple(("q", i + 1) for i in range(omega2.size))),
            damping=AffineOperator((Term("damping", d),)))
        lam = damped_roots(model, 0.0)
        lam = lam[(lam.imag > 0) & (np.abs(lam) > 1.0)]  # the four rigid-body modes: |lambda| < 0.01
        zeta = -lam.real / np.abs(lam)
        assert zeta.min() > 0 and zeta.max() <= top * (1 + 1e-3)
        if ratios[1] == 0.0:  # drum damping only: the modes with the drum moving get most of it
            order = np.argsort(lam.imag)
            mostly_drum = share[omega2 > 1.0] > 0.9
            assert np.all(zeta[order][mostly_drum] > 0.5 * ratios[0])


@pytest.mark.slow
def test_a_damped_whole_brake_run_end_to_end(tmp_path, monkeypatch):
    """brakefe run on a damped case on the default basis: the model, the contact-grid and
    nested-basis check models all carry the damping; the cached whole brake does not depend
    on the damping fields (a second damped run reuses it); the headline is a damped onset."""
    import json

    from brakefe.cli import main

    monkeypatch.setenv("BRAKEFE_CACHE_DIR", str(tmp_path / "cache"))
    argv = ["run", "--set", "mesh.drum_size=0.03", "--set", "mesh.shoe_size=0.02", "--set", "contact.n_theta=24",
            "--set", "contact.n_z=4", "--set", "analysis.full_order_modes=60", "--set", "analysis.mu_steps=101",
            "--set", "analysis.k_sweep_steps=3", "--set", "analysis.sweep_mu_steps=21",
            *(x for kv in DAMPED for x in ("--set", kv))]
    assert main([*argv, "--out", str(tmp_path / "out")]) == 0
    s = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert s["case"]["damping"]["drum_modal_ratio"] == 0.01 and "damped" in s["trust"]["model"]
    # the same brake without damping, checked alike, side by side in the report: what a plain
    # brakefe run of the undamped case reports
    assert main([*argv[:-2 * len(DAMPED)], "--out", str(tmp_path / "plain")]) == 0
    alone = json.loads((tmp_path / "plain" / "summary.json").read_text())
    plain = s["without_damping"]
    assert alone["without_damping"] is None and plain["mu_cr_min"] == alone["mu_cr_min"]
    assert plain["converged"] == [r for r in alone["instabilities"] if r["converged"]]
    page = (tmp_path / "out" / "report.html").read_text()
    assert "<th>without damping</th>" in page
    if plain["converged"] or any(r["converged"] for r in s["instabilities"]):
        assert "<h3>With and without damping (converged instabilities)</h3>" in page
    else:
        assert "No converged instability with or without damping." in page
    model = load_model(tmp_path / "out" / "reduced_model.npz")
    assert model.damped and set(model.damping.parameters) == {"zeta_d", "zeta_s", "dphi_dv", "dmu_dv", "mu"}
    again = damped_stability(model, np.linspace(0, 0.5, 101))
    np.testing.assert_allclose(sorted(r["mu_cr"] for r in s["instabilities"]),
                               sorted(x.mu_cr for x in again.instabilities), rtol=1e-9)
    entries = sorted(p.name for p in (tmp_path / "cache").rglob("reference-*.npz"))
    assert main([*argv, "--set", "damping.shoe_modal_ratio=0.02", "--out", str(tmp_path / "o2")]) == 0
    assert sorted(p.name for p in (tmp_path / "cache").rglob("reference-*.npz")) == entries
    s2 = json.loads((tmp_path / "o2" / "summary.json").read_text())
    assert s2["case"]["damping"]["shoe_modal_ratio"] == 0.02 and s2["instabilities"] != s["instabilities"]


@pytest.mark.slow
def test_a_damped_paper_basis_run_end_to_end(tmp_path, monkeypatch):
    """brakefe run on a damped case (paper basis, no whole-brake check): every stage analyses the
    damped model; the summary's headline is a damped onset the checks passed or flagged; the
    reduced model file carries the damping."""
    import json

    from brakefe.cli import main

    monkeypatch.setenv("BRAKEFE_CACHE_DIR", str(tmp_path / "cache"))
    argv = ["run", "--set", "mesh.drum_size=0.03", "--set", "mesh.shoe_size=0.02", "--set", "modal.drum_modes=16",
            "--set", "modal.shoe_modes=16", "--set", "contact.n_theta=24", "--set", "contact.n_z=4",
            "--set", "analysis.mu_steps=101", "--set", "analysis.k_sweep_steps=3", "--set", "analysis.sweep_mu_steps=21",
            "--set", "analysis.basis=paper", "--set", "analysis.full_order_modes=0",
            "--set", "damping.drum_modal_ratio=0.005", "--set", "damping.shoe_modal_ratio=0.005",
            "--set", "damping.friction_slope_per_mu=-0.005", "--set", "damping.lining_pressure=3e5",
            "--set", "damping.sliding_speed=5", "--out", str(tmp_path / "out")]
    assert main(argv) == 0
    s = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert s["instabilities"] and s["case"]["damping"]["drum_modal_ratio"] == 0.005
    model = load_model(tmp_path / "out" / "reduced_model.npz")
    assert model.damped
    again = damped_stability(model, np.linspace(0, 0.5, 101))
    np.testing.assert_allclose(sorted(r["mu_cr"] for r in s["instabilities"]),
                               sorted(x.mu_cr for x in again.instabilities), rtol=1e-9)


@pytest.fixture(scope="module")
def brake_cache(tmp_path_factory):
    return tmp_path_factory.mktemp("edge_cache")


#: The case of the issue: a friction law stated by its absolute slope, steep enough that low modes
#: grow without friction (coarse meshes).
UNSTABLE_AT_REST = ["damping.drum_modal_ratio=0.002", "damping.shoe_modal_ratio=0.01",
                    "damping.friction_law=absolute_slope", "damping.friction_velocity_slope=-0.05",
                    "damping.lining_pressure=1e6", "damping.sliding_speed=5"]
EDGE_RUN = ["mesh.drum_size=0.03", "mesh.shoe_size=0.02", "modal.drum_modes=16", "modal.shoe_modes=16",
            "contact.n_theta=24", "contact.n_z=4", "analysis.full_order_modes=60", "analysis.mu_steps=101",
            "analysis.k_sweep_steps=3", "analysis.sweep_mu_steps=21"]


@pytest.mark.slow
@pytest.mark.parametrize("basis", ["paper", "whole_brake"])
def test_a_brake_unstable_without_friction_gets_a_report_with_its_verdict(tmp_path, monkeypatch, capsys,
                                                                           brake_cache, basis, report_checker):
    """Onsets at mu = 0 on both bases: the run ends with its report (no division by zero, no
    warning from the derivatives), which says 'unstable without friction' and why there is no
    linear estimate; the command line names a mode growing alone 'mode N'."""
    import json
    import re
    import warnings

    from brakefe.cli import main

    monkeypatch.setenv("BRAKEFE_CACHE_DIR", str(brake_cache))
    argv = ["run", *(x for kv in [*EDGE_RUN, f"analysis.basis={basis}", *UNSTABLE_AT_REST] for x in ("--set", kv)),
            "--out", str(tmp_path / "out")]
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        assert main(argv) == 0
    out = capsys.readouterr().out
    s = json.loads((tmp_path / "out" / "summary.json").read_text())
    top = s["headline"]
    assert top["mu_cr"] == 0.0 and top["modes"][0] == top["modes"][1] and s["squeal_propensity"] == 1.0
    assert f"mu_cr,min = 0 (unstable without friction) (mode {top['modes'][0]}," in out
    assert not re.search(r"modes (\d+)/\1\b", out)
    assert s["design"]["steps"] == [] and "no linear estimate" in s["design"]["steps_note"]
    page = (tmp_path / "out" / "report.html").read_text()
    assert report_checker._verdict_problems(page, s) == []
    text = re.sub(r"data:[^'\"]+", "", page)  # the words, not the embedded pictures' base64 (which may hold "+inf")
    assert "Squeal predicted" in text and "no linear estimate" in text and "+inf" not in text
    assert "absolute friction-velocity slope d mu / d v = -0.05 s/m at every mu, mu = 0 included" in s["trust"]["model"]


@pytest.mark.slow
def test_a_brake_with_no_onset_in_its_range_says_so(tmp_path, monkeypatch, capsys, brake_cache, report_checker):
    """No instability in the friction range: the command line, the summary and the report say
    so; the design direction has nothing to divide by."""
    import json

    from brakefe.cli import main

    monkeypatch.setenv("BRAKEFE_CACHE_DIR", str(brake_cache))
    argv = ["run", *(x for kv in [*EDGE_RUN, "analysis.basis=paper", "analysis.mu_max=0.01"] for x in ("--set", kv)),
            "--out", str(tmp_path / "out")]
    assert main(argv) == 0
    assert "no converged instability in the trusted band" in capsys.readouterr().out
    s = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert s["headline"] is None and s["mu_cr_min"] is None and s["squeal_propensity"] == 0.0
    assert s["design"]["steps"] == [] and s["design"]["steps_note"] is None
    page = (tmp_path / "out" / "report.html").read_text()
    assert report_checker._verdict_problems(page, s) == [] and "No squeal predicted" in page


def test_a_rigid_motion_that_round_off_left_oscillating_is_no_squeal():
    """A free shoe motion whose omega^2 came out +5e-5 (round-off around zero, against
    (2 pi 9.3 kHz)^2 at the top) under a falling friction law: its ~0.001 Hz pair grows at any
    mu > 0, and is rigid-body motion, not flutter -- no instability, no complex mode (the nominal
    damped lining-stiffness map counted one at 25 of 26 k before the rigid threshold was the
    undamped analysis')."""
    from brakefe.analysis.damped import complex_modes

    w2 = np.array([5e-5, (2 * np.pi * 2000.0) ** 2, (2 * np.pi * 2100.0) ** 2, (2 * np.pi * 9300.0) ** 2])
    model = ReducedModel(AffineOperator((Term("modal", np.diag(w2)),)), tuple(("q", i + 1) for i in range(4)), {})
    slope = Term("velocity_slope", np.diag([1.0, 0.0, 0.0, 0.0]), ("mu", "dphi_dv"))
    modal = Term("drum_damping", np.diag(2 * np.sqrt(w2)), ("zeta_d",))
    damped = dataclasses.replace(_damped(model, modal, slope), values={"zeta_d": 1e-3, "dphi_dv": -0.005})
    lam = damped_roots(damped, 0.3)
    assert np.any((lam.real > 0) & (lam.imag > 0))  # the rigid pair does grow
    assert damped_stability(damped, np.linspace(0.0, 0.5, 11), workers=1).instabilities == ()
    assert complex_modes(damped, [0.3]) == []

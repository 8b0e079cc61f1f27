"""The transient of the reduced brake with contact loss and nonlinear friction.

Independent truths: the linear model (the Jacobian at the steady state is the CEA's first-order
matrix), central differences (the analytic Jacobian), the matrix exponential (the linear
response), the CEA's growth rates, energy conservation of a frictionless undamped run with
contact loss, and, for a two-DOF friction oscillator with one contact, the closed-form flutter
onset and an independent integration written out here.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
import scipy.integrate as si
import scipy.linalg as sla
from conftest import ROM_CASE, SHARED_CACHE, rom_modes

from brakefe.analysis.exponential import phi_functions
from brakefe.analysis.transient import (
    ContactModel,
    FrictionLaw,
    contact_model,
    integrate,
    linear_roots,
    start_state,
    summarise,
)
from brakefe.params import Damping, with_overrides
from brakefe.rom.reductors.component_modes import reduce_components

DAMPED = ["damping.drum_modal_ratio=0.002", "damping.shoe_modal_ratio=0.002", "damping.friction_slope_per_mu=-0.005",
          "damping.lining_pressure=5e5", "damping.sliding_speed=8"]
CASE = with_overrides(ROM_CASE, DAMPED)


def _reduction(case=CASE):
    return reduce_components(case, {"drum": rom_modes("drum", 20), "shoe": rom_modes("shoe", 20)})


@pytest.mark.parametrize("law", [DAMPED, [*DAMPED[:2], "damping.friction_law=stribeck",
                                          "damping.static_to_kinetic_ratio=1.3", "damping.stribeck_speed=2",
                                          *DAMPED[3:]]])
def test_at_the_steady_state_it_is_the_linear_model(law):
    """The Jacobian at q = 0 is the damped CEA's first-order matrix: K(mu) and D(mu) of the
    reduced model, its friction-law terms included (to (eps / V)^2 and delta^2 / 4 of the
    regularisations, both taken small here); away from it the analytic Jacobian is the central
    difference of the forces, elements open and closed."""
    case = with_overrides(ROM_CASE, law)
    red = _reduction(case)
    m = red.model
    for mu in (0.0, 0.3):
        cm = contact_model(red, case, mu, smoothing=1e-6)
        cm = dataclasses.replace(cm, contact_smoothing=0.0)
        j, n = cm.linear_first_order(), m.n
        k, d = m.stiffness(mu), m.damping_matrix(mu)
        assert np.abs(j[n:, :n] + k).max() < 1e-12 * np.abs(k).max()
        assert np.abs(j[n:, n:] + d).max() < 1e-10 * np.abs(d).max()
        np.testing.assert_array_equal(j[:n, n:], np.eye(n))
    cm = contact_model(red, case, 0.3)
    y = start_state(cm, 3.0)  # some elements open
    y[cm.n:] = np.random.default_rng(2).standard_normal(cm.n) * 1e3 * np.abs(y[:cm.n]).max()
    assert np.any(cm.rows[0] @ y[:cm.n] > cm.opening) and np.any(cm.rows[0] @ y[:cm.n] < cm.opening)
    h = 1e-7 * np.abs(y).max()
    fd = np.column_stack([(cm.rhs(0, y + h * e) - cm.rhs(0, y - h * e)) / (2 * h) for e in np.eye(2 * cm.n)])
    jac = cm.jacobian(0, y)
    assert np.abs(fd - jac).max() < 1e-6 * np.abs(jac).max()


@pytest.mark.parametrize("method", ["RK45", "ETD4"])
def test_without_contact_loss_it_integrates_the_linear_model(method):
    """Small motion with the lift-off corner (delta = 0) never reached: the response equals
    expm(A t) y0 of the linearisation to 1e-6, normwise (ETD4 at its default step, the output
    interval, 50 us: the linear part is its exponential, the remainder O(|y|^2); RK45 at rtol 1e-9:
    measured 1.8e-7 - 3.6e-7, as at rtol 1e-11, the motion's own departure from linear)."""
    red = _reduction()
    cm = dataclasses.replace(contact_model(red, CASE, 0.2, smoothing=1e-6), contact_smoothing=0.0)
    y0 = start_state(cm, 1e-4)
    run = integrate(cm, y0, 0.005, 20e3, rtol=1e-9, atol=np.full_like(y0, 1e-14 * np.abs(y0).max()), method=method)
    a = cm.linear_first_order()
    for k in (10, 50, run.time.size - 1):
        exact = sla.expm(a * run.time[k]) @ y0
        assert np.linalg.norm(run.states[:, k] - exact) < 1e-6 * np.linalg.norm(exact)


def test_below_the_onset_it_decays_above_it_grows_at_the_cea_rates():
    """mu below the damped onset: the perturbation dies out. At mu = 0.3 (three unstable roots):
    each root's modal amplitude grows at its CEA rate Re lambda within 1 % in the linear regime,
    the motion saturates with contact loss, and the fastest-growing root holds the energy."""
    red = _reduction()
    from brakefe.analysis.damped import damped_stability

    onset = min(x.mu_cr for x in damped_stability(red.model, np.linspace(0, 0.5, 51), workers=1).instabilities)
    low = contact_model(red, CASE, 0.5 * onset)
    quiet = summarise(low, integrate(low, start_state(low, 0.5), 0.01, 40e3))
    assert quiet.decays and not quiet.limit_cycle and not quiet.modes
    cm = contact_model(red, CASE, 0.3)
    # at 6.25 us the energy shares at the end (growth meeting saturation) are DOP853's at rtol 1e-9
    # (0.61 against 0.60 for the fastest root); at the default 25 us the two fastest trade places
    run = integrate(cm, start_state(cm, 1e-3), 0.05, 40e3, step=6.25e-6)
    s = summarise(cm, run)
    assert len(s.modes) >= 2 and not s.decays
    for mode in s.modes:
        assert mode["linear_growth_rate"] == pytest.approx(mode["cea_growth_rate"], rel=0.01)
    assert s.max_opening > 1.0 and s.open_fraction.max() > 0.1
    assert s.modes[0]["cea_growth_rate"] == max(m["cea_growth_rate"] for m in s.modes)
    assert s.modes[0]["energy_share"] > 0.5
    assert np.isfinite(s.sound_power_level_db) and s.rms_rotor_velocity > 0


@pytest.mark.parametrize("method", ["RK45", "ETD4"])
def test_frictionless_undamped_motion_with_contact_loss_keeps_its_energy(method):
    """mu = 0, no damping, elements lifting off and touching down: the energy (kinetic, modal and
    the compression-only springs' potential) is conserved to 1e-6 of itself per period of the
    lowest elastic mode over 2 ms, a fifth of the contact opening and closing (RK45 at rtol 1e-9:
    measured 5 % of the bound; ETD4 at 1.25 us: 27 %, and 3e-6 at 2.5 us, a fourth-order method
    that is not symplectic)."""
    case = with_overrides(ROM_CASE, ["damping.lining_pressure=5e5", "damping.sliding_speed=8"])
    red = _reduction(case)
    cm = contact_model(red, case, 0.0)
    assert not cm.damping.any()
    y0 = start_state(cm, 5.0)
    run = integrate(cm, y0, 0.002, 100e3, rtol=1e-9, atol=np.full_like(y0, 1e-13 * np.abs(y0).max()),
                    method=method, step=1.25e-6)
    e = np.array([cm.energy(run.states[:, k]) for k in range(run.time.size)])
    opened = (cm.rows[0] @ run.states[:cm.n] > cm.opening[:, None]).mean()
    assert 0.01 < opened < 0.99  # contact is lost and regained
    w = np.sqrt(np.maximum(np.linalg.eigvalsh(0.5 * (red.model.stiffness(0.0) + red.model.stiffness(0.0).T)), 0.0))
    period = 2 * math.pi / w[w > 1.0].min()
    assert np.abs(e - e[0]).max() < 1e-6 * e[0] * max(run.time[-1] / period, 1.0)


def test_the_remainder_is_the_model_less_its_linearisation():
    """ETD4's remainder N(y), formed per element and projected in single precision, is
    rhs(y) - L y to 1e-6 of itself with a fifth of the contact open, and second order at the
    steady state (halving a small state quarters it, to 2 %)."""
    cm = contact_model(_reduction(), CASE, 0.3)
    lin = cm.linear_first_order()
    y = start_state(cm, 3.0)
    y[cm.n:] = np.random.default_rng(1).standard_normal(cm.n) * 1e3 * np.abs(y[:cm.n]).max()
    exact = cm.rhs(0.0, y) - lin @ y
    assert np.linalg.norm(cm.remainder(y) - exact) < 1e-6 * np.linalg.norm(exact)
    small = 1e-3 * y
    ratio = np.linalg.norm(cm.remainder(small)) / np.linalg.norm(cm.remainder(0.5 * small))
    assert ratio == pytest.approx(4.0, rel=0.02)


def test_phi_functions_are_their_closed_forms():
    """phi_k of a diagonalisable real matrix are the scalar functions phi_1(z) = (e^z - 1) / z,
    phi_2(z) = (e^z - 1 - z) / z^2, phi_3(z) = (e^z - 1 - z - z^2 / 2) / z^3 on its eigenvalues
    (to 1e-12; z = -10, -0.5 +- 3i, 0.2, 2: the closed forms cancel as z -> 0, by eps / z^3 for phi_3)."""
    block = np.zeros((5, 5))
    block[0, 0], block[3, 3], block[4, 4] = -10.0, 0.2, 2.0
    block[1:3, 1:3] = [[-0.5, 3.0], [-3.0, -0.5]]
    v = np.random.default_rng(0).standard_normal((5, 5)) + 5 * np.eye(5)
    a = v @ block @ np.linalg.inv(v)
    z, w = np.linalg.eig(a)
    closed = [np.exp(z), (np.exp(z) - 1) / z, (np.exp(z) - 1 - z) / z ** 2, (np.exp(z) - 1 - z - z ** 2 / 2) / z ** 3]
    for k, phi in enumerate(phi_functions(a)):
        expected = w @ np.diag(closed[k]) @ np.linalg.inv(w)
        assert np.abs(expected.imag).max() < 1e-12 * np.abs(expected).max()
        assert np.abs(phi - expected.real).max() < 1e-12 * max(np.abs(expected).max(), 1.0)


def test_etd4_converges_through_contact_loss():
    """From a state with 5-50 % of the contact open at mu = 0.3, over 2 ms: ETD4's error against
    DOP853 at rtol 1e-9 (its own error 4.5e-8 of the motion against rtol 1e-11, a hundredth of
    ETD4's at 5 us) falls by more than 2^1.5 per halving of the step from 20 us (measured 4.7 and
    3.4, or 7.7 and 9.4, as the seeded start opens more or less of the contact: the lift-off
    corner, rounded to a continuous slope only, leaves about second order of the fourth on smooth
    motion) and is < 5e-5 of the motion at 5 us."""
    red = _reduction()
    cm = contact_model(red, CASE, 0.3)
    # the open share of a random start depends on the modes' signs (the eigensolver's, arbitrary):
    # the smallest amplitude of the seeded start that opens between 5 % and 50 % of the contact
    for amplitude in (2.0, 3.0, 4.5, 7.0, 10.0):
        y0 = start_state(cm, amplitude)
        if 0.05 < np.mean(cm.rows[0] @ y0[:cm.n] > cm.opening) < 0.5:
            break
    else:
        raise AssertionError("no seeded start opens 5-50 % of the contact")
    ref = integrate(cm, y0, 0.002, 50e3, rtol=1e-9, atol=np.full_like(y0, 1e-13 * np.abs(y0).max()), method="DOP853")
    scale = np.linalg.norm(ref.states)
    errors = [np.linalg.norm(integrate(cm, y0, 0.002, 50e3, step=h).states - ref.states) / scale
              for h in (20e-6, 10e-6, 5e-6)]
    assert errors[0] / errors[1] > 2 ** 1.5 and errors[1] / errors[2] > 2 ** 1.5 and errors[2] < 5e-5, errors


def test_the_command_offers_the_integrators_of_the_library():
    from brakefe.analysis.transient import METHODS
    from brakefe.cli.transient import METHODS as OFFERED

    assert OFFERED == METHODS


# ------------------------------------------------------------------ a two-DOF friction oscillator

#: Stiffness of the oscillator without its contact spring, and the contact spring [N/m] (a unit
#: mass: 1 kg in x and y, c = (2 pi 100 Hz)^2).
_C = (2 * math.pi * 100.0) ** 2
_K = _C * np.array([[1.5, -0.05], [-0.05, 1.2]])
_KC = 0.3 * _C


def _oscillator(mu: float, pressure: float = 100.0) -> ContactModel:
    """A two-DOF mode-coupling oscillator on a moving belt (after Hoffmann et al., J. Sound Vib.
    2002): a unit mass, x along the sliding, y normal to it, coupled springs ``_K``, one contact
    spring ``_KC`` preloaded by ``pressure`` [N]; the element opens as y grows (g = y), the belt
    (the rotor) slides along +x under it (rotor minus mass tangential displacement t q = -x), so
    friction drags the mass along +x; light viscous damping."""
    rows = np.array([[[0.0, 1.0]], [[-1.0, 0.0]], [[0.0, 0.0]]])  # g = y, t = -x, z = 0
    return ContactModel(_K, 0.01 * (2 * math.pi * 100.0) * np.eye(2), rows, rows[0], np.array([_KC]),
                        np.array([pressure]), np.array([1.0]), FrictionLaw(Damping(sliding_speed=5.0), mu), 1.0)


def _onset() -> float:
    """mu_cr of the undamped oscillator's linearisation in closed form: K = _K + k_c e_y e_y^T +
    mu k_c e_x e_y^T (the friction mu N = mu (N0 - k_c y) along x), flutter where the discriminant
    of det(K - w^2 I) vanishes: (K11 - K22)^2 + 4 K12 K21 = 0, K12 = k12 + mu k_c."""
    a, d = _K[0, 0], _K[1, 1] + _KC
    return float((-(a - d) ** 2 / (4 * _K[1, 0]) - _K[0, 1]) / _KC)


def test_the_two_dof_oscillator_loses_stability_where_the_discriminant_says():
    """Without damping its linearisation flutters at the closed-form mu_cr (to 1e-6)."""
    mu_cr = _onset()

    def growth(mu):
        cm = dataclasses.replace(_oscillator(mu), damping=np.zeros((2, 2)), smoothing=1e-9, contact_smoothing=0.0)
        return linear_roots(cm)[0].real.max()

    assert mu_cr == pytest.approx(0.05 / 0.3)  # K11 = K22 here: mu_cr = -k12 / k_c
    # 1e-6 on either side: neutral to round-off (a double root: ~1e-8 of omega), then growing at
    # ~sqrt(1e-6) of omega
    assert growth(mu_cr * (1 - 1e-6)) < 1e-4 < 1e-2 < growth(mu_cr * (1 + 1e-6))


def test_the_two_dof_oscillator_limit_cycle_matches_an_independent_integration():
    """Above its onset the oscillator grows into a limit cycle with contact loss (from 0.3 of the
    contact's opening, over 1.5 s = 180 periods; from 1e-3 it took 4 s and 23 s of the suite);
    its amplitude and frequency equal those of the same equations written out here and
    integrated by DOP853 to 1 % (the model's RK45 at rtol 1e-6: its amplitude 3e-5 from rtol
    1e-8's, the same frequency)."""
    mu = 1.5 * _onset()
    cm = _oscillator(mu)
    y0 = np.array([0.0, 0.3 * cm.opening[0], 0.0, 0.0])
    run = integrate(cm, y0, 1.5, 4000.0, rtol=1e-6, method="RK45")
    s = summarise(cm, run, window_periods=20)
    assert s.limit_cycle and s.max_opening > 1.0

    k, d, kc, n0, v = cm.stiffness, cm.damping, cm.spring[0], cm.preload[0], cm.law.speed

    def rhs(t, y):  # the oscillator by hand: N = max(N0 - kc y, 0), its corner rounded as the model's
        x, yy, xd, yd = y
        lin, r = n0 - kc * yy, cm.contact_smoothing * n0
        normal = lin if lin >= r else 0.0 if lin <= -r else (lin + r) ** 2 / (4 * r)
        n_0 = n0
        vt = v - xd
        mu_v = max(mu * (1.0 + cm.law.damping.friction_slope_per_mu * (abs(vt) - v)), 0.0)
        ft = mu_v * normal * vt / math.sqrt(vt ** 2 + cm.smoothing ** 2)
        ft0 = mu * n_0 * v / math.sqrt(v ** 2 + cm.smoothing ** 2)
        force = np.array([ft - ft0, normal - n_0])
        acc = force - k @ np.array([x, yy]) - d @ np.array([xd, yd])
        return [xd, yd, acc[0], acc[1]]

    ref = si.solve_ivp(rhs, (0.0, run.time[-1]), y0, method="DOP853", t_eval=run.time, rtol=1e-9,
                       atol=1e-14 * cm.opening[0])
    tail = slice(int(0.75 * run.time.size), None)
    for a, b in ((run.states[1, tail], ref.y[1, tail]),):
        assert np.ptp(a) == pytest.approx(np.ptp(b), rel=0.01)
    spec = np.abs(np.fft.rfft(ref.y[1, tail] - ref.y[1, tail].mean()))
    f_ref = np.fft.rfftfreq(ref.y[1, tail].size, run.time[1] - run.time[0])[np.argmax(spec[1:]) + 1]
    assert s.dominant_frequency_hz == pytest.approx(f_ref, rel=0.01)


def test_the_friction_law_at_the_sliding_speed_is_the_damped_models():
    """mu(V) = mu and d mu / d v at V = mu phi'(V) of the damped analysis (the closed-form
    slope_per_mu), for the linear and the Stribeck law; the Stribeck slope elsewhere is the
    central difference of mu(v)."""
    for law in (Damping(friction_slope_per_mu=-0.02, sliding_speed=8.0),
                Damping(friction_law="stribeck", static_to_kinetic_ratio=1.4, stribeck_speed=2.0,
                        stribeck_exponent=1.5, sliding_speed=3.0)):
        f = FrictionLaw(law, 0.3)
        value, slope = f(np.array([law.sliding_speed]))
        assert value[0] == pytest.approx(0.3, rel=1e-15)
        assert slope[0] == pytest.approx(0.3 * law.slope_per_mu(), rel=1e-12)
        v, h = np.array([0.7, 5.0]), 1e-6
        fd = (f(v + h)[0] - f(v - h)[0]) / (2 * h)
        np.testing.assert_allclose(f(v)[1], fd, rtol=1e-7)


def test_the_summary_of_a_known_motion_is_its_closed_form():
    """A motion given in closed form, y = a sin(2 pi f t) with a = 2 lift-off openings, summarised:
    a limit cycle at f, largest opening 2, open a third of the time (sin > 1/2: 1/2 - asin(1/2) /
    pi), RMS surface velocity a 2 pi f / sqrt 2, sound power rho c A <v^2> (radiation efficiency
    1), each to the sampling's resolution."""
    from brakefe.analysis.transient import AIR_IMPEDANCE, Transient

    cm = _oscillator(1.5 * _onset())
    f, a, rate = 120.0, 2.0 * cm.opening[0], 24000.0
    t = np.arange(0.0, 1.0, 1.0 / rate)
    w = 2 * math.pi * f
    states = np.vstack([np.zeros_like(t), a * np.sin(w * t), np.zeros_like(t), a * w * np.cos(w * t)])
    s = summarise(cm, Transient(t, states, cm.law.mu), window_periods=20)
    assert s.state == "limit_cycle" and s.limit_cycle and not s.decays
    assert s.dominant_frequency_hz == pytest.approx(f, abs=rate / t.size)
    assert s.max_opening == pytest.approx(2.0, rel=1e-3)
    assert s.open_fraction[0] == pytest.approx(1 / 3, abs=2 * f / rate)
    v_rms = a * w / math.sqrt(2)
    assert s.rms_rotor_velocity == pytest.approx(v_rms, rel=1e-3)
    assert s.sound_power_level_db == pytest.approx(10 * math.log10(AIR_IMPEDANCE * 1.0 * v_rms ** 2 / 1e-12), abs=0.01)


def test_a_transient_needs_the_brake_pressure():
    with pytest.raises(ValueError, match="damping.lining_pressure"):
        contact_model(_reduction(ROM_CASE), ROM_CASE, 0.3)


def test_the_command_writes_what_it_found(tmp_path, monkeypatch, capsys):
    """``brakefe transient`` on the coarse paper model at two friction values: transient.json
    with the documented keys per mu (the CEA's growth rates beside the fitted ones), a compact
    history, a figure per mu; the same results as the library at the same settings."""
    import json

    from brakefe.cli import main

    red = _reduction()  # its modes are in SHARED_CACHE, where the command finds them
    monkeypatch.setenv("BRAKEFE_CACHE_DIR", str(SHARED_CACHE))
    sets = ["mesh.drum_size=0.02", "mesh.shoe_size=0.012", "modal.drum_modes=20", "modal.shoe_modes=20",
            "contact.n_theta=48", "contact.n_z=8", *DAMPED]
    argv = ["transient", "--basis", "paper", *(a for s in sets for a in ("--set", s)), "--mu", "0.05,0.3",
            "--duration", "0.03", "--workers", "1", "--out", str(tmp_path / "out")]
    assert main(argv) == 0
    out = tmp_path / "out"
    data = json.loads((out / "transient.json").read_text())
    assert data["settings"]["method"] == "ETD4" and data["settings"]["sample_rate_hz"] > 0
    assert data["settings"]["step_s"] == pytest.approx(1.0 / data["settings"]["sample_rate_hz"])
    low, high = data["results"]
    for r in (low, high):
        assert {"mu", "state", "decays", "limit_cycle", "dominant_frequency_hz", "modes"} <= set(r)
        history = np.load(out / r["history"])
        assert history["q"].dtype == np.float32 and history["q"].shape[1] == history["time"].size
        assert (out / r["figure"]).stat().st_size > 10_000
    assert low["mu"] == 0.05 and high["mu"] == 0.3 and len(high["modes"]) >= 2
    cm = contact_model(red, CASE, 0.3)
    ref = summarise(cm, integrate(cm, start_state(cm, 1e-3, 0), 0.03, data["settings"]["sample_rate_hz"]))
    for a, b in zip(high["modes"], ref.modes):
        assert a["cea_growth_rate"] == pytest.approx(b["cea_growth_rate"], rel=1e-9)
        assert a["linear_growth_rate"] == pytest.approx(a["cea_growth_rate"], rel=0.01)
    assert "mu = 0.3000" in capsys.readouterr().out
    page = (out / "transient.html").read_text()
    assert page.index("<div class='verdict'>") < page.index("<h2>mu = 0.05</h2>")  # the verdict first
    assert "<b>mu = 0.3</b>: " in page and page.count("<img") == 2

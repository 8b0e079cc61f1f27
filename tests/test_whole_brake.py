"""The default model: the whole FE brake on its coupled modes (coarse meshes, 42k DOFs).

Independent truths: the whole system solved without the half-turn split; the doubled contact
grid solved on its own; direct sparse shift-invert eigenvalues of the non-symmetric whole brake
with friction.
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg as sla
import scipy.sparse as sp
from conftest import WHOLE_BRAKE, shift_invert_covers, whole_brake_system

from brakefe.analysis.stability import stability_analysis
from brakefe.fe.modal import solve_modes
from brakefe.fom.system import full_order_eigenvalues
from brakefe.params import with_overrides
from brakefe.rom.coupled_modes import REFERENCE_TOL, coupled_modes, shoe_phases
from brakefe.rom.reductors.whole_brake import doubled_case, nested_size, reference_inputs, reference_model

CASE = WHOLE_BRAKE
MU = np.linspace(0.0, 0.5, 201)


_system = whole_brake_system  # built once per session (conftest)


@pytest.fixture(scope="module")
def cache(whole_brake_cache):
    return whole_brake_cache


@pytest.fixture(scope="module")
def reference(cache):
    return reference_model(CASE, directory=cache)


def _growing_hz(s: np.ndarray, f_max: float) -> np.ndarray:
    """Frequencies [Hz] of the growing roots of s = -lambda^2 (a merged pair: Im s < 0 root)."""
    s = np.asarray(s)
    f = np.sqrt(s).real / (2 * np.pi)
    return np.sort(f[(s.imag < -1e-6 * np.abs(s)) & (f <= f_max)])


def test_half_turn_classes_give_the_modes_of_the_whole_system():
    system = _system()
    split = system.split
    assert split is not None
    for a in (split.in_phase, split.anti_phase):
        assert abs(a.T @ a - sp.identity(a.shape[1])).max() < 1e-14
    assert abs(split.in_phase.T @ split.anti_phase).max() < 1e-14
    assert split.in_phase.shape[1] + split.anti_phase.shape[1] == system.n_dofs
    w, psi, info = coupled_modes(system, 60)
    w_all, _, _ = solve_modes(system.stiffness(0.0), system.mass, 60, semidefinite=True, tol=REFERENCE_TOL)
    elastic = w_all > 1.0
    np.testing.assert_allclose(w[elastic], w_all[elastic], rtol=1e-8)  # measured 2.4e-9 at REFERENCE_TOL
    np.testing.assert_allclose(psi.T @ (system.mass @ psi), np.eye(60), atol=1e-10)
    # the classes are the shoe phases read off the contact fields (where those are clear)
    phases = shoe_phases(system, psi)
    clear = phases != 0
    assert clear.sum() > 0.8 * 60
    np.testing.assert_array_equal(phases[clear], info["classes"][clear])


def test_an_asymmetric_brake_is_solved_whole():
    case = with_overrides(CASE, ["placement.shoe_angles_deg=[0.0, 170.0]"])
    assert _system(case).split is None


def test_doubled_grid_ritz_basis_matches_its_own_eigen_solve(reference, cache):
    """The contact check's model (Ritz on the nominal modes + their first-order corrections) against the
    doubled-grid brake solved for its own coupled modes."""
    finer = with_overrides(doubled_case(CASE), [f"analysis.full_order_modes={nested_size(120)}"])
    own = stability_analysis(reference_model(finer, directory=cache).model, MU)
    ritz = stability_analysis(reference.doubled.model, MU)
    band = 0.5 * reference.frequencies_hz[-1]
    pairs = [x for x in own.instabilities if x.frequency_hz <= band]
    assert pairs
    for x in pairs:
        y = min(ritz.instabilities, key=lambda y: abs(y.frequency_hz - x.frequency_hz))
        assert abs(y.frequency_hz / x.frequency_hz - 1) < 1e-3
        assert abs(y.mu_cr / x.mu_cr - 1) < 0.01  # measured 0.39 %, 0.53 % (first-order corrections)


class _ToyBrake:
    """A brake of 60 uncoupled modes (100 Hz apart, 100-6000 Hz) and a pair near 300 Hz that
    friction merges (K = [[p, mu c], [-mu c, r]]: growing for mu c > (r - p) / 2), as
    :func:`full_order_eigenvalues` reads a system: ``stiffness(mu, k, k_h)``, ``mass``."""

    def __init__(self):
        p, r = (2 * np.pi * 300.0) ** 2, (2 * np.pi * 320.0) ** 2
        self.merge = 4 * (r - p)  # mu c at mu = 1
        self.diagonal = np.concatenate([[p, r], (2 * np.pi * np.arange(100.0, 6001.0, 100.0)) ** 2])
        self.mass = sp.identity(self.diagonal.size, format="csr")

    def stiffness(self, mu, k=None, k_h=None):
        c = sp.csr_matrix(([mu * self.merge, -mu * self.merge], ([0, 1], [1, 0])), shape=self.mass.shape)
        return (sp.diags(self.diagonal) + c).tocsr()


def test_the_band_check_fails_a_search_that_misses_the_bottom_of_the_band():
    """shift_invert_covers (the check of the direct solve below) on a toy brake with a growing
    pair low in its band [0, 3000 Hz]: the 8 roots nearest the band's top reach past the top, as
    the old check asked, yet miss the growing pair near 310 Hz, and the check fails them; the 36
    nearest 0.72 x the top reach both ends, hold the pair, and pass."""
    toy, band, mu = _ToyBrake(), 3000.0, 0.3
    growth = 0.05 * 2 * np.pi * band
    top = full_order_eigenvalues(toy, mu, band, n=8)
    assert np.sqrt(top).real.max() / (2 * np.pi) >= band  # the old check: passed
    assert _growing_hz(top, band).size == 0  # and the growing pair is missed
    assert not shift_invert_covers(top, band, band, growth)
    whole = full_order_eigenvalues(toy, mu, 0.72 * band, n=36)
    assert shift_invert_covers(whole, 0.72 * band, band, growth)
    found = _growing_hz(whole, band)
    assert found.size == 1 and 300 < found[0] < 320


@pytest.mark.parametrize("mu", [pytest.param(0.15, marks=pytest.mark.slow), 0.3])
def test_unstable_modes_of_the_model_are_those_of_the_whole_brake(reference, mu):
    """Both directions in the trust band: every growing mode of the whole FE brake (direct
    shift-invert Arnoldi on the non-symmetric system) is one of the model's, and no growing mode of
    the model is stable in the whole brake."""
    band = 0.5 * reference.frequencies_hz[-1]
    s = full_order_eigenvalues(_system(), mu, 0.72 * band, n=48)
    # the 48 nearest 0.72 x the top hold every root of the band, bottom (0 Hz) and top, growing at
    # up to 5 % of the top's angular frequency (the fastest measured: 1.9 % of its own, 2435 Hz at
    # mu = 0.3): the farthest of them lies 1.28 sigma away (measured); the 40 nearest reached the
    # band's top but its bottom, s = 0, only at the shoes' rigid modes, exactly sigma away
    assert shift_invert_covers(s, 0.72 * band, band, growth=0.05 * 2 * np.pi * band)
    full = _growing_hz(s, band)
    model = _growing_hz(sla.eigvals(reference.model.stiffness(mu)), band)
    assert full.size >= 1  # measured: 3138 Hz at mu = 0.15; 2435 and 3137 Hz at mu = 0.3
    assert full.size == model.size
    np.testing.assert_allclose(model, full, rtol=2e-3)


def test_the_model_is_cached_and_a_corrupt_entry_is_rebuilt(reference, cache, tmp_path):
    from brakefe.fe.store import CacheWarning

    np.testing.assert_allclose(np.sqrt(np.maximum(np.sort(sla.eigvalsh(reference.model.stiffness(0.0))), 0))
                               / (2 * np.pi), reference.frequencies_hz, rtol=1e-8, atol=1e-3)
    assert {-1, 1} <= set(reference.phases.tolist())
    again = reference_model(CASE, directory=cache)
    np.testing.assert_array_equal(again.model.b1, reference.model.b1)
    np.testing.assert_array_equal(again.doubled.model.a1, reference.doubled.model.a1)
    r = np.random.default_rng(0).standard_normal(120)
    for name in ("drum", "shoe1", "shoe2"):
        np.testing.assert_allclose(again.reduction.fields(r)[name][1],
                                   reference.reduction.fields(r)[name][1])
    assert reference_inputs(CASE) != reference_inputs(with_overrides(CASE, ["contact.n_z=5"]))
    assert reference_inputs(CASE) == reference_inputs(with_overrides(CASE, ["modal.drum_modes=9"]))
    small = with_overrides(CASE, ["analysis.full_order_modes=24"])
    reference_model(small, directory=tmp_path)
    entry = next(tmp_path.glob("reference-*.npz"))
    entry.write_bytes(entry.read_bytes()[:1000])
    with pytest.warns(CacheWarning, match="rebuilding corrupt cache entry"):
        rebuilt = reference_model(small, directory=tmp_path)
    assert rebuilt.frequencies_hz.size == 24
    with pytest.raises(ValueError, match="full_order_modes"):
        reference_model(with_overrides(CASE, ["analysis.basis=paper", "analysis.full_order_modes=0"]),
                        directory=tmp_path)
    with pytest.raises(ValueError, match="analysis.full_order_modes = 0: must be >= 8"):
        with_overrides(CASE, ["analysis.full_order_modes=0"])


def test_assemble_writes_the_whole_brake_for_other_solvers(tmp_path, capsys):
    """brakefe assemble: K, B, M readable by scipy.sparse.load_npz, equal to the system the model is
    built from, with a DOF map that points at the written meshes."""
    import json

    import meshio

    from brakefe.cli import main

    out = tmp_path / "whole"
    argv = ["assemble", "--set", "mesh.drum_size=0.03", "--set", "mesh.shoe_size=0.02",
            "--set", "contact.n_theta=40", "--set", "contact.n_z=8", "--out", str(out)]
    assert main(argv) == 0
    system = _system()
    k, b, m = (sp.load_npz(out / f"{name}.npz") for name in ("K", "B", "M"))
    assert abs(k - system.stiffness(0.0)).max() == 0 and abs(m - system.mass).max() == 0
    assert abs((k + 0.3 * b) - system.stiffness(0.3)).max() <= 1e-9 * abs(k).max()
    rows = (out / "dofs.csv").read_text().splitlines()
    assert rows[0] == "dof,part,node,direction" and len(rows) == 1 + system.n_dofs
    info = json.loads((out / "system.json").read_text())
    assert info["n_dofs"] == system.n_dofs and info["half_turn_symmetric"]
    assert [(p["name"], p["mesh"]) for p in info["parts"]] == [("drum", "drum.msh"), ("shoe1", "shoe.msh"),
                                                                ("shoe2", "shoe.msh")]
    assert [p["angle_deg"] for p in info["parts"]] == pytest.approx([0.0, *CASE.placement.shoe_angles_deg])
    drum_nodes = meshio.read(out / "drum.msh").points.shape[0]
    shoe_nodes = meshio.read(out / "shoe.msh").points.shape[0]
    comps = [r.split(",")[1] for r in rows[1:]]
    nodes = np.array([int(r.split(",")[2]) for r in rows[1:]])
    assert set(comps) == {"drum", "shoe1", "shoe2"}
    assert nodes[np.array(comps) == "drum"].max() < drum_nodes
    assert nodes[np.array(comps) == "shoe2"].max() == shoe_nodes - 1
    # a clamped drum node has no DOF: the mass of the drum's DOFs is the unclamped part's
    assert comps.count("drum") < 3 * drum_nodes


@pytest.mark.slow
def test_coupled_mesh_convergence_follows_the_converged_pairs(tmp_path, monkeypatch, capsys):
    """brakefe convergence --coupled: both meshes refined together; the converged pairs of the
    coarse level are followed by frequency and shoe phase (mode numbers change with the mesh)."""
    import json

    from brakefe.cli import main

    monkeypatch.setenv("BRAKEFE_CACHE_DIR", str(tmp_path / "cache"))
    argv = ["convergence", "--coupled", "--sizes", "1,0.85", "--set", "mesh.drum_size=0.03",
            "--set", "mesh.shoe_size=0.02", "--set", "contact.n_theta=40", "--set", "contact.n_z=8",
            "--set", "analysis.full_order_modes=120", "--set", "analysis.mu_steps=201",
            "--out", str(tmp_path / "conv")]
    assert main(argv) == 0
    data = json.loads((tmp_path / "conv" / "coupled_convergence.json").read_text())
    assert data["n_dofs"][1] > data["n_dofs"][0]
    assert data["followed"], "the coarse level has a converged pair (31/33, tests above)"
    first = data["followed"][0]
    assert first["levels"][0]["modes"] == first["modes"] and first["levels"][0]["converged"]
    fine = first["levels"][1]
    assert fine is not None  # the same anti-phase pair near 2.4 kHz on the finer meshes
    assert abs(fine["frequency_hz"] / first["levels"][0]["frequency_hz"] - 1) < 0.05
    lines = (tmp_path / "conv" / "coupled_convergence.csv").read_text().splitlines()
    assert lines[0].startswith("pair,phase,mu_cr@1,") and len(lines) == 1 + len(data["followed"])
    assert main(["convergence", "--sizes", "1,0.8", "--out", str(tmp_path / "x")]) == 2
    assert "either --component drum|shoe or --coupled" in capsys.readouterr().err


def test_the_transient_on_the_coupled_modes_starts_from_the_linear_model(cache):
    """The whole brake's contact rows (radial, tangential, axial: stored with the reference)
    make the transient's forces: at the steady state their Jacobian is the damped model's
    K(mu) and D(mu), as on the paper's basis (tests/test_transient.py), and the rows are those
    of the FE system on the coupled modes."""
    import dataclasses

    from brakefe.analysis.transient import contact_model
    from brakefe.study.stage import model_stage

    case = with_overrides(CASE, ["damping.drum_modal_ratio=0.002", "damping.shoe_modal_ratio=0.002",
                                 "damping.friction_slope_per_mu=-0.005", "damping.lining_pressure=5e5",
                                 "damping.sliding_speed=8"])
    st = model_stage(case, cache)
    red, m = st.reduction, st.model
    cm = dataclasses.replace(contact_model(red, case, 0.3, smoothing=1e-6), contact_smoothing=0.0)
    j, n = cm.linear_first_order(), m.n
    k, d = m.stiffness(0.3), m.damping_matrix(0.3)
    assert np.abs(j[n:, :n] + k).max() < 1e-9 * np.abs(k).max()
    assert np.abs(j[n:, n:] + d).max() < 1e-9 * np.abs(d).max()
    system, psi = _system(), st.reference.reduction.reconstruction.modes
    for rows, mine in ((system.tangential, red.contact.tangential), (system.axial, red.contact.axial)):
        full = np.asarray(rows @ psi.astype(float))
        assert np.abs(full - mine).max() < 1e-6 * np.abs(full).max()


@pytest.mark.slow
def test_the_assembled_brake_read_back_as_a_foreign_model_flutters_where_the_brake_does(tmp_path):
    """brakefe assemble's model.toml (M, K + mu B of the coarse whole brake, 42k DOFs) through the
    foreign-model solver (complex shift-invert walked up a band around the growing roots): the
    growing roots at mu = 0.3 are those of the direct real shift-invert of M^-1 K(mu) (measured
    2435 and 3137 Hz), frequencies and growth rates to 1e-6, residuals below 1e-8."""
    from brakefe.analysis.quadratic import quadratic_roots
    from brakefe.cli import main
    from brakefe.fom.foreign import load_foreign_model

    out = tmp_path / "whole"
    assert main(["assemble", "--set", "mesh.drum_size=0.03", "--set", "mesh.shoe_size=0.02", "--set",
                 "contact.n_theta=40", "--set", "contact.n_z=8", "--out", str(out)]) == 0
    model = load_foreign_model(out / "model.toml")
    s = full_order_eigenvalues(_system(), 0.3, 2800.0, n=40)
    growing = s[s.imag < -1e-6 * np.abs(s)]
    lam_ref = 1j * np.sqrt(growing)  # s = -lambda^2: the growing root of each merged pair
    lam_ref = np.where(lam_ref.real > 0, lam_ref, -np.conj(lam_ref))
    f_ref = np.sort(lam_ref.imag) / (2 * np.pi)
    assert f_ref.size >= 2
    roots = quadratic_roots(model, model.values(mu=0.3), band_hz=(0.95 * f_ref[0], 1.05 * f_ref[-1]))
    mine = roots.eigenvalues[roots.eigenvalues.real > 1e-6 * np.abs(roots.eigenvalues)]
    assert mine.size == f_ref.size
    np.testing.assert_allclose(np.sort_complex(mine), np.sort_complex(lam_ref), rtol=1e-6)
    assert roots.residuals.max() < 1e-8


@pytest.mark.slow
def test_the_assembled_brake_swept_on_a_pod_basis_has_the_runs_onsets(tmp_path, cache):
    """brakefe assemble's model.toml of the coarse whole brake (41,988 DOFs) reduced on a POD of
    its eigenvectors in 2300-3300 Hz at four values of mu (52 DOFs, measured), its error stated
    at mu = 0.25 against a full sparse solve (< 1e-6; measured 9.4e-8), then swept over mu: the
    onsets of the run's instabilities in the band (40/41 at 3138 Hz, 31/33 at 2436 Hz, on the
    whole-brake basis) to 1 % in mu (measured -0.44 % and +0.23 %) and 0.1 % in frequency."""
    from brakefe.analysis.quadratic_sweep import reduce_foreign, sweep_quadratic
    from brakefe.cli import main
    from brakefe.fom.foreign import load_foreign_model

    band = (2300.0, 3300.0)
    run = stability_analysis(reference_model(WHOLE_BRAKE, directory=cache).model, np.linspace(0.0, 0.5, 201))
    expected = sorted((i.mu_cr, i.frequency_hz) for i in run.instabilities if band[0] <= i.frequency_hz <= band[1])
    assert len(expected) == 2
    out = tmp_path / "whole"
    assert main(["assemble", "--set", "mesh.drum_size=0.03", "--set", "mesh.shoe_size=0.02", "--set",
                 "contact.n_theta=40", "--set", "contact.n_z=8", "--out", str(out)]) == 0
    model = load_foreign_model(out / "model.toml")
    red = reduce_foreign(model, "pod", band, "mu", (0.0, 0.5), snapshots=4, checks=[model.values(mu=0.25)])
    assert red.error < 1e-6 and red.basis.shape[1] < 100
    sweep = sweep_quadratic(red.model, "mu", np.linspace(0.0, 0.5, 26), band)
    onsets = sorted((c.value, c.frequency_hz) for c in sweep.crossings if c.kind == "onset")
    assert len(onsets) == len(expected)
    for (mu, f), (mu_run, f_run) in zip(onsets, expected):
        assert mu == pytest.approx(mu_run, rel=0.01)
        assert f == pytest.approx(f_run, rel=1e-3)

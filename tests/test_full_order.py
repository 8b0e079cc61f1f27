"""The full FE system of the brake, its coupled-mode projection, and residual-flexibility vectors
against it (very coarse meshes: 45k DOFs)."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg as sla
from conftest import (
    FULL_ORDER,
    FULL_ORDER_RESIDUAL,
    full_order_brake,
    full_order_component,
    full_order_coupled,
    whole_brake_mesh,
)

from brakefe.analysis.stability import stability_analysis, static_order
from brakefe.fe.elasticity import assemble
from brakefe.fe.load_patterns import interface_loads
from brakefe.fe.modal import component_materials
from brakefe.fom.system import full_order_eigenvalues
from brakefe.params import with_overrides
from brakefe.rom.coupled_modes import coupled_mode_model
from brakefe.rom.reductors.component_modes import reduce_components
from brakefe.rom.symmetry import half_turn_blocks

CASE, RESIDUAL = FULL_ORDER, FULL_ORDER_RESIDUAL
_system, _coupled, _component = full_order_brake, full_order_coupled, full_order_component


def _component_model(n, residual=False):
    case = RESIDUAL if residual else CASE
    return reduce_components(case, {"drum": _component("drum", n, residual), "shoe": _component("shoe", n, residual)}).model


def _static_hz(model):
    return np.sqrt(np.maximum(static_order(model)[0].real, 0.0)) / (2 * np.pi)


def test_coupled_mode_model_is_exact_at_mu_0_and_converges_to_the_direct_solution():
    omega2, psi, _ = _coupled()
    small, large = (coupled_mode_model(_system(), psi[:, :n]) for n in (40, 80))
    np.testing.assert_allclose(np.sort(sla.eigvalsh(large.stiffness(0.0))), omega2,
                               atol=1e-9 * omega2.max())
    res = stability_analysis(large, np.linspace(0, 0.5, 101))
    assert res.instabilities
    first = res.instabilities[0]
    mu = min(first.mu_cr + 0.1, 0.5)
    ref = full_order_eigenvalues(_system(), mu, first.frequency_hz, n=8)
    assert np.abs(ref.imag).max() > 1e-3 * np.abs(ref).max()  # the merged pair is among them
    errors = []
    for model in (small, large):
        s = sla.eigvals(model.stiffness(mu))
        near = np.array([s[np.argmin(np.abs(s - r))] for r in ref])
        errors.append(np.abs(near - ref).max() / np.abs(ref).max())
    # measured (the nearest eight eigenvalues, incl. the merged pair): 2.5e-2 with 40 coupled
    # modes (the pair near the top of that basis), 7e-5 with 80
    assert errors[1] < 3e-4
    assert errors[1] < 0.1 * errors[0]


@pytest.mark.slow
def test_component_models_are_upper_bounds_that_converge_slowly():
    """Rayleigh-Ritz: every component-mode model bounds the coupled frequencies from above; the
    free-interface modes converge slowly against the stiff lining (the paper's method at 50
    modes is several per cent off), residual-flexibility vectors help."""
    full = np.sqrt(np.maximum(_coupled()[0], 0.0)) / (2 * np.pi)
    band = slice(4, 40)
    errors = {}
    for n, residual in ((16, False), (32, False), (64, False), (16, True)):
        f = _static_hz(_component_model(n, residual))
        assert np.all(f[band] >= full[band] * (1 - 1e-9))  # the four zero modes excluded
        errors[n, residual] = np.abs(f[band] / full[band] - 1).max()
    assert errors[16, False] > errors[32, False] > errors[64, False]
    assert errors[64, False] > 0.01
    assert errors[16, True] < 0.6 * errors[16, False]


def test_residual_vectors_are_orthogonal_k_diagonal_and_keep_the_symmetry():
    for component in ("drum", "shoe"):
        modes = _component(component, 16, residual=True)
        assert modes.n_residual == (96 if component == "drum" else 48)
        basis = modes.augmented()
        k, m = assemble(modes.mesh, component_materials(CASE, component))
        phi = basis.shapes
        np.testing.assert_allclose(phi.T @ (m @ phi), np.eye(basis.n_modes), atol=1e-9)
        kk = phi.T @ (k @ phi)
        np.testing.assert_allclose(kk, np.diag(basis.omega2), atol=1e-8 * basis.omega2.max())
        assert modes.residual_omega2.min() >= modes.omega2[-1] * (1 - 1e-9)
    assert half_turn_blocks(_component_model(16, residual=True)) is not None


def test_residual_vectors_are_cached_apart_from_the_modes_and_checked(tmp_path):
    """The modes' key never depends on where the shoes sit; the residual vectors' key does, and
    vectors computed later for cached modes equal those of the combined solve."""
    from brakefe.fe.modal import component_residuals
    from brakefe.fe.store import load_residuals, modal_inputs, residual_inputs, save_residuals

    moved = with_overrides(RESIDUAL, ["placement.axial_offset=0.01"])
    assert residual_inputs(CASE, "drum") is None
    assert modal_inputs(RESIDUAL, "drum") == modal_inputs(moved, "drum") == modal_inputs(CASE, "drum")
    assert residual_inputs(RESIDUAL, "drum") != residual_inputs(moved, "drum")
    assert residual_inputs(RESIDUAL, "shoe") == residual_inputs(moved, "shoe")
    for name in ("drum", "shoe"):
        modes = _component(name, 16, residual=True)
        w, x, _ = component_residuals(modes, component_materials(RESIDUAL, name),
                                      interface_loads(RESIDUAL, name, modes.mesh),
                                      clamp="clamp" if name == "drum" else None)
        np.testing.assert_allclose(w, modes.residual_omega2, rtol=1e-9)
        np.testing.assert_allclose(x, modes.residual_shapes, atol=1e-9 * np.abs(x).max())
    inputs = residual_inputs(RESIDUAL, "shoe")
    path = save_residuals(w, x, inputs, 1.0, tmp_path / "shoe_residual.npz")
    back = load_residuals(path, inputs, x.shape[0])
    np.testing.assert_array_equal(back[1], x)
    with pytest.raises(ValueError, match="other inputs"):
        load_residuals(path, residual_inputs(with_overrides(RESIDUAL, ["modal.residual_z_order=2"]), "shoe"),
                       x.shape[0])
    with pytest.raises(ValueError, match="do not fit"):
        load_residuals(path, inputs, x.shape[0] + 3)
    with np.load(path) as data:
        arrays = {k: data[k] for k in data.files if k != "residual_shapes"}
    np.savez(tmp_path / "broken.npz", **arrays)
    with pytest.raises(ValueError, match="residual"):
        load_residuals(tmp_path / "broken.npz", inputs, x.shape[0])



def test_whole_brake_shoe_phases_are_the_half_turn_classes_of_its_modes():
    """Independent truth for the phases read off the radial contact fields: the whole FE brake is
    half-turn symmetric, so in each coupled mode shoe 2 moves exactly as +- shoe 1 (each in its
    own frame); the sign is the mode's class."""
    from brakefe.rom.coupled_modes import shoe_phases

    _, psi, _ = _coupled()
    system = _system()
    ns = 3 * whole_brake_mesh("shoe").n_nodes
    nd = system.n_dofs - 2 * ns
    s1, s2 = psi[nd:nd + ns], psi[nd + ns:]
    corr = np.sum(s1 * s2, axis=0) / (np.linalg.norm(s1, axis=0) * np.linalg.norm(s2, axis=0))
    exact = np.abs(corr) > 1 - 1e-6
    assert exact[4:].mean() > 0.9  # degenerate pairs may mix the classes
    phases = shoe_phases(system, psi)
    moving = exact & (phases != 0)
    assert moving.sum() > 0.8 * psi.shape[1]
    np.testing.assert_array_equal(phases[moving], np.sign(corr[moving]))

"""Component modes against independent truths: ring and beam theory, an exact 3-D wave solution
(with its P2 convergence rate), rigid-body modes, orthonormality and residuals."""

from __future__ import annotations

import functools

import numpy as np
import pytest
import scipy.sparse.linalg as spla
from conftest import CASES, COARSE, ROM_MODES, rom_modes
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from brakefe.fe.builders import build_box_mesh, build_ring_mesh
from brakefe.fe.elasticity import assemble, isotropic
from brakefe.fe.modal import component_materials, component_modes, rigid_body_modes

STEEL = dict(youngs_modulus=2.1e11, poisson_ratio=0.3, density=7800.0)


def _steel():
    return isotropic(**STEEL)


# ------------------------------------------------------------------ thin ring (DESIGN.md sec. 5)


@functools.lru_cache(maxsize=None)
def _ring_modes():
    radius, thickness, width = 0.1, 0.002, 0.004  # t/R = 0.02
    mesh = build_ring_mesh(radius - thickness / 2, radius + thickness / 2, width, 0.002)
    return component_modes(mesh, {"ring": _steel()}, 36), (radius, thickness, width)


def test_thin_ring_in_plane_bending_matches_closed_form():
    modes, (radius, t, b) = _ring_modes()
    e, rho = STEEL["youngs_modulus"], STEEL["density"]
    u = modes.shapes.reshape(-1, 3, modes.n_modes)
    axial_share = (u[:, 2] ** 2).sum(0) / (u ** 2).sum((0, 1))
    in_plane = modes.frequencies_hz[(axial_share < 1e-3) & (np.arange(modes.n_modes) >= 6)]
    inertia, area = b * t**3 / 12, b * t
    for n in range(2, 6):
        w2 = e * inertia / (rho * area * radius**4) * n**2 * (n**2 - 1) ** 2 / (n**2 + 1)
        exact = np.sqrt(w2) / (2 * np.pi)
        pair = np.sort(in_plane[np.argsort(np.abs(in_plane - exact))[:2]])
        # a cos/sin doublet, each within 0.2 % of the closed form (the README; measured
        # 0.010 % at n = 2 to 0.117 % at n = 5: thin-ring theory and mesh error both grow with n)
        assert pair == pytest.approx([exact, exact], rel=2e-3), n
        assert pair[1] / pair[0] - 1 < 1e-4


#: The rigid-body checks' bounds: the largest computed rigid-body frequency over the first elastic
#: one (brakefe.fe.modal refuses above RIGID_TOL = 1e-3: these are tighter, so they can fail) and
#: the sine of the largest angle between the computed and the exact rigid-body subspaces. Measured
#: on the ring: 5.8e-5 and 1.4e-9 (PARDISO; SuperLU 3.7e-5 and 8.6e-10); on the coarse shoe: 4.1e-6
#: and 6.8e-12 (SuperLU 2.9e-6, 4.4e-12); round-off, so the margin is for other CPUs and libraries.
RIGID_RATIO, RIGID_SINE = 3e-4, 1e-8


def test_free_ring_has_exactly_six_rigid_modes():
    modes, _ = _ring_modes()
    assert modes.n_rigid == 6
    assert np.all(modes.omega2[:6] == 0) and modes.omega2[6] > 0
    assert modes.diagnostics["rigid_frequency_ratio"] < RIGID_RATIO
    assert modes.diagnostics["rigid_subspace_sine"] < RIGID_SINE


# ------------------------------------------------------------------ cantilever (Timoshenko)


def _timoshenko_cantilever(length, e, nu, rho, width, height, n_freq=1):
    """First bending frequencies [Hz] of a clamped-free Timoshenko beam (bending across
    ``height``) by shooting on the ODEs; shear coefficient of Cowper for a rectangle."""
    g = e / (2 * (1 + nu))
    kappa = 10 * (1 + nu) / (12 + 11 * nu)
    area, inertia = width * height, width * height**3 / 12

    def end_matrix(omega):
        def rhs(_, y):
            w, psi, dw, dpsi = y
            ddw = dpsi - rho * area * omega**2 * w / (kappa * g * area)
            ddpsi = (-kappa * g * area * (dw - psi) - rho * inertia * omega**2 * psi) / (e * inertia)
            return [dw, dpsi, ddw, ddpsi]

        cols = []
        for y0 in ([0, 0, 1, 0], [0, 0, 0, 1]):
            y = solve_ivp(rhs, (0, length), y0, rtol=1e-11, atol=1e-14).y[:, -1]
            cols.append([y[3], y[2] - y[1]])  # free end: moment ~ psi' = 0, shear ~ w' - psi = 0
        return np.linalg.det(np.array(cols).T)

    beta = np.array([1.8751040687, 4.6940911330])[:n_freq] / length
    out = []
    for b in beta:
        w_eb = b**2 * np.sqrt(e * inertia / (rho * area))
        grid = np.linspace(0.8 * w_eb, 1.01 * w_eb, 30)
        vals = [end_matrix(w) for w in grid]
        i = next(i for i in range(len(grid) - 1) if vals[i] * vals[i + 1] < 0)
        out.append(brentq(end_matrix, grid[i], grid[i + 1], xtol=1e-10) / (2 * np.pi))
    return np.array(out)


def test_cantilever_bending_matches_timoshenko_beam():
    length, width, height = 0.2, 0.02, 0.01
    mesh = build_box_mesh((length, width, height), 0.004)
    modes = component_modes(mesh, {"box": _steel()}, 6, clamp="x0")
    u = modes.shapes.reshape(-1, 3, modes.n_modes)
    share = (u**2).sum(0) / (u**2).sum((0, 1))  # (3, n_modes) energy share per direction
    e, nu, rho = STEEL["youngs_modulus"], STEEL["poisson_ratio"], STEEL["density"]
    for direction, (b, h) in ((2, (width, height)), (1, (height, width))):
        found = modes.frequencies_hz[share[direction] > 0.9]
        exact = _timoshenko_cantilever(length, e, nu, rho, b, h)
        assert found[0] == pytest.approx(exact[0], rel=1e-2), direction


# ------------------------------------------------------------------ exact 3-D mode, P2 rate


def _roller_box_error(size):
    """Relative error of the lowest P-wave eigenvalue of a box on rollers (u.n = 0 on all faces):
    u = (sin(pi x / a), 0, 0) exactly, omega^2 = (lambda + 2 mu) / rho (pi / a)^2."""
    a, b, c = 0.1, 0.05, 0.04
    mesh = build_box_mesh((a, b, c), size)
    k, m = assemble(mesh, {"box": _steel()})
    fixed = []
    for axis, name in enumerate("xyz"):
        for end in "01":
            nodes = np.unique(mesh.surfaces[f"{name}{end}"])
            fixed.append(3 * nodes + axis)
    free = np.setdiff1d(np.arange(k.shape[0]), np.concatenate(fixed))
    e, nu, rho = STEEL["youngs_modulus"], STEEL["poisson_ratio"], STEEL["density"]
    lam, mu = e * nu / ((1 + nu) * (1 - 2 * nu)), e / (2 * (1 + nu))
    exact = (lam + 2 * mu) / rho * (np.pi / a) ** 2
    kf, mf = k[free][:, free].tocsc(), m[free][:, free].tocsc()
    vals = spla.eigsh(kf, k=1, M=mf, sigma=0.999 * exact, which="LM")[0]
    return abs(vals[0] - exact) / exact, mesh.n_nodes


def test_p2_eigenvalue_convergence_rate_is_close_to_four():
    # unstructured meshes: measure h by the node count, h ~ n_nodes^(-1/3)
    # four levels over a factor 2.9 in h (measured rate 4.03; with 0.005 added 4.27, +34 s)
    errors, nodes = np.array([_roller_box_error(h) for h in (0.02, 0.014, 0.01, 0.007)]).T
    rate = -3 * np.polyfit(np.log(nodes), np.log(errors), 1)[0]
    assert np.all(np.diff(errors) < 0)
    assert 3.5 < rate < 4.5, (rate, errors)


# ------------------------------------------------------------------ components: invariants


@functools.lru_cache(maxsize=None)
def _coarse_modes(component):
    """The session's coarse modes (conftest.rom_modes: component_modes on the coarse mesh, stored
    once in the shared cache) and the component's K and M."""
    modes = rom_modes(component, ROM_MODES)
    k, m = assemble(modes.mesh, component_materials(COARSE, component))
    return modes, k, m


@pytest.mark.parametrize("component", ["drum", "shoe"])
def test_mass_orthonormal_stiffness_diagonal_small_residual(component):
    modes, k, m = _coarse_modes(component)
    phi = modes.shapes
    np.testing.assert_allclose(phi.T @ (m @ phi), np.eye(modes.n_modes), atol=1e-8)
    scale = modes.omega2.max()
    np.testing.assert_allclose((phi.T @ (k @ phi)) / scale, np.diag(modes.omega2) / scale, atol=1e-8)
    free = modes.mesh.free_dofs("clamp" if component == "drum" else None)
    for j in range(modes.n_rigid, modes.n_modes):
        kphi = (k @ phi[:, j])[free]
        res = kphi - modes.omega2[j] * (m @ phi[:, j])[free]
        assert np.linalg.norm(res) / np.linalg.norm(kphi) < 1e-8, j


def test_drum_is_clamped_at_the_bolt_holes():
    modes, _, _ = _coarse_modes("drum")
    assert modes.n_rigid == 0 and modes.omega2[0] > 0
    clamped = modes.shapes.reshape(-1, 3, modes.n_modes)[modes.fixed_nodes]
    assert np.all(clamped == 0)
    # doublets of the (nearly) axisymmetric drum: cos/sin pairs within 1 %
    f = modes.frequencies_hz
    assert f[1] / f[0] - 1 < 1e-2


def test_free_shoe_rigid_modes_span_translations_and_rotations():
    modes, k, m = _coarse_modes("shoe")
    assert modes.n_rigid == 6
    assert modes.diagnostics["rigid_frequency_ratio"] < RIGID_RATIO
    assert modes.diagnostics["rigid_subspace_sine"] < RIGID_SINE
    nodes = modes.mesh.nodes
    rigid = modes.shapes[:, :6]
    # translations and rotations about any point lie in the span of the six rigid modes
    probes = []
    for i in range(3):
        t = np.zeros_like(nodes)
        t[:, i] = 1
        probes.append(t.ravel())
        probes.append(np.cross(np.eye(3)[i], nodes - [0.1, 0.02, -0.01]).ravel())
    for v in probes:
        coeff = rigid.T @ (m @ v)
        assert np.linalg.norm(v - rigid @ coeff) < 1e-10 * np.linalg.norm(v)
    np.testing.assert_allclose(np.abs(k @ rigid).max() / np.abs(k).max(), 0, atol=1e-12)


def test_shoe_mass_equals_steel_plus_lining():
    from brakefe.fe.components import component as describe

    modes, _, _ = _coarse_modes("shoe")
    case = CASES["nominal"]
    vol = describe("shoe").volumes(case)
    expected = vol["steel"] * case.shoe_material.density + vol["lining"] * case.lining_material.density
    assert modes.mass == pytest.approx(expected, rel=1e-3)


def test_rigid_body_modes_are_m_orthonormal():
    modes, _, m = _coarse_modes("shoe")
    r = rigid_body_modes(modes.mesh.nodes, m)
    np.testing.assert_allclose(r.T @ (m @ r), np.eye(6), atol=1e-12)


def test_observed_rate_recovers_a_known_order():
    from brakefe.fe.modal_convergence import observed_rate

    h = [0.02, 0.013, 0.009]
    assert observed_rate(h, [100 * (1 + 3 * x**4) for x in h]) == pytest.approx(4.0, rel=1e-8)
    assert np.isnan(observed_rate(h, [1.0, 2.0, 1.5]))  # not monotone

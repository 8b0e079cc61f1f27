"""The reduced model: contact grid, interpolation, invariants of A, B, C, and the full-order
cross-check (same springs assembled between FE nodes)."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import ROM_CASE, coarse_mesh, rom_model, rom_modes, rom_reduction

from brakefe.analysis.stability import stability_analysis, static_order
from brakefe.fe.modal import component_materials
from brakefe.fom.brake import brake_assembly
from brakefe.fom.contact import (
    ContactError,
    contact_grid,
    cylindrical_rows,
    surface_interpolation,
)
from brakefe.rom.reductors.component_modes import reduce_components

CASE = ROM_CASE
_modes, _model, _reduction = rom_modes, rom_model, rom_reduction


def test_contact_grid_geometry():
    g = contact_grid(brake_assembly(CASE))
    assert g.n_elements == 2 * 48 * 8
    total = np.radians(CASE.lining.arc_deg) * CASE.drum.inner_radius * CASE.lining.width
    assert g.area.sum() == pytest.approx(2 * total, rel=1e-12)
    k_total = CASE.lining_material.youngs_modulus_r * total / CASE.lining.thickness
    assert g.stiffness.sum() == pytest.approx(2 * k_total, rel=1e-12)
    np.testing.assert_allclose(np.einsum("ij,ij->i", g.normal, g.slip), 0, atol=1e-15)
    # shoe 2 is shoe 1 turned by 180 degrees
    c = g.points
    np.testing.assert_allclose(c[g.interface == 1][:, :2], -c[g.interface == 0][:, :2], atol=1e-12)


@pytest.mark.parametrize("component", ["drum", "shoe"])
def test_interpolation_reproduces_rigid_motions(component):
    mesh = coarse_mesh(component)
    g = contact_grid(brake_assembly(CASE))
    pts = g.points if component == "drum" else g.local_points
    t = surface_interpolation(mesh, "friction_surface", pts)
    for axis in range(3):
        move = np.zeros(3)
        move[axis] = 1.0
        translation = np.tile(move, mesh.n_nodes)
        np.testing.assert_allclose(t @ translation, np.tile(move, len(pts)), atol=1e-12)
        rotation = np.cross(move, mesh.nodes).ravel()
        exact = np.cross(move, pts).ravel()
        assert np.abs(t @ rotation - exact).max() < 1e-6 * np.abs(exact).max()
    theta = np.arctan2(pts[:, 1], pts[:, 0])
    radial, tangential, axial = cylindrical_rows(t, theta)
    spin = np.cross([0, 0, 1.0], mesh.nodes).ravel()  # rotation about the drum axis
    assert np.abs(radial @ spin).max() < 1e-6 * CASE.drum.inner_radius
    np.testing.assert_allclose(tangential @ spin, CASE.drum.inner_radius, rtol=1e-6)


def test_points_off_the_surface_fail_loudly():
    mesh = coarse_mesh("shoe")
    with pytest.raises(ContactError, match="not on surface 'friction_surface'"):
        surface_interpolation(mesh, "friction_surface", np.array([[0.16, 0.0, 0.2]]))


def test_a_c_symmetric_psd_b_zero_sum_and_static_spectrum_real():
    model = _model()
    for m in (model.A, model.C):
        np.testing.assert_allclose(m, m.T, atol=1e-12 * np.abs(m).max() + 1e-300)
        assert np.linalg.eigvalsh(m).min() > -1e-9 * max(np.abs(m).max(), 1.0)
    b = model.B
    assert np.abs(b - b.T).max() > 1e-3 * np.abs(b).max()
    # Eq. 3: equal radial motion of drum and shoe at a centroid (zero gap) gives no force:
    # B annihilates every coordinate vector with zero radial gaps (here: the shoes' free rigid
    # motions), and a one-element model with R_d = R_s has A = B = 0.
    from scipy.linalg import null_space

    from brakefe.fom.coupling import Gaps, lining_matrices
    from brakefe.fom.spring_rows import brake_operators

    grid = contact_grid(brake_assembly(CASE))
    drum, shoe = _modes("drum", 20), _modes("shoe", 20)
    gaps = brake_operators(CASE, {"drum": drum.mesh, "shoe": shoe.mesh}, grid).project(
        {"drum": drum.shapes, "shoe": shoe.shapes})[0]
    null = null_space(gaps.radial, rcond=1e-10)
    assert null.shape[1] == 4
    assert np.abs(b @ null).max() < 1e-10 * np.abs(b).max()
    phi_d = np.array([[0.7, -0.2, 0.1]])  # drum radial modal row; the shoe's is identical
    one = Gaps(phi_d - phi_d, np.array([[0.3, 0.5, -0.4]]), np.array([2e6]))
    a1, b1 = lining_matrices(one)
    assert np.all(a1 == 0) and np.all(b1 == 0)
    # the element matrices of Eq. 3 themselves: B_n rows for (R_d, R_s) sum to zero
    k = 2e6
    bn = np.array([[0, 0, 0, 0], [-k, 0, k, 0], [0, 0, 0, 0], [k, 0, -k, 0]])
    gap = Gaps(np.array([[1.0, 0, -1.0, 0]]), np.array([[0, 1.0, 0, -1.0]]), np.array([k]))
    np.testing.assert_allclose(lining_matrices(gap)[1], bn)
    np.testing.assert_allclose(bn[:, [0, 2]].sum(axis=1), 0)
    s0, _ = static_order(model)
    assert np.abs(s0.imag).max() == 0 and s0.real.min() > -1e-6 * s0.real.max()


def test_zero_modes_are_the_shoes_free_rigid_motions_and_backing_plate_removes_them():
    model = _model()
    res = stability_analysis(model, np.array([0.0, 0.1]))
    assert res.zero_modes == (1, 2, 3, 4)
    _, v = static_order(model)
    nd, ns = 20, 20
    for j in range(4):
        vec = v[:, j].real
        assert np.linalg.norm(vec[:nd]) < 1e-6  # the drum does not take part
    # each zero mode is a combination of the shoes' rigid modes (first six of each shoe)
    rigid = np.zeros(model.n, dtype=bool)
    rigid[nd:nd + 6] = rigid[nd + ns:nd + ns + 6] = True
    assert np.linalg.norm(v[~rigid, :4]) < 1e-6
    held = _model(overrides=("supports.backing_plate_stiffness_z=1e6",
                             "supports.backing_plate_stiffness_theta=1e6"))
    s0, _ = static_order(held)
    assert s0.real.min() > (2 * np.pi * 10) ** 2
    assert stability_analysis(held, np.array([0.0])).zero_modes == ()


def test_hydraulic_springs_raise_static_frequencies():
    soft = static_order(_model())[0].real
    stiff = static_order(_model(overrides=("supports.hydraulic_stiffness=6.5e6",)))[0].real
    assert np.all(stiff >= soft - 1e-6 * soft.max())
    assert (stiff > soft * (1 + 1e-4)).sum() >= 2


def test_reverse_rotation_is_mu_to_minus_mu():
    ccw = _model()
    cw = _model(overrides=("placement.rotation=cw",))
    np.testing.assert_allclose(cw.stiffness(0.3), ccw.stiffness(-0.3), atol=1e-9)


def test_non_uniform_lining_is_data():
    import dataclasses

    model = _model()
    grid = contact_grid(brake_assembly(CASE))
    doubled = reduce_components(CASE, {"drum": _modes("drum", 20), "shoe": _modes("shoe", 20)},
                                dataclasses.replace(grid, modulus=2 * grid.modulus)).model
    np.testing.assert_allclose(doubled.stiffness(0.2), model.stiffness(0.2, k=2.0), rtol=1e-12,
                               atol=1e-9 * np.abs(model.a1).max())
    slots = grid.modulus.copy()
    slots[np.abs(grid.local_theta) < np.radians(5)] = 0.0  # a central segmentation slot
    slotted = reduce_components(CASE, {"drum": _modes("drum", 20), "shoe": _modes("shoe", 20)},
                                dataclasses.replace(grid, modulus=slots)).model
    assert np.trace(slotted.a1) < np.trace(model.a1)


def test_reconstruct_maps_coordinates_to_placed_fe_fields():
    reduction = _reduction()
    model, rec = reduction.model, reduction.reconstruction
    nd, ns = 20, 20
    r = np.zeros(model.n, dtype=complex)
    r[3] = 1.0  # drum mode 4
    r[nd + ns + 8] = 2.0j  # shoe 2, mode 9
    fields = rec.fields(r)
    assert set(fields) == {"drum", "shoe1", "shoe2"}
    np.testing.assert_allclose(fields["drum"][1], _modes("drum", 20).displacement(3))
    np.testing.assert_allclose(fields["shoe1"][1], 0)
    nodes2, u2 = fields["shoe2"]
    local = _modes("shoe", 20).displacement(8)
    np.testing.assert_allclose(u2[:, :2], -2j * local[:, :2], atol=1e-15)  # turned by 180 deg
    np.testing.assert_allclose(u2[:, 2], 2j * local[:, 2], atol=1e-15)
    np.testing.assert_allclose(nodes2[:, :2], -coarse_mesh("shoe").nodes[:, :2], atol=1e-15)
    assert nodes2[:, 2].mean() == pytest.approx(CASE.drum.ring_width / 2, abs=0.01)


def test_static_modes_fall_into_exact_shoe_phase_classes():
    """Half-turn symmetric drum mesh + identical shoes: every statically coupled mode in which the
    shoes move is exactly in phase or in anti-phase (paper, Fig. 8)."""
    reduction = _reduction()
    _, v = static_order(reduction.model)
    phase, corr = reduction.phases(v[:, 4:])  # skip the four zero modes
    moving = np.abs(corr) > 0
    assert moving.sum() > 40
    np.testing.assert_allclose(np.abs(corr[moving]), 1.0, atol=1e-6)
    assert {1, -1} <= set(phase.tolist())


def test_support_springs_see_relative_motion_only():
    """Invariants of C: turning the whole brake rigidly about the drum axis (both shoes spinning
    together) stretches no hydraulic cylinder, spinning the shoes against each other does, and
    the backing-plate theta springs resist any spin; an axial shift loads only the z springs."""
    model = _model(overrides=("supports.hydraulic_stiffness=1e6",
                              "supports.backing_plate_stiffness_theta=1e5"))
    shoe = _modes("shoe", 20)
    nodes = shoe.mesh.nodes
    from brakefe.fe.elasticity import assemble

    _, m = assemble(shoe.mesh, component_materials(CASE, "shoe"))
    spin = np.cross([0, 0, 1.0], nodes).ravel()
    c_spin = shoe.shapes[:, :6].T @ (m @ spin)  # spin in the shoe's rigid modes (exact span)
    nd, ns = 20, 20
    together, against = np.zeros(model.n), np.zeros(model.n)
    together[nd:nd + 6] = together[nd + ns:nd + ns + 6] = c_spin
    against[nd:nd + 6], against[nd + ns:nd + ns + 6] = c_spin, -c_spin
    c1 = model.c1
    c0 = sum(model.values[p] * model.operator.term(t).matrix
             for t, p in (("backing_z", "k_bz"), ("backing_theta", "k_bt")))
    scale = against @ c1 @ against
    assert scale > 0
    assert abs(together @ c1 @ together) < 1e-10 * scale
    # backing-plate theta springs: 3 pads per shoe, k each; a pad's theta motion under a unit spin
    # is the mean of r cos(theta_node - theta_pad) over its nodes (r = rib inner radius)
    from brakefe.fe.node_sets import shoe_node_sets

    arms = []
    for pad in (ids for name, ids in shoe_node_sets(CASE, shoe.mesh).items() if name.startswith("backing_pad_")):
        t = np.arctan2(nodes[pad, 1], nodes[pad, 0])
        t_pad = np.arctan2(nodes[pad, 1].mean(), nodes[pad, 0].mean())
        arms.append(np.mean(CASE.shoe.rib_inner_radius * np.cos(t - t_pad)))
    expected = 2 * 1e5 * np.sum(np.square(arms))
    assert together @ c0 @ together == pytest.approx(expected, rel=1e-6)
    lift = np.zeros(3 * shoe.mesh.n_nodes)
    lift[2::3] = 1.0
    c_lift = shoe.shapes[:, :6].T @ (m @ lift)
    axial = np.zeros(model.n)
    axial[nd:nd + 6] = axial[nd + ns:nd + ns + 6] = c_lift
    assert abs(axial @ c0 @ axial) < 1e-10 * expected  # z springs are zero in this case

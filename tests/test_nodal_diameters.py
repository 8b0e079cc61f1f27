"""Nodal diameters of rotor mode shapes: pure orders recovered on an unstructured mesh, the thin
ring's n = 2 mode, and the coarse drum's doublets (each pair one order)."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import coarse_mesh, rom_modes

from brakefe.fe.elasticity import isotropic
from brakefe.fe.hexahedra import ring_mesh
from brakefe.fe.modal import component_modes
from brakefe.fe.nodal_diameters import harmonic_shares, nodal_diameters


@pytest.mark.parametrize("k", range(9))
def test_a_pure_order_on_the_unstructured_drum_mesh_is_found(k):
    """u = f(r, z) cos(k theta + phase) in every cylindrical component, f changing sign across
    the section, on the coarse drum's nodes: order k holds > 85 % (the rest is the leak of
    unequally spaced nodes: measured 8-12 %), and a complex (travelling) field too."""
    x = coarse_mesh("drum").nodes
    theta, r = np.arctan2(x[:, 1], x[:, 0]), np.hypot(x[:, 0], x[:, 1])
    f = np.sin(30 * r) * (1 + 10 * x[:, 2])
    for wave in (np.cos(k * theta + 0.3), np.exp(1j * k * theta)):
        u_r, u_t, u_z = f * wave, 0.5 * f * wave, 0.3 * f * wave
        u = np.column_stack([u_r * np.cos(theta) - u_t * np.sin(theta), u_r * np.sin(theta) + u_t * np.cos(theta), u_z])
        order, share = nodal_diameters(x, u)
        assert order == k and share > 0.85, (order, share)
    assert harmonic_shares(x, u).sum() == pytest.approx(1.0, rel=1e-12)


def test_the_thin_rings_bending_mode_has_two_nodal_diameters():
    mesh = ring_mesh("hexahedron27", 0.098, 0.102, 0.01, 48, 1, 1)
    modes = component_modes(mesh, {"ring": isotropic(2.1e11, 0.3, 7800.0)}, 8)
    orders = [nodal_diameters(mesh.nodes, modes.displacement(i)) for i in (6, 7)]
    assert all(k == 2 and share > 0.99 for k, share in orders), orders


def test_the_drums_doublets_are_pairs_of_one_order():
    """The coarse clamped drum's first 20 modes: each of the first ten orders' doublets (modes
    within 0.5 % of each other) share their order, > 90 % of the motion in it; the six bolt holes
    split the doublets of 3 nodal diameters most among the first (the pattern's C6 symmetry
    splits order k where 2k / 6 is an integer; measured 0.23 %, the others 0.01-0.14 %, the
    half-turn-symmetric mesh's error)."""
    drum = coarse_mesh("drum")
    modes = rom_modes("drum", 20)  # the suite's shared coarse drum modes
    f = modes.frequencies_hz
    found = [nodal_diameters(drum.nodes, modes.displacement(i)) for i in range(modes.n_modes)]
    pairs = [(i, i + 1) for i in range(len(f) - 1) if f[i + 1] / f[i] - 1 < 5e-3 and found[i][0] > 0]
    assert len(pairs) >= 7
    for i, j in pairs:
        assert found[i][0] == found[j][0] and min(found[i][1], found[j][1]) > 0.9, (i, found[i], found[j])
    split = {found[i][0]: f[j] / f[i] - 1 for i, j in pairs if f[i] < 2000}
    assert max(split, key=split.get) == 3, split

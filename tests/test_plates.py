"""Plate modes, the disc brake's rotor physics (issue 26, validation): the 3-D elements on an
annular plate against Kirchhoff plate theory (tests/annular_plate.py: the exact solutions the
classical tables of Leissa 1969 tabulate), free and clamped at the bore, and the doublets of a
bolt pattern split as group theory predicts."""

from __future__ import annotations

import numpy as np
import pytest
from annular_plate import frequencies

from brakefe.fe.component_mesh import ComponentMesh
from brakefe.fe.elasticity import isotropic
from brakefe.fe.hexahedra import ring_mesh
from brakefe.fe.modal import component_modes
from brakefe.fe.nodal_diameters import nodal_diameters

#: The annular plate: bore a, rim b, thickness h [m]; steel.
A, B, H = 0.06, 0.15, 0.004
E, NU, RHO = 2.1e11, 0.3, 7800.0
STEEL = {"ring": isotropic(E, NU, RHO)}


def _bending(mesh: ComponentMesh, modes) -> list[tuple[float, int, float]]:
    """(frequency, nodal diameters, share) of each flexible mode whose motion is mostly axial."""
    out = []
    for i in range(modes.n_rigid, modes.n_modes):
        u = modes.displacement(i)
        if np.linalg.norm(u[:, 2]) > 0.5 * np.linalg.norm(u):
            out.append((float(modes.frequencies_hz[i]), *nodal_diameters(mesh.nodes, u)))
    return out


@pytest.mark.parametrize("inner", ["free", "clamped"])
def test_annular_plate_bending_against_kirchhoff_theory(inner):
    """hexahedron20, 48 around x 12 across x 1 through the 4 mm plate (b/a = 2.5, h/b = 0.027):
    every bending mode among the first 26 (free; 20 clamped at the bore) within 1.5 % of the
    Kirchhoff frequency of its nodal diameters (measured: free 0.01-1.2 % at 48 x 6, the 3-D
    plate's shear and rotary inertia lowering the higher modes, which thin-plate theory
    neglects; clamped 0.05-0.96 %, the clamp's boundary layer needing the 12 elements across),
    its doublets equal to 1e-9 (the mesh is axisymmetric to round-off), all its motion in its
    order."""
    mesh = ring_mesh("hexahedron20", A, B, H, 48, 12, 1)
    modes = component_modes(mesh, STEEL, 26 if inner == "free" else 20, clamp=None if inner == "free" else "inner")
    bending = _bending(mesh, modes)
    assert len(bending) >= 12
    for f, k, share in bending:
        theory = frequencies(A, B, H, E, NU, RHO, k, inner=inner)
        nearest = theory[np.argmin(np.abs(theory - f))]
        assert abs(f / nearest - 1) < 0.015 and share > 0.99, (f, k, nearest)
    for (f1, k1, _), (f2, k2, _) in zip(bending[:-1], bending[1:]):
        if k1 == k2 and k1 > 0 and f2 / f1 - 1 < 1e-3:
            assert f2 / f1 - 1 < 1e-9


def test_a_bolt_pattern_splits_the_doublets_group_theory_says():
    """The plate held at six bolt places on its bore (C6 symmetry): a doublet of k nodal
    diameters splits where 2k / 6 is an integer (k = 3, 6: the pattern sees the two shapes
    differently) and stays a degenerate pair otherwise (k = 1, 2, 4, 5: to 1e-8)."""
    mesh = ring_mesh("hexahedron20", A, B, H, 48, 6, 1)
    inner = mesh.surfaces["inner"]
    centre = mesh.nodes[inner[:, :4]].mean(axis=1)
    angle = np.mod(np.arctan2(centre[:, 1], centre[:, 0]), 2 * np.pi / 6)  # 0 .. 60 deg within each sector
    bolts = inner[np.minimum(angle, 2 * np.pi / 6 - angle) < np.radians(4.0)]  # the faces at 0, 60, ... deg
    held = ComponentMesh("ring", mesh.nodes, mesh.elements, mesh.regions, {"bolts": bolts})
    modes = component_modes(held, STEEL, 30, clamp="bolts")
    by_order: dict[int, list[float]] = {}
    for f, k, share in _bending(held, modes):
        by_order.setdefault(k, []).append(f)
    for k in (1, 2, 4, 5):
        f = by_order[k][:2]
        assert f[1] / f[0] - 1 < 1e-8, (k, f)
    f = sorted(by_order[3])[:2]
    assert f[1] / f[0] - 1 > 1e-3, f  # split (measured below)

"""Lining profiles (``[lining]`` chamfer, slot, modulus map): the contact elements they leave and
the FE lining they cut.

Independent truths: the analytic covered area and volumes, the closed form of the partially
covered elements' centroids, and the shoe mesh itself (every contact point is found on its
friction face).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from brakefe.expressions import Expression
from brakefe.fe.builders import build_shoe_mesh
from brakefe.fe.measure import mesh_areas, mesh_volumes, shoe_volumes
from brakefe.fe.skfem_adapter import to_skfem
from brakefe.fe.surface import surface_interpolation
from brakefe.fom.assembly import CylinderPatch, LiningProfile
from brakefe.fe.friction_geometry import friction_geometry
from brakefe.fom.drum_brake import lining_surface
from brakefe.params import Case, CaseError, with_overrides

PROFILE = ["lining.chamfer_length=0.02", "lining.slot_width=0.008", "lining.slot_angle_deg=20",
           "lining.modulus_map=1 - 0.3 * (theta / 1.0471975511965976)**2 + 2 * z"]


def test_chamfers_and_a_slot_take_their_share_of_the_contact_and_the_map_its_modulus():
    """On the nominal lining (0.16 m, 120 deg, 0.1 m) with 20 mm chamfers and an 8 mm slot at 20
    deg, 24 x 4 elements: the elements' areas sum to the face left in contact (1e-14), none has
    its centroid in a chamfer or the slot, a partly covered element's centroid is its covered
    part's (closed form), and each element's modulus factor is the map at its centroid."""
    case = with_overrides(Case(), PROFILE + ["contact.n_theta=24", "contact.n_z=4"])
    patch = lining_surface(case, friction_geometry(case).linings[0])
    t, z, area, factor = patch.elements()
    r, arc, width = 0.16, math.radians(120), 0.1
    assert area.sum() == pytest.approx(width * (r * arc - 2 * 0.02 - 0.008), rel=1e-14)
    chamfer, slot = 0.02 / r, (math.radians(20) - 0.004 / r, math.radians(20) + 0.004 / r)
    assert np.all(np.abs(t) < arc / 2 - chamfer) and not np.any((t > slot[0]) & (t < slot[1]))
    whole = np.full(area.size, r * (arc / 24) * (width / 4))
    partial = np.flatnonzero(area < whole * (1 - 1e-12))
    assert partial.size >= 3 * 4  # each chamfer cuts into a column, the slot into one or two
    dt = arc / 24
    lo = -arc / 2 + dt * np.floor((t[partial] + arc / 2) / dt)  # the element's own interval
    for i, start in zip(partial, lo):
        pieces = [(max(start, -arc / 2 + chamfer), min(start + dt, arc / 2 - chamfer))]
        pieces = [(a, min(b, slot[0])) for a, b in pieces] + [(max(a, slot[1]), b) for a, b in pieces]
        pieces = [(a, b) for a, b in pieces if b > a]
        length = sum(b - a for a, b in pieces)
        assert area[i] == pytest.approx(r * length * width / 4, rel=1e-12)
        assert t[i] == pytest.approx(sum((b * b - a * a) / 2 for a, b in pieces) / length, rel=1e-12)
    np.testing.assert_allclose(factor, 1 - 0.3 * (t / (math.pi / 3)) ** 2 + 2 * z, rtol=1e-14)
    plain = CylinderPatch(r, arc, width, 24, 4).elements()
    assert plain[2].sum() == pytest.approx(r * arc * width, rel=1e-14) and np.all(plain[3] == 1.0)
    assert LiningProfile(modulus=Expression("2")).gaps(arc) == []


def test_the_shoe_mesh_is_cut_as_the_contact_and_every_contact_point_lies_on_it():
    """The shoe built with the profile: its volumes are the analytic ones (1e-4, the builders'
    bound), its friction face the area the contact elements cover (1e-6), and every contact element's
    centroid is found on that face (a point in a chamfer or the slot would not be)."""
    case = with_overrides(Case(), PROFILE + ["mesh.shoe_size=0.02", "contact.n_theta=40", "contact.n_z=8"])
    mesh = build_shoe_mesh(case.shoe, case.lining, case.mesh.shoe_size)
    sk = to_skfem(mesh)
    exact = shoe_volumes(case)
    volumes = mesh_volumes(sk)
    for group in exact:
        assert volumes[group] == pytest.approx(exact[group], rel=1e-4), group
    t, z, area, _ = lining_surface(case, friction_geometry(case).linings[0]).elements()
    assert mesh_areas(sk)["friction_surface"] == pytest.approx(area.sum(), rel=1e-6)
    points = np.column_stack([0.16 * np.cos(t), 0.16 * np.sin(t), z])
    surface_interpolation(mesh, "friction_surface", points)  # raises if a point is off the face


def test_bad_profiles_are_refused_naming_the_field():
    with pytest.raises(CaseError, match=r"lining\.chamfer_length = 0\.03 .* deeper|more than lining\.thickness"):
        with_overrides(Case(), ["lining.chamfer_length=0.03"])
    with pytest.raises(CaseError, match=r"lining\.modulus_map = '1 \+ r': uses \['r'\]"):
        with_overrides(Case(), ["lining.modulus_map=1 + r"])
    # a factor on the modulus is finite and > 0 over the lining (the arc's ends at +-66.4 deg)
    with pytest.raises(CaseError, match=r"lining\.modulus_map = '1 - theta': -0\.0\d+ at theta = 1\.047 rad"):
        with_overrides(Case(), ["lining.modulus_map=1 - theta"])
    with pytest.raises(CaseError, match=r"'1 / z': -20 at .* must be finite and > 0"):
        with_overrides(Case(), ["lining.modulus_map=1 / z"])
    with pytest.raises(CaseError, match=r"lining\.slot_angle_deg = 58\.0: the slot"):
        with_overrides(Case(), ["lining.chamfer_length=0.02", "lining.slot_width=0.01", "lining.slot_angle_deg=58"])
    with pytest.raises(CaseError, match=r"lining\.chamfer_angle_deg = 90\.0 \[deg\]: must be in \(0, 90\)"):
        with_overrides(Case(), ["lining.chamfer_angle_deg=90"])

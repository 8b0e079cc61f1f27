"""The brake as data (brakefe.fom.assembly): the paper's drum brake as an assembly, its checks,
and the springs of any assembly against the invariants of rigid motion and of part order."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from conftest import WHOLE_BRAKE, whole_brake_mesh

from brakefe.fe.components import component
from brakefe.fom.assembly import Assembly, Part, Spring, SpringEnd, Support, rotation_z
from brakefe.fom.brake import brake_assembly
from brakefe.fom.contact import contact_grid
from brakefe.fom.spring_rows import coupling_operators
from brakefe.params import with_overrides

CASE = WHOLE_BRAKE


def _meshes():
    return {c: whole_brake_mesh(c) for c in ("drum", "shoe")}


def _operators(assembly: Assembly):
    meshes = _meshes()
    sets = {c: component(c).node_sets(CASE, m) for c, m in meshes.items()}
    return coupling_operators(assembly, contact_grid(assembly), meshes, sets)


def test_the_drum_brake_is_an_assembly_of_its_case():
    a = brake_assembly(CASE)
    assert [(p.name, p.component) for p in a.parts] == [("drum", "drum"), ("shoe1", "shoe"), ("shoe2", "shoe")]
    assert [p.angle for p in a.parts[1:]] == pytest.approx(np.radians(CASE.placement.shoe_angles_deg), abs=0)
    assert {p.offset for p in a.parts[1:]} == {CASE.drum.ring_width / 2 + CASE.placement.axial_offset}
    assert [(i.rotor, i.stator) for i in a.interfaces] == [("drum", "shoe1"), ("drum", "shoe2")]
    assert [s.term for s in a.supports] == ["hydraulic", "backing_z", "backing_theta"]
    assert [len(s.springs) for s in a.supports] == [2, 6, 6]
    assert a.summary() == "drum, 2 x shoe" and a.rotation == CASE.placement.rotation
    # the rotation by pi: the drum onto itself, the shoes swapped; none for shoes not opposite
    assert a.half_turn() == (0, 2, 1)
    skew = brake_assembly(with_overrides(CASE, ["placement.shoe_angles_deg=[10.0, 170.0]"]))
    assert skew.half_turn() == (0, 1, 2)  # each its own image: the FE check then refuses the shoes


@pytest.mark.parametrize("bad, message", [
    (lambda a: dataclasses.replace(a, interfaces=(dataclasses.replace(a.interfaces[0], stator="shoe9"),)),
     "interface 'lining1': stator 'shoe9' is not a part"),
    (lambda a: dataclasses.replace(a, supports=(Support("hydraulic", (Spring((SpringEnd("pad", "x"),), "axial"),)),)),
     "support 'hydraulic': part 'pad' is not a part"),
    (lambda a: dataclasses.replace(a, parts=a.parts + (Part("drum", "drum"),)), "names must be unique"),
    (lambda a: dataclasses.replace(a, rotation="up"), "rotation = 'up'"),
])
def test_an_assembly_that_does_not_hold_together_is_refused_by_name(bad, message):
    with pytest.raises(ValueError, match=message):
        bad(brake_assembly(CASE))


def test_a_spring_states_its_direction_and_ends():
    end = SpringEnd("shoe1", "rib_end_plus")
    with pytest.raises(ValueError, match="spring direction = 'normal': must be one of chord, axial, tangential, radial"):
        Spring((end,), "normal")
    with pytest.raises(ValueError, match="a 'chord' spring has 1 ends"):
        Spring((end,), "chord")


def test_a_missing_node_set_is_named():
    a = dataclasses.replace(brake_assembly(CASE), supports=(
        Support("hydraulic", (Spring((SpringEnd("shoe1", "piston"),), "axial"),)),))
    with pytest.raises(ValueError, match="component 'shoe' has no node set 'piston'"):
        _operators(a)


def _rigid(assembly: Assembly, motion) -> np.ndarray:
    """Nodal displacements (each part in its own frame) of one rigid motion of the whole brake,
    ``motion(points) -> displacement`` in the brake frame."""
    u = []
    for p in assembly.parts:
        nodes = _meshes()[p.component].nodes
        u.append((motion(p.placed(nodes)) @ rotation_z(p.angle)).ravel())  # back into the part's frame
    return np.concatenate(u)


def test_a_rigid_motion_of_the_whole_brake_strains_no_lining_and_no_cylinder():
    """Gaps are rotor minus stator, each read in its own frame: a rigid translation of the whole
    brake (any direction) opens no lining spring and keeps the hydraulic chords' lengths; a spin
    about the axis opens the tangential gap only by the distance between the two P2 surfaces at
    each centroid (e_theta . (e_z x d) = e_r . d: the radial gap of the position field itself),
    which is small; the backing plate (ground) does not move, so its springs take the spin."""
    a = brake_assembly(CASE)
    ops = _operators(a)
    for direction in ([1.0, 0.0, 0.0], [0.3, -0.7, 0.5]):
        u = _rigid(a, lambda x: np.tile(direction, (len(x), 1)))
        for name in ("radial", "tangential", "axial"):
            assert np.abs(getattr(ops, name) @ u).max() < 1e-12, name
        assert np.abs(ops.supports["hydraulic"] @ u).max() < 1e-12
    spin = _rigid(a, lambda x: np.column_stack([-x[:, 1], x[:, 0], np.zeros(len(x))]))
    mismatch = ops.radial @ _rigid(a, lambda x: x)
    np.testing.assert_allclose(ops.tangential @ spin, mismatch, rtol=0, atol=1e-12)
    assert 0 < np.abs(mismatch).max() < 1e-5 * CASE.drum.inner_radius
    assert np.abs(ops.axial @ spin).max() < 1e-12 and np.abs(ops.supports["hydraulic"] @ spin).max() < 1e-12
    assert np.abs(ops.supports["backing_theta"] @ spin).min() > 0.5 * CASE.shoe.rib_inner_radius


def test_the_order_of_the_parts_is_data():
    """The same brake with the shoes listed the other way round: the same springs on permuted
    DOF blocks (nothing reads a part's place in the list as its role)."""
    a = brake_assembly(CASE)
    swapped = dataclasses.replace(a, parts=(a.parts[0], a.parts[2], a.parts[1]))
    ops, other = _operators(a), _operators(swapped)
    nd, ns = ops.blocks[0], ops.blocks[1]
    order = np.concatenate([np.arange(nd), nd + ns + np.arange(ns), nd + np.arange(ns)])
    for name in ("radial", "tangential", "axial"):
        assert abs(getattr(other, name) - getattr(ops, name)[:, order]).max() == 0, name
    for term, rows in ops.supports.items():
        assert abs(other.supports[term] - rows[:, order]).max() == 0, term

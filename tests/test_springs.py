"""Supports of the case's own (``supports.springs``) between named node sets: the same stiffness
as the arrangement's supports they re-express, the elongation of a two-end spring, box rules,
node sets an imported mesh brings (its file's sets, the case roles that name them), and bad
input refused naming the field."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import COARSE, coarse_mesh, with_fields

from brakefe.fe.component_mesh import MeshError
from brakefe.fom.spring_rows import brake_operators
from brakefe.params import Case, CaseError, dumps_case, loads_case, with_overrides

#: The anchor stiffness of the tests [N/m].
K = 3e7
SIMPLEX = with_overrides(COARSE, ["placement.arrangement=leading-trailing", f"supports.anchor_stiffness={K}"])


def _meshes():
    return {"drum": coarse_mesh("drum"), "shoe": coarse_mesh("shoe")}


def _stiffness(rows, factor=1.0):
    return factor * (rows.T @ rows)


def _with_springs(case: Case, springs: str) -> Case:
    return loads_case(with_fields(dumps_case(case), "supports", {"springs": springs}))


def test_springs_re_expressing_the_anchors_and_the_cylinder_give_their_stiffness():
    """The leading-trailing brake's anchors (tangential and radial springs to ground at shoe1's
    rib_end_minus and shoe2's rib_end_plus) and its cylinder (a chord between the facing ends at
    90 deg), written as supports.springs with their stiffnesses: the same stiffness matrices to
    round-off (1e-12 of the largest entry)."""
    built = brake_operators(SIMPLEX, _meshes())
    own = _with_springs(SIMPLEX, '[{ at = "shoe1:rib_end_minus", directions = ["tangential", "radial"], '
                                 f'stiffness = {K} }}, {{ at = "shoe2:rib_end_plus", directions = '
                                 f'["tangential", "radial"], stiffness = {K} }}, {{ at = "shoe1:rib_end_plus", '
                                 f'to = "shoe2:rib_end_minus", stiffness = 2e6 }}]')
    ops = brake_operators(own, _meshes())
    expected = _stiffness(built.supports["anchor"], K) + _stiffness(built.supports["hydraulic"], 2e6)
    got = _stiffness(ops.supports["springs"])
    assert abs(got - expected).max() <= 1e-12 * abs(expected).max()


def test_a_spring_between_two_parts_stretches_by_their_relative_motion():
    """A radial spring between shoe1's backing pad 2 and shoe2's: a rigid translation of the
    whole brake does not stretch it; shoe2 alone moved by 1 mm along the spring's direction
    (the radius through the centroid of shoe1's pad, in the brake frame) stretches it by 1 mm
    (times sqrt(k))."""
    case = _with_springs(COARSE, '[{ at = "shoe1:backing_pad_2", to = "shoe2:backing_pad_2", '
                                 'directions = ["radial"], stiffness = 4e6 }]')
    ops = brake_operators(case, _meshes())
    row = ops.supports["springs"].toarray()[0]
    from brakefe.fom.brake import brake_assembly

    parts = brake_assembly(case).parts
    edges = np.concatenate([[0], np.cumsum(ops.blocks)])

    def moved(t_by_part):
        u = np.zeros(edges[-1])
        for i, p in enumerate(parts):
            u[edges[i]:edges[i + 1]] = np.tile(p.rotation.T @ t_by_part.get(p.name, np.zeros(3)), ops.blocks[i] // 3)
        return u

    t = np.array([0.3e-3, -0.7e-3, 0.2e-3])
    assert abs(row @ moved({p.name: t for p in parts})) < 1e-12 * np.linalg.norm(row) * 1e-3
    from brakefe.fe.node_sets import shoe_node_sets

    centroid = coarse_mesh("shoe").nodes[shoe_node_sets(COARSE, coarse_mesh("shoe"))["backing_pad_2"]].mean(0)
    theta = np.arctan2(centroid[1], centroid[0])
    d = parts[1].rotation @ np.array([np.cos(theta), np.sin(theta), 0.0])  # e_r at shoe1's pad 2, brake frame
    assert row @ moved({"shoe2": 1e-3 * d}) == pytest.approx(np.sqrt(4e6) * 1e-3, rel=1e-9)


def test_box_rules_and_bad_springs():
    mesh = coarse_mesh("shoe")
    lo, hi = mesh.nodes.min(axis=0), mesh.nodes.max(axis=0)
    cut = lo[0] + 0.1 * (hi[0] - lo[0])
    rule = f"box:{lo[0] - 1},{lo[1] - 1},{lo[2] - 1},{cut},{hi[1] + 1},{hi[2] + 1}"
    case = _with_springs(COARSE, f'[{{ at = "shoe1:{rule}", directions = ["axial"], stiffness = 1e6 }}]')
    row = brake_operators(case, _meshes()).supports["springs"]
    offset = 3 * coarse_mesh("drum").n_nodes
    nodes = np.unique((row.indices - offset) // 3)
    np.testing.assert_array_equal(nodes, np.flatnonzero(mesh.nodes[:, 0] <= cut))
    with pytest.raises(CaseError, match=r"supports\.springs\[0\]\.at = 'shoe3:rib_end_minus': no part 'shoe3'.*"
                                        r"drum, shoe1, shoe2"):
        from brakefe.fom.brake import brake_assembly

        brake_assembly(_with_springs(COARSE, '[{ at = "shoe3:rib_end_minus", directions = ["axial"], '
                                             'stiffness = 1e6 }]'))
    with pytest.raises(ValueError, match=r"no node set 'HEEL'"):
        brake_operators(_with_springs(COARSE, '[{ at = "shoe1:HEEL", directions = ["axial"], stiffness = 1e6 }]'),
                        _meshes())
    empty = "box:1,1,1,2,2,2"
    with pytest.raises(MeshError, match=r"no node inside box:1,1,1,2,2,2"):
        brake_operators(_with_springs(COARSE, f'[{{ at = "drum:{empty}", directions = ["axial"], stiffness = 1 }}]'),
                        _meshes())
    for springs, message in (('[{ at = "shoe1:x", stiffness = 0 }]', r"stiffness = 0\.0 \[N/m\]: must be"),
                             ('[{ at = "shoe1:x", stiffness = 1e6 }]', r"a chord runs between two ends"),
                             ('[{ at = "shoe1:x", directions = ["up"], stiffness = 1e6 }]', r"each one of chord"),
                             ('[{ at = "shoe1", directions = ["axial"], stiffness = 1e6 }]', r'expected "part:set"'),
                             ('[{ at = "shoe1:box:1,2", directions = ["axial"], stiffness = 1 }]', r"six numbers"),
                             ('[{ at = "shoe1:x", k = 1 }]', r"keys at, stiffness .*unknown \['k'\]")):
        with pytest.raises(CaseError, match=r"supports\.springs.*" + message):
            _with_springs(COARSE, springs)


def test_an_imported_shoe_names_its_own_support_node_sets(tmp_path):
    """The coarse shoe written as Abaqus with node sets HEEL and TOE (its rib end faces) and
    PIN (a backing pad): the case roles rib_end_minus = "HEEL", ... replace the built shape's
    rule, the file's own sets are spring ends by name, and the operators are the built brake's."""
    import meshio

    from brakefe.fe.imported import write_component_mesh
    from brakefe.fe.node_sets import shoe_node_sets

    shoe = coarse_mesh("shoe")
    sets = shoe_node_sets(COARSE, shoe)
    path = write_component_mesh(shoe, tmp_path / "shoe.inp")
    data = meshio.read(str(path))
    data.point_sets.update({"HEEL": sets["rib_end_minus"], "TOE": sets["rib_end_plus"],
                            **{f"PAD{i}": sets[f"backing_pad_{i}"] for i in (1, 2, 3)}})
    meshio.write(str(path), data)
    roles = '{ steel = "steel", lining = "lining", friction_surface = "friction_surface", rib_end_minus = "HEEL", ' \
            'rib_end_plus = "TOE", backing_pad_1 = "PAD1", backing_pad_2 = "PAD2", backing_pad_3 = "PAD3" }'
    text = with_fields(dumps_case(SIMPLEX), "shoe", {"mesh": f'"{path}"', "groups": roles})
    text = with_fields(text, "supports", {"springs": '[{ at = "shoe2:PAD2", directions = ["axial"], stiffness = 1e6 }]'})
    case = loads_case(text)
    from brakefe.fe.mesh import mesh_component

    imported = mesh_component(case, "shoe")
    assert {"HEEL", "TOE", "rib_end_minus", "backing_pad_3"} <= set(imported.node_sets)
    ops = brake_operators(case, {"drum": coarse_mesh("drum"), "shoe": imported})
    built = brake_operators(_with_springs(SIMPLEX, '[{ at = "shoe2:backing_pad_2", directions = ["axial"], '
                                                   'stiffness = 1e6 }]'), _meshes())
    for term in ("hydraulic", "anchor", "backing_z", "springs"):
        a, b = _stiffness(ops.supports[term]), _stiffness(built.supports[term])
        assert abs(a - b).max() <= 1e-12 * abs(b).max(), term
    bad = with_fields(dumps_case(SIMPLEX), "shoe", {"mesh": f'"{path}"', "groups": roles.replace('"HEEL"', '"HEAL"')})
    from brakefe.fe.imported import ImportedMeshError

    with pytest.raises(ImportedMeshError, match=r"groups\.rib_end_minus = 'HEAL': no such node set"):
        mesh_component(loads_case(bad), "shoe")
    with pytest.raises(CaseError, match=r"unknown roles \['heel'\].*may name the node sets rib_end_minus"):
        loads_case(with_fields(dumps_case(SIMPLEX), "shoe", {"mesh": f'"{path}"', "groups": roles.replace(
            "rib_end_minus", "heel")}))


@pytest.mark.slow
def test_a_run_with_its_own_springs_is_the_run_with_the_arrangements_anchors(tmp_path, monkeypatch):
    """The coarse leading-trailing brake run end to end twice: its anchors as the arrangement's
    (supports.anchor_stiffness) and as supports.springs of the same stiffness at the same sets.
    Every stage -- the whole-brake basis, the checks, the lining-stiffness map on the parametric
    basis -- sees the same brake: the same instabilities (pairs, convergence; mu_cr and the
    frequencies to 1e-6), and the picture of the brake draws the springs."""
    import json

    from brakefe.cli import main
    from brakefe.params import dump_case

    run = ["--set", "mesh.drum_size=0.03", "--set", "mesh.shoe_size=0.02", "--set", "contact.n_theta=24",
           "--set", "contact.n_z=4", "--set", "analysis.full_order_modes=60", "--set", "analysis.mu_steps=101",
           "--set", "analysis.k_sweep_steps=3", "--set", "analysis.sweep_mu_steps=11"]
    base = with_overrides(Case(), ["placement.arrangement=leading-trailing", "supports.hydraulic_stiffness=1e6"])
    anchors = with_overrides(base, [f"supports.anchor_stiffness={K}"])
    springs = _with_springs(base, '[{ at = "shoe1:rib_end_minus", directions = ["tangential", "radial"], '
                                  f'stiffness = {K} }}, {{ at = "shoe2:rib_end_plus", directions = '
                                  f'["tangential", "radial"], stiffness = {K} }}]')
    monkeypatch.setenv("BRAKEFE_CACHE_DIR", str(tmp_path / "cache"))
    out = {}
    for name, case in (("anchors", anchors), ("springs", springs)):
        dump_case(case, tmp_path / f"{name}.toml")
        assert main(["run", str(tmp_path / f"{name}.toml"), *run, "--out", str(tmp_path / name)]) == 0
        out[name] = json.loads((tmp_path / name / "summary.json").read_text())
    a, b = out["anchors"]["instabilities"], out["springs"]["instabilities"]
    assert a and [(r["modes"], r["converged"]) for r in a] == [(r["modes"], r["converged"]) for r in b]
    for x, y in zip(a, b):
        assert x["mu_cr"] == pytest.approx(y["mu_cr"], rel=1e-6)
        assert x["frequency_hz"] == pytest.approx(y["frequency_hz"], rel=1e-6)
    assert out["springs"]["brake_picture"] and (tmp_path / "springs" / out["springs"]["brake_picture"]).is_file()

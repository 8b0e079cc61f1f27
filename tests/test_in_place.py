"""Shoes given in place (``[shoe1]``, ``[shoe2]``): one file per shoe, where it sits in the brake,
so the shoes need not be alike (brakefe.fe.in_place, brakefe.fe.friction_geometry).

Independent truths: the built brake (its shoes written where its parts sit and read back are the
same FE brake), the tables a worn shoe was built from (its fitted lining), closed forms of the
lining springs (k_n = E A / h per shoe), the mirror image (slow), and closed checks on bad input.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
import scipy.sparse.linalg as sla
from conftest import WHOLE_BRAKE, with_fields

from brakefe.cli import main
from brakefe.fe.component_mesh import ComponentMesh
from brakefe.fe.components import case_components
from brakefe.fe.friction_geometry import friction_geometry
from brakefe.fe.imported import ImportedMeshError, write_component_mesh
from brakefe.fe.mesh import mesh_component
from brakefe.fe.store import modal_inputs
from brakefe.fom.brake import brake_assembly, placed_mesh
from brakefe.fom.contact import contact_grid
from brakefe.fom.system import full_order_system
from brakefe.params import CaseError, dumps_case, load_case, with_overrides

GROUPS = '{ steel = "steel", lining = "lining", friction_surface = "friction_surface" }'
#: The second shoe of the unlike brake: its lining worn from 11 to 8 mm, the shoe moved out to the drum.
WORN = ["lining.thickness=0.008", "shoe.table_outer_radius=0.152"]


def in_place_case(tmp_path, base=WHOLE_BRAKE, shoes=(None, None), suffixes=(".inp", ".bdf"), flip=1.0,
                  sections=("shoe1", "shoe2")):
    """``base`` with each shoe given in place: the built shoe of ``base`` (or of ``base`` with the
    overrides ``shoes[i]``) written where part ``shoe<i+1>`` sits (in mm; ``flip = -1``: the whole
    brake mirrored y -> -y, the drum too), named in a case file beside them."""
    text = dumps_case(base)
    if flip != 1.0:
        drum = mesh_component(base, "drum")
        path = write_component_mesh(ComponentMesh("drum", drum.nodes * [1.0, flip, 1.0], drum.elements, drum.regions,
                                                  drum.surfaces), tmp_path / "drum_mirror.inp")
        text = with_fields(text, "drum", {"mesh": f'"{path.name}"',
                                          "groups": '{ clamp = "clamp", friction_surface = "friction_surface" }'})
    for section, overrides, suffix in zip(sections, shoes, suffixes):
        source = base if overrides is None else with_overrides(base, overrides)
        m = placed_mesh(source, section)
        mesh = ComponentMesh(section, m.nodes * [1.0, flip, 1.0], m.elements, m.regions, m.surfaces)
        path = write_component_mesh(mesh, tmp_path / f"{section}{suffix}", units="mm")
        groups = GROUPS if suffix != ".bdf" else '{ steel = "1", lining = "2", friction_surface = "3" }'
        text = with_fields(text, section, {"mesh": f'"{path.name}"', "units": '"mm"', "groups": groups})
    (tmp_path / "case.toml").write_text(text)
    return load_case(tmp_path / "case.toml")


def test_shoes_written_where_they_sit_are_the_same_brake(tmp_path):
    """The coarse brake's shoes written where its parts sit (Abaqus files, mm) and given in place: each shoe a component of its own, placed where its file put it (angles to
    1e-12 rad, shifts to 1e-12 m), its mesh in its own frame the built shoe's (1e-12 m), the
    linings the tables' (1e-10), and the whole FE brake the built one: mass and stiffness at
    mu = 0.3 equal normwise to 1e-12 (measured 3e-16, 4e-15); the modes' cache keys are the
    files' content, and the coupled model's key has what the contact grid reads beside them
    (the lining's profile: an imported shoe's key leaves the [lining] geometry out)."""
    case = in_place_case(tmp_path, suffixes=(".inp", ".inp"))
    assert case.shoes_in_place and case_components(case) == ("drum", "shoe1", "shoe2")
    built, placed = brake_assembly(WHOLE_BRAKE), brake_assembly(case)
    assert [p.component for p in placed.parts] == ["drum", "shoe1", "shoe2"]
    for a, b in zip(built.parts, placed.parts):
        assert abs(np.angle(np.exp(1j * (a.angle - b.angle)))) < 1e-12 and abs(a.offset - b.offset) < 1e-12
    shoe = mesh_component(WHOLE_BRAKE, "shoe")
    for name in ("shoe1", "shoe2"):
        own = mesh_component(case, name)
        assert np.abs(own.nodes - shoe.nodes).max() < 1e-12 and np.array_equal(own.elements, shoe.elements)
    fitted, tables = friction_geometry(case), friction_geometry(WHOLE_BRAKE)
    assert fitted.fitted == ("shoe1", "shoe2")
    for a, b in zip(fitted.linings, tables.linings):
        for name in ("arc_deg", "width", "thickness", "offset"):
            assert getattr(a, name) == pytest.approx(getattr(b, name), rel=1e-10), name
    one = full_order_system(WHOLE_BRAKE, {c: mesh_component(WHOLE_BRAKE, c) for c in built.components})
    two = full_order_system(case, {c: mesh_component(case, c) for c in placed.components})
    assert one.mass.shape == two.mass.shape
    assert sla.norm(one.mass - two.mass) <= 1e-12 * sla.norm(one.mass)
    assert sla.norm(one.stiffness(0.3) - two.stiffness(0.3)) <= 1e-12 * sla.norm(one.stiffness(0.3))
    keys = [modal_inputs(case, name) for name in ("shoe1", "shoe2")]
    assert keys[0]["mesh_file"]["sha256"] != keys[1]["mesh_file"]["sha256"]
    assert all(k["mesh_file"]["units"] == "mm" and "shoe1" not in k and "mesh_size" not in k for k in keys)
    from brakefe.rom.reductors.whole_brake import reference_inputs

    reference = reference_inputs(case)  # what the contact grid reads beside the meshes is in the model's key
    for change in ("lining.chamfer_length=0.01", "lining.modulus_map='1 + z'", "lining_material.youngs_modulus_r=3e8"):
        assert reference_inputs(with_overrides(case, [change])) != reference, change
    for unused in ("placement.shoe_angles_deg=[10.0, 190.0]", "placement.axial_offset=0.01"):  # the files place them
        assert reference_inputs(with_overrides(case, [unused])) == reference, unused


def test_unlike_shoes_each_have_their_own_lining_springs_and_supports(tmp_path):
    """A brake whose second shoe is worn (lining 8 mm, the shoe moved out to the drum; the first
    the nominal 11 mm; an Abaqus and a Nastran file): each lining read from its own file
    (thickness to 5e-11 m: Nastran's 11 significant digits, measured 1.3e-11; arc and width the
    tables' to 1e-9), each interface's springs k_n = E A_n / h of its own lining (the sum over a
    lining = E arc r w / h, to 1e-12), and the supports' node sets found on each shoe's own
    shape (the worn shoe's backing pads on its own rib edge, 3 mm further out)."""
    case = in_place_case(tmp_path, shoes=(None, WORN))
    g = friction_geometry(case)
    assert [lin.thickness for lin in g.linings] == pytest.approx([0.011, 0.008], rel=0, abs=5e-11)
    for lin in g.linings:
        assert lin.arc_deg == pytest.approx(WHOLE_BRAKE.lining.arc_deg, rel=1e-9)
        assert lin.width == pytest.approx(WHOLE_BRAKE.lining.width, rel=1e-9)
    grid = contact_grid(brake_assembly(case))
    for i, lin in enumerate(g.linings):
        mine = grid.interface == i
        exact = case.lining_material.youngs_modulus_r * lin.arc * g.radius * lin.width / lin.thickness
        assert grid.stiffness[mine].sum() == pytest.approx(exact, rel=1e-12)
    from brakefe.fom.spring_rows import component_node_sets

    assembly = brake_assembly(case)
    meshes = {c: mesh_component(case, c) for c in assembly.components}
    sets = component_node_sets(case, assembly, meshes)
    for name, rib_edge in (("shoe1", WHOLE_BRAKE.shoe.rib_inner_radius),
                           ("shoe2", with_overrides(WHOLE_BRAKE, WORN).shoe.rib_inner_radius)):
        nodes = meshes[name].nodes
        for pad in ("backing_pad_1", "backing_pad_2", "backing_pad_3"):
            r = np.hypot(*nodes[sets[name][pad], :2].T)
            assert r.size >= 3 and np.abs(r - rib_edge).max() < 1e-9, (name, pad)
        for end, sign in (("rib_end_minus", -1), ("rib_end_plus", 1)):
            t = np.arctan2(nodes[sets[name][end], 1], nodes[sets[name][end], 0])
            assert np.abs(t - sign * math.radians(WHOLE_BRAKE.shoe.arc_deg) / 2).max() < 1e-7


def test_bad_shoes_in_place_are_refused_naming_the_section_the_file_and_the_numbers(tmp_path, capsys):
    """One shoe in place without the other; a [shoe] file beside them; two files of the same
    place (the shoes overlap); a worn lining left where it was (off the drum by 3 mm); a shoe
    pushed out of the drum's band; chamfers longer than the lining read on the mesh; a modulus
    map that turns negative on a lining wider than the tables': each refused before any FE work,
    naming what and where."""
    case = in_place_case(tmp_path)
    text = (tmp_path / "case.toml").read_text()
    only = with_fields(text, "shoe2", {"mesh": '""', "units": '"m"', "groups": "{}"})
    (tmp_path / "only.toml").write_text(only)
    with pytest.raises(CaseError, match=r"\[shoe1\] gives a shoe in place without \[shoe2\]"):
        load_case(tmp_path / "only.toml")
    both = with_fields(text, "shoe", {"mesh": '"shoe1.inp"', "groups": GROUPS})
    (tmp_path / "both.toml").write_text(both)
    with pytest.raises(CaseError, match=r"shoe\.mesh = .*shoe1\.inp.* with shoes in place"):
        load_case(tmp_path / "both.toml")
    same = with_fields(text, "shoe2", {"mesh": '"shoe1.inp"', "groups": GROUPS})
    (tmp_path / "same.toml").write_text(same)
    with pytest.raises(ImportedMeshError, match=r"place the shoes at -?0\.00 and -?0\.00 deg, 0\.00 deg apart: the shoes \(132\.8 and 132\.8 deg\) overlap"):
        friction_geometry(load_case(tmp_path / "same.toml"))
    from brakefe.fe.builders import build_shoe_mesh

    thin = dataclasses.replace(WHOLE_BRAKE.lining, thickness=0.008)  # worn, the shoe not moved out
    m = build_shoe_mesh(WHOLE_BRAKE.shoe, thin, WHOLE_BRAKE.mesh.shoe_size)
    write_component_mesh(ComponentMesh("shoe2", brake_assembly(case).parts[2].placed(m.nodes), m.elements, m.regions,
                                       m.surfaces), tmp_path / "worn.inp", units="mm")
    (tmp_path / "off.toml").write_text(with_fields(text, "shoe2", {"mesh": '"worn.inp"', "units": '"mm"',
                                                                  "groups": GROUPS}))
    assert main(["run", str(tmp_path / "off.toml"), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert "worn.inp" in err and "at radius 0.157 m" in err and "does not sit on the drum" in err
    assert not (tmp_path / "out").exists()
    m = mesh_component(case, "shoe1")
    lin = friction_geometry(case).linings[0]
    pushed = ComponentMesh("shoe1", brake_assembly(case).parts[1].placed(m.nodes) + [0.0, 0.0, 0.03], m.elements,
                           m.regions, m.surfaces)
    write_component_mesh(pushed, tmp_path / "shoe1.inp", units="mm")
    with pytest.raises(ImportedMeshError, match=r"shoe1\.inp: the lining \(0\.1 m wide, its mid-plane \+0\.03 m from "
                                                r"the band's\) leaves the drum's friction band"):
        friction_geometry(load_case(tmp_path / "case.toml"))
    assert lin.offset == pytest.approx(WHOLE_BRAKE.drum.ring_width / 2)
    write_component_mesh(placed_mesh(WHOLE_BRAKE, "shoe1"), tmp_path / "shoe1.inp", units="mm")
    with pytest.raises(ImportedMeshError, match=r"shoe1\.inp: lining\.chamfer_length = 0\.17 .* do not fit the lining "
                                                r"read on the mesh \(0\.3351 m long on its face"):
        friction_geometry(with_overrides(load_case(tmp_path / "case.toml"), ["lining.chamfer_length=0.17",
                                                                             "lining.chamfer_angle_deg=1"]))
    wide = tmp_path / "wide"  # shoe 2's lining 130 deg, the tables' 120: a map positive on these only
    wide.mkdir()
    case = in_place_case(wide, shoes=(None, ["lining.arc_deg=130"]))
    with pytest.raises(ImportedMeshError, match=r"shoe2\.bdf: lining\.modulus_map = '1 - \(theta / 1\.08\)\*\*2': "
                                                r"-0\.1\d* at theta = -1\.134 rad, z = -0\.05 m of the lining read on the mesh "
                                                r"\(130 deg"):
        friction_geometry(with_overrides(case, ["lining.modulus_map='1 - (theta / 1.08)**2'"]))


def test_brakefe_mesh_writes_a_part_where_it_sits(tmp_path, capsys):
    """``brakefe mesh --component shoe --part shoe2``: the shoe turned and shifted as part shoe2
    sits (nodes to 1e-12 m of the assembly's placement); a part of another component, a part
    the brake does not have and CAD output with --part are refused (exit 2, naming them)."""
    coarse = ["--set", "mesh.shoe_size=0.02"]
    out = tmp_path / "shoe2.vtu"
    assert main(["mesh", "--component", "shoe", "--part", "shoe2", *coarse, "--out", str(out)]) == 0
    import meshio

    case = with_overrides(WHOLE_BRAKE, ["mesh.shoe_size=0.02"])
    expected = brake_assembly(case).parts[2].placed(mesh_component(case, "shoe").nodes)
    assert np.abs(meshio.read(out).points - expected).max() < 1e-12
    capsys.readouterr()
    for args, words in ((["--component", "drum", "--part", "shoe2"], "a part of component 'shoe', not of --component"),
                        (["--component", "shoe", "--part", "shoe3"], "not a part of this drum brake; its parts: drum"),
                        (["--component", "shoe", "--part", "shoe1", "--out", str(tmp_path / "x.step")],
                         "with --part: a part in place is written as a mesh")):
        assert main(["mesh", *args, *coarse, *([] if "--out" in args else ["--out", str(tmp_path / "x.inp")])]) == 2
        assert words in capsys.readouterr().err


#: The slow tests' brake: the coarse whole brake with the end-to-end runs' sweeps.
SLOW = with_overrides(WHOLE_BRAKE, ["analysis.mu_steps=201", "analysis.k_sweep_steps=4", "analysis.sweep_mu_steps=21"])


def _same_rows(a_rows, b_rows, mu_rel=1e-6, f_rel=1e-8):
    assert len(a_rows) == len(b_rows) >= 3
    for a, b in zip(a_rows, b_rows):
        assert (a["modes"], a["converged"], a["phases"]) == (b["modes"], b["converged"], b["phases"])
        assert a["mu_cr"] == pytest.approx(b["mu_cr"], rel=mu_rel)
        assert a["frequency_hz"] == pytest.approx(b["frequency_hz"], rel=f_rel)


@pytest.mark.slow
def test_alike_shoes_in_place_solved_whole_give_the_half_turn_split_brakes_instabilities(tmp_path):
    """The coarse brake's own shoes given in place: two components, no half-turn symmetry to use,
    so the whole brake is solved in one piece; its instabilities are the built brake's (solved in
    its in-phase and anti-phase halves) -- pairs, convergence, shoe phases -- with mu_cr to 1e-6
    and frequencies to 1e-8 (measured 6e-8 and 1.2e-10: the coupled modes converge to 1e-10)."""
    from brakefe.study.evaluation import evaluate
    from brakefe.study.stage import model_stage

    case = in_place_case(tmp_path, base=SLOW, suffixes=(".inp", ".inp"))
    rows = [evaluate(c, model_stage(c, str(tmp_path / "cache"))).checks.rows for c in (SLOW, case)]
    _same_rows(*rows)
    assert any(r["converged"] for r in rows[0])


@pytest.mark.slow
def test_an_unlike_brake_and_its_mirror_image_turning_the_other_way_have_the_same_instabilities(tmp_path,
                                                                                               monkeypatch):
    """``brakefe run`` on the coarse brake with its second shoe worn (8 mm against 11 mm), each
    shoe in place: the trusted report, which says the placement and the linings' geometry are
    read from the files and shows each lining; its mirror image y -> -y (drum and shoes
    reflected, the rotation reversed) has the same instabilities (mu_cr to 1e-6, frequencies to
    1e-8; measured 5e-8 and 1e-10), the brake turning the other way without the mirror is
    another brake (its onsets move: 0.0969 -> 0.0615), and the worn shoe moves the nominal
    brake's converged anti-phase pair near 2.4 kHz (2435.8 Hz, mu_cr 0.2036) to 2529.8 Hz at 0.1423."""
    import json

    from brakefe.study.evaluation import evaluate
    from brakefe.study.stage import model_stage

    monkeypatch.setenv("BRAKEFE_CACHE_DIR", str(tmp_path / "cache"))
    brake = tmp_path / "brake"
    brake.mkdir()
    in_place_case(brake, base=SLOW, shoes=(None, WORN))
    assert main(["run", str(brake / "case.toml"), "--out", str(tmp_path / "out")]) == 0
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert set(summary["components"]) == {"drum", "shoe1", "shoe2"}
    assert [lin["thickness"] for lin in summary["interface"]["linings"]] == pytest.approx([0.011, 0.008], abs=5e-11)
    page = (tmp_path / "out" / "report.html").read_text()
    assert "placement.shoe_angles_deg, placement.axial_offset are not used" in page and "thickness 8.0000 mm" in page
    rows = {}
    for name, flip, extra in (("mirror", -1.0, ["placement.rotation=cw"]), ("reversed", 1.0, ["placement.rotation=cw"])):
        folder = tmp_path / name
        folder.mkdir()
        case = with_overrides(in_place_case(folder, base=SLOW, shoes=(None, WORN), flip=flip), extra)
        rows[name] = evaluate(case, model_stage(case, str(tmp_path / "cache"))).checks.rows
    _same_rows(summary["instabilities"], rows["mirror"])
    first = [r["mu_cr"] for r in summary["instabilities"]]
    assert max(abs(a / b["mu_cr"] - 1) for a, b in zip(first, rows["reversed"])) > 0.1
    converged = [r for r in summary["instabilities"] if r["converged"]]
    assert converged and converged[0]["mu_cr"] == pytest.approx(0.1423, abs=5e-4)
    assert converged[0]["frequency_hz"] == pytest.approx(2529.8, rel=1e-3)

"""A disc brake of the user's own files: the disc and the pads as mesh files or CAD (``[disc]``,
``[pad]`` ``mesh`` / ``cad``), their friction faces read on the meshes (brakefe.fe.pad_geometry).

Independent truths: the built disc brake (its meshes written and read back are the same FE
brake), the tables they were built from (the pad's radii, arcs and thicknesses, the disc's
faces), the closed-form area of a chamfered face, and closed checks on bad files.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import scipy.sparse.linalg as sla
from conftest import with_fields
from test_disc import DISC

from brakefe.cli import main
from brakefe.fe.component_mesh import ComponentMesh
from brakefe.fe.imported import ImportedMeshError, write_component_mesh
from brakefe.fe.measure import pad_areas
from brakefe.fe.mesh import mesh_component
from brakefe.fe.pad_geometry import pad_geometry
from brakefe.fe.store import modal_inputs
from brakefe.fom.brake import brake_assembly
from brakefe.fom.disc_brake import disc_interface
from brakefe.fom.contact import contact_grid
from brakefe.fom.spring_rows import component_node_sets
from brakefe.fom.system import full_order_system
from brakefe.params import PadGeometry, dumps_case, load_case, with_overrides

DISC_GROUPS = '{ clamp = "clamp", friction_outboard = "friction_outboard", friction_inboard = "friction_inboard" }'
PAD_GROUPS = '{ steel = "steel", lining = "lining", friction_surface = "friction_surface" }'


def imported_case(tmp_path, base=DISC, disc=None, pad=None, disc_groups=DISC_GROUPS, pad_groups=PAD_GROUPS,
                  text_fields=None):
    """``base`` with its disc and pad read from Abaqus files (mm) beside a case file (``disc``,
    ``pad``: other meshes to write instead of ``base``'s; ``text_fields``: more fields by section)."""
    text = dumps_case(base)
    for name, mesh, groups in (("disc", disc, disc_groups), ("pad", pad, pad_groups)):
        path = write_component_mesh(mesh or mesh_component(base, name), tmp_path / f"{name}.inp", units="mm")
        text = with_fields(text, name, {"mesh": f'"{path.name}"', "units": '"mm"', "groups": groups,
                                        **(text_fields or {}).get(name, {})})
    (tmp_path / "case.toml").write_text(text)
    return load_case(tmp_path / "case.toml")


def test_a_disc_and_pads_read_back_from_files_are_the_built_disc_brake(tmp_path):
    """The coarse disc brake's disc and pad written as Abaqus files (mm) and imported: the pad's
    shape read on its mesh is the tables' (radii, thicknesses to 1e-12 m, arcs to 1e-9 deg), the
    disc's faces at +-t/2 (1e-12 m), the caliper's node sets found on the imported pad are the
    built pad's, and the whole FE brake is the built one (mass and stiffness at mu = 0.3 to
    1e-12 normwise); the modes' cache keys are the files', not the geometry sections."""
    case = imported_case(tmp_path)
    fitted, tables = pad_geometry(case), pad_geometry(DISC)
    assert fitted.fitted == ("disc", "pad") and tables.fitted == ()
    for name in PadGeometry.SHAPE_FIELDS:
        tol = 1e-9 if name.endswith("_deg") else 1e-12
        assert getattr(fitted.pad, name) == pytest.approx(getattr(tables.pad, name), rel=0, abs=tol), name
    assert fitted.faces_z == pytest.approx(tables.faces_z, rel=0, abs=1e-12)
    built, read = brake_assembly(DISC), brake_assembly(case)
    meshes = {c: mesh_component(case, c) for c in read.components}
    ours = component_node_sets(DISC, built, {c: mesh_component(DISC, c) for c in built.components})
    theirs = component_node_sets(case, read, meshes)
    for name in ("piston", "ear_minus", "ear_plus"):
        assert np.array_equal(np.sort(ours["pad"][name]), np.sort(theirs["pad"][name])), name
    one = full_order_system(DISC, {c: mesh_component(DISC, c) for c in built.components})
    two = full_order_system(case, meshes)
    assert sla.norm(one.mass - two.mass) <= 1e-12 * sla.norm(one.mass)
    assert sla.norm(one.stiffness(0.3) - two.stiffness(0.3)) <= 1e-12 * sla.norm(one.stiffness(0.3))
    for name in ("disc", "pad"):
        key = modal_inputs(case, name)
        assert "mesh_file" in key and name not in key and "mesh_size" not in key
    from brakefe.output.report import _imported
    from brakefe.params import as_dict
    from brakefe.rom.reductors.whole_brake import reference_inputs

    reference = reference_inputs(case)  # the pads' place and chamfers are in the coupled model's key
    for change in ("pad.angle_deg=30", "pad.piston_radius=0.02", "caliper.piston_stiffness=1e7"):
        assert reference_inputs(with_overrides(case, [change])) != reference, change
    text = _imported({"case": as_dict(case), "interface": disc_interface(case)})["text"]
    assert "read on the meshes of: disc, pad" in text and "friction material 97.0000-137.0000 mm" in text
    assert "nan" not in text and "pad.inner_radius" in text


def test_an_imported_chamfered_pad_is_read_with_the_chamfers_its_case_states(tmp_path):
    """A pad chamfered 4 mm at 25 deg, imported: with pad.chamfer_length = 0.004 its friction
    face is the sector less the chamfers (the contact grid's area the closed form to 1e-9);
    stated without its chamfers (a face 7.8 % smaller than the sector) it is refused, naming both
    areas."""
    chamfered = with_overrides(DISC, ["pad.chamfer_length=0.004"])
    pad = mesh_component(chamfered, "pad")
    case = imported_case(tmp_path, pad=pad, text_fields={"pad": {"chamfer_length": "0.004"}})
    grid = contact_grid(brake_assembly(case))
    exact = pad_areas(chamfered)["friction_surface"]
    assert float(np.sum(grid.area)) == pytest.approx(2 * exact, rel=1e-9)
    (tmp_path / "plain").mkdir()
    plain = imported_case(tmp_path / "plain", pad=pad, text_fields={"pad": {"chamfer_length": "0.0"}})
    with pytest.raises(ImportedMeshError, match=r"pad\.inp: the friction face's area is 0\.003764\d+ m\^2, the annular "
                                                r"sector .* less the chamfers pad\.chamfer_length = 0\.0 m 0\.004084\d+ m\^2"):
        pad_geometry(plain)


def test_bad_imported_disc_brakes_are_refused_naming_the_file_and_the_numbers(tmp_path, capsys):
    """A pad given where it sits instead of in its own frame; a disc whose friction face group is
    not a plane (the bolt holes' walls) or whose faces are named the wrong way round; a disc too
    small for the pads: each refused before any FE work (``brakefe run``: exit 2), naming the
    file and the numbers."""
    from brakefe.fe.disc_builders import build_disc_mesh

    part = brake_assembly(DISC).parts[1]
    pad = mesh_component(DISC, "pad")
    placed = ComponentMesh("pad", part.placed(pad.nodes), pad.elements, pad.regions, pad.surfaces)
    imported_case(tmp_path, pad=placed)
    assert main(["run", str(tmp_path / "case.toml"), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert "pad.inp" in err and "friction face up to 0.006 m off z = 0" in err and not (tmp_path / "out").exists()
    for groups, words in (('{ clamp = "clamp", friction_outboard = "friction_outboard", friction_inboard = "clamp" }',
                           r"groups\.friction_inboard is not a plane z = const: its nodes lie up to 0\.0035 m off z = 0\.0425 m"),
                          ('{ clamp = "clamp", friction_outboard = "friction_inboard", friction_inboard = "friction_outboard" }',
                           r"groups\.friction_inboard \(z = 0\.006 m\) is not below groups\.friction_outboard")):
        with pytest.raises(ImportedMeshError, match=words):
            pad_geometry(imported_case(tmp_path, disc_groups=groups))
    small = build_disc_mesh(dataclasses.replace(DISC.disc, outer_radius=0.13), DISC.mesh.disc_size)
    with pytest.raises(ImportedMeshError, match=r"the pads' friction material \(0\.097-0\.137 m\) leaves the disc's "
                                                r"outboard friction face \(0\.085-0\.13 m\)"):
        pad_geometry(imported_case(tmp_path, disc=small))


def test_a_disc_from_step_has_the_built_discs_faces(tmp_path):
    """``brakefe mesh --component disc --out disc.step``, imported as CAD with its roles by rule
    (the bolt holes by their cylinder, each friction face by a thin box around its plane) and
    meshed at the case's size: its friction faces are the built disc's planes (1e-9 m), and the
    imported pad sits on them."""
    step = tmp_path / "disc.step"
    assert main(["mesh", "--component", "disc", "--set", "brake.kind=disc", "--set", "mesh.disc_size=0.015",
                 "--out", str(step)]) == 0
    half = DISC.disc.thickness / 2
    box = "box:-0.2,-0.2,{0},0.2,0.2,{1}"
    groups = ('{ clamp = "cylinder:0.007", friction_outboard = "' + box.format(half - 1e-4, half + 1e-4)
              + '", friction_inboard = "' + box.format(-half - 1e-4, -half + 1e-4) + '" }')
    text = with_fields(dumps_case(DISC), "disc", {"cad": f'"{step}"', "groups": groups})
    (tmp_path / "case.toml").write_text(text)
    case = load_case(tmp_path / "case.toml")
    g = pad_geometry(case)
    assert g.fitted == ("disc",) and g.faces_z == pytest.approx((half, -half), rel=0, abs=1e-9)
    assert mesh_component(case, "disc").surfaces["clamp"].shape[0] > 0


@pytest.mark.slow
def test_an_imported_disc_brake_has_the_built_ones_instabilities(tmp_path):
    """The coarse disc brake evaluated as built and from its own meshes written and read back
    (Abaqus files): the same instabilities -- pairs, convergence, the pads' phases -- with mu_cr
    to 1e-6 and the frequencies to 1e-8."""
    from brakefe.study.evaluation import evaluate
    from brakefe.study.stage import model_stage

    case = imported_case(tmp_path)
    rows = [evaluate(c, model_stage(c, str(tmp_path / "cache"))).checks.rows for c in (DISC, case)]
    assert len(rows[0]) == len(rows[1]) >= 1
    for a, b in zip(*rows):
        assert (a["modes"], a["converged"], a["phases"]) == (b["modes"], b["converged"], b["phases"])
        assert a["mu_cr"] == pytest.approx(b["mu_cr"], rel=1e-6)
        assert a["frequency_hz"] == pytest.approx(b["frequency_hz"], rel=1e-8)

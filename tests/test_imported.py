"""Component meshes read from other FE codes' files (brakefe.fe.imported) and the friction
interface fitted on them (brakefe.fe.friction_geometry).

Independent truths: the built meshes themselves (written by meshio in each format and read
back), the case's tables (the fitted interface), and closed checks on bad files.
"""

from __future__ import annotations

import re

import meshio
import numpy as np
import pytest
from conftest import ROM_CASE, coarse_mesh, with_fields

from brakefe.fe.component_mesh import ComponentMesh
from brakefe.fe.friction_geometry import friction_geometry
from brakefe.fe.imported import ImportedMeshError, MeshSource, read_component_mesh, write_component_mesh
from brakefe.fe.store import modal_inputs
from brakefe.params import CaseError, dumps_case, load_case, loads_case

#: Each format's groups as the file holds them: named sets (Abaqus), tags (Nastran), names (gmsh).
FORMATS = {".inp": "names", ".bdf": "tags", ".msh": "names", ".vtu": "tags"}
ROLES = {"drum": ((None), ("clamp", "friction_surface")), "shoe": (("steel", "lining"), ("friction_surface",))}


def _source(path, component, kind, units="mm"):
    mesh = coarse_mesh(component)
    volumes, surfaces = ROLES[component]
    if kind == "names":
        return MeshSource(path, units, None if volumes is None else {v: v for v in volumes}, {s: s for s in surfaces})
    tag = {name: str(i) for i, name in enumerate([*mesh.regions, *mesh.surfaces], start=1)}
    return MeshSource(path, units, None if volumes is None else {v: tag[v] for v in volumes},
                      {s: tag[s] for s in surfaces})


@pytest.mark.parametrize("component", ["drum", "shoe"])
@pytest.mark.parametrize("suffix", list(FORMATS))
def test_a_built_mesh_written_and_read_back_is_the_same_mesh(tmp_path, component, suffix):
    """The coarse drum and shoe written in mm by meshio as Abaqus, Nastran, gmsh and VTK files and
    read back: the same nodes (1e-15 m; Nastran's 11 significant digits: 1e-11 m), the same
    tetra10 connectivity in the same node order, the same volume and surface groups."""
    built = coarse_mesh(component)
    path = write_component_mesh(built, tmp_path / f"{component}{suffix}", units="mm")
    read = read_component_mesh(component, _source(path, component, FORMATS[suffix]))
    assert np.abs(read.nodes - built.nodes).max() < (1e-11 if suffix == ".bdf" else 1e-15)
    assert np.array_equal(read.elements, built.elements)
    assert {k: v.tolist() for k, v in read.regions.items()} == {k: v.tolist() for k, v in built.regions.items()}
    for name, faces in built.surfaces.items():
        assert np.array_equal(np.unique(np.sort(read.surfaces[name][:, :3], axis=1), axis=0),
                              np.unique(np.sort(faces[:, :3], axis=1), axis=0)), name
        assert np.array_equal(np.unique(read.surfaces[name]), np.unique(faces)), name  # mid nodes too


def _imported_case(tmp_path, drum_suffix=".inp", shoe_suffix=".bdf", base=ROM_CASE):
    """``base`` with its coarse drum and shoe imported from files, written beside a case file
    that names them by relative paths."""
    write_component_mesh(coarse_mesh("drum"), tmp_path / f"drum{drum_suffix}", units="mm")
    write_component_mesh(coarse_mesh("shoe"), tmp_path / f"shoe{shoe_suffix}", units="mm")
    groups = {}
    for component, suffix in (("drum", drum_suffix), ("shoe", shoe_suffix)):
        s = _source(tmp_path, component, FORMATS[suffix])
        g = {**(s.volumes or {}), **s.surfaces}
        groups[component] = "{ " + ", ".join(f'{k} = "{v}"' for k, v in g.items()) + " }"
    text = dumps_case(base)
    for component, suffix in (("drum", drum_suffix), ("shoe", shoe_suffix)):
        text = with_fields(text, component, {"mesh": f'"{component}{suffix}"', "units": '"mm"',
                                             "groups": groups[component]})
    (tmp_path / "case.toml").write_text(text)
    return load_case(tmp_path / "case.toml")


def _same_interface(fitted, tables, length, degrees):
    """Two friction interfaces agree: radius, band centre and each lining's width, thickness and
    place to ``length`` [m], its arc and angle to ``degrees``."""
    for name in ("radius", "band_centre"):
        assert getattr(fitted, name) == pytest.approx(getattr(tables, name), rel=0, abs=length), name
    assert len(fitted.linings) == len(tables.linings)
    for a, b in zip(fitted.linings, tables.linings):
        for name in ("width", "thickness", "offset"):
            assert getattr(a, name) == pytest.approx(getattr(b, name), rel=0, abs=length), name
        assert a.arc_deg == pytest.approx(b.arc_deg, rel=0, abs=degrees)
        assert np.degrees(np.angle(np.exp(1j * (a.angle - b.angle)))) == pytest.approx(0.0, abs=degrees)


def test_the_interface_is_fitted_on_the_imported_meshes(tmp_path):
    """A case whose drum (Abaqus) and shoe (Nastran) are files named relative to the case file:
    the paths resolve against it, and the friction interface fitted on the meshes is the
    tables' (radius, width, lining thickness, band centre to 5e-11 m, arc to 1e-8 deg: the
    Nastran file's 11 significant digits); the cache key is the files' content, not their
    place."""
    case = _imported_case(tmp_path)
    assert case.drum.mesh == str(tmp_path / "drum.inp")
    fitted, tables = friction_geometry(case), friction_geometry(ROM_CASE)
    assert fitted.fitted == ("drum", "shoe") and tables.fitted == ()
    _same_interface(fitted, tables, 5e-11, 1e-8)
    key = modal_inputs(case, "drum")
    moved = tmp_path / "elsewhere"
    moved.mkdir()
    (moved / "drum.inp").write_bytes((tmp_path / "drum.inp").read_bytes())
    text = (tmp_path / "case.toml").read_text().replace('mesh = "drum.inp"', 'mesh = "elsewhere/drum.inp"')
    assert modal_inputs(loads_case(text, base=tmp_path), "drum") == key
    assert "drum" not in key and "mesh_size" not in key  # the mesh decides the geometry and the sizes


def test_a_first_order_mesh_is_made_quadratic_with_a_warning(tmp_path):
    """tetra4 (the coarse drum's corners): mid-edge nodes added at the straight edges' midpoints,
    shared between elements, with a warning that says the curved surfaces stay faceted."""
    built = coarse_mesh("drum")
    corners = np.unique(built.elements[:, :4])
    renumber = np.full(built.n_nodes, -1)
    renumber[corners] = np.arange(corners.size)
    tri = np.vstack(list(built.surfaces.values()))[:, :3]
    tags = np.concatenate([np.full(len(v), i) for i, v in enumerate(built.surfaces.values(), start=2)])
    meshio.write(tmp_path / "drum4.vtu", meshio.Mesh(
        built.nodes[corners] * 1e3, [("tetra", renumber[built.elements[:, :4]]), ("triangle", renumber[tri])],
        cell_data={"cell_tags": [np.ones(built.n_elements, int), tags]}))
    with pytest.warns(ImportWarning, match="first-order tetrahedra"):
        mesh = read_component_mesh("drum", MeshSource(tmp_path / "drum4.vtu", "mm", None,
                                                      {"clamp": "2", "friction_surface": "3"}))
    assert mesh.n_elements == built.n_elements
    edges = mesh.elements[:, [0, 1]]
    np.testing.assert_allclose(mesh.nodes[mesh.elements[:, 4]], mesh.nodes[edges].mean(axis=1), atol=1e-15)
    assert mesh.n_nodes == corners.size + np.unique(np.sort(mesh.elements[:, 4:], axis=None)).size


def _write(path, points, cells, **sets):
    meshio.write(path, meshio.Mesh(points, cells, **sets))
    return path


def test_bad_mesh_files_are_refused_naming_the_file_the_group_and_the_numbers(tmp_path):
    """Before any FE work: a missing group (the file's groups listed), an empty one, mixed
    orientation, a degenerate element, units that make the drum 344 m across, solid elements
    other than tetrahedra and hexahedra; and in the case file a missing file, an unknown or a missing role."""
    good = write_component_mesh(coarse_mesh("drum"), tmp_path / "drum.inp", units="mm")
    ok = {"clamp": "clamp", "friction_surface": "friction_surface"}
    with pytest.raises(ImportedMeshError, match=r"groups\.clamp = 'BOLTS': no such .*the file has: .*clamp"):
        read_component_mesh("drum", MeshSource(good, "mm", None, {**ok, "clamp": "BOLTS"}))
    with pytest.raises(ImportedMeshError, match=r"make the drum 344 m across"):
        read_component_mesh("drum", MeshSource(good, "m", None, ok))
    built = coarse_mesh("drum")
    vtk = built.elements[:, [0, 1, 2, 3, 4, 5, 6, 7, 9, 8]]
    flipped = vtk.copy()
    flipped[7] = flipped[7][[0, 2, 1, 3, 6, 5, 4, 7, 9, 8]]
    bad = _write(tmp_path / "inverted.vtu", built.nodes, [("tetra10", flipped)])
    with pytest.raises(ImportedMeshError, match=r"1 of 7958 elements are inverted .* element 7"):
        read_component_mesh("drum", MeshSource(bad, "m", None, {}))
    flat = built.nodes.copy()
    flat[built.elements[3, 3]] = flat[built.elements[3, :3]].mean(axis=0)
    bad = _write(tmp_path / "flat.vtu", flat, [("tetra10", vtk)])
    with pytest.raises(ImportedMeshError, match=r"degenerate element"):
        read_component_mesh("drum", MeshSource(bad, "m", None, {}))
    pyramid = _write(tmp_path / "pyramid.vtu", np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0.5, 0.5, 1]],
                                                        float) * 0.1, [("pyramid", np.arange(5)[None, :])])
    with pytest.raises(ImportedMeshError, match=r"no solid elements \(element types \['pyramid'\]; read: tetra10, .*wedge15"):
        read_component_mesh("drum", MeshSource(pyramid, "m", None, {}))
    surface_only = _write(tmp_path / "empty.inp", built.nodes * 1e3, [("tetra10", vtk)],
                          point_sets={"clamp": np.array([0]), "rub": np.unique(built.surfaces["friction_surface"])})
    with pytest.raises(ImportedMeshError, match=r"groups\.clamp = 'clamp': no boundary face of the solid lies in it"):
        read_component_mesh("drum", MeshSource(surface_only, "mm", None, {"clamp": "clamp", "friction_surface": "rub"}))
    text = dumps_case(ROM_CASE)
    with pytest.raises(CaseError, match=r"drum\.mesh = .*nowhere\.inp.*: no such file"):
        loads_case(text.replace('mesh = ""', 'mesh = "nowhere.inp"', 1), base=tmp_path)
    drum = '[drum]\nmesh = "drum.inp"\nunits = "mm"\ngroups = { clamp = "c", rubbing = "r" }\n'
    with pytest.raises(CaseError, match=r"drum\.groups = .*unknown roles \['rubbing'\]; missing roles "
                                        r"\['friction_surface'\]"):
        loads_case(drum, base=tmp_path)
    with pytest.raises(CaseError, match=r"drum\.units = 'ft': must be one of"):
        loads_case(drum.replace('"mm"', '"ft"'), base=tmp_path)


def test_a_lining_that_does_not_sit_on_the_drum_is_refused(tmp_path, capsys):
    """The imported shoe scaled by 1.01 about the drum axis: its friction face 1.6 mm off the
    drum's radius (the tolerance is 1e-3 of it): ``brakefe run`` refuses it before any FE work
    (exit 2), naming the file and both radii; the imported shoe off +x: refused, naming its
    centre."""
    from brakefe.cli import main

    shoe = coarse_mesh("shoe")
    big = ComponentMesh("shoe", shoe.nodes * [1.01, 1.01, 1.0], shoe.elements, shoe.regions, shoe.surfaces)
    _imported_case(tmp_path)
    write_component_mesh(big, tmp_path / "shoe.bdf", units="mm")
    assert main(["run", str(tmp_path / "case.toml"), "--out", str(tmp_path / "out")]) == 2
    assert re.search(r"shoe\.bdf: the lining's face is at radius 0\.1616 m, the drum's friction surface at 0\.16 m",
                     capsys.readouterr().err)
    assert not (tmp_path / "out").exists()
    turned = ComponentMesh("shoe", shoe.nodes @ np.array([[0.0, 1, 0], [-1, 0, 0], [0, 0, 1]]), shoe.elements,
                           shoe.regions, shoe.surfaces)
    write_component_mesh(turned, tmp_path / "shoe.bdf", units="mm")
    with pytest.raises(ImportedMeshError, match=r"centred at 90 deg"):
        friction_geometry(load_case(tmp_path / "case.toml"))


def test_the_nastran_drum_has_the_built_drums_modes(tmp_path):
    """The coarse drum through Nastran's 11-digit fields (the lossiest format) and back: its 20
    clamped modes' frequencies within 1e-10 of the built drum's, and each shape within 1e-7 of
    the built modes' span (mass-weighted projection; the top doublet, cut at 20, left out)."""
    from conftest import ROM_MODES, rom_modes

    from brakefe.fe.elasticity import assemble
    from brakefe.fe.modal import component_materials, component_modes

    built = rom_modes("drum", ROM_MODES)
    path = write_component_mesh(coarse_mesh("drum"), tmp_path / "drum.bdf", units="mm")
    mesh = read_component_mesh("drum", _source(path, "drum", "tags"))
    read = component_modes(mesh, component_materials(ROM_CASE, "drum"), ROM_MODES, clamp="clamp")
    np.testing.assert_allclose(np.sqrt(read.omega2), np.sqrt(built.omega2), rtol=1e-10)
    _, m = assemble(mesh, component_materials(ROM_CASE, "drum"))
    projection = built.shapes.T @ (m @ read.shapes)
    kept = 18
    assert np.abs(np.linalg.norm(projection[:, :kept], axis=0) - 1).max() < 1e-7


def _cad_case(tmp_path, base=ROM_CASE, drum_groups=None, shoe_groups=None):
    """``base`` with its drum and shoe meshed from STEP files of their built geometry (written by
    gmsh), their roles by rule."""
    from brakefe.fe.builders import write_cad

    write_cad(base, "drum", tmp_path / "drum.step")
    write_cad(base, "shoe", tmp_path / "shoe.step")
    drum = drum_groups or '{ clamp = "cylinder:0.008", friction_surface = "cylinder:0.16" }'
    shoe = shoe_groups or ('{ steel = "box:0.04,-0.15,-0.052,0.15,0.15,0.052", '
                           'lining = "box:0.07,-0.15,-0.051,0.161,0.15,0.051", friction_surface = "cylinder:0.16" }')
    text = dumps_case(base)
    for section, groups in (("drum", drum), ("shoe", shoe)):
        text = with_fields(text, section, {"cad": f'"{section}.step"', "groups": groups})
    (tmp_path / "case.toml").write_text(text)
    return load_case(tmp_path / "case.toml")


def test_step_files_are_meshed_with_their_roles_found_by_rule(tmp_path):
    """The built drum and shoe written as STEP by gmsh (in mm: the file's unit is read) and meshed
    from it at the case's sizes: the bolt holes and the friction surfaces found by
    cylinder:R, steel and lining by box; the meshed volumes within 1e-4 of the analytic solids,
    the fitted interface the tables' (1e-9 m, 1e-9 deg); the cache key is the file's content
    and the mesh size."""
    from brakefe.fe.measure import drum_volumes, mesh_volumes, shoe_volumes
    from brakefe.fe.mesh import mesh_component
    from brakefe.fe.skfem_adapter import to_skfem

    case = _cad_case(tmp_path)
    assert "ISO-10303-21" in (tmp_path / "drum.step").read_text()[:40]
    drum, shoe = mesh_component(case, "drum"), mesh_component(case, "shoe")
    assert set(drum.surfaces) == {"clamp", "friction_surface"} and set(shoe.regions) == {"steel", "lining"}
    holes = np.unique(drum.surfaces["clamp"])
    r = np.hypot(*drum.nodes[holes, :2].T)
    assert np.all(np.abs(r - case.drum.bolt_hole_pitch_radius) <= case.drum.bolt_hole_diameter / 2 + 1e-9)
    for mesh, exact in ((drum, drum_volumes(ROM_CASE)), (shoe, shoe_volumes(ROM_CASE))):
        measured = mesh_volumes(to_skfem(mesh))
        for group, volume in exact.items():
            assert measured[group] == pytest.approx(volume, rel=1e-4), group
    fitted, tables = friction_geometry(case), friction_geometry(ROM_CASE)
    _same_interface(fitted, tables, 1e-9, 1e-9)
    key = modal_inputs(case, "drum")
    assert "cad_file" in key and key["mesh_size"] == ROM_CASE.mesh.drum_size and "drum" not in key


def test_bad_cad_input_is_refused_naming_the_rule_and_the_file(tmp_path):
    """A rule that selects nothing (the file's entities listed), a malformed rule, solids in no
    volume role, a mesh and a CAD file at once, a CAD file of another kind."""
    from brakefe.fe.mesh import mesh_component

    case = _cad_case(tmp_path, drum_groups='{ clamp = "cylinder:0.009", friction_surface = "cylinder:0.16" }')
    with pytest.raises(ImportedMeshError, match=r"drum\.step: groups\.clamp = 'cylinder:0\.009' selects no surface"):
        mesh_component(case, "drum")
    case = _cad_case(tmp_path, drum_groups='{ clamp = "box:1,2", friction_surface = "cylinder:0.16" }')
    with pytest.raises(ImportedMeshError, match=r"expected cylinder:R or box:X0,Y0,Z0,X1,Y1,Z1"):
        mesh_component(case, "drum")
    case = _cad_case(tmp_path, shoe_groups='{ steel = "box:0,0,0,0,0,0", lining = "box:0.07,-0.15,-0.051,0.161,0.15,'
                                           '0.051", friction_surface = "cylinder:0.16" }')
    with pytest.raises(ImportedMeshError, match=r"groups\.steel = 'box:0,0,0,0,0,0' selects no solid \(the file's "
                                                r"solids: \d+ "):
        mesh_component(case, "shoe")
    (tmp_path / "drum.igs").write_text("x")
    base = '[drum]\ngroups = { clamp = "c", friction_surface = "f" }\n'
    with pytest.raises(CaseError, match=r"drum\.mesh = .* and drum\.cad = .*: give one of them"):
        loads_case(base + 'mesh = "drum.step"\ncad = "drum.step"\n', base=tmp_path)
    (tmp_path / "drum.stl").write_text("x")
    with pytest.raises(CaseError, match=r"drum\.cad = .*drum\.stl.*: a CAD file is one of \.step"):
        loads_case(base + 'cad = "drum.stl"\n', base=tmp_path)


@pytest.mark.slow
def test_a_cad_drum_has_the_built_drums_modes_within_the_mesh_error(tmp_path):
    """The coarse drum meshed from its STEP (a mesh of its own, not the built one's half-turn
    copy): each of its 20 clamped frequencies differs from the built mesh's by less than the
    built mesh changes them under one refinement (0.03 -> 0.02 m), i.e. within the mesh error."""
    from conftest import ROM_MODES, rom_modes

    from brakefe.fe.mesh import mesh_component
    from brakefe.fe.modal import component_materials, component_modes
    from brakefe.params import with_overrides

    case = _cad_case(tmp_path)
    materials = component_materials(ROM_CASE, "drum")
    cad = component_modes(mesh_component(case, "drum"), materials, ROM_MODES, clamp="clamp")
    built = rom_modes("drum", ROM_MODES)
    coarser = component_modes(mesh_component(with_overrides(ROM_CASE, ["mesh.drum_size=0.03"]), "drum"), materials,
                              ROM_MODES, clamp="clamp")
    f_cad, f_built, f_coarse = (np.sqrt(m.omega2) for m in (cad, built, coarser))
    difference = np.abs(f_cad / f_built - 1)
    refinement = np.abs(f_coarse / f_built - 1)
    assert difference.max() < refinement.max() and np.median(difference) < np.median(refinement), \
        (difference.max(), refinement.max())

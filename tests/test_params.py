"""The case: defaults = geometry/huang2006.toml, validation errors, TOML round trip, overrides."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest

from brakefe.params import (
    Case,
    CaseError,
    DrumGeometry,
    LiningMaterial,
    dump_case,
    dumps_case,
    load_case,
    loads_case,
    with_overrides,
)

GEOMETRY = Path(__file__).resolve().parents[1] / "geometry"


def test_nominal_file_equals_package_defaults():
    assert load_case(GEOMETRY / "huang2006.toml") == Case()


def test_paper_table_values():
    c = Case()
    table1 = [
        c.drum.inner_radius, c.drum.ring_width, c.drum.ring_thickness, c.drum.cap_thickness,
        c.drum.cap_inner_radius, c.shoe.arc_deg, c.shoe.table_width, c.shoe.table_thickness,
        c.shoe.rib_width, c.shoe.rib_height, c.lining.arc_deg, c.lining.width, c.lining.thickness,
    ]
    assert table1 == [0.160, 0.148, 0.012, 0.009, 0.075, 132.8, 0.102, 0.0038, 0.006, 0.032,
                      120.0, 0.1, 0.011]
    table2 = [c.drum_material.density, c.drum_material.youngs_modulus, c.shoe_material.density,
              c.shoe_material.youngs_modulus, c.lining_material.density,
              c.lining_material.youngs_modulus_r]
    assert table2 == [7250.0, 1.1e11, 7860.0, 2.1e11, 1650.0, 2.1e8]


def test_every_case_file_loads():
    for path in GEOMETRY.glob("*.toml"):
        load_case(path)


def test_toml_round_trip(tmp_path):
    case = with_overrides(Case(), ["drum.bolt_hole_count=4", "lining_material.model=isotropic",
                                   "placement.shoe_angles_deg=[10.0, 190.0]"])
    assert loads_case(dumps_case(case)) == case
    dump_case(case, tmp_path / "c.toml")
    assert load_case(tmp_path / "c.toml") == case


def test_every_field_documented_in_geometry_readme():
    readme = (GEOMETRY / "README.md").read_text()
    for section in dataclasses.fields(Case):
        for f in dataclasses.fields(getattr(Case(), section.name)):
            key = f"{section.name}.{f.name}"
            assert f"`{key}`" in readme, key
            if "ASSUMED" in f.metadata["doc"]:
                row = next(line for line in readme.splitlines() if line.startswith(f"| `{key}`"))
                assert "ASSUMED" in row, key


BAD = [
    (["drum.inner_radius=-0.1"], r"drum\.inner_radius = -0\.1 \[m\]: must be > 0"),
    (["shoe.rib_height=0"], r"shoe\.rib_height = 0\.0 \[m\]: must be > 0"),
    (["lining.thickness=-0.011"], r"lining\.thickness"),
    (["lining.arc_deg=140"], r"lining\.arc_deg = 140\.0 \[deg\]: must not exceed shoe\.arc_deg"),
    (["lining.width=0.11"], r"lining\.width = 0\.11 \[m\]: must not exceed shoe\.table_width"),
    (["shoe.table_outer_radius=0.148"], r"leaves a gap to the drum"),
    (["shoe.table_outer_radius=0.1495"], r"leaves an overlap with the drum"),
    (["lining.thickness=0.012"], r"leaves an overlap with the drum"),
    (["drum.bolt_hole_count=50"], r"drum\.bolt_hole_count = 50: .*overlap each other.*at most 43 holes"),
    (["drum.bolt_hole_pitch_radius=0.08"], r"the holes leave the cap"),
    (["drum.bolt_hole_pitch_radius=0.168"], r"the holes leave the cap"),
    (["drum.bolt_hole_diameter=0.2"], r"the holes leave the cap"),
    (["drum_material.poisson_ratio=0.5"], r"drum_material\.poisson_ratio = 0\.5: must lie in \(-1, 0\.5\)"),
    (["shoe_material.poisson_ratio=-1.0"], r"must lie in \(-1, 0\.5\)"),
    (["lining_material.poisson_ratio_thetaz=0.7"], r"poisson_ratio_thetaz"),
    (["lining_material.poisson_ratio_rtheta=0.3"], r"not positive definite"),
    (["lining_material.model=plastic"], r"must be one of 'orthotropic', 'isotropic'"),
    (["drum.bolt_hole_count=2.5"], r"drum\.bolt_hole_count = 2\.5: expected an integer"),
    (["drum.inner_radius=big"], r"drum\.inner_radius = 'big': expected a number"),
    (["drum.cap_outer_radius=0.18"], r"must not exceed the ring outer radius"),
    (["placement.shoe_angles_deg=[0.0, 100.0]"], r"the shoes overlap"),
    (["placement.axial_offset=0.03"], r"the shoe leaves the drum ring"),
    (["analysis.mu_min=0.6"], r"analysis\.mu_min = 0\.6: must be smaller than analysis\.mu_max"),
    (["drum.inner_radiuss=0.2"], r"unknown key drum\.inner_radiuss \(did you mean 'inner_radius'\?\)"),
    (["drums.inner_radius=0.2"], r"unknown table \[drums\] \(did you mean 'drum'\?\)"),
    (["drum.inner_radius"], r"expected section\.key=value"),
]


@pytest.mark.parametrize("overrides, message", BAD)
def test_bad_input_names_field_and_rule(overrides, message):
    with pytest.raises(CaseError, match=message):
        with_overrides(Case(), overrides)


def test_unknown_toml_key_names_file_and_closest_key(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text("[lining]\nthicknes = 0.011\n")
    with pytest.raises(CaseError, match=r"bad\.toml: unknown key lining\.thicknes \(did you mean 'thickness'\?\)"):
        load_case(path)


def test_toml_syntax_error_names_file_and_line(tmp_path):
    path = tmp_path / "broken.toml"
    path.write_text("[drum]\ninner_radius = 0.16\nring_width = = 2\n")
    with pytest.raises(CaseError, match=r"broken\.toml: TOML syntax error: .*line 3"):
        load_case(path)


def test_dataclasses_are_frozen_and_validate_on_construction():
    with pytest.raises(dataclasses.FrozenInstanceError):
        Case().drum.inner_radius = 1.0  # type: ignore[misc]
    with pytest.raises(CaseError, match="drum.ring_width"):
        DrumGeometry(ring_width=0.0)
    assert LiningMaterial(model="isotropic", poisson_ratio_rtheta=0.45).model == "isotropic"


def test_failed_dump_writes_nothing(tmp_path, monkeypatch):
    import brakefe.params as params

    def boom(case):
        raise RuntimeError("interrupted")

    monkeypatch.setattr(params, "dumps_case", boom)
    with pytest.raises(RuntimeError):
        dump_case(Case(), tmp_path / "c.toml")
    assert list(tmp_path.iterdir()) == []

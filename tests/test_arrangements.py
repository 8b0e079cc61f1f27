"""Shoe arrangements as supports (``placement.arrangement``): the springs each one puts where,
and a leading-trailing brake against its mirror image with the rotation reversed.

Independent truth for the mirror test: the mirror image of a brake (y -> -y: its meshes
reflected, its cylinder moved to the mirrored pair, its rotation reversed) is the same physical
system, so its instabilities are the brake's to solver tolerance.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from conftest import with_fields

from brakefe.fom.drum_brake import drum_brake
from brakefe.params import Case, CaseError, dumps_case, load_case, loads_case, with_overrides

GEOMETRY = Path(__file__).resolve().parents[1] / "geometry"


def _springs(case: Case) -> dict[str, list[tuple]]:
    """Support term -> its springs as (direction, (part, node set), ...)."""
    return {s.term: sorted((sp.direction, *((e.part, e.node_set) for e in sp.ends)) for sp in s.springs)
            for s in drum_brake(case).supports}


def test_each_arrangement_puts_its_cylinders_anchors_and_adjuster_where_it_says():
    """Shoes at 0 and 180 deg: shoe1's rib_end_plus faces shoe2's rib_end_minus at 90 deg, shoe2's
    rib_end_plus faces shoe1's rib_end_minus at 270 deg."""
    top = ("chord", ("shoe1", "rib_end_plus"), ("shoe2", "rib_end_minus"))
    bottom = ("chord", ("shoe2", "rib_end_plus"), ("shoe1", "rib_end_minus"))

    def anchors(*ends):
        return sorted((d, e) for e in ends for d in ("radial", "tangential"))

    paper = _springs(Case())
    assert paper["hydraulic"] == sorted([top, bottom]) and "anchor" not in paper
    simplex = _springs(with_overrides(Case(), ["placement.arrangement=leading-trailing"]))
    assert simplex["hydraulic"] == [top]
    assert simplex["anchor"] == anchors(("shoe2", "rib_end_plus"), ("shoe1", "rib_end_minus"))
    mirrored = _springs(with_overrides(Case(), ["placement.arrangement=leading-trailing",
                                                "placement.cylinder_angle_deg=270"]))
    assert mirrored["hydraulic"] == [bottom]
    for rotation, heel, toe in (("ccw", "rib_end_plus", "rib_end_minus"), ("cw", "rib_end_minus", "rib_end_plus")):
        duplex = _springs(with_overrides(Case(), ["placement.arrangement=duplex", f"placement.rotation={rotation}"]))
        assert duplex["hydraulic"] == sorted(("tangential", (s, toe)) for s in ("shoe1", "shoe2"))
        assert duplex["anchor"] == anchors(("shoe1", heel), ("shoe2", heel))
    servo = _springs(with_overrides(Case(), ["placement.arrangement=duo-servo"]))
    assert servo["hydraulic"] == [top] and servo["adjuster"] == [bottom]
    assert servo["anchor"] == anchors(("shoe1", "rib_end_plus"), ("shoe2", "rib_end_minus"))
    for name in ("leading_trailing", "duplex", "duo_servo"):
        case = load_case(GEOMETRY / f"{name}.toml")
        assert case.placement.arrangement == name.replace("_", "-") and case.supports.anchor_stiffness == 1e8
    with pytest.raises(CaseError, match=r"placement\.arrangement = 'simplex': must be one of 'duo-duplex'"):
        with_overrides(Case(), ["placement.arrangement=simplex"])


@pytest.mark.slow
def test_a_leading_trailing_brake_and_its_mirror_image_turning_the_other_way_have_the_same_instabilities(tmp_path):
    """The coarse leading-trailing brake (cylinder at 90 deg, ccw; a brake without the half-turn
    symmetry, solved whole) and its mirror image y -> -y (meshes reflected, written and read
    back as Abaqus files; cylinder at 270 deg; cw): the same instabilities -- pairs, convergence --
    with mu_cr to 1e-6 and frequencies to 1e-8 (measured 1.4e-8 and 4e-10); the brake turning
    the other way without the mirror is another brake (its lowest onset moves by a third)."""
    from brakefe.fe.component_mesh import ComponentMesh
    from brakefe.fe.imported import write_component_mesh
    from brakefe.fe.mesh import mesh_component
    from brakefe.study.evaluation import evaluate
    from brakefe.study.stage import model_stage

    coarse = ["mesh.drum_size=0.03", "mesh.shoe_size=0.02", "modal.drum_modes=16", "modal.shoe_modes=16",
              "contact.n_theta=40", "contact.n_z=8", "analysis.mu_steps=201", "analysis.k_sweep_steps=4",
              "analysis.sweep_mu_steps=21", "analysis.basis_check_modes=24", "analysis.full_order_modes=120"]
    base = with_overrides(load_case(GEOMETRY / "leading_trailing.toml"), coarse)
    groups = {"drum": '{ clamp = "clamp", friction_surface = "friction_surface" }',
              "shoe": '{ steel = "steel", lining = "lining", friction_surface = "friction_surface" }'}
    rows = {}
    for name, flip, extra in (("brake", 1.0, []), ("mirror", -1.0, ["placement.rotation=cw",
                                                                      "placement.cylinder_angle_deg=270"]),
                              ("reversed", 1.0, ["placement.rotation=cw"])):
        text = dumps_case(base)
        for component in ("drum", "shoe"):
            m = mesh_component(base, component)
            path = write_component_mesh(ComponentMesh(component, m.nodes * [1.0, flip, 1.0], m.elements, m.regions,
                                                      m.surfaces), tmp_path / f"{component}_{name}.inp")
            text = with_fields(text, component, {"mesh": f'"{path}"', "groups": groups[component]})
        case = with_overrides(loads_case(text), extra)
        rows[name] = evaluate(case, model_stage(case, str(tmp_path / "cache"))).checks.rows
    brake, mirror = rows["brake"], rows["mirror"]
    assert len(brake) == len(mirror) >= 5
    for a, b in zip(brake, mirror):
        assert (a["modes"], a["converged"]) == (b["modes"], b["converged"])
        assert a["mu_cr"] == pytest.approx(b["mu_cr"], rel=1e-6)
        assert a["frequency_hz"] == pytest.approx(b["frequency_hz"], rel=1e-8)
    assert abs(rows["reversed"][0]["mu_cr"] / brake[0]["mu_cr"] - 1) > 0.1


@pytest.mark.slow
@pytest.mark.parametrize("name", ["leading_trailing", "duplex", "duo_servo"])
def test_each_example_arrangement_runs_end_to_end(name, tmp_path, monkeypatch):
    """``brakefe run geometry/<arrangement>.toml`` on the coarse meshes: a trusted report like the
    paper's brake, its case showing the arrangement and the supports' stiffnesses."""
    import json

    from brakefe.cli import main

    monkeypatch.setenv("BRAKEFE_CACHE_DIR", str(tmp_path / "cache"))
    coarse = [v for s in ("mesh.drum_size=0.03", "mesh.shoe_size=0.02", "contact.n_theta=40", "contact.n_z=8",
                          "analysis.mu_steps=201", "analysis.k_sweep_steps=4", "analysis.full_order_modes=120")
              for v in ("--set", s)]
    assert main(["run", str(GEOMETRY / f"{name}.toml"), *coarse, "--out", str(tmp_path / "out")]) == 0
    s = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert s["case"]["placement"]["arrangement"] == name.replace("_", "-")
    assert s["instabilities"] and all("checks" in r for r in s["instabilities"])
    page = (tmp_path / "out" / "report.html").read_text()
    assert page.index("id='verdict'") < page.index("The case at a glance")

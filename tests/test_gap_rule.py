"""Where the gap rule's number comes from (issue #40, item 7): GAP_RULE was measured once, on the
nominal drum brake's meshes refined x 0.8 (README, "Mesh convergence of the instabilities"); every
other brake applies it unmeasured, and summary.json and the report say which."""

from __future__ import annotations

import html
import json
from pathlib import Path

import pytest

from brakefe.params import Case, load_case, with_overrides
from brakefe.study.trust import GAP_RULE, gap_rule_record

GEOMETRY = Path(__file__).resolve().parents[1] / "geometry"
NOMINAL = load_case(GEOMETRY / "huang2006.toml")


@pytest.mark.parametrize("case", [
    NOMINAL,
    Case(),  # the package defaults: the same brake
    # what the meshes' error does not depend on: the basis, the mode counts, the contact grid
    with_overrides(NOMINAL, ["analysis.basis=paper", "modal.drum_modes=80", "modal.shoe_modes=60",
                             "contact.n_theta=80", "contact.n_z=16"]),
])
def test_the_gap_rule_was_measured_for_the_nominal_drum_brakes_meshes(case):
    rule = gap_rule_record(case)
    assert rule["value"] == GAP_RULE
    assert rule["measured_for_this_brake"] is True and rule["differs"] == []
    assert "geometry/huang2006.toml" in rule["source"] and rule["source"] in rule["statement"]
    assert "NOT measured" not in rule["statement"]
    json.dumps(rule)  # summary.json's trust.gap_rule


@pytest.mark.parametrize("case, differs", [
    (with_overrides(NOMINAL, ["mesh.drum_size=0.008"]), ["drum: mesh.drum_size"]),
    (with_overrides(NOMINAL, ["mesh.drum_size=0.008", "mesh.shoe_size=0.0048"]),
     ["drum: mesh.drum_size", "shoe: mesh.shoe_size"]),
    (with_overrides(NOMINAL, ["shoe.rib_height=0.031"]), ["shoe: [shoe]"]),
    (load_case(GEOMETRY / "disc_brake.toml"), ["brake.kind = 'disc'"]),
])
def test_any_other_brake_applies_the_nominal_drums_gap_rule_unmeasured(case, differs):
    """A changed mesh size or geometry, a disc brake: not the brake the rule was measured on, and
    the record names what differs."""
    rule = gap_rule_record(case)
    assert rule["value"] == GAP_RULE
    assert rule["measured_for_this_brake"] is False and rule["differs"] == differs
    assert "NOT measured for this brake" in rule["statement"]
    assert all(d in rule["statement"] for d in differs)


@pytest.mark.slow
def test_summary_and_report_state_where_the_gap_rule_comes_from(tmp_path, monkeypatch):
    """``brakefe run`` on a coarse disc brake (paper's basis, 20 s): summary.json's trust section
    says the gap rule was not measured for it, and the report shows that statement (marked); the
    report of a summary whose rule was measured shows that one, unmarked."""
    from brakefe.cli import main
    from brakefe.output.report import write_report

    monkeypatch.setenv("BRAKEFE_CACHE_DIR", str(tmp_path / "cache"))
    out = tmp_path / "out"
    assert main(["run", str(GEOMETRY / "disc_brake.toml"), "--set", "mesh.disc_size=0.015",
                 "--set", "mesh.pad_size=0.01", "--set", "contact.n_theta=12", "--set", "contact.n_r=4",
                 "--set", "modal.disc_modes=10", "--set", "modal.pad_modes=8", "--set", "analysis.basis=paper",
                 "--set", "analysis.full_order_modes=0", "--set", "analysis.k_sweep_steps=2",
                 "--out", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text())
    rule = summary["trust"]["gap_rule"]
    assert rule["measured_for_this_brake"] is False and rule["differs"] == ["brake.kind = 'disc'"]
    page = (out / "report.html").read_text()
    assert f"<span id='gap-rule' class=warn>Its {html.escape(rule['statement'])}.</span>" in page
    summary["trust"]["gap_rule"] = gap_rule_record(NOMINAL)
    page = write_report(summary, out).read_text()
    assert f"<span id='gap-rule'>Its {html.escape(summary['trust']['gap_rule']['statement'])}.</span>" in page

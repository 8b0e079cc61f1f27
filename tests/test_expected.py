"""The console's expectation of each long stage (brakefe.study.expected): from the nominal brake's
figures before any measurement, from the last measurement after one, scaled by the work's size."""

from __future__ import annotations

import json

import pytest

from brakefe.params import Case, with_overrides
from brakefe.study import expected


def test_a_stage_is_expected_from_the_nominal_figures_then_from_the_last_run(tmp_path):
    nominal = Case()
    assert expected.work_size(nominal) == pytest.approx(expected.NOMINAL["size"], rel=1e-3)
    seconds, source = expected.expected_seconds("model", nominal, tmp_path)
    assert seconds == pytest.approx(expected.NOMINAL["model"], rel=1e-3) and "nominal" in source
    coarse = with_overrides(nominal, ["mesh.drum_size=0.03", "mesh.shoe_size=0.02"])
    ratio = expected.work_size(coarse) / expected.work_size(nominal)
    assert 0 < ratio < 0.2  # the coarse meshes: far less work, and less time, but not in proportion
    seconds, _ = expected.expected_seconds("model", coarse, tmp_path)
    scaled = expected.NOMINAL["model"] * (expected.work_size(coarse) / expected.NOMINAL["size"]) ** expected.SCALING
    assert seconds == pytest.approx(scaled, rel=1e-12)
    expected.record_seconds("model", coarse, 12.0, tmp_path)
    seconds, source = expected.expected_seconds("model", coarse, tmp_path)
    assert seconds == pytest.approx(12.0) and "last run" in source
    assert json.loads((tmp_path / expected.FILE).read_text())["model"]["seconds"] == 12.0
    assert expected.expected_seconds("outputs", coarse, tmp_path) is None
    assert expected.expectation_text("outputs", coarse, tmp_path) == ""
    assert "from the cache" in expected.expectation_text("model", coarse, tmp_path, cached=True)
    assert "expected about 12 s" in expected.expectation_text("model", coarse, tmp_path)


def test_an_unwritable_cache_keeps_no_figure_and_the_run_goes_on(tmp_path):
    blocked = tmp_path / "file"
    blocked.write_text("not a folder")
    expected.record_seconds("model", Case(), 1.0, blocked)  # no error
    assert expected.expected_seconds("model", Case(), blocked)[1].startswith("the nominal")

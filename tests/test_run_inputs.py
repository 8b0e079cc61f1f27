"""``brakefe run`` refuses a case file it cannot use before any work (no model: the fast suite)."""

from __future__ import annotations

import pytest

from brakefe.cli import main


@pytest.mark.parametrize(
    "text, message",
    [
        ("[drum\ninner_radius = 0.16\n", "TOML syntax error"),
        ("[drum]\ninner_radus = 0.16\n", "unknown key drum.inner_radus (did you mean 'inner_radius'?)"),
        ("[lining]\narc_deg = 200.0\n", "lining.arc_deg = 200.0 [deg]: must not exceed shoe.arc_deg"),
    ],
)
def test_bad_case_files_fail_before_any_work(tmp_path, capsys, text, message):
    case = tmp_path / "bad.toml"
    case.write_text(text)
    out = tmp_path / "results"
    assert main(["run", str(case), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert message in err and "bad.toml" in err
    assert not out.exists()

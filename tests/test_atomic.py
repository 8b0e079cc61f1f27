"""Results folders are all-or-nothing: the old results stay complete until the new ones are."""

from __future__ import annotations

import json
import os

import pytest

from brakefe.atomic import MARKER, OutputError, check_results_folder, results_folder


def _files(path):
    return sorted(str(p.relative_to(path)) for p in path.rglob("*"))


def test_a_finished_run_replaces_the_folder_as_a_whole(tmp_path):
    out = tmp_path / "results"
    with results_folder(out, "run", "1") as tmp:
        (tmp / "old.txt").write_text("old")
        (tmp / "sub").mkdir()
        (tmp / "sub" / "stale.csv").write_text("stale")
    with results_folder(out, "run", "1") as tmp:
        (tmp / "new.txt").write_text("new")
    assert _files(out) == [MARKER, "new.txt"]  # no stale file of the earlier run
    assert json.loads((out / MARKER).read_text()) == {"command": "run", "version": "1"}
    assert _files(tmp_path) == ["results"] + [f"results/{f}" for f in _files(out)]


@pytest.mark.parametrize("failure", [KeyboardInterrupt, RuntimeError])
def test_an_interrupted_or_failed_run_leaves_the_old_results(tmp_path, failure):
    out = tmp_path / "results"
    with results_folder(out, "run") as tmp:
        (tmp / "summary.json").write_text("{}")
    before = {f: (out / f).read_bytes() for f in _files(out)}
    with pytest.raises(failure):
        with results_folder(out, "run") as tmp:
            (tmp / "summary.json").write_text('{"half": true}')
            (tmp / "new.npz").write_bytes(b"x")
            raise failure()
    assert {f: (out / f).read_bytes() for f in _files(out)} == before
    assert _files(tmp_path) == ["results"] + [f"results/{f}" for f in before]  # no temporary left


def test_leftovers_of_a_killed_process_are_removed(tmp_path):
    dead = 2**22 + 12345  # above the default pid_max: no such process
    left = tmp_path / f".results.new-{dead}-abc"
    left.mkdir()
    (left / "partial.vtu").write_text("x")
    mine = tmp_path / f".results.new-{os.getpid()}-def"  # a live process's: kept
    mine.mkdir()
    with results_folder(tmp_path / "results", "run"):
        pass
    assert not left.exists() and mine.exists()


def test_folders_that_cannot_be_replaced_are_refused(tmp_path):
    (tmp_path / "file").write_text("x")
    with pytest.raises(OutputError, match="is a file"):
        check_results_folder(tmp_path / "file", "run")
    (tmp_path / "mine").mkdir()
    (tmp_path / "mine" / "thesis.tex").write_text("x")
    with pytest.raises(OutputError, match="holds files brakefe did not write"):
        check_results_folder(tmp_path / "mine", "run")
    with results_folder(tmp_path / "sweep", "sweep"):
        pass
    with pytest.raises(OutputError, match="holds the results of 'brakefe sweep'"):
        check_results_folder(tmp_path / "sweep", "map")
    (tmp_path / "empty").mkdir()
    assert check_results_folder(tmp_path / "empty", "run") == tmp_path / "empty"
    with pytest.raises(OutputError, match="cannot write in"):
        check_results_folder(tmp_path / "file" / "results", "run")

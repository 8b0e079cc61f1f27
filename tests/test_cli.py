"""The command line, in-process (main(argv)) and as the installed console script."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import meshio
import pytest

from brakefe.cli import main


def test_mesh_command_writes_msh_with_groups(tmp_path, capsys):
    out = tmp_path / "shoe.msh"
    assert main(["mesh", "--component", "shoe", "--set", "mesh.shoe_size=0.012", "--out", str(out)]) == 0
    assert "wrote" in capsys.readouterr().out
    m = meshio.read(out)
    assert {"steel", "lining", "friction_surface"} <= set(m.field_data)


def test_mesh_command_writes_vtu_for_a_case_file(tmp_path):
    case = tmp_path / "case.toml"
    case.write_text("[mesh]\ndrum_size = 0.02\n[drum]\nbolt_hole_count = 4\n")
    out = tmp_path / "drum.vtu"
    assert main(["mesh", str(case), "--component", "drum", "--out", str(out)]) == 0
    assert len(meshio.read(out).cells_dict["tetra10"]) > 0


@pytest.mark.parametrize(
    "argv, message",
    [
        (["--set", "drum.bolt_hole_count=0"], "drum.bolt_hole_count = 0: must be an integer >= 1"),
        (["--set", "drum.bolt_hole_cont=4"], "did you mean 'bolt_hole_count'"),
        (["--out", "x.stl"], "extension must be .msh or .vtu"),
        (["missing.toml"], "cannot read case file"),
    ],
)
def test_mesh_command_bad_input(tmp_path, capsys, monkeypatch, argv, message):
    monkeypatch.chdir(tmp_path)
    assert main(["mesh", "--component", "drum", *argv]) == 2
    assert message in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


def test_usage_errors_return_nonzero(capsys):
    assert main(["mesh", "--component", "pad"]) == 2
    assert main([]) == 2
    assert main(["--version"]) == 0


def test_console_script_and_module(tmp_path):
    beside = Path(sys.executable).with_name("brakefe")  # the environment running the tests
    exe = str(beside) if beside.exists() else shutil.which("brakefe")
    assert exe is not None, "console script 'brakefe' is not installed"
    out = tmp_path / "shoe.msh"
    run = subprocess.run(
        [exe, "mesh", "--component", "shoe", "--set", "mesh.shoe_size=0.015", "--out", str(out)],
        capture_output=True, text=True, check=False,
    )
    assert run.returncode == 0, run.stderr
    assert out.is_file()
    run = subprocess.run([sys.executable, "-m", "brakefe", "--help"], capture_output=True, text=True)
    assert run.returncode == 0 and "mesh" in run.stdout


def test_modes_command_writes_npz_msh_vtu(tmp_path, monkeypatch, capsys):
    import numpy as np

    monkeypatch.setenv("BRAKEFE_CACHE_DIR", str(tmp_path / "cache"))
    out = tmp_path / "shoe"
    argv = ["modes", "--component", "shoe", "--set", "mesh.shoe_size=0.02",
            "--set", "modal.shoe_modes=10", "--out", str(out)]
    assert main(argv) == 0
    assert "10 modes (6 rigid-body)" in capsys.readouterr().out
    with np.load(out / "modes.npz") as data:
        f, shapes = data["frequencies_hz"], data["shapes"]
    assert f.shape == (10,) and shapes.shape[1:] == (3, 10) and np.all(f[:6] == 0)
    m = meshio.read(out / "modes.vtu")
    assert len([k for k in m.point_data if k.startswith("mode_")]) == 10
    assert {"steel", "lining", "friction_surface"} <= set(meshio.read(out / "mesh.msh").field_data)
    assert main(argv) == 0  # second run from the cache
    assert "from cache" in capsys.readouterr().err


def test_convergence_command(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("BRAKEFE_CACHE_DIR", str(tmp_path / "cache"))
    out = tmp_path / "conv"
    argv = ["convergence", "--component", "drum", "--sizes", "0.04,0.03,0.024",
            "--set", "modal.drum_modes=6", "--out", str(out)]
    assert main(argv) == 0
    lines = (out / "convergence.csv").read_text().splitlines()
    assert lines[0].startswith("mode,f_40mm_hz,f_30mm_hz,f_24mm_hz") and len(lines) == 7
    assert (out / "convergence.png").stat().st_size > 1000
    assert "largest relative change" in capsys.readouterr().out
    assert main(["convergence", "--component", "drum", "--sizes", "0.04", "--out", str(out)]) == 2

"""The command line, in-process (main(argv)) and as the installed console script."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import meshio
import pytest
from conftest import descendants, interruptible, source_env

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
        (["--out", "x.stl"], "extension must be one of .msh, .vtu, .inp, .bdf, .step, .brep"),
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
        capture_output=True, text=True, check=False, env=source_env(dict(os.environ)),
    )
    assert run.returncode == 0, run.stderr
    assert out.is_file()
    run = subprocess.run([sys.executable, "-m", "brakefe", "--help"], capture_output=True, text=True,
                         env=source_env(dict(os.environ)))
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
    assert (out / "modes.csv").read_text().splitlines()[0] == "mode,frequency_hz"  # a stator: no diameters
    assert main(argv) == 0  # second run from the cache
    assert "from cache" in capsys.readouterr().err
    drum = tmp_path / "drum"
    assert main(["modes", "--component", "drum", "--set", "mesh.drum_size=0.03", "--set", "modal.drum_modes=6",
                 "--out", str(drum)]) == 0
    assert "nodal diameters of modes 1..: 2 2 1 1 0" in capsys.readouterr().out  # the coarse drum's doublets
    lines = (drum / "modes.csv").read_text().splitlines()
    assert lines[0] == "mode,frequency_hz,nodal_diameters,share" and len(lines) == 7


@pytest.mark.slow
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


#: Bad inputs a user can give, each refused before any work: (argv, part of the message).
BAD_INPUTS = [
    (["run", "--set", "mesh.drum_size=1e-5"],
     "mesh.drum_size = 1e-05 [m]: about 1.51e+13 elements, more than the limit of 300,000; "
     "allowed 0.00369 .. 0.054 m"),
    (["run", "--set", "mesh.drum_size=1.0"],
     "mesh.drum_size = 1.0 [m]: too coarse for the thinnest wall (drum.cap_thickness = 0.009 m)"),
    (["modes", "--component", "shoe", "--set", "mesh.shoe_size=0.05"],
     "mesh.shoe_size = 0.05 [m]: too coarse for the thinnest wall (shoe.table_thickness = 0.0038 m)"),
    (["run", "--out", "a_file"], "--out 'a_file': is a file; give a folder"),
    (["run", "--out", "a_file/results"], "cannot write in"),
    (["run", "--out", "others"], "exists and holds files brakefe did not write"),
    (["sweep", "--param", "mu", "--values", "0:0.5:11", "--out", "old_run"],
     "holds the results of 'brakefe run', which 'brakefe sweep' would replace"),
    (["sweep", "--param", "mu", "--values", "1:0:5"], "need N >= 2 and START < STOP"),
    (["sweep", "--param", "mu", "--values", "0:1:1"], "need N >= 2 and START < STOP"),
    (["sweep", "--param", "lining_stiffness", "--values", "0:1.2:3"], "lining stiffness scale k must be > 0"),
    (["map", "--k", "0.9:1.1:2", "--k-h", "5e6:1e6:3"], "need N >= 2 and 0 <= START < STOP"),
    (["run", "--set", "analysis.basis_check_modes=40"],
     "analysis.basis_check_modes = 40: must exceed the basis it checks"),
    (["run", "--set", "analysis.mu_max=-1"], "analysis.mu_max = -1"),
    (["convergence", "--component", "drum", "--sizes", "0.02,1e-5"],
     "mesh.drum_size = 1e-05 [m]: about"),
    (["convergence", "--coupled", "--sizes", "1,0.01"], "mesh.drum_size = 0.0001 [m]: about"),
    (["cea", "missing.npz"], "unreadable reduced model"),
    (["cea", "a_file"], "unreadable reduced model"),
    (["mesh", "--component", "drum", "--out", "others"], "extension must be one of .msh, .vtu, .inp, .bdf, .step, .brep"),
    (["mesh", "--component", "drum", "--out", "a_file/drum.msh"], "cannot write in"),
    (["run", "--set", "placement.shoe_angles_deg=[0, 90]"], "the shoes overlap"),
    (["run", "--set", "damping.drum_modal_ratio=1.5"], "damping.drum_modal_ratio = 1.5: must lie in [0, 1)"),
    (["run", "--set", "damping.sliding_speed=0"], "damping.sliding_speed = 0"),
    (["run", "--set", "damping.lining_pressure=-1e5"], "damping.lining_pressure = -100000.0"),
    (["sweep", "--param", "damping.friction_velocity_slope", "--values=-0.01:0:3"],
     "the slope of damping.friction_law = 'absolute_slope', and the case's law is 'linear'"),
    (["run", "--set", "damping.friction_velocity_slope=-0.05"],
     "damping.friction_velocity_slope = -0.05: used by damping.friction_law = 'absolute_slope' only"),
    (["run", "garbage.toml"], "garbage.toml: not a case file: a case is TOML text in UTF-8, and byte 0 is not UTF-8"),
    (["sweep", "garbage.toml", "--param", "mu", "--values", "0:0.5:11"], "garbage.toml: not a case file"),
    (["transient", "--mu", "0.3"], "damping.lining_pressure = 0.0: a transient needs the brake pressure"),
    (["transient", "--mu", "0.3", "--duration", "0"], "'0': expected a number > 0"),
    (["transient", "--mu", "-0.3"], "friction values must be finite and >= 0"),
    (["transient", "--mu", "0.3", "--set", "damping.lining_pressure=5e5", "--out", "old_run"],
     "holds the results of 'brakefe run', which 'brakefe transient' would replace"),
]


@pytest.mark.parametrize("argv, message", BAD_INPUTS, ids=[" ".join(a) for a, _ in BAD_INPUTS])
def test_bad_input_is_refused_before_any_work(tmp_path, capsys, monkeypatch, argv, message):
    """Exit code 2, ``brakefe: error:`` with the field and what is allowed, no traceback, and
    nothing written: no results, no cache entry, no temporary files."""
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("BRAKEFE_CACHE_DIR", str(tmp_path / "cache"))
    (tmp_path / "a_file").write_text("not a folder")
    (tmp_path / "others").mkdir()
    (tmp_path / "others" / "notes.txt").write_text("mine")
    (tmp_path / "old_run").mkdir()
    (tmp_path / "old_run" / ".brakefe-results.json").write_text('{"command": "run", "version": "0.1.0"}')
    (tmp_path / "garbage.toml").write_bytes(bytes([0xA1, 0x00, 0xFF, 0x13]) * 64)  # random bytes
    before = sorted(p.relative_to(tmp_path) for p in tmp_path.rglob("*"))
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert "brakefe: error: " in err.splitlines()[-1] and message in err and "Traceback" not in err
    assert sorted(p.relative_to(tmp_path) for p in tmp_path.rglob("*")) == before


def test_a_cache_that_cannot_be_written_costs_a_warning_not_the_results(tmp_path, capsys, monkeypatch):
    """The cache is an optimisation: a cache path that cannot hold a folder gives one warning
    naming it, and the command writes its results."""
    import brakefe.fe.store as store
    from brakefe.fe.store import CacheWarning

    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(store, "_UNWRITABLE", set())
    (tmp_path / "a_file").write_text("x")
    monkeypatch.setenv("BRAKEFE_CACHE_DIR", str(tmp_path / "a_file"))
    with pytest.warns(CacheWarning, match="cache folder .*a_file.* cannot be written .*needs [0-9.]+ MB"):
        assert main(["modes", "--component", "shoe", "--set", "mesh.shoe_size=0.02",
                     "--set", "modal.shoe_modes=8"]) == 0
    assert (tmp_path / "modes" / "modes.npz").is_file() and (tmp_path / "a_file").read_text() == "x"


def test_a_results_disk_that_fills_names_the_folder_and_the_space(tmp_path, capsys, monkeypatch):
    """ENOSPC while the results are written (simulated after 1 MB): exit 2, one line naming
    --out and the space the results need; nothing replaced, no temporary folder left."""
    import errno

    import brakefe.output.vtu as vtu

    real = vtu.atomic_savez

    def fills(path, **arrays):
        Path(path).with_name("part").write_bytes(b"\0" * 1_000_000)
        raise OSError(errno.ENOSPC, "No space left on device", str(path))

    monkeypatch.setenv("BRAKEFE_CACHE_DIR", str(tmp_path / "cache"))
    argv = ["modes", "--component", "shoe", "--set", "mesh.shoe_size=0.02", "--set", "modal.shoe_modes=8",
            "--out", str(tmp_path / "out")]
    monkeypatch.setattr(vtu, "atomic_savez", fills)
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()[-1]
    assert err.startswith(f"brakefe: error: --out '{tmp_path / 'out'}': no space left on device")
    assert "need more than the 1.0 MB written" in err and "MB free" in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["cache"]
    monkeypatch.setattr(vtu, "atomic_savez", real)


def _forked_children(pid: int) -> list[int]:
    """The live processes below ``pid`` forked from it (the same command line; Linux /proc)."""
    try:
        mine = Path(f"/proc/{pid}/cmdline").read_bytes()
        return [c for c in descendants(pid) if Path(f"/proc/{c}/cmdline").read_bytes() == mine]
    except OSError:  # a process ended meanwhile
        return []


@pytest.mark.slow
def test_ctrl_c_stops_meshing_and_its_gmsh_child(tmp_path):
    """gmsh cannot be interrupted from Python: meshing runs in a child process that is killed.
    Bound by events, not by wall time (a busy machine only makes each step slower): SIGINT once
    the mesher child runs; the command ends with 130, the child is gone and nothing is written
    (a mesh that ran to its end would have been written)."""
    import signal

    proc = subprocess.Popen([sys.executable, "-m", "brakefe", "mesh", "--component", "drum", "--set",
                             "mesh.drum_size=0.004", "--out", str(tmp_path / "drum.msh")],
                            stderr=subprocess.PIPE, text=True, env=source_env(dict(os.environ)),
                            preexec_fn=interruptible)
    try:
        children = []
        while not children and proc.poll() is None:  # imports, then the mesher's fork
            children = _forked_children(proc.pid)
            time.sleep(0.05)
        assert children and proc.poll() is None, proc.stderr.read()
        proc.send_signal(signal.SIGINT)
        code = proc.wait(timeout=120)
    finally:
        proc.kill()
    assert code == 130 and "brakefe: interrupted" in proc.stderr.read()
    for child in children:
        assert not Path(f"/proc/{child}").exists() or "zombie" in Path(f"/proc/{child}/status").read_text()
    assert list(tmp_path.iterdir()) == []


@pytest.fixture(scope="module")
def examples_cache(tmp_path_factory):
    return tmp_path_factory.mktemp("examples_cache")


@pytest.mark.slow
@pytest.mark.parametrize("script", ["fig06_friction.py", "fig09_lining_stiffness.py", "fig10_11_veering.py"])
def test_examples_run(tmp_path, examples_cache, script):
    """Every example, in its fast variant (coarse meshes, 16 modes), runs and writes its figure
    (component modes computed by the first, cached for the others)."""
    import os

    examples = Path(__file__).resolve().parents[1] / "examples"
    env = source_env({**os.environ, "BRAKEFE_CACHE_DIR": str(examples_cache)})
    run = subprocess.run([sys.executable, str(examples / script), "--fast", "--out", str(tmp_path / "out")],
                         capture_output=True, text=True, env=env, cwd=str(tmp_path), check=False)
    assert run.returncode == 0, run.stderr[-3000:]
    pictures = list((tmp_path / "out").glob("*.png"))
    assert len(pictures) == 1 and pictures[0].stat().st_size > 10_000
    assert f"wrote {pictures[0]}" in run.stdout


def test_top_level_api_is_small_and_light():
    """``import brakefe`` gives the case, the pipeline, the model and its analysis; it loads none
    of the heavy libraries until they are used (a fresh interpreter)."""
    script = (
        "import sys, brakefe\n"
        "heavy = [m for m in ('scipy', 'skfem', 'gmsh', 'pyvista', 'matplotlib') if m in sys.modules]\n"
        "assert not heavy, heavy\n"
        "from brakefe.study.pipeline import run\n"
        "from brakefe.rom.model import ReducedModel, load_model\n"
        "from brakefe.analysis.stability import stability_analysis\n"
        "assert brakefe.run is run and brakefe.ReducedModel is ReducedModel\n"
        "assert brakefe.load_model is load_model and brakefe.stability_analysis is stability_analysis\n"
        "assert set(brakefe.__all__) >= {'Case', 'load_case', 'run', 'load_model', 'stability_analysis'}\n"
    )
    run = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                         env=source_env(dict(os.environ)))
    assert run.returncode == 0, run.stderr

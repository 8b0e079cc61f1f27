"""The content-addressed mode cache: hit, miss, invalidation, corruption."""

from __future__ import annotations

import errno
import os
import re
import subprocess
import sys

import numpy as np
import pytest
from conftest import COARSE, source_env

import brakefe.fe.modal as modal
from brakefe.fe.store import CacheWarning, cache_dir, get_modes, load_modes, modal_inputs, modal_key
from brakefe.params import with_overrides

SMALL = with_overrides(
    COARSE, ["mesh.drum_size=0.03", "mesh.shoe_size=0.02", "modal.drum_modes=8", "modal.shoe_modes=10"]
)


@pytest.fixture
def counted(monkeypatch):
    """Count the modal solves get_modes really performs."""
    calls = []
    real = modal.component_modes

    def spy(mesh, *args, **kwargs):
        calls.append(mesh.name)
        return real(mesh, *args, **kwargs)

    monkeypatch.setattr(modal, "component_modes", spy)
    return calls


def test_hit_returns_identical_modes_without_solving(tmp_path, counted):
    first = get_modes(SMALL, "shoe", directory=tmp_path)
    second = get_modes(SMALL, "shoe", directory=tmp_path)
    assert counted == ["shoe"]
    np.testing.assert_array_equal(first.shapes, second.shapes)
    np.testing.assert_array_equal(first.omega2, second.omega2)
    assert second.mesh.surfaces.keys() == first.mesh.surfaces.keys()
    assert second.n_rigid == 6 and second.inputs == modal_inputs(SMALL, "shoe")
    sidecar = next(tmp_path.glob("shoe-*.json"))
    assert "lining_material" in sidecar.read_text()


def test_non_fe_parameters_never_change_the_key():
    changed = with_overrides(
        SMALL,
        ["contact.n_theta=10", "supports.hydraulic_stiffness=6.5e6", "analysis.mu_max=0.8",
         "analysis.lining_stiffness_scale=1.1", "placement.axial_offset=0.01",
         "placement.rotation=cw"],
    )
    for component in ("drum", "shoe"):
        assert modal_key(modal_inputs(changed, component)) == modal_key(modal_inputs(SMALL, component))


def test_moving_the_shoes_recomputes_the_drum_residual_vectors_only(tmp_path, counted, monkeypatch):
    """The FE stage does not depend on placement: moved shoes reuse the drum's cached modes and
    only its residual vectors (one factorisation) are made again, equal to a cold solve's."""
    residual = with_overrides(SMALL, ["modal.residual_theta_order=4", "modal.residual_z_order=2"])
    moved = with_overrides(residual, ["placement.axial_offset=0.005"])
    made = []
    real = modal.component_residuals
    monkeypatch.setattr(modal, "component_residuals", lambda *a, **k: made.append(1) or real(*a, **k))
    first = get_modes(residual, "drum", directory=tmp_path)
    again = get_modes(moved, "drum", directory=tmp_path)
    assert counted == ["drum"] and made == [1]
    assert len(list(tmp_path.glob("drum-*.npz"))) == 1 and len(list(tmp_path.glob("drum_residual-*.npz"))) == 2
    np.testing.assert_array_equal(again.shapes, first.shapes)
    cold = get_modes(moved, "drum", directory=tmp_path / "cold")
    np.testing.assert_allclose(again.residual_omega2, cold.residual_omega2, rtol=1e-9)
    np.testing.assert_allclose(again.residual_shapes, cold.residual_shapes,
                               atol=1e-9 * np.abs(cold.residual_shapes).max())
    assert get_modes(moved, "drum", directory=tmp_path).n_residual == again.n_residual
    assert counted == ["drum", "drum"] and made == [1]  # the last one entirely from the cache


def test_shoe_edit_recomputes_the_shoe_only(tmp_path, counted):
    get_modes(SMALL, "drum", directory=tmp_path)
    get_modes(SMALL, "shoe", directory=tmp_path)
    edited = with_overrides(SMALL, ["shoe.rib_height=0.03"])
    get_modes(edited, "drum", directory=tmp_path)
    get_modes(edited, "shoe", directory=tmp_path)
    assert counted == ["drum", "shoe", "shoe"]
    assert modal_key(modal_inputs(edited, "drum")) == modal_key(modal_inputs(SMALL, "drum"))
    assert modal_key(modal_inputs(edited, "shoe")) != modal_key(modal_inputs(SMALL, "shoe"))


@pytest.fixture(scope="module")
def sound_drum(tmp_path_factory):
    """A cache folder with one sound drum entry, and its modes."""
    folder = tmp_path_factory.mktemp("sound")
    return folder, get_modes(SMALL, "drum", directory=folder)


@pytest.mark.parametrize("damage", ["truncate", "flip", "garbage", "empty"])
def test_corrupt_entry_is_detected_and_rebuilt(tmp_path, counted, damage, sound_drum):
    import shutil

    folder, good = sound_drum
    for f in folder.iterdir():
        shutil.copy(f, tmp_path / f.name)
    path = next(tmp_path.glob("drum-*.npz"))
    data = path.read_bytes()
    if damage == "truncate":
        path.write_bytes(data[: len(data) // 2])
    elif damage == "flip":
        pos = len(data) // 2
        path.write_bytes(data[:pos] + bytes([data[pos] ^ 0xFF]) + data[pos + 1:])
    elif damage == "garbage":
        path.write_bytes(b"not a zip file")
    else:
        path.write_bytes(b"")
    with pytest.raises(ValueError):
        load_modes(path)
    with pytest.warns(CacheWarning, match="rebuilding corrupt cache entry"):
        rebuilt = get_modes(SMALL, "drum", directory=tmp_path)
    assert counted == ["drum"]
    np.testing.assert_allclose(rebuilt.omega2, good.omega2, rtol=1e-10)
    load_modes(path)  # the rebuilt entry is sound


def test_entry_from_other_inputs_is_rejected(tmp_path):
    get_modes(SMALL, "drum", directory=tmp_path)
    path = next(tmp_path.glob("drum-*.npz"))
    with pytest.raises(ValueError, match="made from other inputs"):
        load_modes(path, expected_inputs=modal_inputs(with_overrides(SMALL, ["drum.bolt_hole_count=4"]), "drum"))


def test_cache_location(monkeypatch, tmp_path):
    monkeypatch.setenv("BRAKEFE_CACHE_DIR", str(tmp_path / "c"))
    assert cache_dir() == tmp_path / "c"
    monkeypatch.delenv("BRAKEFE_CACHE_DIR")
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "x"))
    assert cache_dir() == tmp_path / "x" / "brakefe"


def test_key_and_sidecar_carry_the_software(tmp_path, counted, monkeypatch):
    """An entry made by other code or library versions is never used: it is rebuilt under a new
    key; each entry's .json records what made it; 'brakefe cache' lists, sizes and clears."""
    import json

    import brakefe.fe.store as store
    from brakefe.cli import main

    get_modes(SMALL, "shoe", directory=tmp_path)
    made = json.loads(next(tmp_path.glob("shoe-*.json")).read_text())["software"]
    assert set(made) == {"brakefe", "code_sha256", "numpy", "scipy", "scikit-fem", "gmsh"}
    assert made == store.software() and len(made["code_sha256"]) == 64
    other = {**store.software(), "scipy": "0.0.1"}
    real = store.software
    monkeypatch.setattr(store, "software", lambda scope="model": other if scope == "model" else real(scope))
    assert modal_key(modal_inputs(SMALL, "shoe")) != made_key(made)
    get_modes(SMALL, "shoe", directory=tmp_path)  # another scipy: solved again, a second entry
    assert counted == ["shoe", "shoe"] and len(list(tmp_path.glob("shoe-*.npz"))) == 2
    entries = store.cache_entries(tmp_path)
    assert [e.current for e in entries] == [False, True] and all(e.size > 0 for e in entries)
    monkeypatch.setenv("BRAKEFE_CACHE_DIR", str(tmp_path))
    assert main(["cache", "list"]) == 0
    assert main(["cache", "clear", "--stale"]) == 0
    assert [e.current for e in store.cache_entries(tmp_path)] == [True]
    assert main(["cache", "clear"]) == 0
    assert store.cache_entries(tmp_path) == [] and not list(tmp_path.iterdir())


def made_key(software):
    """The key the entry made by ``software`` has."""
    return modal_key({**modal_inputs(SMALL, "shoe"), "software": software})


def test_read_failure_that_is_not_corruption_is_raised_not_recomputed(tmp_path, counted, monkeypatch):
    get_modes(SMALL, "drum", directory=tmp_path)

    def denied(*args, **kwargs):
        raise PermissionError(13, "Permission denied", str(args[0]))

    monkeypatch.setattr(np, "load", denied)
    with pytest.raises(PermissionError):
        get_modes(SMALL, "drum", directory=tmp_path)
    assert counted == ["drum"]


def test_a_cache_that_cannot_be_written_warns_once_and_the_modes_are_computed(tmp_path, counted, monkeypatch):
    """No space (simulated at the write), or a cache path that is a file: the modes are computed
    and returned, one warning per folder names it and the size the entry needed, nothing is left."""
    import brakefe.fe.store as store

    def full(*args, **kwargs):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(store, "_UNWRITABLE", set())
    monkeypatch.setattr(store, "atomic_savez", full)
    with pytest.warns(CacheWarning) as caught:
        shoe = get_modes(SMALL, "shoe", directory=tmp_path / "full")
        drum = get_modes(SMALL, "drum", directory=tmp_path / "full")
    assert counted == ["shoe", "drum"] and shoe.n_rigid == 6 and drum.n_modes == 8
    assert len(caught) == 1
    text = str(caught[0].message)
    size = float(re.search(r"needs ([0-9.]+) MB", text).group(1))
    assert "full" in text and "No space left on device" in text and "MB free" in text and size > 0.1
    assert not any((tmp_path / "full").glob("*"))
    monkeypatch.undo()
    (tmp_path / "a_file").write_text("x")
    with pytest.warns(CacheWarning, match="a_file.* cannot be written"):
        again = get_modes(SMALL, "shoe", directory=tmp_path / "a_file")
    np.testing.assert_array_equal(again.omega2, shoe.omega2)


@pytest.mark.skipif(not hasattr(os, "geteuid") or os.geteuid() != 0, reason="mounting a file system needs root")
def test_a_full_file_system_for_the_cache_loses_no_work(tmp_path):
    """A real 256 kB file system as the cache (mounted where this machine allows it): the modes
    command writes its results and warns about the cache once."""
    small = tmp_path / "small"
    small.mkdir()
    if subprocess.run(["mount", "-t", "tmpfs", "-o", "size=256k", "tmpfs", str(small)],
                      capture_output=True).returncode:
        pytest.skip("cannot mount a tmpfs here")
    try:
        run = subprocess.run([sys.executable, "-m", "brakefe", "modes", "--component", "shoe", "--set",
                              "mesh.shoe_size=0.02", "--set", "modal.shoe_modes=10", "--out", str(tmp_path / "out")],
                             env=source_env({**os.environ, "BRAKEFE_CACHE_DIR": str(small / "cache")}),
                             capture_output=True, text=True)
        assert run.returncode == 0, run.stderr
        assert run.stderr.count("CacheWarning") == 1 and "No space left on device" in run.stderr
        assert (tmp_path / "out" / "modes.npz").is_file()
        assert not list((small / "cache").glob("*.npz"))
    finally:
        subprocess.run(["umount", str(small)], check=False)


def test_every_module_of_the_cached_packages_is_in_the_key():
    """The key's code digest reads every module of fe/, fom/ and rom/, those of their
    subpackages (rom/reductors/) too: an edit anywhere there is a new key."""
    from pathlib import Path

    import brakefe
    from brakefe.fe.store import cached_code_files

    root = Path(brakefe.__file__).parent
    hashed = {f.relative_to(root).as_posix() for f in cached_code_files()}
    expected = {f.relative_to(root).as_posix() for part in ("fe", "fom", "rom") for f in (root / part).rglob("*.py")}
    assert expected <= hashed and {"params.py", "affine.py", "rom/reductors/whole_brake.py"} <= hashed


def test_each_entry_is_current_for_the_code_of_its_own_scope(tmp_path, monkeypatch):
    """A study basis is made by the analysis and study code beside the model code, and keyed on
    all of it: an edit of a study module makes it stale but leaves the modes current; an edit of
    a model module makes both stale. ``cache clear --stale`` removes exactly the stale ones (it
    once listed every study basis as stale: its maker was stored under another name)."""
    import numpy as np

    import brakefe.fe.store as store
    from brakefe.cli import main

    model_py, study_py = tmp_path / "model.py", tmp_path / "study.py"
    model_py.write_text("A = 1\n")
    study_py.write_text("B = 1\n")
    monkeypatch.setattr(store, "CODE_SCOPES", {"model": (str(model_py),), "study": (str(model_py), str(study_py)),
                                               "uq": (str(model_py), str(study_py))})
    store.software.cache_clear()
    cache = tmp_path / "cache"
    try:
        for kind, scope in (("shoe", "model"), ("study", "study")):
            inputs = {"kind": kind, "software": store.software(scope)}
            store.write_entry(store.entry_path(cache, kind, inputs), {"x": np.zeros(3)}, inputs)

        def current():
            store.software.cache_clear()
            return {e.kind: e.current for e in store.cache_entries(cache)}

        assert current() == {"shoe": True, "study": True}
        monkeypatch.setenv("BRAKEFE_CACHE_DIR", str(cache))
        assert main(["cache", "clear", "--stale"]) == 0
        assert current() == {"shoe": True, "study": True}  # nothing current removed
        study_py.write_text("B = 2\n")  # an edit of the study code
        assert current() == {"shoe": True, "study": False}
        assert main(["cache", "clear", "--stale"]) == 0
        assert current() == {"shoe": True}
        model_py.write_text("A = 2\n")  # an edit of the model code
        assert current() == {"shoe": False}
    finally:
        store.software.cache_clear()

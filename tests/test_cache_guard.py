"""The suite's guard of the user's cache (tests/conftest.py), on a suite of its own: a child
pytest with this conftest, a home of its own (its user's cache ``HOME/.cache/brakefe``) and none
of this session's settings."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

from conftest import source_env

CASES = '''
import os
from pathlib import Path

from conftest import SESSION_DEFAULT_CACHE


def _write_a_folderless_entry():
    from brakefe.fe.store import entry_path

    path = entry_path(None, "modes", {"a": 1})  # what get_modes(case, component) writes to
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(b"")
    return path


def test_a_folderless_entry_goes_to_the_sessions_default_cache():
    assert _write_a_folderless_entry().parent == SESSION_DEFAULT_CACHE


def test_unsetting_the_sessions_cache_is_caught(monkeypatch):
    monkeypatch.delenv("BRAKEFE_CACHE_DIR")
    _write_a_folderless_entry()


def test_naming_the_users_cache_is_caught(monkeypatch):
    monkeypatch.setenv("BRAKEFE_CACHE_DIR", str(Path.home() / ".cache" / "brakefe"))
    _write_a_folderless_entry()
'''


def test_a_test_that_uses_the_users_cache_fails_and_nothing_lands_there(tmp_path):
    suite, home = tmp_path / "suite", tmp_path / "home"
    suite.mkdir()
    home.mkdir()
    shutil.copy(Path(__file__).with_name("conftest.py"), suite / "conftest.py")
    (suite / "test_cases.py").write_text(CASES)
    env = {k: v for k, v in os.environ.items()
           if not k.startswith(("BRAKEFE_", "PYTEST_", "XDG_CACHE_HOME"))}
    env["HOME"] = str(home)
    run = subprocess.run([sys.executable, "-m", "pytest", "-p", "no:cacheprovider", "-p", "no:xdist",
                          "-q", "-rA", str(suite)], cwd=suite, env=source_env(env),
                         capture_output=True, text=True, timeout=300)
    out = run.stdout + run.stderr
    assert run.returncode == 1, out
    assert "1 passed" in out and "2 failed" in out and "ERROR" not in out, out
    user = home / ".cache" / "brakefe"
    for name in ("unsetting_the_sessions_cache", "naming_the_users_cache"):
        assert f"test_cases.py::test_{name}_is_caught used the user's cache {user}" in out, out
    assert not user.exists()  # given the session's default cache instead

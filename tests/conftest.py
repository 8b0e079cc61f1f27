"""Shared fixtures: meshes are built once per session (gmsh is the slow part of these tests)."""

from __future__ import annotations

import contextlib
import fcntl
import functools
import os
import shutil
import tempfile
from pathlib import Path

if os.environ.get("PYTEST_XDIST_WORKER"):
    # Each of the suite's pytest-xdist workers (pyproject.toml) on one core: with threaded BLAS and
    # PARDISO in two workers on two cores the threads contend (the suite took 195 s, against 121 s
    # single-threaded; the small dense problems of most tests gain nothing from a second thread).
    # Set before numpy loads its BLAS; a subprocess a test starts inherits it.
    for _var in ("OMP_NUM_THREADS", "MKL_NUM_THREADS", "OPENBLAS_NUM_THREADS"):
        os.environ.setdefault(_var, "1")

import numpy as np
import pytest

from brakefe.params import Case, with_overrides


def source_env(environ: dict) -> dict:
    """``environ`` for a child Python that imports the brakefe under test (this checkout's,
    ahead of any installed copy)."""
    import os
    from pathlib import Path

    root = str(Path(__file__).resolve().parents[1])
    return {**environ, "PYTHONPATH": os.pathsep.join([root, *filter(None, [environ.get("PYTHONPATH")])])}


def interruptible() -> None:
    """``preexec_fn`` of a child a test interrupts with SIGINT: the child's SIGINT back to its
    default action, whatever the suite inherited (a shell without job control starts background
    jobs with SIGINT ignored, and a Python started so never raises KeyboardInterrupt)."""
    import signal

    signal.signal(signal.SIGINT, signal.SIG_DFL)


def descendants(pid: int) -> list[int]:
    """Every live process below ``pid``, whichever of its threads started it (Linux /proc: Dask
    starts its workers from a thread of its own)."""
    out, todo = [], [pid]
    while todo:
        p = todo.pop()
        kids = []
        for task in Path(f"/proc/{p}/task").glob("*"):
            try:
                kids += [int(c) for c in (task / "children").read_text().split()]
            except OSError:  # the thread or the process ended meanwhile
                continue
        out += kids
        todo += kids
    return out


#: Whether this process made the session's shared cache (below) and removes it at the end; a
#: pytest-xdist worker, or any child a test starts that imports this module (a Dask worker
#: unpickling a test's function), inherits its path.
_MADE_HERE = not os.environ.get("BRAKEFE_TEST_SHARED_CACHE")
if _MADE_HERE:
    os.environ["BRAKEFE_TEST_SHARED_CACHE"] = tempfile.mkdtemp(prefix="brakefe-tests-")
#: One cache of the test session, shared by its pytest-xdist workers (made by the process that
#: starts them, which removes it at the end; the workers inherit its path): the coarse modes of
#: :func:`rom_modes` and the coarse whole brake's reference model (:func:`whole_brake_cache`) are
#: made in it once, whichever worker asks first, and a test that runs the command line on the same
#: meshes points ``BRAKEFE_CACHE_DIR`` here and finds them instead of solving again. Its entries
#: are keyed by their inputs like any cache's; a test of the cache itself takes its own.
SHARED_CACHE = Path(os.environ["BRAKEFE_TEST_SHARED_CACHE"])
SHARED_CACHE.mkdir(parents=True, exist_ok=True)


#: The default cache of the session: where a test that names no folder (``get_modes`` or the
#: command line without a directory or a ``BRAKEFE_CACHE_DIR`` of its own) puts its entries, in
#: place of the user's cache; inside :data:`SHARED_CACHE`, so removed with it.
SESSION_DEFAULT_CACHE = SHARED_CACHE / "default"


def pytest_configure(config):
    """The suite's first process (not an xdist worker, which inherits what it sets; not a child a
    test starts, which never runs this hook): the user's cache noted (``BRAKEFE_TEST_USER_CACHE``:
    where brakefe would cache in the environment the suite was started from), then the session,
    its workers and every child they start pointed at the session's own default cache."""
    if os.environ.get("PYTEST_XDIST_WORKER"):
        return
    if "BRAKEFE_TEST_USER_CACHE" not in os.environ:  # a suite started inside a suite keeps the outer user's
        from brakefe.fe.store import cache_dir

        os.environ["BRAKEFE_TEST_USER_CACHE"] = str(cache_dir())
    os.environ["BRAKEFE_CACHE_DIR"] = str(SESSION_DEFAULT_CACHE)


#: Where a test had brakefe's cache resolve to the user's (the guard's record) and whether its
#: report says so yet.
_USER_CACHE_USES = pytest.StashKey[dict]()


def _guard_message(nodeid: str, folder: Path) -> str:
    return (f"{nodeid} used the user's cache {folder} (a test caches in a folder of its own, tmp_path or "
            f"conftest.SHARED_CACHE; one that names none gets {SESSION_DEFAULT_CACHE})")


@pytest.fixture(autouse=True)
def _the_users_cache_is_left_alone(request, monkeypatch):
    """The guard: a test that has brakefe's cache resolve to the user's (``brakefe.fe.store.cache_dir``,
    the one default of every cache use: a test that unsets or sets ``BRAKEFE_CACHE_DIR`` so that
    it names no folder of the session's) fails, naming the folder (its call's report, or its
    teardown if it asked there); brakefe is given the session's default cache instead, so nothing
    is read or written there. (A check of the user's folder itself could not tell the test's
    writes from those of the user's own brakefe runs meanwhile.)"""
    import brakefe.fe.store as store

    user, resolve = Path(os.environ["BRAKEFE_TEST_USER_CACHE"]).resolve(), store.cache_dir
    record = request.node.stash[_USER_CACHE_USES] = {"folders": [], "reported": False}

    def guarded() -> Path:
        folder = resolve()
        if folder.resolve() == user or user in folder.resolve().parents:
            record["folders"].append(folder)
            return SESSION_DEFAULT_CACHE
        return folder

    monkeypatch.setattr(store, "cache_dir", guarded)
    yield
    if record["folders"] and not record["reported"]:
        pytest.fail(_guard_message(request.node.nodeid, record["folders"][0]), pytrace=False)


@pytest.hookimpl(wrapper=True)
def pytest_runtest_makereport(item, call):
    """A test that passed but used the user's cache (the guard's record) fails."""
    report = yield
    record = item.stash.get(_USER_CACHE_USES, None)
    if report.when == "call" and record and record["folders"] and report.passed:
        report.outcome, report.longrepr = "failed", _guard_message(item.nodeid, record["folders"][0])
        record["reported"] = True
    return report


def pytest_sessionfinish(session, exitstatus):
    if _MADE_HERE:
        shutil.rmtree(SHARED_CACHE, ignore_errors=True)


@contextlib.contextmanager
def _one_worker_at_a_time(name: str):
    """Hold the shared cache's lock ``name`` (the other worker waits, then finds the entry made)."""
    with open(SHARED_CACHE / f"{name}.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(lock, fcntl.LOCK_UN)


#: The nominal case and two perturbed cases (geometry changed in every group of fields).
CASES = {
    "nominal": Case(),
    "perturbed_a": with_overrides(
        Case(),
        [
            "drum.ring_thickness=0.014", "drum.cap_outer_radius=0.174", "drum.bolt_hole_count=4",
            "drum.bolt_hole_diameter=0.02", "drum.bolt_hole_pitch_radius=0.12",
            "drum.bolt_hole_phase_deg=45", "shoe.arc_deg=110", "lining.arc_deg=100",
        ],
    ),
    "perturbed_b": with_overrides(
        Case(),
        [
            "drum.inner_radius=0.14", "drum.ring_width=0.12", "drum.cap_outer_radius=0.15",
            "drum.cap_inner_radius=0.06", "drum.bolt_hole_pitch_radius=0.1",
            "shoe.table_width=0.09", "shoe.rib_height=0.028", "lining.width=0.08",
            "lining.thickness=0.009", "shoe.table_outer_radius=0.131",
        ],
    ),
}


@functools.lru_cache(maxsize=None)
def component_mesh(case_name: str, component: str):
    from brakefe.fe.mesh import mesh_component

    return mesh_component(CASES[case_name], component)


@functools.lru_cache(maxsize=None)
def skfem_mesh(case_name: str, component: str):
    from brakefe.fe.skfem_adapter import to_skfem

    return to_skfem(component_mesh(case_name, component))


#: The coarse whole brake of the whole-brake and parametric tests (42k DOFs): 40 x 8 contact
#: elements per shoe (the coarse grid 24 x 4 of other tests does not converge under doubling on
#: these meshes: mu_cr of its in-band pairs moves by 35-45 %).
WHOLE_BRAKE = with_overrides(Case(), ["mesh.drum_size=0.03", "mesh.shoe_size=0.02", "contact.n_theta=40",
                                      "contact.n_z=8", "analysis.full_order_modes=120"])


@pytest.fixture(scope="session")
def whole_brake_cache(tmp_path_factory):
    """A cache holding the coarse whole brake's reference model: built once per test session
    (11 s) in the shared cache, under its lock, and copied into this worker's own folder, where
    its tests add their studies and runs."""
    from brakefe.rom.reductors.whole_brake import reference_model

    shared = SHARED_CACHE / "whole_brake"
    with _one_worker_at_a_time("whole_brake"):
        reference_model(WHOLE_BRAKE, directory=shared)
    own = tmp_path_factory.mktemp("whole_brake_cache")
    shutil.copytree(shared, own, dirs_exist_ok=True)
    return own


@pytest.fixture(params=list(CASES))
def case_name(request):
    return request.param


#: Coarse meshes for the modal tests: fast, yet with every feature of the nominal geometry.
COARSE = with_overrides(
    CASES["nominal"],
    ["mesh.drum_size=0.02", "mesh.shoe_size=0.012", "modal.drum_modes=20", "modal.shoe_modes=20"],
)


@functools.lru_cache(maxsize=None)
def coarse_mesh(component: str):
    from brakefe.fe.mesh import mesh_component

    return mesh_component(COARSE, component)


# ------------------------------------------------------------------ the coarse models several files use

#: The component-mode model of the reduced-model tests: coarse meshes, 48 x 8 contact elements.
ROM_CASE = with_overrides(COARSE, ["contact.n_theta=48", "contact.n_z=8"])
ROM_MODES = 20


@functools.lru_cache(maxsize=None)
def _rom_all_modes(component):
    from brakefe.fe.store import get_modes

    assert (ROM_CASE.modal.drum_modes, ROM_CASE.modal.shoe_modes) == (ROM_MODES, ROM_MODES)
    with _one_worker_at_a_time(f"rom_{component}"):
        return get_modes(ROM_CASE, component, directory=SHARED_CACHE)


def rom_modes(component, n):
    """The first n coarse modes of ``component`` (nested: a smaller solve gives the same modes to
    solver tolerance)."""
    import dataclasses

    full = _rom_all_modes(component)
    return dataclasses.replace(full, omega2=full.omega2[:n], shapes=full.shapes[:, :n])


@functools.lru_cache(maxsize=None)
def rom_reduction(n=20, overrides=()):
    """The paper's reduction of ROM_CASE (with ``overrides``) on n modes per component."""
    from brakefe.rom.reductors.component_modes import reduce_components

    case = with_overrides(ROM_CASE, list(overrides)) if overrides else ROM_CASE
    return reduce_components(case, {"drum": rom_modes("drum", n), "shoe": rom_modes("shoe", n)})


def rom_model(n=20, overrides=()):
    """The reduced model of :func:`rom_reduction`."""
    return rom_reduction(n, overrides).model


@functools.lru_cache(maxsize=None)
def whole_brake_mesh(component: str):
    """The coarse whole brake's meshes (drum 0.03 m, shoe 0.02 m): WHOLE_BRAKE's and
    FULL_ORDER's (the contact grid is no input of a mesh)."""
    from brakefe.fe.mesh import mesh_component

    return mesh_component(WHOLE_BRAKE, component)


@functools.lru_cache(maxsize=None)
def whole_brake_system(case=WHOLE_BRAKE):
    """The FE system of ``case`` on the coarse whole brake's meshes."""
    from brakefe.fom.system import full_order_system

    assert (case.mesh.drum_size, case.mesh.shoe_size) == (WHOLE_BRAKE.mesh.drum_size, WHOLE_BRAKE.mesh.shoe_size)
    return full_order_system(case, {c: whole_brake_mesh(c) for c in ("drum", "shoe")})


#: The full-order tests' brake: the same meshes, the coarse 24 x 4 contact grid.
FULL_ORDER = with_overrides(Case(), ["mesh.drum_size=0.03", "mesh.shoe_size=0.02", "contact.n_theta=24",
                                     "contact.n_z=4"])
FULL_ORDER_RESIDUAL = with_overrides(FULL_ORDER, ["modal.residual_theta_order=8", "modal.residual_z_order=3"])


def full_order_brake():
    """The FE system of FULL_ORDER."""
    return whole_brake_system(FULL_ORDER)


@functools.lru_cache(maxsize=None)
def full_order_coupled(n=80):
    """The n lowest coupled modes of FULL_ORDER."""
    from brakefe.rom.coupled_modes import coupled_modes

    return coupled_modes(full_order_brake(), n)


@functools.lru_cache(maxsize=None)
def full_order_component(component, n, residual=False):
    """n component modes of FULL_ORDER (with its residual vectors if ``residual``)."""
    from brakefe.fe.load_patterns import interface_loads
    from brakefe.fe.modal import component_materials, component_modes

    case = FULL_ORDER_RESIDUAL if residual else FULL_ORDER
    mesh = whole_brake_mesh(component)
    return component_modes(mesh, component_materials(case, component), n,
                           clamp="clamp" if component == "drum" else None,
                           loads=interface_loads(case, component, mesh))


def shift_invert_covers(s: np.ndarray, target_hz: float, band_hz: float, growth: float) -> bool:
    """Whether the eigenvalues ``s`` of a shift-invert solve about sigma = (2 pi target_hz)^2
    (:func:`brakefe.fom.system.full_order_eigenvalues`: the n nearest sigma in the complex plane,
    so every eigenvalue nearer sigma than the farthest of them is among them) hold every root of
    the band [0, ``band_hz``], its bottom as its top, growing at up to ``growth`` [1/s]: each
    lambda = a + i omega, 0 <= omega <= 2 pi band_hz, 0 <= a <= growth, has s = -lambda^2 inside
    that disc. |s - sigma| is largest on the rectangle's boundary (maximum modulus) and, convex
    in omega^2 and in a^2 along each side, at its corners: the four corners decide."""
    sigma = (2 * np.pi * target_hz) ** 2
    radius = np.abs(np.asarray(s) - sigma).max()
    omega = 2 * np.pi * band_hz
    corners = -np.array([0.0, growth, 1j * omega, growth + 1j * omega]) ** 2
    return bool(np.abs(corners - sigma).max() < radius)


# ------------------------------------------------------------------ random models of the stability tests

def random_model(n, seed):
    """A random n-mode model with friction (frequencies 800-1400 Hz)."""
    from brakefe.rom.model import ReducedModel


    rng = np.random.default_rng(seed)
    w = (2 * np.pi * np.sort(rng.uniform(800, 1400, n))) ** 2
    g = rng.normal(size=(n, n)) * np.sqrt(w.mean()) * 0.2
    b1 = rng.normal(size=(n, n)) * w.mean() * 0.3
    z = np.zeros((n, n))
    return ReducedModel.from_matrices(w, g @ g.T, b1, z, z, tuple(("q", i + 1) for i in range(n)))



def interchangeable(earlier, mu):
    """Mode number -> a representative of the modes it cannot be told from at ``mu``: the two
    modes of a pair that split (restabilised) before are a conjugate pair at the split, so which of
    them merges next with another mode is a labelling, not a physical fact."""
    rep = {}

    def find(m):
        while rep.get(m, m) != m:
            m = rep[m]
        return m

    for x in earlier:
        if x.mu_end is not None and x.mu_end < mu:
            a, b = (find(m) for m in x.modes)
            rep[max(a, b)] = min(a, b)
    return find


# ------------------------------------------------------------------ the report in a browser


@pytest.fixture(scope="session")
def report_checker():
    """scripts/check_report.py as a module (headless Chromium: pictures load, console clean)."""
    import importlib.util
    import sys
    from pathlib import Path

    spec = importlib.util.spec_from_file_location(
        "check_report", Path(__file__).resolve().parents[1] / "scripts" / "check_report.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules["check_report"] = module  # its dataclass looks itself up there
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="session")
def chromium(report_checker):
    """The headless Chromium of the page checks, or the test is skipped (``.ci/run`` installs it:
    apt-get install chromium)."""
    found = report_checker.chromium_path()
    if found is None:
        pytest.skip("headless Chromium is not installed (apt-get install chromium; .ci/run installs it)")
    return found


def example_module(path: str):
    """A module of the repository's examples (e.g. ``"examples/foreign_chain/chain.py"``), loaded
    from its file."""
    import importlib.util

    file = Path(__file__).resolve().parents[1] / path
    spec = importlib.util.spec_from_file_location(file.stem, file)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def with_fields(text: str, section: str, fields: dict[str, str]) -> str:
    """The case TOML ``text`` (:func:`brakefe.params.dumps_case`'s, one line per key) with the
    keys ``fields`` of ``[section]`` set to the given TOML values."""
    head, sep, rest = text.partition(f"[{section}]\n")
    body, nxt, tail = rest.partition("\n\n")
    lines = [f"{line.split(' = ')[0]} = {fields[line.split(' = ')[0]]}" if line.split(" = ")[0] in fields else line
             for line in body.split("\n")]
    return head + sep + "\n".join(lines) + nxt + tail

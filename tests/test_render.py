"""Pictures of mode shapes: the boundary surface they are drawn on, and the renderer."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import coarse_mesh, source_env

from brakefe.output.render import boundary_triangles


def test_boundary_is_closed_and_outward():
    """Every edge of the boundary is shared by exactly two triangles, and the divergence theorem
    over the (outward) triangles gives the volume of the straight-sided tetrahedra."""
    mesh = coarse_mesh("drum")
    x, tets = mesh.nodes, mesh.elements[:, :4]
    tri = boundary_triangles(mesh.elements)
    edges = np.sort(np.vstack([tri[:, [0, 1]], tri[:, [1, 2]], tri[:, [2, 0]]]), axis=1)
    _, count = np.unique(edges, axis=0, return_counts=True)
    assert set(count.tolist()) == {2}
    a, b, c = x[tri[:, 0]], x[tri[:, 1]], x[tri[:, 2]]
    surface_volume = np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6
    d = x[tets[:, 1:]] - x[tets[:, :1]]
    tet_volume = np.abs(np.linalg.det(d)).sum() / 6
    assert surface_volume > 0
    assert abs(surface_volume - tet_volume) < 1e-12 * tet_volume


def _placed():
    """Coarse drum and one shoe, as the fields a reduction gives (nodes, complex displacement)."""
    drum, shoe = coarse_mesh("drum"), coarse_mesh("shoe")
    elements = {"drum": drum.elements, "shoe1": shoe.elements}
    return elements, {"drum": drum.nodes, "shoe1": shoe.nodes + [0.0, 0.0, 0.03]}


def test_views_draw_each_shape_in_two_views_and_animate_one_period(tmp_path):
    from PIL import Image

    from brakefe.output.views import ANIMATION_SCALE, FRAMES, BrakeViews, peak_phase

    elements, nodes = _placed()
    notes = []
    with BrakeViews(elements, {"drum"}, window_size=(480, 240)) as views:
        still = {k: (x, 0 * x) for k, x in nodes.items()}
        notes.append(views.brake(still, nodes["drum"][:20], tmp_path / "brake.png", "the brake"))
        # the supports drawn: a chord between two points and a spring to ground, in their colours
        shoe = nodes["shoe1"]
        supports = [("hydraulic", shoe[[0, -1]], np.array([1.0, 0.0, 0.0])),
                    ("anchor", shoe[[len(shoe) // 2]], np.array([0.0, 1.0, 0.0]))]
        notes.append(views.brake(still, nodes["drum"][:20], tmp_path / "supported.png", "the brake", supports))
        for axis in range(3):
            fields = {}
            for k, x in nodes.items():
                u = np.zeros_like(x, dtype=complex)
                u[:, axis] = x[:, 2] + 1j * x[:, 0]
                fields[k] = (x, u)
            notes.append(views.mode(fields, tmp_path / f"{axis}.png",
                                    tmp_path / f"{axis}.gif" if axis == 0 else None, "t"))
    from brakefe.output.views import NO_BACKEND

    if notes[0] is not None:  # no renderer here: every picture says so, none is half-written
        assert all(n and n.startswith(NO_BACKEND) for n in notes) and not list(tmp_path.iterdir()), notes
        pytest.skip(f"no off-screen rendering on this machine: {notes[0]}")
    assert notes == [None] * 5, notes
    with Image.open(tmp_path / "brake.png") as bare, Image.open(tmp_path / "supported.png") as drawn:
        from brakefe.output.views import SUPPORT_COLOURS

        vermilion = tuple(int(SUPPORT_COLOURS["hydraulic"][0][i:i + 2], 16) for i in (1, 3, 5))
        def count(img):
            rgb = np.asarray(img.convert("RGB")).astype(int)
            return int((np.abs(rgb - vermilion).sum(axis=2) < 40).sum())
        assert count(bare) == 0 < count(drawn)  # the cylinder is drawn, in its colour
    (tmp_path / "supported.png").unlink()
    pictures = [(tmp_path / f"{axis}.png").read_bytes() for axis in range(3)]
    assert all(p[:8] == b"\x89PNG\r\n\x1a\n" for p in pictures)
    assert len(set(pictures)) == 3  # each picture shows its own shape
    with Image.open(tmp_path / "0.gif") as gif:
        assert gif.n_frames == FRAMES and gif.size == (int(ANIMATION_SCALE * 480), int(ANIMATION_SCALE * 240))
        frames = set()
        for k in range(FRAMES):
            gif.seek(k)
            frames.add(gif.convert("RGB").tobytes())
        assert len(frames) > FRAMES // 2  # it moves
    assert sorted(p.name for p in tmp_path.iterdir()) == ["0.gif", "0.png", "1.png", "2.png", "brake.png"]
    # the still is drawn at the instant of largest displacement: a real field times e^{ia}
    u = {"a": np.exp(0.7j) * np.arange(6.0).reshape(2, 3)}
    np.testing.assert_allclose((peak_phase(u) * u["a"]).imag, 0, atol=1e-12)


def test_outputs_leave_global_state_alone(tmp_path):
    """Importing brakefe and drawing figures and pictures must not switch the caller's matplotlib
    backend, load pyplot for a figure, flip pyvista's global OFF_SCREEN or leave a variable in the
    environment (a fresh interpreter, headless); where libEGL exists VTK goes there without trying
    an X server first, and prints nothing about one."""
    import subprocess
    import sys

    script = f"""
import sys
import matplotlib, numpy as np, pyvista as pv
backend, off = matplotlib.rcParams._get_backend_or_none(), pv.OFF_SCREEN
import brakefe, brakefe.cli, brakefe.study.pipeline
from brakefe.output.plot import plot_convergence
from brakefe.fe.modal_convergence import ConvergenceStudy
from brakefe.output.views import BrakeViews
from conftest import coarse_mesh
study = ConvergenceStudy("drum", np.array([0.02, 0.01]), np.array([10, 80]),
                         np.array([[100.0, 200.0], [99.0, 198.0]]))
plot_convergence(study, {str(tmp_path / 'c.png')!r})
assert "matplotlib.pyplot" not in sys.modules, "pyplot loaded"  # (pyvista's colormaps load it)
mesh = coarse_mesh("shoe")
with BrakeViews({{"shoe1": mesh.elements}}, (), window_size=(64, 48)) as r:
    r.mode({{"shoe1": (mesh.nodes, mesh.nodes + 0j)}}, {str(tmp_path / 's.png')!r})
assert matplotlib.rcParams._get_backend_or_none() == backend, "backend switched"
assert pv.OFF_SCREEN == off, "pyvista OFF_SCREEN flipped"
import os
assert "VTK_DEFAULT_OPENGL_WINDOW" not in os.environ, "environment changed"
"""
    import ctypes.util
    import os

    env = source_env({k: v for k, v in os.environ.items()
                      if k not in ("DISPLAY", "WAYLAND_DISPLAY", "VTK_DEFAULT_OPENGL_WINDOW")})
    run = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, env=env,
                         cwd=str(__import__("pathlib").Path(__file__).parent))
    assert run.returncode == 0, run.stderr[-2000:]
    if ctypes.util.find_library("EGL"):  # headless: no X server is tried, so VTK says nothing of one
        assert "bad X server connection" not in run.stderr, run.stderr[-2000:]
    assert (tmp_path / "c.png").stat().st_size > 1000


def _drawn_twice(views, nodes, tmp_path):
    """The brake and a mode drawn: each call's note, or the exception it raised."""
    out = []
    fields = {k: (x, (1 + 1j) * x) for k, x in nodes.items()}
    for draw in (lambda: views.brake({k: (x, 0 * x) for k, x in nodes.items()}, nodes["drum"][:5],
                                     tmp_path / "brake.png"),
                 lambda: views.mode(fields, tmp_path / "mode.png", tmp_path / "mode.gif")):
        try:
            out.append(draw())
        except Exception as exc:  # noqa: BLE001 -- the test looks at what came out
            out.append(exc)
    return out


@pytest.mark.parametrize("where", ["_shells", "_polydata", "_camera"])
@pytest.mark.parametrize("error", [TypeError("drawing bug"), ValueError("drawing bug"),
                                   KeyError("drawing bug"),
                                   ImportError("cannot import name 'Nope' from 'pyvista'", name="pyvista",
                                               path="/site-packages/pyvista/__init__.py"),
                                   ModuleNotFoundError("No module named 'brakefe.nope'", name="brakefe.nope"),
                                   RuntimeError("drawing bug")], ids=lambda e: type(e).__name__)
def test_a_fault_in_drawing_propagates_and_is_never_a_skipped_picture(tmp_path, monkeypatch, where, error):
    """Only a machine without a renderer may turn into "renders skipped": a fault raised inside
    the drawing (here in a step of it, behind a plotter that needs no OpenGL) reaches the caller
    of both pictures, and nothing is written."""
    from unittest import mock

    from brakefe.output.views import BrakeViews

    def fault(*args, **kwargs):
        raise error

    elements, nodes = _placed()
    monkeypatch.setattr(BrakeViews, "_start", lambda self: mock.MagicMock())
    monkeypatch.setattr(BrakeViews, where, fault)
    with BrakeViews(elements, {"drum"}, window_size=(64, 48)) as views:
        got = _drawn_twice(views, nodes, tmp_path)
    assert all(x is error for x in got), got
    assert not list(tmp_path.iterdir())


def test_a_programming_error_with_a_real_plotter_propagates(tmp_path):
    """No monkeypatching: a field of a part the views were not given (a caller's bug) is a
    KeyError out of both pictures, not a note."""
    from brakefe.output.views import BrakeViews

    elements, nodes = _placed()
    with BrakeViews({"drum": elements["drum"]}, {"drum"}, window_size=(64, 48)) as views:
        got = _drawn_twice(views, nodes, tmp_path)
    assert [type(x) for x in got] == [KeyError, KeyError], got
    assert not list(tmp_path.iterdir())


def _render_window_unavailable():
    from pyvista.plotting.errors import RenderWindowUnavailable

    return RenderWindowUnavailable("Render window is not current.")


@pytest.mark.parametrize("missing", [
    "pyvista not importable",
    "render window not current",
    "libGL absent",
    "a compiled VTK module that cannot load",
    "VTK without its OpenGL module",
])
def test_a_machine_without_a_renderer_gives_the_skip_note(tmp_path, monkeypatch, missing):
    """What pyvista / VTK raise where no picture can be drawn (pyvista not installed; pyvista's
    RenderWindowUnavailable, raised when its render window is absent or cannot be made current;
    the loader's ImportError of a VTK extension whose libGL / libEGL is absent) becomes the
    note ``NO_BACKEND: ...`` of every picture, and nothing is written."""
    import sys

    from brakefe.output.views import NO_BACKEND, BrakeViews

    elements, nodes = _placed()
    if missing == "pyvista not importable":  # `import pyvista` fails as it does where it is not installed
        monkeypatch.setitem(sys.modules, "pyvista", None)
    else:
        vtk_so = "/site-packages/vtkmodules/vtkRenderingOpenGL2.cpython-311-x86_64-linux-gnu.so"
        error = {"render window not current": _render_window_unavailable,
                 "libGL absent": lambda: ImportError(
                     "libGL.so.1: cannot open shared object file: No such file or directory"),
                 "a compiled VTK module that cannot load": lambda: ImportError(
                     f"{vtk_so}: undefined symbol: glXGetProcAddress", name="vtkRenderingOpenGL2", path=vtk_so),
                 "VTK without its OpenGL module": lambda: ModuleNotFoundError(
                     "No module named 'vtkmodules.vtkRenderingOpenGL2'", name="vtkmodules.vtkRenderingOpenGL2"),
                 }[missing]()

        def no_renderer(self):
            raise error

        monkeypatch.setattr(BrakeViews, "_start", no_renderer)
    with BrakeViews(elements, {"drum"}, window_size=(64, 48)) as views:
        got = _drawn_twice(views, nodes, tmp_path)
    assert all(isinstance(x, str) and x.startswith(NO_BACKEND + ": ") for x in got), got
    assert not list(tmp_path.iterdir())

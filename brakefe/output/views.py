"""Pictures a person can read without ParaView: the brake as analysed, and each squeal mode
deformed in two views and animated over one period.

Every picture has two views side by side: an oblique view with the front half of the drum cut
away (so the shoes inside are seen), and the view along the drum axis from its open side (the
shoes' radial motion, hence their phase, is seen directly). A squeal mode is drawn deformed, its
largest displacement scaled to ``DRAWN_SHARE`` of the drum diameter (a linear mode's amplitude
is arbitrary; the scale is stated on the picture), coloured by |u| / max |u| with a colour bar.
Its animation is one period of the complex mode, u(t) = Re(v) cos(wt) - Im(v) sin(wt), as an
animated GIF written with Pillow (already installed with matplotlib).

Rendering needs an off-screen OpenGL context (pyvista/VTK); where there is none (pyvista or a
compiled VTK module cannot be imported, or pyvista has no render window) every method returns the
reason instead of a picture, starting with :data:`NO_BACKEND`, and nothing is half-written. Any
other error in drawing is a fault of the drawing and propagates.
"""

from __future__ import annotations

import contextlib
import os
import re
import sys
from importlib.machinery import EXTENSION_SUFFIXES
from pathlib import Path
from typing import Collection, Mapping, Sequence

import numpy as np

from brakefe.atomic import atomic_path
from brakefe.output.render import boundary_triangles

__all__ = ["BrakeViews", "DRAWN_SHARE", "FRAMES", "ANIMATION_SCALE", "NO_BACKEND", "peak_phase"]

#: Largest displacement drawn, as a share of the drum's outer diameter.
DRAWN_SHARE = 0.04
#: Frames of one period of an animation.
FRAMES = 16
#: Size of an animation's frames relative to the still pictures (software OpenGL renders a
#: 1200 x 540 frame of the nominal brake in 0.14 s on 2 cores with 8 x multi-sampling, the
#: still's; the frames are drawn without it, 3 x faster).
ANIMATION_SCALE = 0.8
#: Part colours of the brake picture (rotors: the drum; stators: the shoes; contact points):
#: colour-blind safe (Okabe-Ito).
_PART_COLOURS = {"rotor": "#bbbbbb", "stator": "#0072b2", "contact": "#e69f00"}
#: Colours of the supports by term, and their words in the legend (colour-blind safe, as the
#: parts'); a term not listed: black.
SUPPORT_COLOURS = {"hydraulic": ("#d55e00", "vermilion"), "anchor": ("#000000", "black"),
                   "adjuster": ("#cc79a7", "pink"), "backing_z": ("#009e73", "green"),
                   "backing_theta": ("#56b4e9", "sky blue"), "springs": ("#f0e442", "yellow")}
#: Length of a spring to ground as drawn, as a share of the brake's size.
GROUND_SPRING_SHARE = 0.06
_BAR = {"title": "rel. displ.", "n_labels": 3, "fmt": "%.1f", "vertical": True,
        "position_x": 0.8, "position_y": 0.25, "width": 0.05, "height": 0.5,
        "title_font_size": 12, "label_font_size": 11}
#: Surface look: shaded by the light (a uniform colour still shows the parts' shapes).
_SURFACE = {"smooth_shading": True, "split_sharp_edges": True, "ambient": 0.15, "diffuse": 0.75,
            "specular": 0.2}
_VIEWS = ("oblique view, front half of the rotor cut away", "along the axis, from +z (a drum's open side, a disc's hat)")
#: How every note of a picture skipped begins: the only reason a picture is skipped.
NO_BACKEND = "no off-screen rendering backend"
#: A system library of a display or an OpenGL context, named by the loader when it is absent
#: (``libGL.so.1: cannot open shared object file``; libEGL, libOSMesa, libX11, libXrender, ...).
_GRAPHICS_LIBRARY = re.compile(r"\blib(?:E?GL\w*|OpenGL|OSMesa|X\w+|xcb\w*)\.(?:so|dylib)", re.IGNORECASE)


def _no_backend(exc: BaseException) -> bool:
    """Is ``exc`` the lack of an off-screen renderer on this machine, not a fault in drawing?

    - pyvista or VTK not installed (or VTK built without a module pyvista needs):
      ``ModuleNotFoundError`` naming ``pyvista``, ``vtk`` or a ``vtkmodules`` module;
    - a compiled VTK module that cannot be loaded, its display or OpenGL libraries absent:
      ``ImportError`` from an extension file of VTK's (its ``path``) or naming such a library;
    - pyvista without a render window, or with one that cannot be made current (no context):
      :class:`pyvista.plotting.errors.RenderWindowUnavailable`.

    ``cannot import name`` from pyvista (an API that is not there), a module of our own missing
    or any other error is a fault, never a skipped picture. (Where VTK cannot create any
    window it may instead abort the process, which no handler sees: with VTK 9.7 a screenshot
    segfaults where neither X, EGL nor OSMesa can be opened.)"""
    if isinstance(exc, ModuleNotFoundError):
        name = exc.name or ""
        return name in ("pyvista", "vtk") or name.partition(".")[0] == "vtkmodules"
    if isinstance(exc, ImportError):
        path = Path(exc.path) if exc.path else None
        compiled_vtk = path is not None and path.name.endswith(tuple(EXTENSION_SUFFIXES)) and bool(
            {"vtk", "vtkmodules"} & set(path.parts))
        return compiled_vtk or bool(_GRAPHICS_LIBRARY.search(str(exc)))
    errors = sys.modules.get("pyvista.plotting.errors")  # loaded if pyvista raised it
    return errors is not None and isinstance(exc, errors.RenderWindowUnavailable)


def _note(exc: Exception) -> str:
    """Why a picture was skipped, ``exc`` being the lack of a renderer (:func:`_no_backend`)."""
    return f"{NO_BACKEND}: {type(exc).__name__}: {exc}"


@contextlib.contextmanager
def _headless_egl():
    """While the block creates a render window, and only without a display: VTK opens its EGL
    window at once where libEGL exists (it tries X first otherwise, and prints
    ``vtkXOpenGLRenderWindow ... bad X server connection`` on every headless run before falling
    back to EGL itself). The environment is left as it was; a choice of the user's (the variable
    set) stands."""
    import ctypes.util

    key = "VTK_DEFAULT_OPENGL_WINDOW"
    headless = not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))
    if key in os.environ or not headless or not ctypes.util.find_library("EGL"):
        yield
        return
    os.environ[key] = "vtkEGLRenderWindow"
    try:
        yield
    finally:
        del os.environ[key]


def peak_phase(u: Mapping[str, np.ndarray]) -> complex:
    """The unit factor e^{i a} that makes the real part of the complex field ``u`` (by part,
    (n, 3) each) as large as possible (||Re(e^{ia} u)|| maximal): the instant of a period at
    which the still picture is drawn."""
    s = sum(np.sum(np.asarray(x) ** 2) for x in u.values())
    return complex(np.exp(-0.5j * np.angle(s))) if abs(s) > 0 else 1.0 + 0j


def _palette(frame):
    """An adaptive 255-colour palette of ``frame`` (a PIL image) that also holds the viridis
    ramp, so the colour bar and the largest displacements keep their colours in a GIF."""
    from matplotlib import colormaps
    from PIL import Image

    ramp = (255 * colormaps["viridis"](np.linspace(0, 1, 64))[:, :3]).astype(np.uint8)
    strip = np.repeat(np.repeat(ramp[None], 24, axis=0), max(1, frame.width // 64), axis=1)
    both = Image.new("RGB", (frame.width, frame.height + 24), "white")
    both.paste(frame, (0, 0))
    both.paste(Image.fromarray(strip), (0, frame.height))
    return both.convert("P", palette=Image.Palette.ADAPTIVE, colors=255)


class BrakeViews:
    """Off-screen pictures of the placed parts of a brake.

    Parameters
    ----------
    elements
        Tetra10 connectivity of each part (``drum``, ``shoe1``, ...), as in the fields drawn.
    rotors
        The parts that are rotors (:attr:`brakefe.fom.assembly.Assembly.rotors`): drawn grey and
        cut open in the oblique view; the others in the stators' colour.
    window_size
        Pixels of a picture (both views).

    The boundary surface of each mesh is found once; one render window serves every picture.
    Use as a context manager.
    """

    def __init__(self, elements: Mapping[str, np.ndarray], rotors: Collection[str],
                 window_size: tuple[int, int] = (1200, 540)):
        self._window_size = window_size
        self._rotors = frozenset(rotors)
        cache: dict[int, tuple[np.ndarray, np.ndarray]] = {}
        self._surfaces = {}
        for name, conn in elements.items():
            if id(conn) not in cache:
                tri = boundary_triangles(conn)
                points, inverse = np.unique(tri, return_inverse=True)
                cache[id(conn)] = (points, inverse.reshape(tri.shape))
            self._surfaces[name] = cache[id(conn)]
        self._plotter = None

    def __enter__(self) -> "BrakeViews":
        return self

    def __exit__(self, *exc) -> None:
        if self._plotter is not None:
            self._plotter.close()
            self._plotter = None

    # -- scene -----------------------------------------------------------------------------
    def _start(self):
        import pyvista as pv

        if self._plotter is None:
            with _headless_egl():
                self._plotter = pv.Plotter(off_screen=True, shape=(1, 2), window_size=self._window_size,
                                           border=False)
        self._plotter.clear()  # actors, scalar bars and lights: the light kit comes back
        self._plotter.enable_lightkit()
        return self._plotter

    def _shells(self, fields: Mapping[str, tuple[np.ndarray, np.ndarray]], view: int):
        """(part, points (p, 3) undeformed, displacement (p, 3) complex, faces) per part; the
        rotors' front half (y > 0) is left out of the oblique view."""
        out = []
        for name, (nodes, u) in fields.items():
            points, tri = self._surfaces[name]
            x = nodes[points]
            if view == 0 and name in self._rotors:
                tri = tri[x[tri].mean(axis=1)[:, 1] < 0.0]
            out.append((name, x, np.asarray(u)[points], tri))
        return out

    @staticmethod
    def _camera(plotter, view: int, centre: np.ndarray, size: float) -> None:
        if view == 0:
            direction = np.array([0.45, 1.0, 0.75])
            plotter.camera.position = tuple(centre + 2.6 * size * direction / np.linalg.norm(direction))
            plotter.camera.focal_point = tuple(centre)
            plotter.camera.up = (0.0, 0.0, 1.0)
        else:
            plotter.camera.position = tuple(centre + [0.0, 0.0, 2.6 * size])
            plotter.camera.focal_point = tuple(centre)
            plotter.camera.up = (0.0, 1.0, 0.0)
        plotter.reset_camera(render=False)

    @staticmethod
    def _polydata(x: np.ndarray, tri: np.ndarray):
        import pyvista as pv

        return pv.PolyData(x.copy(), np.hstack([np.full((len(tri), 1), 3), tri]).ravel())

    def _screenshot(self, path: Path) -> None:
        with atomic_path(path) as tmp:
            self._plotter.screenshot(str(tmp))

    # -- pictures --------------------------------------------------------------------------
    def brake(self, fields: Mapping[str, tuple[np.ndarray, np.ndarray]], contact: np.ndarray,
              path: str | os.PathLike[str], title: str = "",
              supports: Sequence[tuple[str, np.ndarray, np.ndarray]] = ()) -> str | None:
        """The brake as analysed (undeformed): drum, shoes, the contact centroids ``contact``
        (m, 3) [m] and the supports ``(term, ends (1 or 2, 3) [m], direction (3,))`` in the
        colours of :data:`SUPPORT_COLOURS` -- a spring between two ends as the line joining
        them, one to ground as a line along its direction ending in a cube; returns None, or why
        the picture was skipped (no renderer here: :data:`NO_BACKEND`)."""
        try:
            import pyvista as pv

            plotter = self._start()
            allx = np.vstack([x for x, _ in fields.values()])
            centre, size = 0.5 * (allx.min(0) + allx.max(0)), float(np.ptp(allx, axis=0).max())
            terms = list(dict.fromkeys(t for t, _, _ in supports))
            legend = ", ".join(f"{t} ({SUPPORT_COLOURS.get(t, ('', 'black'))[1]})" for t in terms)
            for view in range(2):
                plotter.subplot(0, view)
                for name, x, _, tri in self._shells(fields, view):
                    colour = _PART_COLOURS["rotor" if name in self._rotors else "stator"]
                    plotter.add_mesh(self._polydata(x, tri), color=colour, render=False, **_SURFACE)
                plotter.add_points(np.asarray(contact, dtype=float), color=_PART_COLOURS["contact"],
                                   point_size=4, render_points_as_spheres=True, render=False)
                for term, ends, direction in supports:
                    colour = SUPPORT_COLOURS.get(term, ("#000000",))[0]
                    far = ends[1] if len(ends) == 2 else ends[0] + GROUND_SPRING_SHARE * size * np.asarray(direction)
                    plotter.add_mesh(pv.Line(ends[0], far), color=colour, line_width=4, render=False)
                    plotter.add_points(np.asarray(ends, dtype=float), color=colour, point_size=11,
                                       render_points_as_spheres=True, render=False)
                    if len(ends) == 1:
                        edge = 0.012 * size
                        plotter.add_mesh(pv.Cube(center=far, x_length=edge, y_length=edge, z_length=edge),
                                         color=colour, render=False)
                text = (title + "\n" if view == 0 and title else "") + (
                    f"supports: {legend}\n" if view == 0 and legend else "") + _VIEWS[view]
                plotter.add_text(text, font_size=9, render=False)
                self._camera(plotter, view, centre, size)
            self._screenshot(Path(path))
            return None
        except Exception as exc:
            if not _no_backend(exc):  # a fault in drawing, not a machine without OpenGL
                raise
            return _note(exc)

    def mode(self, fields: Mapping[str, tuple[np.ndarray, np.ndarray]], png: str | os.PathLike[str],
             gif: str | os.PathLike[str] | None = None, title: str = "",
             frames: int = FRAMES) -> str | None:
        """A complex mode (fields by part: nodes [m], complex displacement) deformed at its peak
        instant in both views (``png``) and, with ``gif``, animated over one period; returns
        None, or why the pictures were skipped (no renderer here: :data:`NO_BACKEND`)."""
        try:
            plotter = self._start()
            turn = peak_phase({k: u for k, (_, u) in fields.items()})
            allx = np.vstack([x for x, _ in fields.values()])
            centre, size = 0.5 * (allx.min(0) + allx.max(0)), float(np.ptp(allx, axis=0).max())
            peak = max(float(np.sqrt((np.abs(u) ** 2).sum(axis=1)).max()) for _, u in fields.values())
            peak = max(peak, 1e-300)
            scale = DRAWN_SHARE * size / peak
            shells = []
            for view in range(2):
                plotter.subplot(0, view)
                for i, (name, x, u, tri) in enumerate(self._shells(fields, view)):
                    u = turn * u / peak
                    poly = self._polydata(x + scale * peak * u.real, tri)
                    poly.point_data["|u|"] = np.linalg.norm(u.real, axis=1)
                    bar = view == 1 and i == 0  # one colour bar, beside the axial view
                    plotter.add_mesh(poly, scalars="|u|", cmap="viridis", clim=(0.0, 1.0),
                                     show_scalar_bar=bar, scalar_bar_args=_BAR if bar else None,
                                     render=False, **_SURFACE)
                    shells.append((poly, x, u))
                text = (title + "\n" if view == 0 and title else "") + _VIEWS[view]
                if view == 1:
                    text += f"\nlargest displacement drawn as {DRAWN_SHARE:.0%} of the rotor diameter"
                plotter.add_text(text, font_size=9, render=False)
                self._camera(plotter, view, centre, size)
            self._screenshot(Path(png))
            if gif is not None:
                self._animate(shells, scale * peak, Path(gif), frames)
            return None
        except Exception as exc:
            if not _no_backend(exc):  # a fault in drawing, not a machine without OpenGL
                raise
            return _note(exc)

    def _animate(self, shells: list, scale: float, path: Path, frames: int) -> None:
        """One period: the points and colours of every shell moved in place, one render each."""
        from PIL import Image

        still, window = self._plotter.window_size, self._plotter.render_window
        samples = window.GetMultiSamples()
        self._plotter.window_size = [int(ANIMATION_SCALE * v) for v in still]
        window.SetMultiSamples(0)  # no multi-sampling: 3 x faster per frame in software OpenGL
        images = []
        for phase in 2 * np.pi * np.arange(frames) / frames:
            for poly, x, u in shells:
                now = u.real * np.cos(phase) - u.imag * np.sin(phase)
                poly.points = x + scale * now
                poly.point_data["|u|"] = np.linalg.norm(now, axis=1)
            self._plotter.render()
            shot = self._plotter.screenshot(None, return_img=True)
            frame = Image.fromarray(shot)
            if not images:  # one palette for every frame: the first frame's and the colour map's
                palette = _palette(frame)
            images.append(frame.quantize(palette=palette, dither=Image.Dither.NONE))
        self._plotter.window_size = still
        window.SetMultiSamples(samples)
        with atomic_path(path) as tmp:
            images[0].save(tmp, format="GIF", save_all=True, append_images=images[1:],
                           duration=int(1000 / frames), loop=0)

"""Content-addressed cache of component modes.

The key is the sha256 of the canonical FE inputs of one component (its geometry, materials, mesh
size, number of modes, boundary condition, element and solver settings, and a format version) and
of the software that computed them (:func:`software`: brakefe's version and a hash of its FE and
model code, numpy, scipy, scikit-fem and gmsh versions), so changing a friction, contact, support or
placement parameter never recomputes modes, changing the shoe recomputes the shoe only, and an entry
made by other code or other library versions is never used (it is rebuilt). Residual-flexibility
vectors (the static responses to the interface loads, which for the drum depend on where the shoes
sit) are entries of their own, ``<component>_residual-<key>``, keyed by the modes' key and the loads:
moving the shoes makes those vectors again (one factorisation), never the modes. Each entry is one ``.npz``
(written atomically) with the inputs stored inside and beside it (``.json``). A truncated or
corrupt entry is detected (zip CRCs, key and shape checks), reported with a warning and rebuilt; a
failure to read that is not corruption (permissions, memory) is raised, never silently recomputed.
A cache that cannot be written (a full disk, read-only, over quota) is warned about once and the
computation goes on without it (:func:`write_entry`).

Location: ``$BRAKEFE_CACHE_DIR``, else ``$XDG_CACHE_HOME/brakefe``, else ``~/.cache/brakefe``.
"""

from __future__ import annotations

import dataclasses
import functools
import hashlib
import json
import logging
import os
import shutil
import time
import warnings
from importlib import metadata
from pathlib import Path
from typing import Any, Callable, NamedTuple, TypeVar

import numpy as np

from brakefe.fe.component_mesh import ComponentMesh
from brakefe.fe.friction_geometry import friction_geometry
from brakefe.fe.components import component as describe
from brakefe.fe.modal import ComponentModes
from brakefe.atomic import atomic_savez, atomic_write_text
from brakefe.params import Case
from brakefe.progress import solves

__all__ = [
    "FORMAT_VERSION",
    "CacheWarning",
    "cache_dir",
    "CODE_SCOPES",
    "cached_code_files",
    "modal_inputs",
    "modal_key",
    "canonical_json",
    "entry_path",
    "load_entry",
    "cached",
    "residual_inputs",
    "save_modes",
    "write_entry",
    "load_modes",
    "save_residuals",
    "load_residuals",
    "get_modes",
    "mesh_arrays",
    "mesh_from_arrays",
    "read_npz",
    "software",
    "CacheEntry",
    "cache_entries",
    "clear_cache",
]

T = TypeVar("T")
_log = logging.getLogger(__name__)

#: Bump when the meaning of cached arrays, the meshing or the FE formulation changes
#: (2: half-turn symmetric drum meshes).
FORMAT_VERSION = 2

#: Element and solver settings that are part of every key.
_FE_SETTINGS = {
    "element": "tetra10 | hexahedron 8/20/27",
    "quadrature": {"stiffness": "tet-4pt | gauss-2^3/3^3", "mass": "tet-14pt | gauss-2^3/3^3"},
    "eigensolver": {"method": "block-lanczos-shift-invert+rayleigh-ritz", "tol": 1e-10},
}


class CacheWarning(UserWarning):
    """A cache entry was unusable and is being rebuilt, or the cache cannot be written."""


#: The code whose results are cached, by scope: ``model`` (modes, the whole-brake model: any change
#: to it is a new key), ``study`` (a study's basis and its checks and estimates, made by the
#: analysis and study code too) and ``uq`` (a robustness study's sample records).
CODE_SCOPES = {
    "model": ("fe", "fom", "rom", "params.py", "affine.py"),
    "study": ("fe", "fom", "rom", "params.py", "affine.py", "analysis", "study"),
    "uq": ("fe", "fom", "rom", "params.py", "affine.py", "analysis", "study", "uq"),
}
#: The libraries whose versions are part of every key.
_LIBRARIES = ("numpy", "scipy", "scikit-fem", "gmsh")


def cached_code_files(scope: str = "model") -> list[Path]:
    """The source files whose bytes are part of the keys of ``scope`` (:data:`CODE_SCOPES`;
    ``model``: every module of ``fe/``, ``fom/`` and ``rom/`` (their subpackages too) and
    ``params.py``, ``affine.py``)."""
    root = Path(__file__).resolve().parents[1]
    return [f for part in CODE_SCOPES[scope]
            for f in ([root / part] if part.endswith(".py") else sorted((root / part).rglob("*.py")))]


@functools.lru_cache(maxsize=None)
def software(scope: str = "model") -> dict[str, str]:
    """What computes a cache entry of ``scope`` (:data:`CODE_SCOPES`): brakefe's version, the
    sha256 of the source of the code it runs (``model``: ``fe/``, ``fom/``, ``rom/``,
    ``params.py``, ``affine.py``; any edit is a new key, a development install included), and
    the versions of numpy, scipy, scikit-fem, gmsh."""
    from brakefe import __version__

    root = Path(__file__).resolve().parents[1]
    digest = hashlib.sha256()
    for f in cached_code_files(scope):
        name = f.relative_to(root) if f.is_relative_to(root) else f
        digest.update(name.as_posix().encode() + b"\0" + f.read_bytes() + b"\0")
    out = {"brakefe": __version__, "code_sha256": digest.hexdigest()}
    if scope != "model":
        out["scope"] = scope
    for name in _LIBRARIES:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = "unknown"
    return out


def cache_dir() -> Path:
    """The cache folder (not created)."""
    env = os.environ.get("BRAKEFE_CACHE_DIR")
    if env:
        return Path(env)
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "brakefe"


def modal_inputs(case: Case, component: str) -> dict[str, Any]:
    """The canonical inputs that determine the modes of ``component`` (and nothing else: not
    where the shoes sit, nor the residual vectors, see :func:`residual_inputs`)."""
    return {"format": FORMAT_VERSION, "component": component, **_FE_SETTINGS,
            **describe(component).fe_inputs(case), "software": software()}


def residual_inputs(case: Case, component: str) -> dict[str, Any] | None:
    """The canonical inputs of the residual-flexibility vectors of ``component`` (None if the
    case asks for none): its modes (their key), the interface loads (lining footprint, the
    Legendre orders) and, for the drum, where every shoe sits. A placement change therefore
    recomputes these vectors only (one factorisation), never the drum's modes."""
    if case.modal.residual_theta_order == 0 or case.modal.residual_z_order == 0:
        return None
    g = friction_geometry(case)
    residual: dict[str, Any] = {
        "theta_order": case.modal.residual_theta_order,
        "z_order": case.modal.residual_z_order,
        "radius": g.radius,
        # where the loads act (for the drum every shoe's footprint, so the placement) and how large
        "footprints": [[f.angle, f.offset, f.arc_deg, f.width] for f in describe(component).footprints(case, g)],
    }
    return {"format": FORMAT_VERSION, "component": component,
            "modes_key": modal_key(modal_inputs(case, component)), "residual": residual,
            "software": software()}


def canonical_json(inputs: dict[str, Any]) -> str:
    """The canonical (sorted, compact) JSON text of a cache entry's inputs."""
    return json.dumps(inputs, sort_keys=True, separators=(",", ":"))


def modal_key(inputs: dict[str, Any]) -> str:
    """sha256 hex digest of the canonical JSON of ``inputs``."""
    return hashlib.sha256(canonical_json(inputs).encode()).hexdigest()


def entry_path(directory: str | os.PathLike[str] | None, kind: str, inputs: dict[str, Any]) -> Path:
    """Where the cache entry of ``kind`` (a file-name prefix) made from ``inputs`` lives."""
    return (Path(directory) if directory is not None else cache_dir()) / f"{kind}-{modal_key(inputs)}.npz"


def load_entry(path: Path, load: Callable[[Path], T]) -> T | None:
    """The entry at ``path``, or None if there is none or it is unusable (``load`` raises
    ValueError; reported with a :class:`CacheWarning`, to be rebuilt)."""
    if path.exists():
        try:
            return load(path)
        except ValueError as exc:
            warnings.warn(f"rebuilding corrupt cache entry: {exc}", CacheWarning, stacklevel=3)
    return None


def cached(path: Path, load: Callable[[Path], T], build: Callable[[], T],
           save: Callable[[T, Path], object]) -> tuple[T, bool]:
    """The entry at ``path`` if it loads (:func:`load_entry`), else ``build()``, saved with
    ``save``. Returns the value and whether it came from the cache."""
    value = load_entry(path, load)
    if value is not None:
        return value, True
    value = build()
    save(value, path)
    return value, False


def read_npz(path: Path, what: str) -> dict[str, np.ndarray]:
    """Every array of the ``.npz`` at ``path`` (each read, so zip CRCs are checked).

    Raises
    ------
    ValueError
        The file is truncated or corrupt (an entry to rebuild).
    OSError, MemoryError
        Reading failed for another reason (permissions, a disk error, memory): not the entry's
        fault, so not silently recomputed.
    """
    try:
        with np.load(path, allow_pickle=False) as data:
            return {k: data[k] for k in data.files}
    except (OSError, MemoryError):
        raise
    except Exception as exc:  # zipfile.BadZipFile, EOFError, ValueError, zlib.error, ...
        raise ValueError(f"{path}: unreadable {what} ({type(exc).__name__}: {exc})") from None


def mesh_arrays(mesh: ComponentMesh, prefix: str = "") -> dict[str, np.ndarray]:
    """The arrays of ``mesh`` for an ``.npz`` entry (keys start with ``prefix``)."""
    arrays = {
        f"{prefix}name": np.array(mesh.name),
        f"{prefix}nodes": mesh.nodes,
        f"{prefix}elements": mesh.elements,
        f"{prefix}region_names": np.array(list(mesh.regions), dtype=str),
        f"{prefix}surface_names": np.array(list(mesh.surfaces), dtype=str),
        f"{prefix}node_set_names": np.array(list(mesh.node_sets), dtype=str),
    }
    for i, ids in enumerate(mesh.regions.values()):
        arrays[f"{prefix}region_{i}"] = ids
    for i, faces in enumerate(mesh.surfaces.values()):
        arrays[f"{prefix}surface_{i}"] = faces
    for i, nodes in enumerate(mesh.node_sets.values()):
        arrays[f"{prefix}node_set_{i}"] = nodes
    return arrays


def mesh_from_arrays(arrays: dict[str, np.ndarray], prefix: str = "") -> ComponentMesh:
    """The mesh written by :func:`mesh_arrays` (KeyError if a part is missing)."""
    regions = {str(n): arrays[f"{prefix}region_{i}"] for i, n in enumerate(arrays[f"{prefix}region_names"])}
    surfaces = {str(n): arrays[f"{prefix}surface_{i}"]
                for i, n in enumerate(arrays[f"{prefix}surface_names"])}
    node_sets = {str(n): arrays[f"{prefix}node_set_{i}"]
                 for i, n in enumerate(arrays[f"{prefix}node_set_names"])}
    return ComponentMesh(str(arrays[f"{prefix}name"]), arrays[f"{prefix}nodes"],
                         arrays[f"{prefix}elements"], regions, surfaces, node_sets)


def write_entry(path: Path, arrays: dict[str, Any], inputs: dict[str, Any]) -> Path | None:
    """Write the cache entry ``path`` (.npz: ``arrays`` with the key and the inputs; the inputs
    beside it as .json), each file atomically. Returns ``path``, or None if the cache cannot be
    written (no space, read-only, quota, not a folder): the cache is an optimisation, so the
    computation goes on, with one :class:`CacheWarning` per folder naming it and the size the
    entry needed."""
    try:
        atomic_savez(path, key=np.array(modal_key(inputs)), inputs=np.array(canonical_json(inputs)), **arrays)
        atomic_write_text(path.with_suffix(".json"), json.dumps(inputs, indent=2, sort_keys=True))
        return path
    except OSError as exc:
        folder = path.parent.absolute()
        if folder not in _UNWRITABLE:
            _UNWRITABLE.add(folder)
            size = sum(np.asarray(a).nbytes for a in arrays.values())
            warnings.warn(f"cache folder {str(folder)!r} cannot be written ({exc.strerror or exc}; this entry "
                          f"needs {size / 1e6:.1f} MB{_free_space(folder)}): going on without caching, so "
                          "the next run computes it again; free space or set BRAKEFE_CACHE_DIR to another "
                          "folder", CacheWarning, stacklevel=2)
        return None


#: Cache folders that could not be written in this process (warned once each).
_UNWRITABLE: set[Path] = set()


def _free_space(folder: Path) -> str:
    """``", X MB free"`` for the file system of ``folder`` (empty if unknown)."""
    while not folder.exists() and folder != folder.parent:
        folder = folder.parent
    try:
        return f", {shutil.disk_usage(folder).free / 1e6:.1f} MB free"
    except OSError:
        return ""


def save_modes(modes: ComponentModes, path: str | os.PathLike[str]) -> Path | None:
    """Write ``modes`` (mesh included, residual vectors not: :func:`save_residuals`) to ``path``
    (.npz) atomically, inputs beside it (.json) (:func:`write_entry`: None if the cache cannot
    be written)."""
    arrays = {
        **mesh_arrays(modes.mesh),
        "omega2": modes.omega2,
        "shapes": modes.shapes,
        "mass": np.array(modes.mass),
        "n_rigid": np.array(modes.n_rigid),
        "fixed_nodes": modes.fixed_nodes,
        "timings": np.array(json.dumps(dict(modes.timings))),
        "diagnostics": np.array(json.dumps(dict(modes.diagnostics))),
    }
    return write_entry(Path(path), arrays, dict(modes.inputs))


def load_modes(path: str | os.PathLike[str], expected_inputs: dict[str, Any] | None = None) -> ComponentModes:
    """Read modes written by :func:`save_modes`.

    Raises
    ------
    ValueError
        If the file is truncated or corrupt, inconsistent, or (with ``expected_inputs``) was
        made from other inputs.
    OSError, MemoryError
        If it cannot be read for another reason (see :func:`read_npz`).
    """
    path = Path(path)
    arrays = read_npz(path, "modes file")
    try:
        inputs = json.loads(str(arrays["inputs"]))
        if modal_key(inputs) != str(arrays["key"]):
            raise ValueError("stored key does not match the stored inputs")
        if expected_inputs is not None and canonical_json(inputs) != canonical_json(expected_inputs):
            raise ValueError("made from other inputs")
        mesh = mesh_from_arrays(arrays)
        omega2, shapes = arrays["omega2"], arrays["shapes"]
        if shapes.shape != (3 * mesh.n_nodes, omega2.size) or not np.all(np.isfinite(shapes)):
            raise ValueError(f"shapes {shapes.shape} do not fit {mesh.n_nodes} nodes x {omega2.size} modes")
        return ComponentModes(
            mesh=mesh,
            omega2=omega2,
            shapes=shapes,
            mass=float(arrays["mass"]),
            n_rigid=int(arrays["n_rigid"]),
            fixed_nodes=arrays["fixed_nodes"],
            inputs=inputs,
            timings=json.loads(str(arrays["timings"])),
            diagnostics=json.loads(str(arrays["diagnostics"])),
        )
    except (KeyError, ValueError, json.JSONDecodeError) as exc:
        raise ValueError(f"{path}: inconsistent modes file ({exc})") from None


def save_residuals(omega2: np.ndarray, shapes: np.ndarray, inputs: dict[str, Any], seconds: float,
                   path: str | os.PathLike[str]) -> Path | None:
    """Write residual-flexibility vectors (Rayleigh quotients [rad^2/s^2], shapes (3 n_nodes,
    n)) made from ``inputs`` (:func:`residual_inputs`) in ``seconds`` to ``path`` atomically
    (:func:`write_entry`: None if the cache cannot be written)."""
    return write_entry(Path(path), {"residual_omega2": omega2, "residual_shapes": shapes,
                                      "seconds": np.array(seconds)}, inputs)


def load_residuals(path: str | os.PathLike[str], expected_inputs: dict[str, Any],
                   n_dofs: int) -> tuple[np.ndarray, np.ndarray]:
    """The Rayleigh quotients and vectors written by :func:`save_residuals`.

    Raises
    ------
    ValueError
        If the file is truncated, corrupt or malformed (shapes other than (``n_dofs``, n)), or
        was made from other inputs. OSError, MemoryError as :func:`read_npz`.
    """
    path = Path(path)
    arrays = read_npz(path, "residual-vectors file")
    try:
        inputs = json.loads(str(arrays["inputs"]))
        if modal_key(inputs) != str(arrays["key"]) or canonical_json(inputs) != canonical_json(expected_inputs):
            raise ValueError("made from other inputs")
        omega2, shapes = arrays["residual_omega2"], arrays["residual_shapes"]
        if shapes.shape != (n_dofs, omega2.size) or not np.all(np.isfinite(shapes)):
            raise ValueError(f"residual vectors {shapes.shape} do not fit {n_dofs} DOFs x {omega2.size}")
        return omega2, shapes
    except (KeyError, ValueError, json.JSONDecodeError) as exc:
        raise ValueError(f"{path}: inconsistent residual-vectors file ({exc})") from None


def get_modes(
    case: Case,
    component: str,
    *,
    directory: str | os.PathLike[str] | None = None,
) -> ComponentModes:
    """The modes of ``component``: from the cache if present and sound, else computed and cached.

    Parameters
    ----------
    case
        The case; only the component's FE inputs (see :func:`modal_inputs`) matter.
    component
        ``"drum"`` (clamped on ``clamp``) or ``"shoe"`` (free-free).
    directory
        Cache folder (default :func:`cache_dir`).

    Stage messages are logged (INFO), the Lanczos solves as progress records
    (:mod:`brakefe.progress`).
    """
    from brakefe.fe.load_patterns import interface_loads
    from brakefe.fe.mesh import mesh_component
    from brakefe.fe.modal import component_materials, component_modes, component_residuals

    say = _log.info
    described = describe(component)
    inputs, res_inputs = modal_inputs(case, component), residual_inputs(case, component)
    path = entry_path(directory, component, inputs)
    res_path = None if res_inputs is None else entry_path(directory, f"{component}_residual", res_inputs)
    modes = load_entry(path, lambda p: load_modes(p, expected_inputs=inputs))
    if modes is None:  # one factorisation for the modes and the residual vectors
        start = time.perf_counter()
        mesh = mesh_component(case, component)
        mesh_time = time.perf_counter() - start
        say(f"{component}: meshed, {mesh.n_nodes} nodes, {mesh.n_elements} {mesh.element.name} in {mesh_time:.1f} s")
        n_modes = inputs["n_modes"]
        modes = component_modes(
            mesh, component_materials(case, component), n_modes, clamp=described.clamp, inputs=inputs,
            on_solve=lambda n: solves(component, n, 3 * n_modes),
            loads=interface_loads(case, component, mesh) if res_inputs is not None else (),
        )
        modes = dataclasses.replace(modes, timings={"mesh": mesh_time, **modes.timings})
        save_modes(modes, path)
        if res_path is not None:
            save_residuals(modes.residual_omega2, modes.residual_shapes, res_inputs,
                           modes.timings["residual"], res_path)
        return modes
    say(f"{component}: {modes.n_modes} modes from cache {path}")
    if res_path is None:
        return modes
    n_dofs = 3 * modes.mesh.n_nodes
    found = load_entry(res_path, lambda p: load_residuals(p, res_inputs, n_dofs))
    if found is None:  # e.g. the shoes moved: the same modes, new interface loads
        w, x, seconds = component_residuals(modes, component_materials(case, component),
                                            interface_loads(case, component, modes.mesh),
                                            clamp=described.clamp)
        save_residuals(w, x, res_inputs, seconds, res_path)
        say(f"{component}: {w.size} residual vectors for this placement in {seconds:.1f} s")
        found = (w, x)
    return dataclasses.replace(modes, residual_omega2=found[0], residual_shapes=found[1])


class CacheEntry(NamedTuple):
    """One cache entry: its ``.npz`` path, kind (``drum``, ``shoe``, ``reference``), size [bytes],
    modification time [s since the epoch], the software that made it (from its ``.json``; empty if
    unknown) and whether that is the software running now (else it is never used again)."""

    path: Path
    kind: str
    size: int
    mtime: float
    software: dict
    current: bool


def cache_entries(directory: str | os.PathLike[str] | None = None) -> list[CacheEntry]:
    """Every entry of the cache folder, oldest first."""
    folder = Path(directory) if directory is not None else cache_dir()
    now = {scope: software(scope) for scope in CODE_SCOPES}
    out = []
    for path in sorted(folder.glob("*-*.npz")):
        side = path.with_suffix(".json")
        try:
            inputs = json.loads(side.read_text(encoding="utf-8"))
        except (OSError, ValueError):
            inputs = {}
        made = inputs.get("software") or {}
        stat = path.stat()
        size = stat.st_size + (side.stat().st_size if side.exists() else 0)
        current = bool(made) and made == now.get(made.get("scope", "model"))
        out.append(CacheEntry(path, path.name.split("-")[0], size, stat.st_mtime, made, current))
    return sorted(out, key=lambda e: e.mtime)


def clear_cache(directory: str | os.PathLike[str] | None = None, stale_only: bool = False) -> tuple[int, int]:
    """Remove the cache entries (with ``stale_only``: those made by other software); returns how
    many and how many bytes."""
    count = freed = 0
    for entry in cache_entries(directory):
        if stale_only and entry.current:
            continue
        for f in (entry.path, entry.path.with_suffix(".json")):
            if f.exists():
                f.unlink()
        count, freed = count + 1, freed + entry.size
    return count, freed

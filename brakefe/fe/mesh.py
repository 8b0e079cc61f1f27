"""Second-order tetrahedral meshes of the drum and the shoe: the mesh type and the entry point.

The geometry builders are :mod:`brakefe.fe.builders`, the gmsh session and mesh files
:mod:`brakefe.fe.gmsh_io` (the only module that talks to gmsh), the scikit-fem adapter
:mod:`brakefe.fe.skfem_adapter`.

Frames
------
* Drum: axis z; the ring occupies ``0 <= z <= w_d``, the cap ``-h_c <= z <= 0``.
* Shoe (with lining): its own frame, centred on the +x axis (theta = 0) with its mid-plane at
  ``z = 0``. :mod:`brakefe.rom` places each shoe rigidly (rotation about z, axial shift), so the
  shoe's modes never depend on where the shoe sits.

Physical groups
---------------
* drum: volume ``drum``; surfaces ``clamp`` (bolt-hole walls), ``friction_surface``
  (ring inner surface ``r = r_d``).
* shoe: volumes ``steel`` (table + rib) and ``lining``; surface ``friction_surface`` (lining outer
  surface ``r = r_d``).

Elements are gmsh ``tetra10`` with the mid-edge nodes placed on the CAD geometry (curved
boundaries); connectivity is stored in gmsh's node order.
"""

from __future__ import annotations

import multiprocessing
import signal
from dataclasses import dataclass, field
from typing import Mapping

import numpy as np

from brakefe.errors import BrakefeError
from brakefe.parallel import in_process_only
from brakefe.params import Case

__all__ = ["ComponentMesh", "MeshError", "mesh_component"]



class MeshError(BrakefeError, RuntimeError):
    """Meshing failed or produced an unusable mesh."""


def _frozen(array: np.ndarray, dtype: type) -> np.ndarray:
    out = np.ascontiguousarray(array, dtype=dtype)
    out.flags.writeable = False
    return out


@dataclass(frozen=True, eq=False)
class ComponentMesh:
    """A tagged second-order tetrahedral mesh of one component.

    Attributes
    ----------
    name
        Component name (``"drum"`` or ``"shoe"``).
    nodes
        Node coordinates, shape (n_nodes, 3) [m].
    elements
        tetra10 connectivity in gmsh node order, shape (n_elements, 10).
    regions
        Volume physical group name -> indices into ``elements``.
    surfaces
        Surface physical group name -> triangle6 connectivity, shape (n_faces, 6).
    """

    name: str
    nodes: np.ndarray
    elements: np.ndarray
    regions: Mapping[str, np.ndarray] = field(default_factory=dict)
    surfaces: Mapping[str, np.ndarray] = field(default_factory=dict)

    def __post_init__(self) -> None:
        object.__setattr__(self, "nodes", _frozen(self.nodes, np.float64))
        object.__setattr__(self, "elements", _frozen(self.elements, np.int64))
        object.__setattr__(
            self, "regions", {k: _frozen(v, np.int64) for k, v in self.regions.items()}
        )
        object.__setattr__(
            self, "surfaces", {k: _frozen(v, np.int64) for k, v in self.surfaces.items()}
        )
        if self.nodes.ndim != 2 or self.nodes.shape[1] != 3:
            raise MeshError(f"{self.name}: nodes must have shape (n, 3), got {self.nodes.shape}")
        if self.elements.ndim != 2 or self.elements.shape[1] != 10:
            raise MeshError(f"{self.name}: elements must be tetra10, got {self.elements.shape}")

    @property
    def n_nodes(self) -> int:
        """Number of nodes."""
        return int(self.nodes.shape[0])

    @property
    def n_elements(self) -> int:
        """Number of tetra10 elements."""
        return int(self.elements.shape[0])

    def region_ids(self) -> np.ndarray:
        """1-based index of each element's volume group (in ``regions`` order), (n_elements,)."""
        ids = np.zeros(self.n_elements, dtype=np.int32)
        for i, members in enumerate(self.regions.values(), start=1):
            ids[members] = i
        return ids

    def free_dofs(self, clamp: str | None) -> np.ndarray:
        """DOFs (3 * node + component) not fixed by clamping the surface group ``clamp``
        in all directions; all DOFs when ``clamp`` is None."""
        free = np.ones(3 * self.n_nodes, dtype=bool)
        if clamp is not None:
            if clamp not in self.surfaces:
                raise MeshError(f"{self.name}: no surface group {clamp!r} to clamp")
            fixed = np.unique(self.surfaces[clamp])
            free[(3 * fixed[:, None] + np.arange(3)).ravel()] = False
        return np.flatnonzero(free)


def mesh_component(case: Case, component: str) -> ComponentMesh:
    """Mesh ``component`` (``"drum"`` or ``"shoe"``) of ``case`` at the case's mesh size.

    gmsh runs in a child process: a call into gmsh cannot be interrupted from Python, so on
    Ctrl-C (KeyboardInterrupt) the child is killed at once and the interrupt goes on; gmsh's
    memory is returned when the child ends. Where this process may not start one -- a daemonic
    process, such as a default Dask worker, or a task of a distributed study
    (:func:`brakefe.parallel.in_process`), which its engine cancels and restarts itself -- gmsh
    runs here.
    """
    from brakefe.fe.components import check_mesh_sizes, component as describe

    described = describe(component)
    check_mesh_sizes(case, (component,))
    if in_process_only():
        return described.build(case)
    mesh = _in_child(described.build, case)
    # unpickled arrays are writeable again: rebuild to freeze them
    return ComponentMesh(mesh.name, mesh.nodes, mesh.elements, mesh.regions, mesh.surfaces)


def _child_main(conn, fn, args) -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the parent decides, and kills
    try:
        conn.send(("ok", fn(*args)))
    except Exception as exc:  # sent to the parent, raised there
        try:
            conn.send(("error", exc))
        except Exception:  # not picklable
            conn.send(("error", MeshError(f"{type(exc).__name__}: {exc}")))
    finally:
        conn.close()


def _in_child(fn, *args):
    """``fn(*args)`` in a forked child process (spawned where fork does not exist); the child
    is killed on KeyboardInterrupt in the parent."""
    method = "fork" if "fork" in multiprocessing.get_all_start_methods() else "spawn"
    ctx = multiprocessing.get_context(method)
    receive, send = ctx.Pipe(duplex=False)
    child = ctx.Process(target=_child_main, args=(send, fn, args), daemon=True)
    child.start()
    send.close()
    try:
        try:
            status, value = receive.recv()
        except EOFError:
            child.join()
            raise MeshError(f"meshing process ended without a result (exit code {child.exitcode}; "
                            "out of memory?)") from None
    except BaseException:
        child.kill()
        child.join()
        raise
    finally:
        receive.close()
    child.join()
    if status == "error":
        raise value
    return value

"""Second-order tetrahedral meshes of the drum and the shoe: the entry point.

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

import functools
import multiprocessing
import signal
from pathlib import Path
from typing import TYPE_CHECKING

from brakefe.fe.component_mesh import ComponentMesh, MeshError
from brakefe.fe.in_place import Place, file_place, own_frame
from brakefe.parallel import in_process_only
from brakefe.params import Case

if TYPE_CHECKING:
    from brakefe.fe.imported import MeshSource

#: ComponentMesh and MeshError live in :mod:`brakefe.fe.component_mesh` (a leaf, so that the
#: builders and every stage can import them without this entry point); named here too, as before.
__all__ = ["ComponentMesh", "MeshError", "mesh_component", "shoe_place", "source_path"]



def mesh_component(case: Case, component: str) -> ComponentMesh:
    """Mesh ``component`` (``"drum"``, ``"shoe"``, ...) of ``case`` at the case's mesh size (from
    its tables, or from the CAD file the case names: :mod:`brakefe.fe.cad`), or read it from the
    mesh file the case names (:mod:`brakefe.fe.imported`); a shoe given in place in its own
    frame (:mod:`brakefe.fe.in_place`).

    gmsh runs in a child process: a call into gmsh cannot be interrupted from Python, so on
    Ctrl-C (KeyboardInterrupt) the child is killed at once and the interrupt goes on; gmsh's
    memory is returned when the child ends. Where this process may not start one -- a daemonic
    process, such as a default Dask worker, or a task of a distributed study
    (:func:`brakefe.parallel.in_process`), which its engine cancels and restarts itself -- gmsh
    runs here.
    """
    from brakefe.fe.components import component as describe

    described = describe(component)
    if described.in_place:  # its file is in the brake frame: kept in its own
        return own_frame(_from_file(case, component), shoe_place(case, component))
    return _from_file(case, component) if source_path(case, component) else _built(case, described)


def shoe_place(case: Case, component: str) -> Place:
    """Where shoe ``component`` given in place (``"shoe1"``, ``"shoe2"``) sits in the brake, read
    from its file (:func:`brakefe.fe.in_place.file_place`)."""
    return file_place(_from_file(case, component))


def _from_file(case: Case, component: str) -> ComponentMesh:
    """``component``'s mesh as its mesh or CAD file gives it (read once per process and file)."""
    from brakefe.fe.components import check_mesh_sizes, component as describe
    from brakefe.fe.imported import file_sha256, mesh_source, read_cached

    source = mesh_source(case, component)
    if source is not None:  # read from its file (meshio: interruptible, no child needed)
        check_mesh_sizes(case, (component,))
        return read_cached(component, source)
    cad = mesh_source(case, component, "cad")  # mesh_cad bounds a CAD mesh itself, from the
    return _cad_once(component, cad, file_sha256(cad.path), describe(component).size(case))  # volume it imports


def _built(case: Case, described) -> ComponentMesh:
    """The component of ``case`` meshed by its builder (gmsh in a child process)."""
    from brakefe.fe.components import check_mesh_sizes

    check_mesh_sizes(case, (described.name,))
    if in_process_only():
        return described.build(case)
    mesh = _in_child(described.build, case)
    # unpickled arrays are writeable again: rebuild to freeze them
    return ComponentMesh(mesh.name, mesh.nodes, mesh.elements, mesh.regions, mesh.surfaces)


@functools.lru_cache(maxsize=4)
def _cad_once(component: str, source: "MeshSource", sha256: str, size: float) -> ComponentMesh:
    """A CAD file meshed once per process, file content and size (gmsh in a child, as the builders)."""
    from brakefe.fe.cad import mesh_cad
    from brakefe.fe.components import ELEMENTS_PER_H3, MAX_ELEMENTS

    args = (component, source, size, MAX_ELEMENTS, ELEMENTS_PER_H3)
    mesh = mesh_cad(*args) if in_process_only() else _in_child(mesh_cad, *args)
    return ComponentMesh(mesh.name, mesh.nodes, mesh.elements, mesh.regions, mesh.surfaces)


def source_path(case: Case, component: str) -> Path | None:
    """The file ``component`` of ``case`` is made from (its section's ``mesh`` or ``cad``), or
    None if it is built from the case's tables."""
    section = getattr(case, component, None)
    name = next((getattr(section, k) for k in ("mesh", "cad") if getattr(section, k, "")), "")
    return Path(name) if name else None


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

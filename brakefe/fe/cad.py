"""A component meshed from a CAD file: STEP (``.step``, ``.stp``), IGES (``.iges``, ``.igs``) or
BREP (``.brep``) through gmsh's OpenCASCADE importer, with the builders' mesh options (second
order, mid-edge nodes on the CAD surfaces, the component's mesh size and its element bound).

STEP and IGES carry their unit and are read in metres; a BREP has none and is scaled by the
case's ``units``. Several solids are fragmented into one conforming mesh. The roles (the case's
``groups``) are found by name or by rule:

* ``"cylinder:R"`` -- the surfaces on a cylinder of radius R [m] whose axis is parallel to z
  (any centre: the bolt holes of a drum, ``cylinder:0.008``; its friction surface,
  ``cylinder:0.16``);
* ``"box:X0,Y0,Z0,X1,Y1,Z1"`` -- the entities (solids for a volume role, surfaces for a surface
  role) whose bounding box lies inside this box [m];
* any other text -- the entities whose name in the file (STEP labels) is it or ends in ``/`` it.

A component that is one volume (the drum) is every solid of the file. A role that finds nothing,
or solids left in no volume role, are refused (:class:`~brakefe.fe.imported.ImportedMeshError`,
naming the file, the role and what the file holds).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from brakefe.fe.component_mesh import ComponentMesh
from brakefe.fe.gmsh_io import _add_physical, _extract, _set_mesh_options, _surface_points, gmsh_session
from brakefe.fe.imported import ImportedMeshError, MeshSource
from brakefe.fe.measure import fit_circle
from brakefe.params import CAD_SUFFIXES, UNITS, parse_box

__all__ = ["mesh_cad", "cad_volume"]
#: Relative tolerance of the cylinder rule (CAD surfaces are exact).
_CYLINDER_TOL = 1e-6


def _import(gmsh, source: MeshSource) -> None:
    """The file's shapes in the current model, in metres, fragmented into conforming solids."""
    path = Path(source.path)
    if path.suffix.lower() not in CAD_SUFFIXES:
        raise ImportedMeshError(f"{path}: not a CAD file brakefe reads ({', '.join(CAD_SUFFIXES)})")
    occ = gmsh.model.occ
    gmsh.option.setString("Geometry.OCCTargetUnit", "M")  # STEP / IGES carry their unit
    try:
        occ.importShapes(str(path))
    except Exception as exc:  # noqa: BLE001 -- gmsh raises a bare Exception with OCC's reason
        raise ImportedMeshError(f"{path}: OpenCASCADE cannot read it ({exc})") from None
    solids = occ.getEntities(3)
    if not solids:
        raise ImportedMeshError(f"{path}: holds no solid (a component is meshed from its solids)")
    if path.suffix.lower() == ".brep" and UNITS[source.units] != 1.0:
        scale = UNITS[source.units]
        occ.dilate(occ.getEntities(), 0, 0, 0, scale, scale, scale)
    if len(solids) > 1:
        occ.fragment(solids, [])
    occ.synchronize()


def cad_volume(source: MeshSource) -> float:
    """The volume [m^3] of a CAD file's solids (the element-count estimate's)."""
    with gmsh_session("cad") as gmsh:
        _import(gmsh, source)
        return float(sum(gmsh.model.occ.getMass(3, t) for _, t in gmsh.model.occ.getEntities(3)))


def _on_cylinder(points: np.ndarray, radius: float) -> bool:
    """Whether ``points`` lie on a z-parallel cylinder of ``radius`` [m], about any axis."""
    cx, cy, _ = fit_circle(points[:, :2])
    r = np.hypot(points[:, 0] - cx, points[:, 1] - cy)
    return bool(np.all(np.abs(r - radius) < _CYLINDER_TOL * radius)) and math.isfinite(radius)


def _find(gmsh, dim: int, rule: str, path: Path, role: str) -> list[int]:
    """The entities of dimension ``dim`` a rule (module docstring) selects."""
    model = gmsh.model
    tags = [t for _, t in model.getEntities(dim)]
    kind, _, spec = rule.partition(":")
    try:
        if kind == "cylinder" and dim == 2:
            radius = float(spec)
            return [t for t in tags if _on_cylinder(_surface_points(gmsh, t), radius)]
        if kind == "box":
            lo, hi = parse_box(rule)
            return [t for t in tags if np.all(np.array(model.getBoundingBox(dim, t)[:3]) >= lo)
                    and np.all(np.array(model.getBoundingBox(dim, t)[3:]) <= hi)]
    except ValueError:
        raise ImportedMeshError(f"{path}: groups.{role} = {rule!r}: expected cylinder:R or "
                                "box:X0,Y0,Z0,X1,Y1,Z1 (numbers, metres) or a name in the file") from None
    return [t for t in tags if model.getEntityName(dim, t) == rule or model.getEntityName(dim, t).endswith("/" + rule)]


def mesh_cad(name: str, source: MeshSource, size: float, max_elements: int, per_h3: float) -> ComponentMesh:
    """Component ``name`` meshed from the CAD file of ``source`` at element size ``size`` [m]
    (module docstring); refused before meshing if its estimated element count ``per_h3`` V /
    size^3 exceeds ``max_elements``.

    Raises
    ------
    ImportedMeshError
        Naming the file, the role and the numbers.
    """
    path = Path(source.path)
    with gmsh_session(name) as gmsh:
        _import(gmsh, source)
        model = gmsh.model
        solids = [t for _, t in model.getEntities(3)]
        volume = sum(model.occ.getMass(3, t) for t in solids)
        estimate = per_h3 * volume / size ** 3
        if estimate > max_elements:
            raise ImportedMeshError(f"{path}: about {estimate:,.0f} elements at {size:g} m ({volume:.4g} m^3), more "
                                    f"than the limit of {max_elements:,}: a coarser mesh size")
        if source.volumes is None:
            _add_physical(gmsh, 3, solids, name, name)
        else:
            taken: set[int] = set()
            for role, rule in source.volumes.items():
                found = _find(gmsh, 3, rule, path, role)
                if not found:
                    raise ImportedMeshError(f"{path}: groups.{role} = {rule!r} selects no solid (the file's "
                                            f"solids: {_listing(gmsh, 3)})")
                _add_physical(gmsh, 3, found, role, name)
                taken.update(found)
            left = sorted(set(solids) - taken)
            if left:
                raise ImportedMeshError(f"{path}: solids {left} are in no group of "
                                        f"{', '.join(f'{r} = {g!r}' for r, g in source.volumes.items())}")
        for role, rule in source.surfaces.items():
            found = _find(gmsh, 2, rule, path, role)
            if not found:
                raise ImportedMeshError(f"{path}: groups.{role} = {rule!r} selects no surface (the file has "
                                        f"{len(model.getEntities(2))} surfaces; names: {_listing(gmsh, 2)})")
            _add_physical(gmsh, 2, found, role, name)
        _set_mesh_options(gmsh, size)
        model.mesh.generate(3)
        return _extract(gmsh, name)


def _listing(gmsh, dim: int) -> str:
    """The entities of dimension ``dim``: tag, name and bounding box (for messages)."""
    model = gmsh.model
    rows = []
    for _, t in model.getEntities(dim)[:12]:
        box = ", ".join(f"{v:.4g}" for v in model.getBoundingBox(dim, t))
        rows.append(f"{t} {model.getEntityName(dim, t) or '(unnamed)'} [{box}]")
    return "; ".join(rows) or "none"

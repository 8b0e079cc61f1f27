"""One description of each brake component: everything the FE stages need to know about it.

A :class:`Component` names the case sections its geometry and materials come from (its FE inputs,
so the cache key), its volume groups and their materials, its boundary condition, its mesh-size
and mode-count fields, its thinnest walls (the mesh-size bound) and its mesh builder. Meshing,
materials, the mode cache, mesh-size checks and convergence studies read it instead of
switching on the component's name, so a new component is one more description.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Callable

import numpy as np

from brakefe.fe.measure import (disc_areas, disc_volumes, drum_areas, drum_volumes, pad_areas, pad_volumes,
                                shoe_areas, shoe_volumes)
from brakefe.fe.node_sets import pad_node_sets, shoe_node_sets
from brakefe.params import IN_PLACE_SHOES, Case, CaseError, as_dict, field_value

if TYPE_CHECKING:
    from brakefe.fe.component_mesh import ComponentMesh

__all__ = ["Component", "COMPONENTS", "KIND_COMPONENTS", "case_components", "component", "check_mesh_sizes", "estimated_elements", "MAX_ELEMENTS",
           "ELEMENTS_PER_H3", "MAX_SIZE_PER_WALL"]

#: Largest estimated number of tetra10 elements per component (about 1.5 M DOFs): beyond it the
#: whole-brake eigen-solve outgrows a 24 GiB machine. The estimate is 6 V / h^3 (V the component's
#: volume, h its mesh size); measured: 5.4 (drum, 4 mm: 213,806 elements) to 8.9 (drum, 10 mm).
MAX_ELEMENTS = 300_000
#: Coefficient of that estimate.
ELEMENTS_PER_H3 = 6.0
#: Largest mesh size, as a multiple of the component's thinnest wall: coarser elements span the
#: wall; gmsh returned inverted elements for the drum at 0.15 m (16 x its 9 mm cap) and the shoe
#: at 0.05 m (13 x its 3.8 mm table), valid ones at 0.08 m and 0.03 m.
MAX_SIZE_PER_WALL = 6.0


@dataclass(frozen=True)
class Component:
    """A brake component as the FE stages see it.

    Attributes
    ----------
    name
        ``"drum"``, ``"shoe"`` (``"shoe1"``, ``"shoe2"`` in place), ``"disc"``, ``"pad"``.
    sections
        Case sections its FE result depends on (geometry and materials; with the mesh size and
        mode count, its cache key).
    materials
        Volume group -> case section of its material.
    clamp
        Surface group clamped in all directions, None for a free-free component.
    size_field, modes_field
        The case fields of its mesh size [m] and number of modes.
    walls
        Case fields of its wall thicknesses [m] (the coarsest mesh allowed is MAX_SIZE_PER_WALL
        times the thinnest).
    build
        The mesh builder ``build(case) -> ComponentMesh``.
    volumes, areas
        Exact volumes [m^3] of its volume groups and areas [m^2] of its surface groups,
        ``f(case) -> {group: value}`` (mesh checks, the element-count bound).
    footprints
        The linings on its friction surface, in its own frame:
        ``f(case, geometry) -> (Lining, ...)`` (:class:`brakefe.fe.friction_geometry.Lining`,
        ``geometry`` the case's :class:`~brakefe.fe.friction_geometry.FrictionGeometry`): the
        interface loads of its residual-flexibility vectors; a shoe sees its own lining at its
        frame's origin, the drum every shoe's where it sits.
    node_sets
        Its named node sets, where supports act: ``f(case, nodes) -> {name: node indices}``
        (nodes in its own frame; :mod:`brakefe.fe.node_sets`).
    geometry
        The sections of ``sections`` an imported mesh decides (not used then).
    in_place
        Whether it is one shoe given in place (``[shoe1]``, ``[shoe2]``: its file in the brake
        frame, kept in its own frame, :mod:`brakefe.fe.in_place`).
    """

    name: str
    sections: tuple[str, ...]
    materials: dict
    clamp: str | None
    size_field: str
    modes_field: str
    walls: tuple[str, ...]
    build: Callable[[Case], "ComponentMesh"]
    volumes: Callable[[Case], dict]
    areas: Callable[[Case], dict]
    footprints: Callable[[Case, Any], tuple]
    node_sets: Callable[[Case, np.ndarray], dict]
    geometry: tuple[str, ...] = ()
    in_place: bool = False

    def size(self, case: Case) -> float:
        """Its mesh size in ``case`` [m]."""
        return float(field_value(case, self.size_field))

    def n_modes(self, case: Case) -> int:
        """Its number of modes in ``case``."""
        return int(field_value(case, self.modes_field))

    def sized(self, case: Case, size: float) -> Case:
        """``case`` with this component's mesh size set to ``size`` [m]."""
        section, key = self.size_field.split(".")
        return dataclasses.replace(case, **{section: dataclasses.replace(getattr(case, section), **{key: size})})

    def imported(self, case: Case) -> bool:
        """Whether ``case`` gives this component as a mesh file (its section's ``mesh``)."""
        return bool(getattr(getattr(case, self.name), "mesh", ""))

    def from_cad(self, case: Case) -> bool:
        """Whether ``case`` gives this component as a CAD file (its section's ``cad``)."""
        return bool(getattr(getattr(case, self.name), "cad", ""))

    def fe_inputs(self, case: Case) -> dict[str, Any]:
        """The case values its modes depend on (geometry, materials, mesh size, mode count,
        boundary condition); for an imported mesh, the file's content (sha256), units and groups
        instead of the geometry sections and the mesh size (a moved file keeps its modes)."""
        plain = as_dict(case)  # JSON's types: what a cache entry's inputs read back as
        boundary = {"n_modes": self.n_modes(case), "boundary": "free" if self.clamp is None else self.clamp}
        if not (self.imported(case) or self.from_cad(case)):
            return {**{s: plain[s] for s in self.sections}, "mesh_size": self.size(case), **boundary}
        from brakefe.fe.imported import file_sha256

        section = getattr(case, self.name)
        key = "mesh" if self.imported(case) else "cad"
        inputs = {**{s: plain[s] for s in self.sections if s not in self.geometry},
                  f"{key}_file": {"sha256": file_sha256(getattr(section, key)), "units": section.units,
                                  "groups": section.groups.as_dict()}, **boundary}
        return inputs if key == "mesh" else {**inputs, "mesh_size": self.size(case)}


def _build_drum(case: Case) -> "ComponentMesh":
    from brakefe.fe.builders import build_drum_mesh

    return build_drum_mesh(case.drum, case.mesh.drum_size)


def _build_shoe(case: Case) -> "ComponentMesh":
    from brakefe.fe.builders import build_shoe_mesh

    return build_shoe_mesh(case.shoe, case.lining, case.mesh.shoe_size)


def _build_disc(case: Case) -> "ComponentMesh":
    from brakefe.fe.disc_builders import build_disc_mesh

    return build_disc_mesh(case.disc, case.mesh.disc_size)


def _build_pad(case: Case) -> "ComponentMesh":
    from brakefe.fe.disc_builders import build_pad_mesh

    return build_pad_mesh(case.pad, case.mesh.pad_size)


def _in_place_only(case: Case) -> "ComponentMesh":
    raise CaseError("a shoe in place is made from its own file ([shoe1], [shoe2]: mesh or cad), not built")


def _no_footprints(case: Case, geometry: Any) -> tuple:
    return ()


def _every_shoe(case: Case, geometry: Any) -> tuple:
    return geometry.linings


def _own_lining(index: int) -> Callable[[Case, Any], tuple]:
    def footprints(case: Case, geometry: Any) -> tuple:
        return (geometry.linings[index].at_origin(),)

    return footprints


#: Every component brakefe builds or reads: the drum brake's (its shoes one component, or one
#: per shoe given in place) and the disc brake's.
COMPONENTS: dict[str, Component] = {c.name: c for c in (
    Component("drum", ("drum", "drum_material"), {"drum": "drum_material"}, "clamp",
              "mesh.drum_size", "modal.drum_modes", ("drum.ring_thickness", "drum.cap_thickness"),
              _build_drum, drum_volumes, drum_areas, _every_shoe, lambda case, mesh: {}, ("drum",)),
    Component("shoe", ("shoe", "lining", "shoe_material", "lining_material"),
              {"steel": "shoe_material", "lining": "lining_material"}, None,
              "mesh.shoe_size", "modal.shoe_modes",
              ("shoe.table_thickness", "shoe.rib_width", "lining.thickness"), _build_shoe,
              shoe_volumes, shoe_areas, _own_lining(0), shoe_node_sets, ("shoe", "lining")),
    *(Component(name, (name, "lining", "shoe_material", "lining_material"),
                {"steel": "shoe_material", "lining": "lining_material"}, None, "mesh.shoe_size", "modal.shoe_modes",
                (), _in_place_only, _in_place_only, _in_place_only,
                _own_lining(i), shoe_node_sets, (name, "lining"), in_place=True)
      for i, name in enumerate(IN_PLACE_SHOES)),
    Component("disc", ("disc", "disc_material"), {"disc": "disc_material"}, "clamp", "mesh.disc_size",
              "modal.disc_modes", ("disc.thickness", "disc.hat_wall", "disc.hat_top_thickness"), _build_disc,
              disc_volumes, disc_areas, _no_footprints, lambda case, mesh: {}, ("disc",)),
    Component("pad", ("pad", "pad_material", "friction_material"),
              {"steel": "pad_material", "lining": "friction_material"}, None, "mesh.pad_size", "modal.pad_modes",
              ("pad.thickness", "pad.backing_thickness"), _build_pad, pad_volumes, pad_areas, _no_footprints,
              pad_node_sets, ("pad",)),
)}

#: The components of each kind of brake (``brake.kind``), rotor first.
KIND_COMPONENTS: dict[str, tuple[str, ...]] = {"drum": ("drum", "shoe"), "disc": ("disc", "pad")}


def case_components(case: Case) -> tuple[str, ...]:
    """The components of the brake ``case`` describes (by its ``brake.kind``), rotor first; a
    drum brake whose shoes are given in place has one component per shoe."""
    if case.shoes_in_place:
        return ("drum", *IN_PLACE_SHOES)
    return KIND_COMPONENTS[case.brake.kind]


def component(name: str) -> Component:
    """The description of component ``name``.

    Raises
    ------
    ValueError
        For an unknown name, with the names allowed.
    """
    try:
        return COMPONENTS[name]
    except KeyError:
        raise ValueError(f"component = {name!r}: must be one of {', '.join(COMPONENTS)}") from None


def estimated_elements(case: Case, name: str) -> float:
    """The element count gmsh is expected to make for component ``name`` of ``case``
    (ELEMENTS_PER_H3 x volume / size^3; the nominal meshes have 1.4-1.5 x this); an imported
    mesh's own count."""
    c = component(name)
    if c.imported(case):
        from brakefe.fe.imported import mesh_source, read_cached

        return float(read_cached(name, mesh_source(case, name)).n_elements)
    if c.from_cad(case):
        from brakefe.fe.cad import cad_volume
        from brakefe.fe.imported import mesh_source

        return ELEMENTS_PER_H3 * cad_volume(mesh_source(case, name, "cad")) / c.size(case) ** 3
    return ELEMENTS_PER_H3 * sum(c.volumes(case).values()) / c.size(case) ** 3


def check_mesh_sizes(case: Case, names: tuple[str, ...] | None = None) -> None:
    """Refuse, before any meshing, a mesh size too coarse for a component's thinnest wall
    (> MAX_SIZE_PER_WALL x its thickness) or so fine that the estimated element count exceeds
    MAX_ELEMENTS; for the components ``names`` (default: all).

    Raises
    ------
    CaseError
        Naming the field (e.g. ``mesh.drum_size``) and the sizes allowed.
    """
    for c in map(component, case_components(case) if names is None else names):
        if c.imported(case):  # its sizes are the file's: only its element count is bounded
            count = estimated_elements(case, c.name)
            if count > MAX_ELEMENTS:
                raise CaseError(f"{c.name}.mesh = {getattr(case, c.name).mesh!r}: {count:,.0f} elements, more than "
                                f"the limit of {MAX_ELEMENTS:,} (the whole-brake eigen-solve outgrows 24 GiB)")
            continue
        if c.from_cad(case):  # its walls are the CAD's: the element count bounds the mesh size
            count = estimated_elements(case, c.name)
            if count > MAX_ELEMENTS:
                raise CaseError(f"{c.size_field} = {c.size(case)!r} [m]: about {count:,.0f} elements of "
                                f"{c.name}.cad, more than the limit of {MAX_ELEMENTS:,}: a coarser size")
            continue
        size = c.size(case)
        wall, thickness = min(((w, float(field_value(case, w))) for w in c.walls), key=lambda kv: kv[1])
        volume = sum(c.volumes(case).values())
        smallest = (ELEMENTS_PER_H3 * volume / MAX_ELEMENTS) ** (1 / 3)
        largest = MAX_SIZE_PER_WALL * thickness
        if size > largest:
            raise CaseError(f"{c.size_field} = {size!r} [m]: too coarse for the thinnest wall "
                            f"({wall} = {thickness:g} m); allowed {smallest:.3g} .. {largest:.3g} m")
        estimate = estimated_elements(case, c.name)
        if estimate > MAX_ELEMENTS:
            raise CaseError(f"{c.size_field} = {size!r} [m]: about {estimate:.3g} elements, more than "
                            f"the limit of {MAX_ELEMENTS:,}; allowed {smallest:.3g} .. {largest:.3g} m")

"""The case: frozen dataclasses of every input, their validation, and TOML load/dump.

The package defaults *are* the nominal case of Huang, Krousgrill & Bajaj (2006), Tables 1-2,
completed by the values the paper does not give (marked ASSUMED here and in
``geometry/README.md``). ``geometry/huang2006.toml`` holds the same values; a test says so.

All quantities are SI: metres, kilograms, pascals, N/m; angles given in degrees carry ``_deg`` in
their name.

Every field is validated when a dataclass is built, so a :class:`Case` that exists is a valid case.
Errors are :class:`CaseError` and name the field (``section.key``), the offending value and what
is allowed.
"""

from __future__ import annotations

import dataclasses
import difflib
import math
import os
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Mapping

import numpy as np

from brakefe.errors import BrakefeError
from brakefe.atomic import atomic_write_text

__all__ = [
    "CaseError",
    "BRAKE_KINDS",
    "KIND_ONLY_SECTIONS",
    "KIND_ONLY_FIELDS",
    "kind_sections",
    "read_by",
    "check_read",
    "BrakeSettings",
    "DiscGeometry",
    "PadGeometry",
    "DiscMaterial",
    "PadMaterial",
    "FrictionMaterial",
    "Caliper",
    "DrumGeometry",
    "ShoeGeometry",
    "LiningGeometry",
    "Material",
    "DrumMaterial",
    "ShoeMaterial",
    "LiningMaterial",
    "Placement",
    "MeshSettings",
    "ModalSettings",
    "ContactSettings",
    "Supports",
    "AnalysisSettings",
    "Case",
    "load_case",
    "loads_case",
    "dump_case",
    "dumps_case",
    "with_overrides",
    "field_value",
    "as_dict",
]

#: Tolerance [m] for geometric equalities (lining outer radius == drum inner radius).
GEOMETRY_TOL = 1e-9


class CaseError(BrakefeError, ValueError):
    """An invalid case: names the field, the value and what is allowed."""


# --------------------------------------------------------------------------------------------
# field checks


def _positive(value: float) -> str | None:
    return None if value > 0 else "must be > 0"


def _nonnegative(value: float) -> str | None:
    return None if value >= 0 else "must be >= 0"


def _finite(value: float) -> str | None:
    return None if math.isfinite(value) else "must be a finite number"


def _ratio(value: float) -> str | None:
    return None if 0.0 <= value < 1.0 else "must lie in [0, 1)"


def _acute(value: float) -> str | None:
    return None if 0.0 < value < 90.0 else "must be in (0, 90)"


def _poisson(value: float) -> str | None:
    return None if -1.0 < value < 0.5 else "must lie in (-1, 0.5)"


def _open_angle(value: float) -> str | None:
    return None if 0.0 < value < 360.0 else "must lie in (0, 360) degrees"


def _count(minimum: int) -> Callable[[int], str | None]:
    def check(value: int) -> str | None:
        return None if value >= minimum else f"must be an integer >= {minimum}"

    return check


def _one_of(*allowed: str) -> Callable[[str], str | None]:
    def check(value: str) -> str | None:
        return None if value in allowed else f"must be one of {', '.join(map(repr, allowed))}"

    return check


class Groups(tuple):
    """A component's roles -> the names of their groups in its mesh file: in TOML an inline table
    (``groups = { clamp = "BOLT_HOLES" }``), kept as (role, name) pairs sorted by role."""

    def as_dict(self) -> dict[str, str]:
        """Role -> group name."""
        return dict(self)


#: How a spring acts (``supports.springs`` and every support of :mod:`brakefe.fom.assembly`):
#: ``chord`` along the line between its two ends' centroids, ``axial`` along the brake axis,
#: ``tangential`` and ``radial`` along e_theta and e_r at its first end's centroid.
SPRING_DIRECTIONS = ("chord", "axial", "tangential", "radial")


@dataclass(frozen=True)
class SpringSpec:
    """One spring of ``supports.springs`` (a TOML inline table).

    Attributes
    ----------
    at
        Its first end, ``"part:set"``: a part of the brake (``drum``, ``shoe1``, ``shoe2``, ...)
        and a node set of its component (:mod:`brakefe.fe.node_sets`: a set of its mesh file, a
        built set such as ``rib_end_minus``, or ``box:X0,Y0,Z0,X1,Y1,Z1`` in the component's
        frame [m]); the end moves as the mean of the set's nodes.
    to
        ``"ground"`` or the other end, ``"part:set"``.
    directions
        One spring per direction, each of :data:`SPRING_DIRECTIONS` (``chord`` needs two ends).
    stiffness
        Of each of them [N/m], > 0.
    """

    at: str
    to: str = "ground"
    directions: tuple[str, ...] = ("chord",)
    stiffness: float = 0.0

    def __post_init__(self) -> None:
        for key, end in (("at", self.at), ("to", self.to)):
            if key == "to" and end == "ground":
                continue
            part, colon, name = end.partition(":") if isinstance(end, str) else ("", "", "")
            if not (part and colon and name):
                raise ValueError(f"{key} = {end!r}: expected \"part:set\", e.g. \"shoe1:rib_end_minus\""
                                 + (' or "ground"' if key == "to" else ""))
            if name.startswith("box:"):
                parse_box(name)
        if not (math.isfinite(self.stiffness) and self.stiffness > 0):
            raise ValueError(f"stiffness = {self.stiffness!r} [N/m]: must be a finite number > 0")
        if not self.directions or any(d not in SPRING_DIRECTIONS for d in self.directions):
            raise ValueError(f"directions = {list(self.directions)!r}: each one of {', '.join(SPRING_DIRECTIONS)}")
        if "chord" in self.directions and self.to == "ground":
            raise ValueError('directions = ["chord"] (the default): a chord runs between two ends; give to = '
                             '"part:set", or directions to ground (axial, tangential, radial)')


def parse_box(rule: str) -> tuple[np.ndarray, np.ndarray]:
    """The corners (lo, hi) [m] of a ``box:X0,Y0,Z0,X1,Y1,Z1`` rule; ValueError if it is none."""
    kind, _, spec = rule.partition(":")
    values = [float(v) for v in spec.split(",")] if kind == "box" else []
    if len(values) != 6:
        raise ValueError(f"{rule!r}: expected box:X0,Y0,Z0,X1,Y1,Z1 (six numbers, metres)")
    lo, hi = np.array(values[:3]), np.array(values[3:])
    if np.any(lo > hi):
        raise ValueError(f"{rule!r}: each of X0, Y0, Z0 must not exceed X1, Y1, Z1")
    return lo, hi


class Springs(tuple):
    """The springs of ``supports.springs``: a TOML list of inline tables, each a
    :class:`SpringSpec` (``{ at = "shoe1:HEEL", to = "ground", directions = ["tangential",
    "radial"], stiffness = 5e7 }``)."""


def _springs(name: str, value: Any) -> Springs | None:
    """``value`` (a list of tables or of :class:`SpringSpec`) as :class:`Springs`, or None if it is
    no list of tables; a bad spring raises :class:`CaseError` naming it."""
    if not isinstance(value, (list, tuple)):
        return None
    out = []
    for i, item in enumerate(value):
        if isinstance(item, SpringSpec):
            out.append(item)
            continue
        if not isinstance(item, Mapping):
            return None
        unknown = sorted(set(item) - {"at", "to", "directions", "stiffness"})
        if unknown or "at" not in item or "stiffness" not in item:
            raise CaseError(f"{name}[{i}] = {dict(item)!r}: keys at, stiffness (required), to, directions"
                            + (f"; unknown {unknown}" if unknown else ""))
        directions = item.get("directions", ("chord",))
        directions = (directions,) if isinstance(directions, str) else tuple(directions)
        stiffness = item["stiffness"]
        try:
            if isinstance(stiffness, bool) or not isinstance(stiffness, (int, float)):
                raise ValueError(f"stiffness = {stiffness!r} [N/m]: must be a number")
            out.append(SpringSpec(item["at"], item.get("to", "ground"), directions, float(stiffness)))
        except ValueError as exc:
            raise CaseError(f"{name}[{i}]: {exc}") from None
    return Springs(out)


#: The shoe arrangements (:func:`brakefe.fom.drum_brake.drum_brake`).
ARRANGEMENTS = ("duo-duplex", "leading-trailing", "duplex", "duo-servo")

#: Length units an imported mesh may be in -> metres.
UNITS = {"m": 1.0, "mm": 1e-3, "cm": 1e-2, "in": 0.0254}


def _param(default: Any, check: Callable[[Any], str | None] | None, unit: str, doc: str) -> Any:
    """A dataclass field with its check, unit and one-line meaning as metadata."""
    return field(default=default, metadata={"check": check, "unit": unit, "doc": doc})


class _Section:
    """Mixin: type coercion and per-field checks in ``__post_init__``."""

    #: TOML table name of the section, set on each subclass.
    section: str = ""

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):  # type: ignore[arg-type]
            name = f"{self.section}.{f.name}"
            value = _coerce(name, getattr(self, f.name), f.default)
            object.__setattr__(self, f.name, value)
            check = f.metadata.get("check")
            if check is not None:
                problems = [check(v) for v in (value if isinstance(value, tuple) else (value,))]
                problem = next((p for p in problems if p), None)
                if problem:
                    unit = f" [{f.metadata['unit']}]" if f.metadata.get("unit") else ""
                    raise CaseError(f"{name} = {value!r}{unit}: {problem}")
        self._check_section()

    def _check_section(self) -> None:
        """Cross-field checks inside one section (override)."""


def _coerce(name: str, value: Any, default: Any) -> Any:
    """Convert a TOML value to the type of the field's default, or raise :class:`CaseError`."""
    kind = type(default)
    if kind is bool:
        if isinstance(value, bool):
            return value
    elif kind is int:
        if isinstance(value, int) and not isinstance(value, bool):
            return value
        if isinstance(value, float) and value.is_integer():
            return int(value)
    elif kind is float:
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            value = float(value)
            if math.isfinite(value):
                return value
            raise CaseError(f"{name} = {value!r}: must be a finite number")
    elif kind is str:
        if isinstance(value, str):
            return value
    elif kind is Groups:
        pairs = value.items() if isinstance(value, Mapping) else value if isinstance(value, (list, tuple)) else None
        try:
            pairs = sorted((k, v) for k, v in pairs)
        except (TypeError, ValueError):
            pairs = None
        if pairs is not None and all(isinstance(k, str) and isinstance(v, str) for k, v in pairs):
            return Groups(pairs)
    elif kind is Springs:
        springs = _springs(name, value)
        if springs is not None:
            return springs
    elif kind is tuple:
        if isinstance(value, (list, tuple)) and value:
            return tuple(_coerce(name, v, default[0]) for v in value)
    raise CaseError(f"{name} = {value!r}: expected {_kind_name(default)}")


def _kind_name(default: Any) -> str:
    if isinstance(default, Springs):
        return 'a list of tables { at = "part:set", to = "ground" or "part:set", directions = [...], stiffness = N/m }'
    if isinstance(default, Groups):
        return 'a table of role = "group name in the mesh file"'
    if isinstance(default, tuple):
        return f"a non-empty list of {_kind_name(default[0])}s"
    return {bool: "true/false", int: "an integer", float: "a number", str: "a string"}[type(default)]


# --------------------------------------------------------------------------------------------
# sections


#: The CAD files a component may be meshed from.
CAD_SUFFIXES = (".step", ".stp", ".iges", ".igs", ".brep")


def _check_imported(section: str, mesh: str, cad: str, units: str, groups: Groups, roles: tuple[str, ...],
                    node_set_roles: tuple[str, ...] = ()) -> None:
    """The fields of a component given as a mesh or a CAD file: one of them, the file exists,
    its units are known, its groups name exactly the component's roles (and, a mesh file, any
    of its node-set roles: where the supports act, instead of the built shape's rule); without
    a file, no groups."""
    if mesh and cad:
        raise CaseError(f"{section}.mesh = {mesh!r} and {section}.cad = {cad!r}: give one of them")
    key, name = ("mesh", mesh) if mesh else ("cad", cad)
    if not name:
        if groups:
            raise CaseError(f"{section}.groups = {dict(groups)!r}: only with {section}.mesh or {section}.cad (the "
                            "file whose groups they name)")
        return
    if not Path(name).is_file():
        raise CaseError(f"{section}.{key} = {name!r}: no such file (a relative path is taken from the case "
                        "file's folder)")
    if cad and Path(cad).suffix.lower() not in CAD_SUFFIXES:
        raise CaseError(f"{section}.cad = {cad!r}: a CAD file is one of {', '.join(CAD_SUFFIXES)}")
    if units not in UNITS:
        raise CaseError(f"{section}.units = {units!r}: must be one of {', '.join(map(repr, UNITS))}")
    given = dict(groups)
    unknown = sorted(set(given) - set(roles) - set(node_set_roles))
    missing = [r for r in roles if r not in given]
    if unknown or missing:
        raise CaseError(f"{section}.groups = {given!r}: " + (f"unknown roles {unknown}; " if unknown else "")
                        + (f"missing roles {missing}; " if missing else "")
                        + f"a {section} file names the groups of {', '.join(roles)}"
                        + (f" (and may name the node sets {', '.join(node_set_roles)})" if node_set_roles else ""))
    sets = sorted(set(given) & set(node_set_roles))
    if cad and sets:
        raise CaseError(f"{section}.groups: node-set roles {sets} name node sets of a mesh file; a CAD file has "
                        "none (give supports.springs a box: rule instead)")


@dataclass(frozen=True)
class _FromFile:
    """Mixin of a component's section: the component given as a mesh or CAD file instead of its
    builder (its frame and roles: ``geometry/README.md``; checked by :func:`_check_imported`)."""

    mesh: str = _param("", None, "", "a mesh file of this component instead of the builder (meshio: .inp, .bdf, .msh, "
                                     ".vtu, .med; its frame: geometry/README.md); empty: built")
    cad: str = _param("", None, "", "a CAD file of this component (STEP, IGES, BREP) meshed at its mesh size, in the "
                                    "same frame; empty: built")
    units: str = _param("m", None, "", "length unit of the mesh file or of a BREP (m, mm, cm, in)")
    groups: Groups = _param(Groups(), None, "", "roles -> group names (or CAD rules) in the file (each component's "
                                                "roles: geometry/README.md)")

    #: The roles a file of this component names, those of them that are volumes (none: the
    #: component is one volume), and the node sets it may name (where supports act).
    ROLES = ()
    VOLUME_ROLES = ()
    NODE_SET_ROLES = ()

    @property
    def given(self) -> bool:
        """Whether the component is given as a file."""
        return bool(self.mesh or self.cad)

    def _check_file(self) -> None:
        _check_imported(self.section, self.mesh, self.cad, self.units, self.groups, self.ROLES,
                        self.NODE_SET_ROLES)


@dataclass(frozen=True)
class DrumGeometry(_FromFile, _Section):
    """Drum: a cylindrical ring plus an end cap with bolt holes (Table 1, rows 1-5).

    The ring occupies ``inner_radius <= r <= inner_radius + ring_thickness``,
    ``0 <= z <= ring_width``; the cap is the annulus ``cap_inner_radius <= r <= cap_outer_radius``,
    ``-cap_thickness <= z <= 0``, pierced by ``bolt_hole_count`` axial holes.
    """

    section = "drum"
    inner_radius: float = _param(0.160, _positive, "m", "inner radius of drum ring r_d (Table 1)")
    ring_width: float = _param(0.148, _positive, "m", "width of drum ring w_d (Table 1)")
    ring_thickness: float = _param(0.012, _positive, "m", "height of drum ring h_d (Table 1)")
    cap_thickness: float = _param(0.009, _positive, "m", "thickness of drum cap h_c (Table 1)")
    cap_inner_radius: float = _param(0.075, _positive, "m", "inner radius of drum cap b_c (Table 1)")
    cap_outer_radius: float = _param(
        0.172, _positive, "m", "outer radius of the cap, ASSUMED flush with the ring r_d + h_d"
    )
    bolt_hole_count: int = _param(6, _count(1), "", "number of bolt holes in the cap, ASSUMED")
    bolt_hole_diameter: float = _param(0.016, _positive, "m", "bolt hole diameter, ASSUMED")
    bolt_hole_pitch_radius: float = _param(
        0.111125, _positive, "m", "radius of the bolt circle, ASSUMED (222.25 mm PCD)"
    )
    bolt_hole_phase_deg: float = _param(
        0.0, None, "deg", "angle of the first bolt hole from +x, ASSUMED"
    )

    #: The roles an imported drum mesh names, and those of them that are volumes (none: the drum
    #: is one volume).
    ROLES = ("clamp", "friction_surface")

    @property
    def outer_radius(self) -> float:
        """Outer radius of the ring [m]."""
        return self.inner_radius + self.ring_thickness

    def _check_section(self) -> None:
        self._check_file()
        if self.mesh or self.cad:
            return  # the file decides the geometry
        if self.cap_inner_radius >= self.cap_outer_radius:
            raise CaseError(
                f"drum.cap_inner_radius = {self.cap_inner_radius!r} [m]: must be smaller than "
                f"drum.cap_outer_radius = {self.cap_outer_radius!r}"
            )
        if self.cap_outer_radius > self.outer_radius + GEOMETRY_TOL:
            raise CaseError(
                f"drum.cap_outer_radius = {self.cap_outer_radius!r} [m]: must not exceed the ring "
                f"outer radius drum.inner_radius + drum.ring_thickness = {self.outer_radius!r}"
            )
        if self.cap_outer_radius <= self.inner_radius:
            raise CaseError(
                f"drum.cap_outer_radius = {self.cap_outer_radius!r} [m]: must exceed "
                f"drum.inner_radius = {self.inner_radius!r} so that cap and ring are joined"
            )
        hole_r = self.bolt_hole_diameter / 2
        if self.bolt_hole_pitch_radius - hole_r <= self.cap_inner_radius or (
            self.bolt_hole_pitch_radius + hole_r >= self.cap_outer_radius
        ):
            raise CaseError(
                f"drum.bolt_hole_pitch_radius = {self.bolt_hole_pitch_radius!r} [m] with "
                f"drum.bolt_hole_diameter = {self.bolt_hole_diameter!r}: the holes leave the cap; "
                f"allowed: cap_inner_radius + d/2 < pitch_radius < cap_outer_radius - d/2, i.e. "
                f"({self.cap_inner_radius + hole_r:.6g}, {self.cap_outer_radius - hole_r:.6g})"
            )
        if self.bolt_hole_count > 1:
            spacing = 2 * self.bolt_hole_pitch_radius * math.sin(math.pi / self.bolt_hole_count)
            if spacing <= self.bolt_hole_diameter:
                raise CaseError(
                    f"drum.bolt_hole_count = {self.bolt_hole_count}: bolt holes of diameter "
                    f"{self.bolt_hole_diameter!r} m on a {self.bolt_hole_pitch_radius!r} m bolt "
                    f"circle overlap each other (centre spacing {spacing:.6g} m); allowed: "
                    f"at most {self.max_bolt_holes()} holes"
                )

    def max_bolt_holes(self) -> int:
        """Largest hole count whose holes do not overlap on the bolt circle."""
        ratio = self.bolt_hole_diameter / (2 * self.bolt_hole_pitch_radius)
        return 1 if ratio >= 1 else int(math.floor(math.pi / math.asin(ratio) - 1e-12))


@dataclass(frozen=True)
class ShoeGeometry(_FromFile, _Section):
    """Shoe: a curved T-section, table (w_t x h_t) on a central rib (w_s x h_s) (Table 1).

    The table's outer face is the cylinder ``r = table_outer_radius`` on which the lining sits; the
    rib hangs radially inward from the table's inner face, centred in width, over the full arc.
    """

    section = "shoe"
    arc_deg: float = _param(132.8, _open_angle, "deg", "arc length of shoe gamma_s (Table 1)")
    table_width: float = _param(0.102, _positive, "m", "width of shoe top w_t (Table 1)")
    table_thickness: float = _param(0.0038, _positive, "m", "height of shoe top h_t (Table 1)")
    rib_width: float = _param(0.006, _positive, "m", "width of shoe rib w_s (Table 1)")
    rib_height: float = _param(0.032, _positive, "m", "height of shoe rib h_s (Table 1)")
    table_outer_radius: float = _param(
        0.149, _positive, "m", "outer radius of the table, ASSUMED r_d - h_lin (lining in contact)"
    )

    #: The roles an imported shoe mesh names, and those of them that are volumes.
    ROLES = ("steel", "lining", "friction_surface")
    VOLUME_ROLES = ("steel", "lining")
    #: The node sets where the arrangement's supports act (:mod:`brakefe.fe.node_sets`): an
    #: imported shoe may name them in ``groups``, else they are found on it as on the built shoe.
    NODE_SET_ROLES = ("rib_end_minus", "rib_end_plus", "backing_pad_1", "backing_pad_2", "backing_pad_3")

    @property
    def rib_inner_radius(self) -> float:
        """Inner radius of the rib [m]."""
        return self.table_outer_radius - self.table_thickness - self.rib_height

    def _check_section(self) -> None:
        self._check_file()
        if self.mesh or self.cad:
            return  # the file decides the geometry
        if self.rib_width > self.table_width:
            raise CaseError(
                f"shoe.rib_width = {self.rib_width!r} [m]: must not exceed "
                f"shoe.table_width = {self.table_width!r}"
            )
        if self.rib_inner_radius <= 0:
            raise CaseError(
                f"shoe.rib_height = {self.rib_height!r} [m]: the rib reaches past the drum axis; "
                f"allowed: table_thickness + rib_height < table_outer_radius = "
                f"{self.table_outer_radius!r}"
            )


@dataclass(frozen=True)
class ShoeInPlace(_FromFile, _Section):
    """One shoe given as its own file, meshed in place: the shoe and its lining where they sit in
    the brake (the drum's frame: axis z, the drum's friction band where its mesh or tables put
    it), so the shoes need not be alike. Both ``[shoe1]`` and ``[shoe2]`` or neither; with them,
    ``[shoe]`` and ``placement.shoe_angles_deg``, ``placement.axial_offset`` are not used (each
    shoe's place is read from its file: :mod:`brakefe.fe.in_place`)."""


    ROLES = ShoeGeometry.ROLES
    VOLUME_ROLES = ShoeGeometry.VOLUME_ROLES
    NODE_SET_ROLES = ShoeGeometry.NODE_SET_ROLES

    def _check_section(self) -> None:
        self._check_file()


@dataclass(frozen=True)
class Shoe1InPlace(ShoeInPlace):
    """The first shoe in place (part ``shoe1``)."""

    section = "shoe1"


@dataclass(frozen=True)
class Shoe2InPlace(ShoeInPlace):
    """The second shoe in place (part ``shoe2``)."""

    section = "shoe2"


#: The sections of the shoes given in place, one per shoe (part ``shoe1``, ``shoe2``).
IN_PLACE_SHOES = ("shoe1", "shoe2")
#: The ``[placement]`` fields the files of shoes in place replace (each shoe sits where its file puts it).
IN_PLACE_REPLACES = ("shoe_angles_deg", "axial_offset")


def profile_misfit(lining: "LiningGeometry", radius: float, arc_deg: float) -> str | None:
    """How the lining's chamfers and slot fail to fit a lining of ``arc_deg`` [deg] on a friction
    face of ``radius`` [m]: ``"face"`` (they leave no friction face), ``"slot"`` (the slot leaves
    the face or enters a chamfer), or None where they fit."""
    face = radius * math.radians(arc_deg)  # the lining's length along its face
    if 2 * lining.chamfer_length + lining.slot_width >= face:
        return "face"
    slot_edge = abs(radius * math.radians(lining.slot_angle_deg)) + lining.slot_width / 2
    if lining.slot_width and slot_edge > face / 2 - lining.chamfer_length:
        return "slot"
    return None


def modulus_map_violation(expression: str, arc_deg: float, width: float) -> tuple[float, float, float] | None:
    """Where the lining's modulus factor ``expression`` (of theta [rad], z [m]) is not finite and
    > 0 over a lining of ``arc_deg`` [deg] and ``width`` [m] (checked on a 41 x 11 grid): the
    first such (factor, theta, z), or None."""
    from brakefe.expressions import Expression

    half = math.radians(arc_deg) / 2
    theta, z = np.meshgrid(np.linspace(-half, half, 41), np.linspace(-width / 2, width / 2, 11))
    factor = Expression(expression).array({"theta": theta.ravel(), "z": z.ravel()}, (theta.size,))
    bad = np.flatnonzero(~(np.isfinite(factor) & (factor > 0)))
    if not bad.size:
        return None
    i = int(bad[0])
    return float(factor[i]), float(theta.ravel()[i]), float(z.ravel()[i])


@dataclass(frozen=True)
class LiningGeometry(_Section):
    """Lining block bonded to the shoe table, centred on the shoe (Table 1, rows 11-13)."""

    section = "lining"
    arc_deg: float = _param(120.0, _open_angle, "deg", "arc length of lining gamma_lin (Table 1)")
    width: float = _param(0.1, _positive, "m", "width of lining w_lin (Table 1)")
    thickness: float = _param(0.011, _positive, "m", "thickness of lining h_lin (Table 1)")
    chamfer_length: float = _param(0.0, _nonnegative, "m", "chamfer at both ends of the lining, along its friction "
                                                          "face (0: none); not in contact, and cut from the FE lining")
    chamfer_angle_deg: float = _param(25.0, _acute, "deg", "angle of the chamfer to the friction face (its depth at "
                                                            "the end: chamfer_length x tan(angle))")
    slot_width: float = _param(0.0, _nonnegative, "m", "width of a slot across the lining, through its thickness, "
                                                      "radial sides, along the friction face (0: none)")
    slot_angle_deg: float = _param(0.0, None, "deg", "angle of the slot's centre from the lining's centre")
    modulus_map: str = _param("", None, "", "factor on the lining modulus across the interface, an expression in "
                                           "theta [rad, from the lining centre] and z [m, from its mid-plane], e.g. "
                                           "1 - 0.3 * (theta / 1.047)**2 (a worn lining); empty: uniform")

    def _check_section(self) -> None:
        depth = self.chamfer_length * math.tan(math.radians(self.chamfer_angle_deg))
        if depth > self.thickness:
            raise CaseError(f"lining.chamfer_length = {self.chamfer_length!r} [m] at lining.chamfer_angle_deg = "
                            f"{self.chamfer_angle_deg!r}: {depth:.4g} m deep, more than lining.thickness = "
                            f"{self.thickness!r}; allowed chamfer_length <= {self.thickness / math.tan(math.radians(self.chamfer_angle_deg)):.4g} m")
        if self.modulus_map:
            from brakefe.expressions import Expression

            try:
                names = Expression(self.modulus_map).parameters
            except ValueError as exc:
                raise CaseError(f"lining.modulus_map = {self.modulus_map!r}: {exc}") from None
            if set(names) - {"theta", "z"}:
                raise CaseError(f"lining.modulus_map = {self.modulus_map!r}: uses {sorted(set(names) - {'theta', 'z'})}; "
                                "only theta [rad] and z [m] are allowed")
            bad = modulus_map_violation(self.modulus_map, self.arc_deg, self.width)
            if bad:
                raise CaseError(f"lining.modulus_map = {self.modulus_map!r}: {bad[0]:.4g} at theta = {bad[1]:.4g} rad, "
                                f"z = {bad[2]:.4g} m; a factor on the lining modulus must be finite and > 0 over the "
                                "lining (theta within +-lining.arc_deg / 2, z within +-lining.width / 2)")


@dataclass(frozen=True)
class Material(_Section):
    """Isotropic linear-elastic material."""

    section = "material"
    density: float = _param(7850.0, _positive, "kg/m^3", "mass density")
    youngs_modulus: float = _param(2.1e11, _positive, "Pa", "Young's modulus")
    poisson_ratio: float = _param(0.3, _poisson, "", "Poisson ratio")


@dataclass(frozen=True)
class DrumMaterial(Material):
    """Drum material: grey cast iron (Table 2; Poisson ratio ASSUMED)."""

    section = "drum_material"
    density: float = _param(7250.0, _positive, "kg/m^3", "density of drum rho_d (Table 2)")
    youngs_modulus: float = _param(1.1e11, _positive, "Pa", "Young's modulus of drum E_d (Table 2)")
    poisson_ratio: float = _param(0.26, _poisson, "", "Poisson ratio, ASSUMED (grey cast iron)")


@dataclass(frozen=True)
class ShoeMaterial(Material):
    """Shoe material: steel (Table 2; Poisson ratio ASSUMED)."""

    section = "shoe_material"
    density: float = _param(7860.0, _positive, "kg/m^3", "density of shoe rho_s (Table 2)")
    youngs_modulus: float = _param(2.1e11, _positive, "Pa", "Young's modulus of shoe E_s (Table 2)")
    poisson_ratio: float = _param(0.29, _poisson, "", "Poisson ratio, ASSUMED (steel)")


@dataclass(frozen=True)
class LiningMaterial(_Section):
    """Lining material, cylindrically orthotropic in the drum's (r, theta, z) frame.

    Table 2 gives only the density and the radial modulus E_r; the in-plane moduli, shear moduli
    and Poisson ratios are ASSUMED. ``poisson_ratio_ij`` is -eps_j / eps_i under uniaxial stress
    sigma_i. With ``model = "isotropic"`` only ``youngs_modulus_r`` and ``poisson_ratio_thetaz``
    are used.
    """

    section = "lining_material"
    model: str = _param("orthotropic", _one_of("orthotropic", "isotropic"), "", "lining model")
    density: float = _param(1650.0, _positive, "kg/m^3", "density of lining rho_lin (Table 2)")
    youngs_modulus_r: float = _param(2.1e8, _positive, "Pa", "radial modulus E_lin (Table 2)")
    youngs_modulus_theta: float = _param(6.0e9, _positive, "Pa", "tangential modulus, ASSUMED (calibrated)")
    youngs_modulus_z: float = _param(6.0e9, _positive, "Pa", "axial modulus, ASSUMED (calibrated)")
    shear_modulus_rtheta: float = _param(3.2e8, _positive, "Pa", "shear modulus G_rt, ASSUMED (calibrated)")
    shear_modulus_rz: float = _param(3.2e8, _positive, "Pa", "shear modulus G_rz, ASSUMED (calibrated)")
    shear_modulus_thetaz: float = _param(2.4e9, _positive, "Pa", "shear modulus G_tz, ASSUMED")
    poisson_ratio_rtheta: float = _param(0.02, _poisson, "", "Poisson ratio nu_rt, ASSUMED")
    poisson_ratio_rz: float = _param(0.02, _poisson, "", "Poisson ratio nu_rz, ASSUMED")
    poisson_ratio_thetaz: float = _param(0.25, _poisson, "", "Poisson ratio nu_tz, ASSUMED")

    def _check_section(self) -> None:
        if self.model != "orthotropic":
            return
        # positive-definite compliance: 1 - nu_rt nu_tr - nu_rz nu_zr - nu_tz nu_zt
        #                                 - 2 nu_tr nu_zt nu_rz > 0 and every |nu_ij| < sqrt(Ei/Ej)
        er, et, ez = self.youngs_modulus_r, self.youngs_modulus_theta, self.youngs_modulus_z
        pairs = {
            "poisson_ratio_rtheta": (self.poisson_ratio_rtheta, er, et),
            "poisson_ratio_rz": (self.poisson_ratio_rz, er, ez),
            "poisson_ratio_thetaz": (self.poisson_ratio_thetaz, et, ez),
        }
        for key, (nu, ei, ej) in pairs.items():
            if abs(nu) >= math.sqrt(ei / ej):
                raise CaseError(
                    f"{self.section}.{key} = {nu!r}: the compliance is not positive definite; "
                    f"allowed |nu| < sqrt(E_i/E_j) = {math.sqrt(ei / ej):.6g}"
                )
        nrt, nrz, ntz = self.poisson_ratio_rtheta, self.poisson_ratio_rz, self.poisson_ratio_thetaz
        ntr, nzr, nzt = nrt * et / er, nrz * ez / er, ntz * ez / et
        det = 1 - nrt * ntr - nrz * nzr - ntz * nzt - 2 * ntr * nzt * nrz
        if det <= 0:
            raise CaseError(
                f"{self.section}.poisson_ratio_*: the orthotropic compliance is not positive "
                f"definite (1 - sum nu_ij nu_ji - 2 nu_tr nu_zt nu_rz = {det:.6g} <= 0)"
            )


@dataclass(frozen=True)
class FrictionMaterial(LiningMaterial):
    """A pad's friction material, orthotropic in the disc's cylindrical (r, theta, z) frame: soft
    across the pad (``youngs_modulus_z``, the modulus of the contact springs k_n = E_z A_n /
    h_pad), stiffer in its plane. Every value ASSUMED (typical of organic pads: through-thickness
    compressive modulus of some 0.3-1 GPa, in-plane several GPa)."""

    section = "friction_material"
    density: float = _param(2500.0, _positive, "kg/m^3", "density of the friction material, ASSUMED")
    youngs_modulus_r: float = _param(5.0e9, _positive, "Pa", "radial (in-plane) modulus, ASSUMED")
    youngs_modulus_theta: float = _param(5.0e9, _positive, "Pa", "tangential (in-plane) modulus, ASSUMED")
    youngs_modulus_z: float = _param(5.0e8, _positive, "Pa", "modulus across the pad E_pad (the contact springs), "
                                                             "ASSUMED")
    shear_modulus_rtheta: float = _param(2.0e9, _positive, "Pa", "in-plane shear modulus G_rt, ASSUMED")
    shear_modulus_rz: float = _param(3.0e8, _positive, "Pa", "shear modulus G_rz, ASSUMED")
    shear_modulus_thetaz: float = _param(3.0e8, _positive, "Pa", "shear modulus G_tz, ASSUMED")
    poisson_ratio_rtheta: float = _param(0.25, _poisson, "", "Poisson ratio nu_rt, ASSUMED")
    poisson_ratio_rz: float = _param(0.1, _poisson, "", "Poisson ratio nu_rz, ASSUMED")
    poisson_ratio_thetaz: float = _param(0.1, _poisson, "", "Poisson ratio nu_tz, ASSUMED")


@dataclass(frozen=True)
class Placement(_Section):
    """Where the two shoes sit in the drum (all ASSUMED: the paper shows a sketch only)."""

    section = "placement"
    shoe_angles_deg: tuple[float, ...] = _param(
        (0.0, 180.0), None, "deg", "angle of each shoe's centre from +x, ASSUMED"
    )
    axial_offset: float = _param(
        0.0, None, "m", "shoe mid-plane minus drum ring mid-plane along z, ASSUMED"
    )
    rotation: str = _param(
        "ccw", _one_of("ccw", "cw"), "", "rotor rotation (the drum or the disc) seen from +z; cw is the same as mu -> -mu"
    )
    arrangement: str = _param(
        "duo-duplex", _one_of(*ARRANGEMENTS), "", "the shoes' supports: duo-duplex (the paper's: a cylinder "
        "between each pair of facing ends), leading-trailing, duplex, duo-servo"
    )
    cylinder_angle_deg: float = _param(
        90.0, None, "deg", "leading-trailing, duo-servo: the facing ends nearest this angle hold the cylinder "
        "(and a duo-servo's anchor pin), the others the anchor (the adjuster)"
    )


@dataclass(frozen=True)
class MeshSettings(_Section):
    """Target element sizes of the second-order (tetra10) meshes."""

    section = "mesh"
    drum_size: float = _param(0.010, _positive, "m", "target element size of the drum mesh")
    shoe_size: float = _param(0.006, _positive, "m", "target element size of the shoe mesh")
    disc_size: float = _param(0.008, _positive, "m", "target element size of the disc mesh")
    pad_size: float = _param(0.006, _positive, "m", "target element size of the pad mesh")


@dataclass(frozen=True)
class ModalSettings(_Section):
    """Component modes to extract (paper: 50 drum, 50 per shoe including 6 rigid-body modes)."""

    section = "modal"
    drum_modes: int = _param(50, _count(1), "", "number of drum modes")
    shoe_modes: int = _param(50, _count(7), "", "number of shoe modes, six rigid-body included")
    disc_modes: int = _param(50, _count(1), "", "number of disc modes (brake.kind = disc)")
    pad_modes: int = _param(30, _count(7), "", "number of pad modes, six rigid-body included (brake.kind = disc)")
    residual_theta_order: int = _param(
        0, _count(0), "", "interface load patterns along the lining arc for residual-flexibility "
        "vectors (Legendre orders; 0 = modes only, as in the paper)"
    )
    residual_z_order: int = _param(
        3, _count(1), "", "interface load patterns across the lining width (Legendre orders)"
    )


@dataclass(frozen=True)
class ContactSettings(_Section):
    """Virtual contact mesh on each lining/drum interface: n_theta x n_z elements per shoe."""

    section = "contact"
    n_theta: int = _param(160, _count(1), "", "contact elements along the arc per shoe (or pad)")
    n_z: int = _param(32, _count(1), "", "contact elements across the width per shoe")
    n_r: int = _param(12, _count(1), "", "contact elements across a pad's radial width (brake.kind = disc; "
                                         "n_theta along its arc)")


@dataclass(frozen=True)
class Supports(_Section):
    """Hydraulic cylinders and backing plate (zero in the paper's sections 3.1-3.2)."""

    section = "supports"
    hydraulic_stiffness: float = _param(0.0, _nonnegative, "N/m", "k_h of each cylinder spring")
    backing_plate_stiffness_z: float = _param(0.0, _nonnegative, "N/m", "shoe-to-ground, z")
    backing_plate_stiffness_theta: float = _param(
        0.0, _nonnegative, "N/m", "shoe-to-ground, theta"
    )
    anchor_stiffness: float = _param(0.0, _nonnegative, "N/m", "each anchor (abutment) spring of a shoe end to "
                                                               "ground, tangential and radial (placement.arrangement)")
    adjuster_stiffness: float = _param(0.0, _nonnegative, "N/m", "the adjuster link between the shoes of a duo-servo "
                                                                 "brake (placement.arrangement)")
    springs: Springs = _param(Springs(), None, "", "springs of their own stiffness between node sets of the parts "
                                                   "or to ground, besides the arrangement's: [{ at = \"shoe1:SET\", "
                                                   "to = \"ground\", directions = [\"radial\"], stiffness = 1e7 }]")


@dataclass(frozen=True)
class Damping(_Section):
    """Damping and velocity-dependent friction (defaults: none, the paper's undamped model).

    The damped model is q'' + (D + mu D1) q' + K(mu) q = 0 (:mod:`brakefe.rom.damping`). The
    friction law is ``mu(v) = mu * phi(v)`` with ``phi(V) = 1``: the swept mu is the friction at
    the sliding speed V, and its slope d mu / d v = mu phi'(V) vanishes with it
    (:meth:`slope_per_mu`):

    - ``"linear"``: phi(v) = 1 + c (v - V), c = ``friction_slope_per_mu`` [s/m];
    - ``"stribeck"``: mu(v) = mu_k (1 + (r - 1) exp(-(v / v_s)^delta)), r =
      ``static_to_kinetic_ratio`` (mu_s / mu_k), v_s = ``stribeck_speed``, delta =
      ``stribeck_exponent``, scaled so that mu(V) = mu;
    - ``"absolute_slope"``: the earlier model, d mu / d v = ``friction_velocity_slope`` at every
      mu, mu = 0 included (a brake without friction then has a friction law's negative damping).
    """

    section = "damping"
    drum_modal_ratio: float = _param(0.0, _ratio, "", "viscous damping ratio of each elastic drum mode")
    shoe_modal_ratio: float = _param(0.0, _ratio, "", "viscous damping ratio of each elastic shoe mode")
    friction_law: str = _param(
        "linear", _one_of("linear", "stribeck", "absolute_slope"), "",
        "mu(v) = mu phi(v), phi(V) = 1: 'linear' (slope per unit mu), 'stribeck' (static/kinetic "
        "ratio, characteristic speed), or 'absolute_slope' (d mu / d v fixed, at mu = 0 too)"
    )
    friction_slope_per_mu: float = _param(
        0.0, _finite, "s/m", "linear law: phi'(V) = (d mu / d v) / mu (< 0: friction falls with speed)"
    )
    static_to_kinetic_ratio: float = _param(1.0, _positive, "", "Stribeck law: mu_s / mu_k (> 1: falls with speed)")
    stribeck_speed: float = _param(1.0, _positive, "m/s", "Stribeck law: characteristic sliding speed v_s")
    stribeck_exponent: float = _param(1.0, _positive, "", "Stribeck law: exponent delta of (v / v_s)")
    friction_velocity_slope: float = _param(
        0.0, _finite, "s/m", "absolute_slope law only: d mu / d v_rel at every mu, mu = 0 included"
    )
    lining_pressure: float = _param(
        0.0, _nonnegative, "Pa", "steady contact pressure p: each contact element carries N0 = p A_n"
    )
    sliding_speed: float = _param(1.0, _positive, "m/s", "drum surface speed V at the lining")

    def _check_section(self) -> None:
        unused = {"linear": ("friction_velocity_slope", "static_to_kinetic_ratio"),
                  "stribeck": ("friction_velocity_slope", "friction_slope_per_mu"),
                  "absolute_slope": ("friction_slope_per_mu", "static_to_kinetic_ratio")}[self.friction_law]
        defaults = {f.name: f.default for f in dataclasses.fields(self)}
        for key in unused:
            value = getattr(self, key)
            if value != defaults[key]:
                law = {"friction_velocity_slope": "'absolute_slope'", "friction_slope_per_mu": "'linear'",
                       "static_to_kinetic_ratio": "'stribeck'"}[key]
                raise CaseError(f"damping.{key} = {value!r}: used by damping.friction_law = {law} only, "
                                f"the case's law is {self.friction_law!r}; set the law, or leave "
                                f"{key} at {defaults[key]!r}")

    def slope_per_mu(self) -> float:
        """phi'(V) [s/m] of the friction law: d mu / d v = mu phi'(V) at the sliding speed
        (0 for the absolute slope, which is :attr:`friction_velocity_slope` instead).

        For the Stribeck law, with E = (r - 1) exp(-(V / v_s)^delta),
        phi'(V) = -E delta (V / v_s)^delta / (V (1 + E)).
        """
        if self.friction_law == "linear":
            return self.friction_slope_per_mu
        if self.friction_law == "absolute_slope":
            return 0.0
        x = (self.sliding_speed / self.stribeck_speed) ** self.stribeck_exponent
        e = (self.static_to_kinetic_ratio - 1.0) * math.exp(-x)
        return -e * self.stribeck_exponent * x / (self.sliding_speed * (1.0 + e))

    def law_text(self) -> str:
        """The friction law in words, with what it implies at mu = 0."""
        if self.friction_law == "absolute_slope":
            return (f"absolute friction-velocity slope d mu / d v = {self.friction_velocity_slope:g} s/m at "
                    "every mu, mu = 0 included (without friction the law still damps"
                    + (" negatively)" if self.friction_velocity_slope < 0 else ")"))
        if self.friction_law == "stribeck":
            return (f"Stribeck law mu_s / mu_k = {self.static_to_kinetic_ratio:g}, v_s = {self.stribeck_speed:g} "
                    f"m/s, delta = {self.stribeck_exponent:g}: d mu / d v = {self.slope_per_mu():.4g} mu s/m "
                    f"at V = {self.sliding_speed:g} m/s")
        return f"d mu / d v = {self.friction_slope_per_mu:g} mu s/m (linear law, zero without friction)"

    def phi(self, v):
        """phi(v) = mu(v) / mu(V) of the friction law at the speeds ``v`` [m/s] (a number or an
        array; the absolute slope: not a ratio, NaN)."""
        return self._phi(v)[0]

    def phi_slope(self, v):
        """phi'(v) [s/m] at the speeds ``v`` (a number or an array; the absolute slope: NaN);
        at V it is :meth:`slope_per_mu`."""
        return self._phi(v)[1]

    def _phi(self, v):
        v = np.asarray(v, dtype=float)
        if self.friction_law == "linear":
            return 1.0 + self.friction_slope_per_mu * (v - self.sliding_speed), np.full_like(v, self.friction_slope_per_mu)
        if self.friction_law == "absolute_slope":
            return np.full_like(v, np.nan), np.full_like(v, np.nan)

        def shape(u):
            x = (u / self.stribeck_speed) ** self.stribeck_exponent
            e = (self.static_to_kinetic_ratio - 1.0) * np.exp(-x)
            return 1.0 + e, -e * self.stribeck_exponent * x / np.maximum(u, 1e-300)

        at_v = shape(np.asarray(self.sliding_speed, dtype=float))[0]
        value, slope = shape(v)
        return value / at_v, slope / at_v


@dataclass(frozen=True)
class AnalysisSettings(_Section):
    """Complex eigenvalue analysis range and the lining stiffness scale k of Eq. 12."""

    section = "analysis"
    mu_min: float = _param(0.0, _nonnegative, "", "smallest friction coefficient")
    mu_max: float = _param(0.5, _positive, "", "largest friction coefficient")
    mu_steps: int = _param(501, _count(2), "", "friction coefficients in the range")
    lining_stiffness_scale: float = _param(1.0, _positive, "", "k of Eq. 12")
    k_sweep_min: float = _param(0.8, _positive, "", "lining stiffness map: smallest k")
    k_sweep_max: float = _param(1.3, _positive, "", "lining stiffness map: largest k")
    k_sweep_steps: int = _param(26, _count(2), "", "lining stiffness map: number of k values")
    sweep_mu_steps: int = _param(51, _count(2), "", "mu values per point of a stiffness map")
    basis_check_modes: int = _param(
        0, _count(0), "", "brakefe run: modes per component of a richer basis to check every "
        "instability against (0 = no basis check)"
    )
    basis: str = _param(
        "whole_brake", _one_of("whole_brake", "paper"), "",
        "the model: 'whole_brake' = the whole FE brake on its coupled modes (converged, the "
        "default), 'paper' = 50 + 2 x 50 free-interface component modes as in the paper"
    )
    full_order_modes: int = _param(
        200, _count(0), "", "coupled modes of the whole FE brake: the model itself with "
        "basis = 'whole_brake'; with basis = 'paper' the reference every instability is checked "
        "against (0 = no check). 200 take ~110 s once on 2 cores at the default meshes, then cached"
    )

    def _check_section(self) -> None:
        if self.mu_min >= self.mu_max:
            raise CaseError(
                f"analysis.mu_min = {self.mu_min!r}: must be smaller than "
                f"analysis.mu_max = {self.mu_max!r}"
            )
        if self.basis == "whole_brake" and self.full_order_modes < 8:
            raise CaseError(
                f"analysis.full_order_modes = {self.full_order_modes!r}: must be >= 8 with "
                "analysis.basis = 'whole_brake' (the number of coupled modes of the model)"
            )
        if self.k_sweep_min >= self.k_sweep_max:
            raise CaseError(
                f"analysis.k_sweep_min = {self.k_sweep_min!r}: must be smaller than "
                f"analysis.k_sweep_max = {self.k_sweep_max!r}"
            )


# --------------------------------------------------------------------------------------------
# disc brakes (``brake.kind = "disc"``): every value ASSUMED, a solid passenger-car disc


#: The kinds of brake a case may describe, each with its components (:mod:`brakefe.fe.components`).
BRAKE_KINDS = ("drum", "disc")


@dataclass(frozen=True)
class BrakeSettings(_Section):
    """Which brake the case describes."""

    section = "brake"
    kind: str = _param("drum", _one_of(*BRAKE_KINDS), "", "drum (the paper's: [drum], [shoe], [lining], ...) or "
                                                          "disc ([disc], [pad], [caliper], ...)")


@dataclass(frozen=True)
class DiscGeometry(_FromFile, _Section):
    """A solid disc (rotor plate) with its hat, clamped at the bolt holes of the hat's top.

    The plate is the annulus ``hat_radius - hat_wall <= r <= outer_radius``,
    ``-thickness/2 <= z <= thickness/2``; the hat's wall ``hat_radius - hat_wall <= r <=
    hat_radius`` rises from the plate's outboard face (+z) by ``hat_height``; its top, of
    thickness ``hat_top_thickness``, closes it down to the bore ``bore_radius`` and carries
    ``bolt_hole_count`` holes on the bolt circle. The friction faces are the plate's two faces
    (outboard z = +thickness/2 outside the hat, inboard z = -thickness/2).
    """

    section = "disc"
    outer_radius: float = _param(0.140, _positive, "m", "outer radius of the disc, ASSUMED (280 mm disc)")
    thickness: float = _param(0.012, _positive, "m", "thickness of the plate (solid disc), ASSUMED")
    hat_radius: float = _param(0.085, _positive, "m", "outer radius of the hat's wall, ASSUMED")
    hat_wall: float = _param(0.006, _positive, "m", "thickness of the hat's wall, ASSUMED")
    hat_height: float = _param(0.040, _positive, "m", "height of the hat above the plate's outboard face, ASSUMED")
    hat_top_thickness: float = _param(0.007, _positive, "m", "thickness of the hat's top, ASSUMED")
    bore_radius: float = _param(0.033, _positive, "m", "radius of the centre bore in the hat's top, ASSUMED")
    bolt_hole_count: int = _param(5, _count(1), "", "bolt holes in the hat's top, ASSUMED")
    bolt_hole_diameter: float = _param(0.014, _positive, "m", "bolt hole diameter, ASSUMED")
    bolt_hole_pitch_radius: float = _param(0.0555, _positive, "m", "radius of the bolt circle, ASSUMED (111 mm PCD)")
    bolt_hole_phase_deg: float = _param(0.0, None, "deg", "angle of the first bolt hole from +x, ASSUMED")
    vane_count: int = _param(0, _count(0), "", "radial vanes of a ventilated disc (0: a solid disc), the first on "
                                              "+x, evenly spaced")
    vent_height: float = _param(0.010, _positive, "m", "ventilated disc: the gap between its two cheeks (the vanes' "
                                                        "height), centred on the mid-plane")
    vane_width: float = _param(0.006, _positive, "m", "ventilated disc: each vane's width across its radial line")

    #: The roles an imported disc names (the disc is one volume).
    ROLES = ("clamp", "friction_outboard", "friction_inboard")

    @property
    def hat_inner_radius(self) -> float:
        """Inner radius of the hat's wall (and of the plate) [m]."""
        return self.hat_radius - self.hat_wall

    def _check_section(self) -> None:
        self._check_file()
        if self.mesh or self.cad:
            return  # the file decides the geometry
        if not self.bore_radius < self.hat_inner_radius < self.hat_radius < self.outer_radius:
            raise CaseError(f"disc.bore_radius < disc.hat_radius - disc.hat_wall < disc.hat_radius < "
                            f"disc.outer_radius must hold: {self.bore_radius!r} < {self.hat_inner_radius:.6g} < "
                            f"{self.hat_radius!r} < {self.outer_radius!r} [m]")
        if self.hat_top_thickness >= self.hat_height:
            raise CaseError(f"disc.hat_top_thickness = {self.hat_top_thickness!r} [m]: must be smaller than "
                            f"disc.hat_height = {self.hat_height!r}")
        hole = self.bolt_hole_diameter / 2
        if not self.bore_radius + hole < self.bolt_hole_pitch_radius < self.hat_inner_radius - hole:
            raise CaseError(f"disc.bolt_hole_pitch_radius = {self.bolt_hole_pitch_radius!r} [m] with "
                            f"disc.bolt_hole_diameter = {self.bolt_hole_diameter!r}: the holes leave the hat's top; "
                            f"allowed ({self.bore_radius + hole:.6g}, {self.hat_inner_radius - hole:.6g})")
        if self.vane_count and self.vent_height >= self.thickness:
            raise CaseError(f"disc.vent_height = {self.vent_height!r} [m]: leaves no cheeks; must be smaller than "
                            f"disc.thickness = {self.thickness!r}")
        if self.vane_count > 1 and 2 * self.hat_inner_radius * math.sin(math.pi / self.vane_count) <= self.vane_width:
            raise CaseError(f"disc.vane_count = {self.vane_count}: vanes {self.vane_width!r} m wide overlap at the "
                            f"vents' inner radius {self.hat_inner_radius:.6g} m")
        if self.bolt_hole_count > 1 and 2 * self.bolt_hole_pitch_radius * math.sin(
                math.pi / self.bolt_hole_count) <= self.bolt_hole_diameter:
            raise CaseError(f"disc.bolt_hole_count = {self.bolt_hole_count}: holes of diameter "
                            f"{self.bolt_hole_diameter!r} m overlap on the {self.bolt_hole_pitch_radius!r} m bolt circle")


@dataclass(frozen=True)
class PadGeometry(_FromFile, _Section):
    """A brake pad: friction material on a steel backing plate, both annular sectors.

    In its own frame the pad's friction face is the plane z = 0 (the disc below it), centred on
    +x; the friction material fills ``inner_radius <= r <= outer_radius``, |theta| <=
    ``arc_deg / 2``, ``0 <= z <= thickness``; the backing plate the same radii over
    ``backing_arc_deg`` (its ends are the ears on the abutments), ``thickness <= z <= thickness +
    backing_thickness``. The outboard pad sits on the disc's +z face, the inboard pad is its
    image turned by half a turn about the pads' centre line.
    """

    section = "pad"
    inner_radius: float = _param(0.097, _positive, "m", "inner radius of the friction material, ASSUMED")
    outer_radius: float = _param(0.137, _positive, "m", "outer radius of the friction material, ASSUMED")
    arc_deg: float = _param(50.0, _open_angle, "deg", "angle the friction material spans, ASSUMED")
    thickness: float = _param(0.010, _positive, "m", "thickness of the friction material h_pad, ASSUMED")
    backing_arc_deg: float = _param(58.0, _open_angle, "deg", "angle the backing plate spans (its ends: the "
                                                               "ears), ASSUMED")
    backing_thickness: float = _param(0.005, _positive, "m", "thickness of the backing plate, ASSUMED")
    angle_deg: float = _param(0.0, None, "deg", "angle of the pads' centre line from +x")
    piston_radius: float = _param(0.024, _positive, "m", "radius of the piston's (and of the fingers') contact "
                                                          "circle on the backing plate's back, centred on the "
                                                          "pad's centroid, ASSUMED")
    chamfer_length: float = _param(0.0, _nonnegative, "m", "width of the chamfer of each end of the friction "
                                                           "material, on its face, from the end's radial edge "
                                                           "(0: none)")
    chamfer_angle_deg: float = _param(25.0, _acute, "deg", "angle of the chamfers from the friction face")

    #: The roles an imported pad names, those of them that are volumes, and the node sets where
    #: the caliper acts (found on the pad's shape if not named).
    ROLES = ("steel", "lining", "friction_surface")
    VOLUME_ROLES = ("steel", "lining")
    NODE_SET_ROLES = ("piston", "ear_minus", "ear_plus")
    #: The fields an imported pad's mesh decides (read on it: :func:`brakefe.fe.measure.fitted_pad`).
    SHAPE_FIELDS = ("inner_radius", "outer_radius", "arc_deg", "thickness", "backing_arc_deg", "backing_thickness")

    def _check_section(self) -> None:
        self._check_file()
        if self.mesh or self.cad:
            return  # the file decides the geometry (the chamfer is checked against it)
        if self.inner_radius >= self.outer_radius:
            raise CaseError(f"pad.inner_radius = {self.inner_radius!r} [m]: must be smaller than "
                            f"pad.outer_radius = {self.outer_radius!r}")
        if self.backing_arc_deg < self.arc_deg:
            raise CaseError(f"pad.backing_arc_deg = {self.backing_arc_deg!r} [deg]: must not be smaller than "
                            f"pad.arc_deg = {self.arc_deg!r}")
        if self.arc_deg >= 180.0:
            raise CaseError(f"pad.arc_deg = {self.arc_deg!r} [deg]: a pad spans less than 180 deg")
        if self.chamfer_length and self.chamfer_length >= self.inner_radius * math.sin(math.radians(self.arc_deg) / 2):
            raise CaseError(f"pad.chamfer_length = {self.chamfer_length!r} [m]: the two chamfers meet on the friction "
                            f"face; allowed < {self.inner_radius * math.sin(math.radians(self.arc_deg) / 2):.6g} m "
                            "(inner_radius sin(arc_deg / 2))")
        depth = self.chamfer_length * math.tan(math.radians(self.chamfer_angle_deg))
        if depth >= self.thickness:
            raise CaseError(f"pad.chamfer_angle_deg = {self.chamfer_angle_deg!r}: the chamfer ({depth:.4g} m deep) "
                            f"cuts through the friction material (pad.thickness = {self.thickness!r} m)")
        if self.piston_radius > (self.outer_radius - self.inner_radius):
            raise CaseError(f"pad.piston_radius = {self.piston_radius!r} [m]: larger than the pad's radial width "
                            f"{self.outer_radius - self.inner_radius:.6g} m")


@dataclass(frozen=True)
class DiscMaterial(Material):
    """Disc material: grey cast iron (ASSUMED, the drum's)."""

    section = "disc_material"
    density: float = _param(7250.0, _positive, "kg/m^3", "density of the disc, ASSUMED (grey cast iron)")
    youngs_modulus: float = _param(1.1e11, _positive, "Pa", "Young's modulus of the disc, ASSUMED")
    poisson_ratio: float = _param(0.26, _poisson, "", "Poisson ratio, ASSUMED")


@dataclass(frozen=True)
class PadMaterial(Material):
    """Backing plate material: steel (ASSUMED)."""

    section = "pad_material"
    density: float = _param(7850.0, _positive, "kg/m^3", "density of the backing plate, ASSUMED (steel)")
    youngs_modulus: float = _param(2.1e11, _positive, "Pa", "Young's modulus of the backing plate, ASSUMED")
    poisson_ratio: float = _param(0.29, _poisson, "", "Poisson ratio, ASSUMED")


@dataclass(frozen=True)
class Caliper(_Section):
    """The caliper as supports of the pads (springs to ground, each a rigid piston on its node set)."""

    section = "caliper"
    piston_stiffness: float = _param(1.0e8, _nonnegative, "N/m", "the piston on the inboard pad's back, axial, "
                                                                  "ASSUMED")
    finger_stiffness: float = _param(1.0e8, _nonnegative, "N/m", "the caliper's fingers on the outboard pad's "
                                                                  "back, axial, ASSUMED")
    abutment_stiffness: float = _param(2.0e7, _nonnegative, "N/m", "each ear of each pad on its abutment, "
                                                                    "tangential and radial, ASSUMED")


_SECTIONS: dict[str, type[_Section]] = {
    "drum": DrumGeometry,
    "shoe": ShoeGeometry,
    "shoe1": Shoe1InPlace,
    "shoe2": Shoe2InPlace,
    "lining": LiningGeometry,
    "drum_material": DrumMaterial,
    "shoe_material": ShoeMaterial,
    "lining_material": LiningMaterial,
    "placement": Placement,
    "mesh": MeshSettings,
    "modal": ModalSettings,
    "contact": ContactSettings,
    "supports": Supports,
    "damping": Damping,
    "analysis": AnalysisSettings,
    "brake": BrakeSettings,
    "disc": DiscGeometry,
    "pad": PadGeometry,
    "disc_material": DiscMaterial,
    "pad_material": PadMaterial,
    "friction_material": FrictionMaterial,
    "caliper": Caliper,
}


#: The sections only one kind of brake reads (``brake.kind``); the others are every kind's.
KIND_ONLY_SECTIONS = {"drum": ("drum", "shoe", "shoe1", "shoe2", "lining", "drum_material", "shoe_material", "lining_material"),
                      "disc": ("disc", "pad", "disc_material", "pad_material", "friction_material", "caliper")}


#: The fields of every kind's sections that only one kind of brake reads.
KIND_ONLY_FIELDS = {
    "drum": ("placement.shoe_angles_deg", "placement.axial_offset", "placement.arrangement",
             "placement.cylinder_angle_deg", "mesh.drum_size", "mesh.shoe_size", "modal.drum_modes", "modal.shoe_modes",
             "modal.residual_theta_order", "modal.residual_z_order", "contact.n_z", "supports.hydraulic_stiffness",
             "supports.backing_plate_stiffness_z", "supports.backing_plate_stiffness_theta", "supports.anchor_stiffness",
             "supports.adjuster_stiffness"),
    "disc": ("mesh.disc_size", "mesh.pad_size", "modal.disc_modes", "modal.pad_modes", "contact.n_r"),
}


def read_by(kind: str, field: str) -> bool:
    """Whether a ``kind`` of brake reads the case field ``section.key`` (a field of another kind's
    own sections, or of another kind in a shared section, changes nothing of it)."""
    section = field.partition(".")[0]
    return not any(section in KIND_ONLY_SECTIONS[k] or field in KIND_ONLY_FIELDS[k]
                   for k in KIND_ONLY_SECTIONS if k != kind)


def check_read(case: "Case", field: str, what: str) -> None:
    """Refuse a ``field`` the brake of ``case`` does not read, where a study would vary it
    (``what``: the option, e.g. ``"--vary"``).

    Raises
    ------
    CaseError
        Naming the field and the kind of brake.
    """
    if not read_by(case.brake.kind, field):
        raise CaseError(f"{what} {field}: a {case.brake.kind} brake does not read this field (brake.kind); "
                        "varying it would change nothing")


def kind_sections(kind: str) -> tuple[str, ...]:
    """The case sections a ``kind`` of brake reads (its own and every kind's), in file order."""
    other = {s for k, sections in KIND_ONLY_SECTIONS.items() if k != kind for s in sections}
    return tuple(s for s in _SECTIONS if s not in other)


@dataclass(frozen=True)
class Case:
    """A complete, validated brake case. Defaults = the paper's nominal case (with ASSUMED values)."""

    drum: DrumGeometry = field(default_factory=DrumGeometry)
    shoe: ShoeGeometry = field(default_factory=ShoeGeometry)
    shoe1: Shoe1InPlace = field(default_factory=Shoe1InPlace)
    shoe2: Shoe2InPlace = field(default_factory=Shoe2InPlace)
    lining: LiningGeometry = field(default_factory=LiningGeometry)
    drum_material: DrumMaterial = field(default_factory=DrumMaterial)
    shoe_material: ShoeMaterial = field(default_factory=ShoeMaterial)
    lining_material: LiningMaterial = field(default_factory=LiningMaterial)
    placement: Placement = field(default_factory=Placement)
    mesh: MeshSettings = field(default_factory=MeshSettings)
    modal: ModalSettings = field(default_factory=ModalSettings)
    contact: ContactSettings = field(default_factory=ContactSettings)
    supports: Supports = field(default_factory=Supports)
    damping: Damping = field(default_factory=Damping)
    analysis: AnalysisSettings = field(default_factory=AnalysisSettings)
    brake: BrakeSettings = field(default_factory=BrakeSettings)
    disc: DiscGeometry = field(default_factory=DiscGeometry)
    pad: PadGeometry = field(default_factory=PadGeometry)
    disc_material: DiscMaterial = field(default_factory=DiscMaterial)
    pad_material: PadMaterial = field(default_factory=PadMaterial)
    friction_material: FrictionMaterial = field(default_factory=lambda: FrictionMaterial())
    caliper: Caliper = field(default_factory=Caliper)

    @property
    def shoes_in_place(self) -> bool:
        """Whether each shoe is given as its own file, in place (``[shoe1]``, ``[shoe2]``)."""
        return self.brake.kind == "drum" and self.shoe1.given

    def __post_init__(self) -> None:
        for name, kind in _SECTIONS.items():
            if not isinstance(getattr(self, name), kind):
                raise CaseError(f"{name}: expected a {kind.__name__}")
        if self.brake.kind == "disc":
            self._check_disc_brake()
        else:
            self._check_assembly()
        self._check_analysis()

    def _check_analysis(self) -> None:
        a, m = self.analysis, self.modal
        counts = ("disc_modes", "pad_modes") if self.brake.kind == "disc" else ("drum_modes", "shoe_modes")
        if a.basis_check_modes and a.basis_check_modes <= max(getattr(m, c) for c in counts):
            raise CaseError(
                f"analysis.basis_check_modes = {a.basis_check_modes!r}: must exceed the basis it checks "
                f"({', '.join(f'modal.{c} = {getattr(m, c)}' for c in counts)}), or be 0 "
                "(no richer-basis check)"
            )

    def _check_disc_brake(self) -> None:
        disc, pad = self.disc, self.pad
        built = not (disc.mesh or disc.cad or pad.mesh or pad.cad)  # else checked on the meshes (fe.pad_geometry)
        if built and pad.outer_radius > disc.outer_radius + GEOMETRY_TOL:
            raise CaseError(f"pad.outer_radius = {pad.outer_radius!r} [m]: the pad overhangs the disc "
                            f"(disc.outer_radius = {disc.outer_radius!r})")
        if built and pad.inner_radius < disc.hat_radius - GEOMETRY_TOL:
            raise CaseError(f"pad.inner_radius = {pad.inner_radius!r} [m]: the outboard pad meets the hat "
                            f"(disc.hat_radius = {disc.hat_radius!r}); allowed >= {disc.hat_radius!r}")
        m = self.modal
        if m.residual_theta_order and m.residual_z_order:
            raise CaseError(f"modal.residual_theta_order = {m.residual_theta_order!r}: residual-flexibility vectors "
                            "are built for drum linings only; 0 for a disc brake")

    def _check_assembly(self) -> None:
        drum, shoe, lining, place = self.drum, self.shoe, self.lining, self.placement
        angles = sorted(a % 360.0 for a in place.shoe_angles_deg)
        if len(angles) != 2:
            raise CaseError(
                f"placement.shoe_angles_deg = {list(place.shoe_angles_deg)!r}: exactly two shoes "
                "are supported"
            )
        given = [s for s in IN_PLACE_SHOES if getattr(self, s).given]
        if given and len(given) < len(IN_PLACE_SHOES):
            missing = [s for s in IN_PLACE_SHOES if s not in given]
            raise CaseError(f"[{given[0]}] gives a shoe in place without [{'], ['.join(missing)}]: shoes in place are "
                            f"given all or none (each of {', '.join(IN_PLACE_SHOES)} its own file)")
        if given and (shoe.mesh or shoe.cad):
            key = "mesh" if shoe.mesh else "cad"
            raise CaseError(f"shoe.{key} = {getattr(shoe, key)!r} with shoes in place ([{'], ['.join(given)}]): give "
                            "the shoes one way, one file for both (placed by [placement]) or one file each, in place")
        # what a mesh decides is checked on the mesh (brakefe.fe.friction_geometry)
        built_shoe = not (shoe.mesh or shoe.cad or given)
        built = built_shoe and not (drum.mesh or drum.cad)
        if built_shoe and lining.arc_deg > shoe.arc_deg:
            raise CaseError(
                f"lining.arc_deg = {lining.arc_deg!r} [deg]: must not exceed "
                f"shoe.arc_deg = {shoe.arc_deg!r}"
            )
        if built_shoe and lining.width > shoe.table_width:
            raise CaseError(
                f"lining.width = {lining.width!r} [m]: must not exceed "
                f"shoe.table_width = {shoe.table_width!r}"
            )
        outer = shoe.table_outer_radius + lining.thickness
        face = drum.inner_radius * math.radians(lining.arc_deg)  # the lining's length along its face
        misfit = profile_misfit(lining, drum.inner_radius, lining.arc_deg) if built_shoe else None
        if misfit == "face":
            raise CaseError(f"lining.chamfer_length = {lining.chamfer_length!r} and lining.slot_width = "
                            f"{lining.slot_width!r} [m]: they leave no friction face on the lining ({face:.4g} m "
                            "long)")
        if misfit == "slot":
            raise CaseError(f"lining.slot_angle_deg = {lining.slot_angle_deg!r}: the slot ({lining.slot_width!r} m wide) "
                            f"leaves the lining's face or enters a chamfer (allowed |angle| <= "
                            f"{math.degrees((face / 2 - lining.chamfer_length - lining.slot_width / 2) / drum.inner_radius):.4g} deg)")
        if built and abs(outer - drum.inner_radius) > GEOMETRY_TOL:
            what = "a gap to" if outer < drum.inner_radius else "an overlap with"
            raise CaseError(
                f"lining outer radius shoe.table_outer_radius + lining.thickness = {outer:.9g} m "
                f"leaves {what} the drum (drum.inner_radius = {drum.inner_radius!r}); allowed: "
                f"equal within {GEOMETRY_TOL:g} m, e.g. shoe.table_outer_radius = "
                f"{drum.inner_radius - lining.thickness:.9g}"
            )
        half_span = abs(place.axial_offset) + max(lining.width, shoe.table_width) / 2
        if built and half_span > drum.ring_width / 2 + GEOMETRY_TOL:
            raise CaseError(
                f"placement.axial_offset = {place.axial_offset!r} [m]: the shoe leaves the drum "
                f"ring; allowed |axial_offset| <= (drum.ring_width - shoe.table_width) / 2 = "
                f"{(drum.ring_width - max(lining.width, shoe.table_width)) / 2:.6g}"
            )
        gap = min(angles[1] - angles[0], 360.0 - (angles[1] - angles[0]))
        if built_shoe and gap < shoe.arc_deg:
            raise CaseError(
                f"placement.shoe_angles_deg = {list(place.shoe_angles_deg)!r}: the shoes overlap "
                f"(centres {gap:.6g} deg apart, shoe.arc_deg = {shoe.arc_deg!r}); allowed: "
                "centres at least one shoe arc apart"
            )


# --------------------------------------------------------------------------------------------
# TOML


def _from_mapping(data: Mapping[str, Any], source: str = "case") -> Case:
    """Build a :class:`Case` from nested mappings, rejecting unknown tables and keys."""
    sections: dict[str, _Section] = {}
    for name, table in data.items():
        if name not in _SECTIONS:
            raise CaseError(f"{source}: unknown table [{name}]{_suggest(name, _SECTIONS)}")
        if not isinstance(table, Mapping):
            raise CaseError(f"{source}: [{name}] must be a table of keys")
        kind = _SECTIONS[name]
        known = {f.name for f in dataclasses.fields(kind)}
        for key in table:
            if key not in known:
                raise CaseError(f"{source}: unknown key {name}.{key}{_suggest(key, known)}")
        sections[name] = kind(**table)
    return Case(**sections)


def _suggest(word: str, choices: Any) -> str:
    close = difflib.get_close_matches(word, list(choices), n=1, cutoff=0.5)
    return f" (did you mean {close[0]!r}?)" if close else f"; allowed: {', '.join(sorted(choices))}"


#: The sections whose ``mesh`` or ``cad`` file a case may name.
MESH_SECTIONS = ("drum", "shoe", *IN_PLACE_SHOES, "disc", "pad")


def loads_case(text: str, source: str = "<string>", base: str | os.PathLike[str] | None = None) -> Case:
    """Parse a case from TOML text. Missing keys take the nominal defaults; a relative ``mesh``
    or ``cad`` path is taken from the folder ``base`` (the case file's; default: the working folder) and
    kept absolute."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise CaseError(f"{source}: TOML syntax error: {exc}") from None
    for name in MESH_SECTIONS:
        table = data.get(name)
        for key in ("mesh", "cad"):
            if isinstance(table, dict) and isinstance(table.get(key), str) and table[key]:
                table[key] = str((Path(base or ".") / table[key]).resolve())
    try:
        return _from_mapping(data, source)
    except CaseError as exc:
        message = str(exc)
        raise CaseError(message if message.startswith(source) else f"{source}: {message}") from None


def load_case(path: str | os.PathLike[str]) -> Case:
    """Read a case file (TOML). Errors name the file and the offending key or line."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise CaseError(f"{path}: cannot read case file: {exc.strerror}") from None
    except UnicodeDecodeError as exc:
        raise CaseError(f"{path}: not a case file: a case is TOML text in UTF-8, and byte "
                        f"{exc.start} is not UTF-8 (0x{exc.object[exc.start]:02x})") from None
    return loads_case(text, source=str(path), base=path.parent)


def _toml_value(value: Any) -> str:
    if isinstance(value, SpringSpec):
        return "{" + ", ".join(f"{f.name} = {_toml_value(getattr(value, f.name))}"
                               for f in dataclasses.fields(value)) + "}"
    if isinstance(value, Groups):
        return "{" + ", ".join(f"{k} = {_toml_value(v)}" for k, v in value) + "}"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(value, float):
        text = repr(value)
        if len(text) > 8:  # e.g. 110000000000.0 -> 1.1e+11: shortest exponent form that round-trips
            text = next(t for t in (f"{value:.{p}e}" for p in range(17)) if float(t) == value)
        return text
    if isinstance(value, tuple):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    return str(value)


def dumps_case(case: Case) -> str:
    """The case as TOML text, every field written, with its unit and meaning as a comment."""
    lines: list[str] = []
    for name in _SECTIONS:
        section = getattr(case, name)
        lines.append(f"[{name}]")
        for f in dataclasses.fields(section):
            unit = f" [{f.metadata['unit']}]" if f.metadata.get("unit") else ""
            lines.append(
                f"{f.name} = {_toml_value(getattr(section, f.name))}  # {f.metadata['doc']}{unit}"
            )
        lines.append("")
    return "\n".join(lines)


def dump_case(case: Case, path: str | os.PathLike[str]) -> None:
    """Write the case as TOML, atomically."""
    atomic_write_text(Path(path), dumps_case(case))


def as_dict(case: Case) -> dict[str, dict[str, Any]]:
    """The case as nested plain dicts (tuples become lists), e.g. for JSON."""
    return {
        name: {
            k: (list(v) if isinstance(v, tuple) else v)
            for k, v in dataclasses.asdict(getattr(case, name)).items()
        }
        for name in _SECTIONS
    }


def field_value(case: Case, path: str) -> Any:
    """The value of the case field ``section.key``."""
    section, key = path.split(".")
    return getattr(getattr(case, section), key)


def with_overrides(case: Case, assignments: list[str] | tuple[str, ...]) -> Case:
    """Apply ``section.key=value`` overrides (values parsed as TOML, bare words as strings).

    Raises
    ------
    CaseError
        For a malformed assignment, an unknown section or key, or an invalid value.
    """
    data = as_dict(case)
    for item in assignments:
        target, sep, raw = item.partition("=")
        section, dot, key = target.strip().partition(".")
        if not sep or not dot or not key:
            raise CaseError(f"--set {item!r}: expected section.key=value, e.g. mesh.drum_size=0.01")
        if section not in data:
            raise CaseError(f"--set {item!r}: unknown table [{section}]{_suggest(section, data)}")
        if key not in data[section]:
            raise CaseError(
                f"--set {item!r}: unknown key {section}.{key}{_suggest(key, data[section])}"
            )
        data[section][key] = _parse_value(raw.strip())
    return _from_mapping(data, source="--set")


def _parse_value(raw: str) -> Any:
    try:
        return tomllib.loads(f"v = {raw}")["v"]
    except tomllib.TOMLDecodeError:
        return raw

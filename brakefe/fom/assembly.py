"""The brake as data: parts, friction interfaces and supports.

An :class:`Assembly` is what the whole FE brake, the paper's reductor, the symmetry detection and
the contact checks read; none of them knows what a drum or a shoe is:

* **parts**: placed instances of a component (:mod:`brakefe.fe.components`: its mesh, materials,
  boundary condition and modes), each turned about the brake axis z and shifted along it; parts
  of one component share its mesh and its modes, each in its own frame;
* **interfaces**: a rotor part rubbing on a stator part, with a virtual contact grid laid on a
  parametrised surface carried by the stator (a cylinder patch for a drum lining, an annulus
  sector for a disc pad), lining springs
  k_n = E A_n / h along the surface normal and friction along the rotor's sliding direction;
* **supports**: springs at named node sets of the parts (:attr:`Component.node_sets
  <brakefe.fe.components.Component>`), between two parts or from one part to ground, grouped by
  the affine term (:data:`brakefe.affine.TERM_FACTORS`) whose stiffness they share.

The paper's drum brake is one assembly (:func:`brakefe.fom.drum_brake.drum_brake`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from brakefe.expressions import Expression
from brakefe.params import SPRING_DIRECTIONS

__all__ = ["Part", "FLIP", "LiningProfile", "CylinderPatch", "AnnulusPatch", "PatchGrid", "Interface", "SpringEnd", "Spring", "Support", "Assembly", "rotation_z",
           "SPRING_DIRECTIONS"]


def rotation_z(angle: float) -> np.ndarray:
    """Rotation matrix [3 x 3] by ``angle`` [rad] about +z."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


#: The half turn about x (y -> -y, z -> -z) that a flipped part is turned by before its angle.
FLIP = np.diag([1.0, -1.0, -1.0])


@dataclass(frozen=True)
class Part:
    """One placed instance of a component.

    Attributes
    ----------
    name
        Its name in results and fields (``"drum"``, ``"shoe1"``, ``"pad1"``, ...), unique in the
        assembly.
    component
        The component it is an instance of (a key of :data:`brakefe.fe.components.COMPONENTS`).
    angle
        Rotation about the brake axis z from its own frame to the brake frame [rad].
    offset
        Shift along z after the rotation [m].
    flip
        Whether it is first turned by half a turn about its own x axis (the inboard pad of a disc
        brake: the outboard pad's mesh and modes, facing the other way).
    """

    name: str
    component: str
    angle: float = 0.0
    offset: float = 0.0
    flip: bool = False

    @property
    def rotation(self) -> np.ndarray:
        """Its rotation matrix (own frame -> brake frame)."""
        return rotation_z(self.angle) @ FLIP if self.flip else rotation_z(self.angle)

    def placed(self, points: np.ndarray) -> np.ndarray:
        """``points`` [m] (n, 3) of its own frame in the brake frame."""
        if self.angle == 0.0 and self.offset == 0.0 and not self.flip:
            return np.asarray(points)
        return np.asarray(points) @ self.rotation.T + [0.0, 0.0, self.offset]

    def local(self, points: np.ndarray) -> np.ndarray:
        """``points`` [m] (n, 3) of the brake frame in its own frame (the inverse of :meth:`placed`)."""
        return (np.asarray(points) - [0.0, 0.0, self.offset]) @ self.rotation


@dataclass(frozen=True)
class LiningProfile:
    """Where a lining touches the rotor and how stiffly, over its patch.

    Attributes
    ----------
    chamfer
        Angle [rad] at each end of the patch that a chamfer takes out of contact.
    slot_centre, slot_arc
        Centre angle [rad] (from the patch's centre) and angular width [rad] of a slot out of
        contact (0: none).
    modulus
        Factor on the lining modulus as a function of the angle ``theta`` [rad] from the patch's
        centre and the axial position ``z`` [m] from its mid-plane (None: uniform).
    """

    chamfer: float = 0.0
    slot_centre: float = 0.0
    slot_arc: float = 0.0
    modulus: Expression | None = None

    def gaps(self, arc: float) -> list[tuple[float, float]]:
        """The angle intervals out of contact, from the patch's centre [rad]."""
        out = []
        if self.chamfer > 0:
            out += [(-arc / 2, -arc / 2 + self.chamfer), (arc / 2 - self.chamfer, arc / 2)]
        if self.slot_arc > 0:
            out.append((self.slot_centre - self.slot_arc / 2, self.slot_centre + self.slot_arc / 2))
        return out


@dataclass(frozen=True)
class CylinderPatch:
    """A patch of the cylinder r = ``radius`` in a part's own frame: angles ``centre +- arc/2``,
    axial positions ``z_centre +- width/2``, divided into ``n_theta x n_z`` contact elements.

    Attributes
    ----------
    radius
        Cylinder radius [m].
    arc
        Angular extent [rad].
    width
        Axial extent [m].
    n_theta, n_z
        Contact elements along the arc and across the width.
    centre, z_centre
        Centre angle [rad] and axial centre [m] in the part's frame.
    profile
        Chamfers, slot and modulus map of the lining on it (None: uniform, in contact
        everywhere).
    """

    radius: float
    arc: float
    width: float
    n_theta: int
    n_z: int
    centre: float = 0.0
    z_centre: float = 0.0
    profile: LiningProfile | None = None

    def elements(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """The contact elements in the part's frame (theta-major): centroid angles [rad] and axial
        positions [m], areas [m^2] and modulus factors. An element that a chamfer or a slot takes
        out of contact in part has the area and the centroid of its part in contact; one taken
        out wholly is left out."""
        dt, dz = self.arc / self.n_theta, self.width / self.n_z
        lo = -self.arc / 2 + dt * np.arange(self.n_theta)
        cover, mid = np.full(self.n_theta, dt), lo + dt / 2
        if self.profile is not None and self.profile.gaps(self.arc):
            cover, mid = _covered(lo, lo + dt, self.profile.gaps(self.arc))
        z = -self.width / 2 + dz * (np.arange(self.n_z) + 0.5)
        keep = cover > 1e-12 * dt
        tt, zz = np.meshgrid(mid[keep], z, indexing="ij")
        area = np.repeat(self.radius * cover[keep] * dz, self.n_z)
        factor = np.ones(tt.size)
        if self.profile is not None and self.profile.modulus is not None:
            factor = self.profile.modulus.array({"theta": tt.ravel(), "z": zz.ravel()}, (tt.size,))
            if not np.all(np.isfinite(factor) & (factor > 0)):
                i = int(np.flatnonzero(~(np.isfinite(factor) & (factor > 0)))[0])
                raise ValueError(f"lining modulus map {self.profile.modulus.text!r}: {float(factor[i]):.4g} at theta = "
                                 f"{tt.ravel()[i]:.4g} rad, z = {zz.ravel()[i]:.4g} m (must be finite and > 0)")
        return self.centre + tt.ravel(), self.z_centre + zz.ravel(), area, factor

    def local_grid(self) -> "PatchGrid":
        """The contact elements as a :class:`PatchGrid` in the part's frame: normal e_r (from
        the lining to the drum outside it), across the sliding e_z."""
        t, z, area, factor = self.elements()
        c, s = np.cos(t), np.sin(t)
        zero = np.zeros_like(t)
        return PatchGrid(np.column_stack([self.radius * c, self.radius * s, z]), area, factor,
                         np.column_stack([c, s, zero]), np.column_stack([zero, zero, np.ones_like(t)]), "normal")


@dataclass(frozen=True, eq=False)
class PatchGrid:
    """The contact elements of one patch in its part's frame.

    Attributes
    ----------
    points
        Centroids [m], shape (P, 3).
    area
        Areas A_n [m^2], shape (P,).
    factor
        Modulus factors (the lining's modulus map), shape (P,).
    normal
        Unit normals from the lining toward the rotor, shape (P, 3).
    cross
        Unit vectors in the surface across the sliding direction, shape (P, 3).
    phase
        What the stators' phase compares: ``"normal"`` (their motion across the interface: the
        drum's shoes) or ``"axial"`` (along the brake axis: a disc's pads).
    """

    points: np.ndarray
    area: np.ndarray
    factor: np.ndarray
    normal: np.ndarray
    cross: np.ndarray
    phase: str

    def mirrored(self) -> "PatchGrid":
        """The same elements in the order of their mirror images in the plane y = 0 (theta -> -theta
        at each radius): on a flipped part, element k then lies where element k of an unflipped one
        does, seen in the brake frame (the stators' phase compares them one by one)."""
        theta = np.round(np.arctan2(self.points[:, 1], self.points[:, 0]), 12)
        order = np.lexsort((np.round(np.hypot(self.points[:, 0], self.points[:, 1]), 12), -theta))
        return PatchGrid(self.points[order], self.area[order], self.factor[order], self.normal[order],
                         self.cross[order], self.phase)


@dataclass(frozen=True)
class AnnulusPatch:
    """A sector of the plane z = 0 of a part's own frame (a pad's friction face): radii
    ``inner_radius .. outer_radius``, angles ``+- arc/2``, divided into ``n_r x n_theta`` contact
    elements; the rotor (the disc) lies below it, at z < 0.

    Attributes
    ----------
    inner_radius, outer_radius
        [m].
    arc
        Angular extent [rad].
    n_r, n_theta
        Contact elements across the radii and along the arc.
    chamfer
        Width [m] of the chamfer of each end: the strip of the face closer than this to the end's
        radial edge is out of contact (0: none).
    """

    inner_radius: float
    outer_radius: float
    arc: float
    n_r: int
    n_theta: int
    chamfer: float = 0.0

    def local_grid(self) -> PatchGrid:
        """The contact elements (theta-major; module docstring of :class:`PatchGrid`): centroids
        and areas of the annular sectors exactly (with a chamfer, of their parts in contact, by
        Gauss quadrature in r between the radii where the chamfer's edge crosses an element's
        sides, exact to round-off; elements wholly in a chamfer left out), normal -e_z, across
        the sliding e_r."""
        r = np.linspace(self.inner_radius, self.outer_radius, self.n_r + 1)
        dt = self.arc / self.n_theta
        lo = -self.arc / 2 + dt * np.arange(self.n_theta)
        if self.chamfer > 0:
            area, mx, my = self._chamfered(r, lo, lo + dt)
        else:  # an annular sector: area dt (r1^2 - r0^2) / 2, centroid on its mid-angle
            area = np.outer(np.full(self.n_theta, 0.5 * dt), r[1:] ** 2 - r[:-1] ** 2)
            mid = lo + dt / 2
            first = np.outer(np.full(self.n_theta, 2 * np.sin(dt / 2)), (r[1:] ** 3 - r[:-1] ** 3) / 3)
            mx, my = first * np.cos(mid)[:, None], first * np.sin(mid)[:, None]
        keep = (area > 1e-12 * area.max()).ravel()
        area, mx, my = (a.ravel()[keep] for a in (area, mx, my))
        x, y = mx / area, my / area
        tt = np.arctan2(y, x)
        c, s, zero = np.cos(tt), np.sin(tt), np.zeros(tt.size)
        return PatchGrid(np.column_stack([x, y, zero]), area, np.ones(tt.size),
                         np.column_stack([zero, zero, -np.ones(tt.size)]), np.column_stack([c, s, zero]), "axial")

    def _chamfered(self, r: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, ...]:
        """Area and first moments (x, y) of each element's part in contact, shape (n_theta, n_r):
        at radius rho the face is in contact for |theta| <= arc/2 - asin(chamfer / rho)."""
        half, width = self.arc / 2, self.chamfer
        nodes, weights = np.polynomial.legendre.leggauss(8)
        out = [np.zeros((lo.size, r.size - 1)) for _ in range(3)]
        for j in range(r.size - 1):
            for i in range(lo.size):
                # the radii where the chamfer's edge crosses the element's sides: the integrand's kinks
                cuts = [width / np.sin(half - abs(t)) for t in (lo[i], hi[i]) if abs(t) < half]
                edges = np.unique(np.clip([r[j], r[j + 1], *cuts], r[j], r[j + 1]))
                for a, b in zip(edges[:-1], edges[1:]):
                    rho = 0.5 * (a + b) + 0.5 * (b - a) * nodes
                    edge = half - np.arcsin(np.minimum(width / rho, 1.0))
                    t0, t1 = np.maximum(lo[i], -edge), np.minimum(hi[i], edge)
                    w = 0.5 * (b - a) * weights * (t1 > t0)
                    out[0][i, j] += np.sum(w * rho * (t1 - t0))
                    out[1][i, j] += np.sum(w * rho ** 2 * (np.sin(t1) - np.sin(t0)))
                    out[2][i, j] += np.sum(w * rho ** 2 * (np.cos(t0) - np.cos(t1)))
        return tuple(out)


def _covered(lo: np.ndarray, hi: np.ndarray, gaps: list[tuple[float, float]]) -> tuple[np.ndarray, np.ndarray]:
    """Of each interval [lo, hi], the length outside the ``gaps`` and that part's midpoint (its
    centroid along the arc; the interval's midpoint where nothing is left)."""
    length, moment = hi - lo, 0.5 * (hi ** 2 - lo ** 2)
    for a, b in gaps:
        s, e = np.maximum(lo, a), np.minimum(hi, b)
        cut = e > s
        length = length - np.where(cut, e - s, 0.0)
        moment = moment - np.where(cut, 0.5 * (e ** 2 - s ** 2), 0.0)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.maximum(length, 0.0), np.where(length > 0, moment / np.where(length > 0, length, 1.0), 0.5 * (lo + hi))


@dataclass(frozen=True)
class Interface:
    """A friction interface: the ``rotor`` part sliding on the lining of the ``stator`` part.

    Attributes
    ----------
    name
        Its name (``"lining1"``, ...).
    rotor, stator
        Names of the two parts.
    surface
        Where the contact grid lies, in the stator's frame.
    modulus
        Lining modulus across the interface E [Pa] (k_n = E A_n / h).
    thickness
        Lining thickness h [m].
    group
        The surface group of the stator's mesh on which the grid's points are found.
    rotor_group
        The rotor's surface group under it (None: ``group``).
    """

    name: str
    rotor: str
    stator: str
    surface: CylinderPatch | AnnulusPatch
    modulus: float
    thickness: float
    group: str = "friction_surface"
    rotor_group: str | None = None

    @property
    def groups(self) -> tuple[str, str]:
        """The surface groups of (rotor, stator)."""
        return (self.group if self.rotor_group is None else self.rotor_group), self.group


@dataclass(frozen=True)
class SpringEnd:
    """Where a spring acts: the mean displacement of the node set ``node_set`` of ``part``."""

    part: str
    node_set: str


@dataclass(frozen=True)
class Spring:
    """One spring: its elongation is d . (u_2 - u_1) between two ends, d . u_1 to ground.

    Attributes
    ----------
    ends
        One end (to ground) or two.
    direction
        One of :data:`SPRING_DIRECTIONS` (a chord has two ends; the axis, tangent and radius are
        taken at the first end, in the brake frame).
    stiffness
        Its stiffness [N/m] when it is one of its own (the case's ``supports.springs``); 1 for
        the springs of a support whose stiffness is a parameter (the term's factor).
    """

    ends: tuple[SpringEnd, ...]
    direction: str
    stiffness: float = 1.0

    def __post_init__(self) -> None:
        if self.direction not in SPRING_DIRECTIONS:
            raise ValueError(f"spring direction = {self.direction!r}: must be one of {', '.join(SPRING_DIRECTIONS)}")
        if len(self.ends) not in (1, 2) or (self.direction == "chord" and len(self.ends) != 2):
            raise ValueError(f"a {self.direction!r} spring has {len(self.ends)} ends: a chord has two, "
                             "the others one (to ground) or two")
        if not self.stiffness > 0:
            raise ValueError(f"spring stiffness = {self.stiffness!r} [N/m]: must be > 0")


@dataclass(frozen=True)
class Support:
    """Springs of one stiffness, named by their affine term (``hydraulic``, ``backing_z``, ...)."""

    term: str
    springs: tuple[Spring, ...]


@dataclass(frozen=True)
class Assembly:
    """A brake: its parts, friction interfaces and supports.

    Attributes
    ----------
    parts
        In the order of the stacked FE degrees of freedom (and of the reduced coordinates).
    interfaces
        The friction interfaces, in the order of the contact grid's elements.
    supports
        The support springs.
    rotation
        Sense of the rotors' rotation seen from +z, ``"ccw"`` or ``"cw"`` (the friction's sign).
    """

    parts: tuple[Part, ...]
    interfaces: tuple[Interface, ...]
    supports: tuple[Support, ...]
    rotation: str = "ccw"

    def __post_init__(self) -> None:
        names = [p.name for p in self.parts]
        if len(set(names)) != len(names):
            raise ValueError(f"assembly parts {names}: names must be unique")
        for i in self.interfaces:
            for role in ("rotor", "stator"):
                if getattr(i, role) not in names:
                    raise ValueError(f"interface {i.name!r}: {role} {getattr(i, role)!r} is not a part ({names})")
        for s in self.supports:
            for spring in s.springs:
                for end in spring.ends:
                    if end.part not in names:
                        raise ValueError(f"support {s.term!r}: part {end.part!r} is not a part ({names})")
        if self.rotation not in ("ccw", "cw"):
            raise ValueError(f"rotation = {self.rotation!r}: must be 'ccw' or 'cw'")

    @property
    def components(self) -> tuple[str, ...]:
        """The components of its parts, each once, in order of first appearance."""
        return tuple(dict.fromkeys(p.component for p in self.parts))

    @property
    def rotors(self) -> frozenset[str]:
        """Names of the parts that are the rotor of some interface (their surface moves under the
        lining: the rotor side of every gap)."""
        return frozenset(f.rotor for f in self.interfaces)

    def summary(self) -> str:
        """Its parts in words, e.g. ``"drum, 2 x shoe"``."""
        counts = [(c, sum(p.component == c for p in self.parts)) for c in self.components]
        return ", ".join(c if n == 1 else f"{n} x {c}" for c, n in counts)

    def index(self, name: str) -> int:
        """Position of the part ``name`` in :attr:`parts`."""
        return [p.name for p in self.parts].index(name)

    def part(self, name: str) -> Part:
        """The part ``name``."""
        return self.parts[self.index(name)]

    def half_turn(self, tol: float = 1e-9) -> tuple[int, ...] | None:
        """The parts' images under the rotation by pi about z: part i -> ``image[i]``, the part of
        the same component at its angle + pi and its offset, else the part itself (then its mesh
        must be half-turn symmetric: :mod:`brakefe.fom.symmetry` checks the FE DOFs); None where the
        images are not a permutation."""
        image = []
        for i, p in enumerate(self.parts):
            match = [j for j, q in enumerate(self.parts)
                     if j != i and q.component == p.component and q.flip == p.flip
                     and abs(q.offset - p.offset) <= tol * max(1.0, abs(p.offset))
                     and abs(np.angle(np.exp(1j * (q.angle - p.angle - np.pi)))) <= tol]
            if len(match) > 1:
                return None
            image.append(match[0] if match else i)
        return tuple(image) if sorted(image) == list(range(len(self.parts))) else None

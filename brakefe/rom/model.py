"""The reduced, friction-coupled modal model of the brake (Eq. 10) and its assembly.

    q'' + K q = 0,   K(mu, k, k_h) = diag(omega^2) + k A1 + mu k B1 + k_h C1 + C_bp

with A1, B1 the lining matrices at the nominal lining stiffness (Eq. 12: k = 1), C1 the hydraulic
springs per unit k_h and C_bp the backing-plate springs. The model is affine in its parameters, so
a sweep never reassembles anything.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import numpy as np

from brakefe.errors import BrakefeError
from brakefe.fe.modal import ComponentModes
from brakefe.fe.store import get_modes
from brakefe.io import atomic_savez
from brakefe.params import Case
from brakefe.rom.contact import ContactGrid, contact_grid
from brakefe.rom.coupling import lining_matrices
from brakefe.rom.operators import coupling_operators, rotation_z

__all__ = [
    "ModelError",
    "ReducedModel",
    "build_reduced_model",
    "model_for_case",
    "load_model",
    "Reconstruction",
    "ContactModes",
    "combine",
    "placed_fields",
]


class ModelError(BrakefeError, ValueError):
    """A reduced model whose matrices are inconsistent or unphysical."""


def _check_matrix(name: str, m: np.ndarray, n: int, symmetric: bool) -> np.ndarray:
    m = np.asarray(m, dtype=float)
    if m.shape != (n, n):
        raise ModelError(f"{name}: shape {m.shape}, expected ({n}, {n}) to match omega2")
    if not np.all(np.isfinite(m)):
        raise ModelError(f"{name}: contains NaN or inf")
    if symmetric:
        scale = max(np.abs(m).max(), 1e-300)
        asym = np.abs(m - m.T).max() / scale
        if asym > 1e-9:
            raise ModelError(f"{name}: must be symmetric (max |M - M^T| / max |M| = {asym:.2e})")
        low = np.linalg.eigvalsh(0.5 * (m + m.T)).min()
        if low < -1e-9 * scale * n:
            raise ModelError(f"{name}: must be positive semi-definite (smallest eigenvalue {low:.3e})")
    return m


@dataclass(frozen=True, eq=False)
class ReducedModel:
    """The reduced model of Eq. 10, affine in (mu, k, k_h).

    Attributes
    ----------
    omega2
        Uncoupled component eigenvalues [rad^2/s^2], shape (N,).
    a1, b1
        Lining normal and friction matrices at k = 1 [rad^2/s^2]; b1 per unit mu.
    c1
        Hydraulic-cylinder springs per unit k_h [1/kg].
    c0
        Parameter-free supports (backing plate) [rad^2/s^2].
    labels
        (component, 1-based component mode number) of each coordinate.
    k, k_h
        Nominal lining stiffness scale (Eq. 12) and hydraulic stiffness [N/m].
    """

    omega2: np.ndarray
    a1: np.ndarray
    b1: np.ndarray
    c1: np.ndarray
    c0: np.ndarray
    labels: tuple[tuple[str, int], ...]
    k: float = 1.0
    k_h: float = 0.0
    reconstruction: "Reconstruction | None" = field(default=None, repr=False)
    contact: "ContactModes | None" = field(default=None, repr=False)

    def __post_init__(self) -> None:
        omega2 = np.asarray(self.omega2, dtype=float)
        if omega2.ndim != 1 or omega2.size == 0:
            raise ModelError(f"omega2: expected a non-empty vector, got shape {omega2.shape}")
        if not np.all(np.isfinite(omega2)):
            raise ModelError("omega2: contains NaN or inf")
        if omega2.min() < -1e-9 * max(omega2.max(), 1.0):
            raise ModelError(f"omega2: negative stiffness (min {omega2.min():.3e})")
        n = omega2.size
        object.__setattr__(self, "omega2", omega2)
        for name, sym in (("a1", True), ("b1", False), ("c1", True), ("c0", True)):
            object.__setattr__(self, name, _check_matrix(name, getattr(self, name), n, sym))
        if len(self.labels) != n:
            raise ModelError(f"labels: {len(self.labels)} entries for {n} coordinates")
        if not (np.isfinite(self.k) and self.k > 0):
            raise ModelError(f"k = {self.k!r}: must be > 0")
        if not (np.isfinite(self.k_h) and self.k_h >= 0):
            raise ModelError(f"k_h = {self.k_h!r}: must be >= 0")
        object.__setattr__(self, "labels", tuple((str(c), int(i)) for c, i in self.labels))

    @property
    def n(self) -> int:
        """Number of generalised coordinates N."""
        return int(self.omega2.size)

    @property
    def A(self) -> np.ndarray:  # noqa: N802 (the paper's symbol)
        """Normal lining matrix at the nominal k."""
        return self.k * self.a1

    @property
    def B(self) -> np.ndarray:  # noqa: N802
        """Friction matrix (per unit mu) at the nominal k."""
        return self.k * self.b1

    @property
    def C(self) -> np.ndarray:  # noqa: N802
        """Support matrix at the nominal k_h."""
        return self.k_h * self.c1 + self.c0

    def stiffness(self, mu: float, k: float | None = None, k_h: float | None = None) -> np.ndarray:
        """K(mu, k, k_h) = diag(omega2) + k A1 + mu k B1 + k_h C1 + C0 (nominal k, k_h if None)."""
        k = self.k if k is None else k
        k_h = self.k_h if k_h is None else k_h
        out = k * self.a1 + (mu * k) * self.b1 + k_h * self.c1 + self.c0
        out[np.diag_indices(self.n)] += self.omega2
        return out

    def with_parameters(self, k: float | None = None, k_h: float | None = None) -> "ReducedModel":
        """A copy with other nominal k and/or k_h."""
        from dataclasses import replace

        return replace(self, k=self.k if k is None else k, k_h=self.k_h if k_h is None else k_h)

    def save(self, path: str | os.PathLike[str]) -> Path:
        """Write ``omega2, A, B, C, labels`` (at the nominal k, k_h) and the affine parts."""
        return atomic_savez(
            path, omega2=self.omega2, A=self.A, B=self.B, C=self.C,
            labels=np.array([f"{c}:{i}" for c, i in self.labels]),
            a1=self.a1, b1=self.b1, c1=self.c1, c0=self.c0,
            k=np.array(self.k), k_h=np.array(self.k_h),
        )


def load_model(path: str | os.PathLike[str]) -> ReducedModel:
    """Read a reduced model ``.npz``: at least ``omega2``, ``A``, ``B`` and ``C``.

    ``labels`` are optional ("component:number" strings); without the affine parts (``a1``, ...)
    the file is taken at k = 1, k_h = 0 with C as a parameter-free support matrix.
    """
    path = Path(path)
    try:
        with np.load(path, allow_pickle=False) as data:
            d = {k: data[k] for k in data.files}
    except Exception as exc:
        raise ModelError(f"{path}: unreadable reduced model ({type(exc).__name__}: {exc})") from None
    missing = [k for k in ("omega2", "A", "B", "C") if k not in d]
    if missing:
        raise ModelError(f"{path}: missing array(s) {missing}; expected omega2, A, B, C")
    n = np.asarray(d["omega2"]).size
    labels = (
        tuple((s.rsplit(":", 1)[0], int(s.rsplit(":", 1)[1])) for s in map(str, d["labels"]))
        if "labels" in d else tuple(("q", i + 1) for i in range(n))
    )
    try:
        if "a1" in d:
            return ReducedModel(d["omega2"], d["a1"], d["b1"], d["c1"], d["c0"], labels,
                                float(d["k"]), float(d["k_h"]))
        return ReducedModel(d["omega2"], d["A"], d["B"], np.zeros((n, n)), d["C"], labels)
    except ModelError as exc:
        raise ModelError(f"{path}: {exc}") from None


@dataclass(frozen=True, eq=False)
class ContactModes:
    """Radial modal displacements at the contact centroids, per generalised coordinate.

    Attributes
    ----------
    grid
        The contact elements.
    drum_radial, shoe_radial
        Shape (M, N): radial displacement of the drum surface and of the lining surface at each
        centroid per unit q_j (outward positive).
    """

    grid: ContactGrid
    drum_radial: np.ndarray
    shoe_radial: np.ndarray


@dataclass(frozen=True, eq=False)
class Reconstruction:
    """What is needed to map reduced vectors back to the FE meshes."""

    drum: ComponentModes
    shoe: ComponentModes
    shoe_angles: tuple[float, ...]
    shoe_z: float

    def fields(self, r: np.ndarray) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        """Physical displacement fields of a reduced (complex) vector ``r``.

        Returns
        -------
        dict name -> (nodes (n, 3) [m] in the drum frame, displacement (n, 3), complex), for
        ``drum`` and ``shoe1``, ``shoe2``, ...
        """
        r = np.asarray(r)
        nd, ns = self.drum.n_modes, self.shoe.n_modes
        shoes = [combine(self.shoe.shapes, r[nd + i * ns: nd + (i + 1) * ns])
                 for i in range(len(self.shoe_angles))]
        return placed_fields(self.drum.mesh.nodes, combine(self.drum.shapes, r[:nd]),
                             self.shoe.mesh.nodes, shoes, self.shoe_angles, self.shoe_z)


def combine(shapes: np.ndarray, q: np.ndarray) -> np.ndarray:
    """shapes @ q as (n_nodes, 3) for real shapes (n_dofs, n) and a complex q: one real product
    in the shapes' own precision (no complex or float64 copy of the shapes: 6x and, for the
    float32 coupled modes, 40x faster)."""
    q = np.asarray(q)
    both = shapes @ np.column_stack([q.real, q.imag]).astype(shapes.dtype, copy=False)
    return (both[:, 0] + 1j * both[:, 1]).reshape(-1, 3)


def placed_fields(drum_nodes: np.ndarray, drum_u: np.ndarray, shoe_nodes: np.ndarray,
                  shoe_us: list[np.ndarray], shoe_angles: tuple[float, ...],
                  shoe_z: float) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Drum and shoe displacement fields in the drum frame: each shoe (nodes and field in its own
    frame) turned to its angle [rad] and lifted to the lining mid-plane ``shoe_z`` [m]."""
    out = {"drum": (drum_nodes, drum_u)}
    for i, (angle, u) in enumerate(zip(shoe_angles, shoe_us)):
        rot = rotation_z(angle)
        out[f"shoe{i + 1}"] = (shoe_nodes @ rot.T + [0.0, 0.0, shoe_z], u @ rot.T)
    return out


def model_for_case(
    case: Case,
    *,
    directory: str | os.PathLike[str] | None = None,
    progress: Callable[[str], None] | None = None,
    on_solve: Callable[[str, int, int], None] | None = None,
) -> ReducedModel:
    """The reduced model of ``case`` from its (cached) component modes.

    Parameters are those of :func:`brakefe.fe.store.get_modes`.
    """
    drum, shoe = (get_modes(case, c, directory=directory, progress=progress, on_solve=on_solve)
                  for c in ("drum", "shoe"))
    return build_reduced_model(case, drum, shoe)


def build_reduced_model(
    case: Case, drum: ComponentModes, shoe: ComponentModes, grid: ContactGrid | None = None
) -> ReducedModel:
    """Couple the drum and the shoes of ``case`` through the lining springs and supports.

    Parameters
    ----------
    case
        Contact grid, lining, placement, supports and the nominal k, k_h.
    drum, shoe
        Component modes (the shoe in its own frame; every shoe uses the same modes, placed
        rigidly at its angle), with their residual-flexibility vectors if any.
    grid
        Contact elements (default: the case's uniform grid). Non-uniform linings (pressure-
        dependent modulus, chamfers, slots with zero modulus) are grids with other ``modulus``
        and ``thickness`` arrays, e.g. ``dataclasses.replace(contact_grid(case), modulus=...)``.
    """
    grid = contact_grid(case) if grid is None else grid
    drum, shoe = drum.augmented(), shoe.augmented()  # residual vectors act as further modes
    gaps, c1, c0 = coupling_operators(case, grid, drum.mesh, shoe.mesh).project(drum.shapes, shoe.shapes)
    drum_radial = np.zeros_like(gaps.radial)
    drum_radial[:, :drum.n_modes] = gaps.radial[:, :drum.n_modes]
    a1, b1 = lining_matrices(gaps, case.placement.rotation)
    n_shoes = len(case.placement.shoe_angles_deg)
    omega2 = np.concatenate([drum.omega2] + [shoe.omega2] * n_shoes)
    labels = [("drum", i + 1) for i in range(drum.n_modes)]
    for s in range(n_shoes):
        labels += [(f"shoe{s + 1}", i + 1) for i in range(shoe.n_modes)]
    return ReducedModel(
        omega2=omega2, a1=a1, b1=b1, c1=c1, c0=c0, labels=tuple(labels),
        k=case.analysis.lining_stiffness_scale, k_h=case.supports.hydraulic_stiffness,
        reconstruction=Reconstruction(
            drum, shoe, tuple(np.radians(case.placement.shoe_angles_deg)),
            case.drum.ring_width / 2 + case.placement.axial_offset,
        ),
        contact=ContactModes(grid, drum_radial, drum_radial - gaps.radial),
    )


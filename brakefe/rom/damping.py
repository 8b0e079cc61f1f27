"""Damping of the reduced model: modal (material) damping and the linearised friction law.

The damped model is q'' + (D + mu D1) q' + K(mu) q = 0, D and D1 affine operators of named terms
like K (:class:`~brakefe.affine.AffineOperator`):

- ``drum_damping``, ``shoe_damping`` (factor zeta_d, zeta_s): viscous damping ratio zeta of each
  elastic mode of the component, the same definition on every basis (:func:`component_damping`):
  on the paper's component modes D = diag(2 zeta omega_i) exactly; on the whole brake's coupled
  modes the component's Ritz modes within the basis (its share of the projected mass and
  stiffness) each get the ratio zeta. Rigid-body modes (omega = 0) are undamped;
- ``velocity_slope`` (factors mu, dphi_dv): the friction law mu(v) = mu phi(v), phi(V) = 1, of
  slope d mu / d v = mu phi'(V) at the sliding speed (dphi_dv = phi'(V) [s/m], from the linear
  or Stribeck law of the case, :meth:`brakefe.params.Damping.slope_per_mu`): friction that falls
  with speed, vanishing with mu;
- ``velocity_slope_absolute`` (factor dmu_dv [s/m]): the same matrix for a law stated by its
  absolute slope d mu / d v, which acts at every mu, mu = 0 included (the earlier model);
- ``slip`` (factor mu): friction damps the motion across the sliding direction.

Derivation (one contact element n, steady normal force N0 = p A_n, sliding speed V, the relative
displacement of drum and lining w = G q with tangential and axial rows g_t, g_z). The friction on
the lining is F = mu(|v|) N v / |v|, v = s V e_theta + w' the drum's velocity relative to the lining
(s = +1 counter-clockwise). To first order |v| = V + s w_t' and v / |v| = s e_theta + (w_z' / V) e_z,
and mu(|v|) = mu (1 + phi'(V) s w_t'), so with N = N0 + k_n g_r q (s^2 = 1)

    F_t = s mu N0  +  s mu k_n g_r q  +  mu phi'(V) N0 g_t q'      (the B term, then damping)
    F_z = mu (N0 / V) g_z q'.

The forces act on the lining and, reversed, on the drum: the generalised force is -G^T F, so

    D_slope = mu phi'(V) sum_n N0_n g_t,n g_t,n^T      (negative definite for a falling law)
    D1      = sum_n (N0_n / V) g_z,n g_z,n^T            (positive semi-definite, times mu),

both independent of the sense of rotation (they are quadratic in g), and both zero at mu = 0: a
brake without friction has no damping from its friction law. With the absolute slope the first
is (d mu / d v) sum_n N0_n g_t,n g_t,n^T at every mu. Tested against a one-element hand
calculation and the one-mode closed form in ``tests/test_damping.py``.

Why not Rayleigh damping (alpha M + beta K per component, fitted at two frequencies) on the
whole brake: its ratio alpha / (2 omega) + beta omega / 2 is exact at the two fit frequencies
only, e.g. 0.52 zeta at the nominal squeal frequency (2.6 kHz) for a fit at 0.3 and 6 kHz, so
the two bases would analyse different damping. The Ritz form is the constant-ratio damping
2 zeta M (M^-1 K)^(1/2) of the component approximated in the basis: it converges to it as the
basis grows, equals the paper's modal damping where the basis holds the component modes, and
is tested for both (``tests/test_damping.py``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp

from brakefe.affine import Term
from brakefe.fom.coupling import Gaps
from brakefe.params import Case

if TYPE_CHECKING:  # a saved model's damping terms load without the FE system's modules
    from brakefe.fom.assembly import Assembly
    from brakefe.fom.system import FullOrderSystem

__all__ = ["rotor_component", "DAMPING_FACTORS", "DampingBasis", "component_damping", "coupled_damping_basis", "damping_terms",
           "friction_damping", "friction_sums", "modal_damping"]

def rotor_component(assembly: "Assembly") -> str:
    """The component whose modes take the damping ratio zeta_d (``damping.drum_modal_ratio``): the
    rotors' (the drum, a disc); every other component's take zeta_s (``damping.shoe_modal_ratio``).

    Raises
    ------
    ValueError
        Unless the brake's rotors are parts of one component.
    """
    names = {p.component for p in assembly.parts if p.name in assembly.rotors}
    if len(names) != 1:
        raise ValueError(f"rotors of components {sorted(names)}: the modal damping takes one rotor component")
    return names.pop()

#: Damping term names and their parameters; ``damping`` is a parameter-free matrix of models
#: read from files (``D``).
DAMPING_FACTORS = {"drum_damping": ("zeta_d",), "shoe_damping": ("zeta_s",),
                   "velocity_slope": ("mu", "dphi_dv"), "velocity_slope_absolute": ("dmu_dv",),
                   "slip": ("mu",), "damping": ()}


def modal_damping(omega2: np.ndarray) -> np.ndarray:
    """diag(2 omega_i) [rad/s] of modes with eigenvalues ``omega2``: the modal damping matrix
    per unit damping ratio (zero for rigid-body modes)."""
    return np.diag(2.0 * np.sqrt(np.maximum(np.asarray(omega2, dtype=float), 0.0)))


def friction_sums(tangential: np.ndarray, axial: np.ndarray, weight: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """sum_n w_n g_t,n g_t,n^T and sum_n w_n g_z,n g_z,n^T (symmetrised) from the tangential and
    axial gap rows (M, N) of the contact elements and a weight w_n per element (M,)."""
    w = np.asarray(weight, dtype=float)[:, None]
    slope = tangential.T @ (w * tangential)
    slip = axial.T @ (w * axial)
    return 0.5 * (slope + slope.T), 0.5 * (slip + slip.T)


def friction_damping(gaps: Gaps, normal_force: np.ndarray, speed: float) -> tuple[np.ndarray, np.ndarray]:
    """sum_n N0_n g_t,n g_t,n^T (the velocity-slope term per unit mu phi'(V) [N]) and
    sum_n (N0_n / V) g_z,n g_z,n^T (the slip term D1 per unit mu [N s / m]) from the contact gaps,
    the steady normal forces ``normal_force`` (M,) [N] and the sliding speed ``speed`` [m/s]."""
    if gaps.axial is None:
        raise ValueError("friction damping needs the axial gaps of the contact elements")
    slope, slip = friction_sums(gaps.tangential, gaps.axial, normal_force)
    return slope, slip / speed


def component_damping(mass: np.ndarray, stiffness: np.ndarray, rel: float = 1e-10) -> np.ndarray:
    """Damping per unit modal ratio of one component in a basis where its share of the mass is
    ``mass`` [-] and of the stiffness ``stiffness`` [1/s^2] (both (N, N), symmetric positive
    semi-definite): M V diag(2 omega) V^T M over its Ritz modes V (K V = M V omega^2,
    V^T M V = I) [1/s]. Directions without mass of the component (share below ``rel`` of the
    largest) carry none of its damping; on coordinates that are its own modes (M a unit block,
    K = diag(omega^2)) it is :func:`modal_damping` on that block."""
    mass, stiffness = 0.5 * (mass + mass.T), 0.5 * (stiffness + stiffness.T)
    m, u = sla.eigh(mass)
    keep = m > rel * max(m.max(), 1e-300)
    t = u[:, keep] / np.sqrt(m[keep])
    w2, y = sla.eigh(t.T @ stiffness @ t)
    mv = mass @ (t @ y)
    d = (mv * (2.0 * np.sqrt(np.maximum(w2, 0.0)))) @ mv.T
    return 0.5 * (d + d.T)


@dataclass(frozen=True, eq=False)
class DampingBasis:
    """What the damping terms of a basis are made of, in its coordinates (each (N, N)).

    Attributes
    ----------
    drum_mass, shoe_mass
        The share of the (identity) mass [-] of the parts of the rotor component (:func:`rotor_component`; the
        drum's) and of the others (the shoes').
    drum_stiffness, shoe_stiffness
        Their share of the structural stiffness [1/s^2] (without the lining springs and supports,
        which are not damped).
    slope
        sum_n A_n g_t,n g_t,n^T [m^2]: the velocity-slope damping per unit contact pressure and
        unit d mu / d v.
    slip
        sum_n A_n g_z,n g_z,n^T [m^2]: the slip damping per unit pressure, mu and 1 / V.
    """

    drum_mass: np.ndarray
    drum_stiffness: np.ndarray
    shoe_mass: np.ndarray
    shoe_stiffness: np.ndarray
    slope: np.ndarray
    slip: np.ndarray

    #: Array names (:meth:`arrays`, :meth:`from_arrays`).
    FIELDS = ("drum_mass", "drum_stiffness", "shoe_mass", "shoe_stiffness", "slope", "slip")

    @classmethod
    def of_component_modes(cls, w2: np.ndarray, drum: np.ndarray, gaps: Gaps, area: np.ndarray) -> "DampingBasis":
        """The paper's basis: each part's component modes, of eigenvalues ``w2`` [1/s^2] ((N,),
        ``drum`` true on the coordinates of the rotor component), with the modal gaps
        ``gaps`` of the contact elements of areas ``area`` [m^2]."""
        slope, slip = friction_sums(gaps.tangential, gaps.axial, area)
        return cls(np.diag(drum * 1.0), np.diag(drum * w2), np.diag(~drum * 1.0), np.diag(~drum * w2),
                   slope, slip)

    def arrays(self, prefix: str) -> dict[str, np.ndarray]:
        """The fields as arrays named ``prefix + "damping_" + field``."""
        return {f"{prefix}damping_{f}": getattr(self, f) for f in self.FIELDS}

    @classmethod
    def from_arrays(cls, arrays, prefix: str) -> "DampingBasis":
        """The inverse of :meth:`arrays` (KeyError if one is missing)."""
        return cls(*(np.asarray(arrays[f"{prefix}damping_{f}"], dtype=float) for f in cls.FIELDS))


def damping_terms(case: Case, basis: DampingBasis) -> tuple[Term, ...]:
    """The damping terms of ``case`` on a basis, empty when the case has none (both modal
    ratios and the lining pressure zero: the paper's undamped model, unchanged). A study of a
    damping parameter starts from a case where it is non-zero, so that its term is in the
    model."""
    d = case.damping
    if d.drum_modal_ratio == 0 and d.shoe_modal_ratio == 0 and d.lining_pressure == 0:
        return ()
    p = d.lining_pressure
    return (Term("drum_damping", component_damping(basis.drum_mass, basis.drum_stiffness),
                 DAMPING_FACTORS["drum_damping"]),
            Term("shoe_damping", component_damping(basis.shoe_mass, basis.shoe_stiffness),
                 DAMPING_FACTORS["shoe_damping"]),
            Term("velocity_slope", p * basis.slope, DAMPING_FACTORS["velocity_slope"]),
            Term("velocity_slope_absolute", p * basis.slope, DAMPING_FACTORS["velocity_slope_absolute"]),
            Term("slip", (p / d.sliding_speed) * basis.slip, DAMPING_FACTORS["slip"]))


def coupled_damping_basis(system: "FullOrderSystem", basis: np.ndarray,
                          structure: np.ndarray | None = None) -> DampingBasis:
    """What the damping terms of the assembled brake ``system`` on ``basis`` (M-orthonormal
    columns, (n_dofs, N)) are made of: the block of the mass and structural stiffness of the
    parts of the rotor component (:func:`rotor_component`) projected on it, the other parts' the rest (the identity,
    and ``structure``: the projected structural stiffness, computed here if not given), and the
    friction-damping sums of the contact elements."""
    own = system.component_dofs(rotor_component(system.assembly))
    x = basis[own]

    def drum(a: sp.spmatrix) -> np.ndarray:
        p = x.T @ (a[own][:, own] @ x)
        return 0.5 * (p + p.T)

    if structure is None:
        structure = basis.T @ (system.structure @ basis)
    structure = 0.5 * (structure + structure.T)
    mass, stiffness = drum(system.mass), drum(system.structure)
    slope, slip = friction_sums(np.asarray(system.tangential @ basis), np.asarray(system.axial @ basis),
                                system.contact_area)
    return DampingBasis(mass, stiffness, np.eye(basis.shape[1]) - mass, structure - stiffness, slope, slip)

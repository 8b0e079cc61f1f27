"""Damping of the reduced model: modal (material) damping and the linearised friction law.

The damped model is q'' + (D + mu D1) q' + K(mu) q = 0, D and D1 affine operators of named terms
like K (:class:`~brakefe.rom.operator.AffineOperator`):

- ``drum_damping``, ``shoe_damping`` (factor zeta_d, zeta_s): viscous damping ratio zeta of each
  elastic component mode, D = diag(2 zeta omega_i) on the paper's component basis (rigid-body
  modes, omega = 0, are undamped; residual vectors count with their Rayleigh quotient);
- ``velocity_slope`` (factor dmu_dv = d mu / d v_rel [s/m]): the friction force falls or rises with
  the sliding speed;
- ``slip`` (factor mu): friction damps the motion across the sliding direction.

Derivation (one contact element n, steady normal force N0 = p A_n, sliding speed V, the relative
displacement of drum and lining w = G q with tangential and axial rows g_t, g_z). The friction on
the lining is F = mu(|v|) N v / |v|, v = s V e_theta + w' the drum's velocity relative to the lining
(s = +1 counter-clockwise). To first order |v| = V + s w_t' and v / |v| = s e_theta + (w_z' / V) e_z,
so with N = N0 + k_n g_r q

    F_t = s mu0 N0  +  s mu0 k_n g_r q  +  N0 (d mu / d v) g_t q'      (the B term, then damping)
    F_z = mu0 (N0 / V) g_z q'.

The forces act on the lining and, reversed, on the drum: the generalised force is -G^T F, so

    D_slope = (d mu / d v) sum_n N0_n g_t,n g_t,n^T      (negative definite for a falling law)
    D1      = sum_n (N0_n / V) g_z,n g_z,n^T              (positive semi-definite, times mu),

both independent of the sense of rotation (they are quadratic in g). Tested against a one-element
hand calculation in ``tests/test_damping.py``.
"""

from __future__ import annotations

import numpy as np

from brakefe.params import Case
from brakefe.rom.contact import ContactGrid
from brakefe.rom.coupling import Gaps
from brakefe.rom.operator import Term

__all__ = ["DAMPING_FACTORS", "damping_terms", "friction_damping", "modal_damping"]

#: Damping term names and their parameters; ``damping`` is a parameter-free matrix of models
#: read from files (``D``).
DAMPING_FACTORS = {"drum_damping": ("zeta_d",), "shoe_damping": ("zeta_s",),
                   "velocity_slope": ("dmu_dv",), "slip": ("mu",), "damping": ()}


def modal_damping(omega2: np.ndarray) -> np.ndarray:
    """diag(2 omega_i) [rad/s] of modes with eigenvalues ``omega2``: the modal damping matrix
    per unit damping ratio (zero for rigid-body modes)."""
    return np.diag(2.0 * np.sqrt(np.maximum(np.asarray(omega2, dtype=float), 0.0)))


def friction_damping(gaps: Gaps, normal_force: np.ndarray, speed: float) -> tuple[np.ndarray, np.ndarray]:
    """sum_n N0_n g_t,n g_t,n^T (the velocity-slope term per unit d mu / d v [N]) and
    sum_n (N0_n / V) g_z,n g_z,n^T (the slip term D1 per unit mu [N s / m]) from the contact gaps,
    the steady normal forces ``normal_force`` (M,) [N] and the sliding speed ``speed`` [m/s]."""
    if gaps.axial is None:
        raise ValueError("friction damping needs the axial gaps of the contact elements")
    n0 = np.asarray(normal_force, dtype=float)[:, None]
    slope = gaps.tangential.T @ (n0 * gaps.tangential)
    slip = gaps.axial.T @ ((n0 / speed) * gaps.axial)
    return 0.5 * (slope + slope.T), 0.5 * (slip + slip.T)


def damping_terms(case: Case, grid: ContactGrid, gaps: Gaps, drum_omega2: np.ndarray,
                  shoe_omega2: np.ndarray, n_shoes: int) -> tuple[Term, ...]:
    """The damping terms of ``case`` on the paper's component basis (drum modes, then each shoe's),
    empty when the case has none (both modal ratios and the lining pressure zero: the paper's
    undamped model, unchanged). A study of a damping parameter starts from a case where it is
    non-zero, so that its term is in the model."""
    d = case.damping
    if d.drum_modal_ratio == 0 and d.shoe_modal_ratio == 0 and d.lining_pressure == 0:
        return ()
    nd, ns = drum_omega2.size, shoe_omega2.size
    n = nd + n_shoes * ns
    drum, shoe = np.zeros((n, n)), np.zeros((n, n))
    drum[:nd, :nd] = modal_damping(drum_omega2)
    for i in range(n_shoes):
        block = slice(nd + i * ns, nd + (i + 1) * ns)
        shoe[block, block] = modal_damping(shoe_omega2)
    slope, slip = friction_damping(gaps, d.lining_pressure * grid.area, d.sliding_speed)
    return (Term("drum_damping", drum, DAMPING_FACTORS["drum_damping"]),
            Term("shoe_damping", shoe, DAMPING_FACTORS["shoe_damping"]),
            Term("velocity_slope", slope, DAMPING_FACTORS["velocity_slope"]),
            Term("slip", slip, DAMPING_FACTORS["slip"]))

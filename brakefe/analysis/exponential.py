"""Exponential time differencing: y' = L y + N(y) with the linear part integrated exactly.

The reduced brake's linearisation L carries every mode of the basis, up to its highest
frequency; an explicit method must resolve that frequency at every step (stability and accuracy),
an implicit one pays a Newton iteration with a dense Jacobian. Exponential time differencing
integrates y' = L y exactly through the matrix exponential and approximates only the remainder
N(y) (contact loss, friction beyond its linearisation), so the step follows the remainder's
time scale, not the basis' highest mode. Here: the fourth-order ETDRK4 of Cox & Matthews,
"Exponential time differencing for stiff systems", J. Comput. Phys. 176 (2002) 430-455, Eqs.
26-29, on a fixed step h:

    a = e^{hL/2} u + (h/2) phi_1(hL/2) N(u)
    b = e^{hL/2} u + (h/2) phi_1(hL/2) N(a)
    c = e^{hL/2} a + (h/2) phi_1(hL/2) (2 N(b) - N(u))
    u+ = e^{hL} u + h [(phi_1 - 3 phi_2 + 4 phi_3) N(u) + 2 (phi_2 - 2 phi_3) (N(a) + N(b))
                       + (4 phi_3 - phi_2) N(c)]          (each phi_k at hL)

phi_k(A) = sum_j A^j / (j + k)!, all of them from one exponential of a block matrix (Sidje,
"Expokit", ACM TOMS 24 (1998), Theorem 1), with scipy's scaling and squaring
(:func:`scipy.linalg.expm`). A linear model (N = 0) is integrated to round-off whatever h;
the error of a nonlinear one is O(h^4) (measured in :mod:`brakefe.analysis.transient`).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla

__all__ = ["phi_functions", "ETDRK4", "etdrk4"]


def phi_functions(a: np.ndarray, order: int = 3) -> list[np.ndarray]:
    """e^A = phi_0(A), phi_1(A), ..., phi_order(A) of a square matrix A, from the exponential of
    the block matrix [[A, I, 0..], [0, 0, I, ..], ..., [0, .., 0]] of size (order + 1) n, whose
    first block row they are (Sidje 1998, Theorem 1)."""
    n = a.shape[0]
    big = np.zeros(((order + 1) * n, (order + 1) * n))
    big[:n, :n] = a
    eye = np.eye(n)
    for k in range(order):
        big[k * n:(k + 1) * n, (k + 1) * n:(k + 2) * n] = eye
    e = sla.expm(big)
    return [e[:n, k * n:(k + 1) * n] for k in range(order + 1)]


@dataclass(frozen=True, eq=False)
class ETDRK4:
    """The ETDRK4 step of Cox & Matthews for y' = L y + N(y) at a fixed step (module docstring).

    Attributes
    ----------
    step
        h [s].
    full, half
        e^{hL} and e^{hL/2}.
    half_phi
        (h/2) phi_1(hL/2).
    weights
        h (phi_1 - 3 phi_2 + 4 phi_3), 2 h (phi_2 - 2 phi_3), h (4 phi_3 - phi_2): the weights of
        N(u), N(a) + N(b) and N(c).
    """

    step: float
    full: np.ndarray
    half: np.ndarray
    half_phi: np.ndarray
    weights: tuple[np.ndarray, np.ndarray, np.ndarray]

    @classmethod
    def of(cls, linear: np.ndarray, step: float) -> ETDRK4:
        """The step ``step`` [s] for the linear part ``linear`` (n, n) [1/s]."""
        if not step > 0:
            raise ValueError(f"step = {step!r}: must be > 0 s")
        e, p1, p2, p3 = phi_functions(step * linear)
        e2, q1 = phi_functions(0.5 * step * linear, order=1)
        h = step
        return cls(float(step), e, e2, 0.5 * h * q1,
                   (h * (p1 - 3.0 * p2 + 4.0 * p3), 2.0 * h * (p2 - 2.0 * p3), h * (4.0 * p3 - p2)))

    def __call__(self, u: np.ndarray, remainder: Callable[[np.ndarray], np.ndarray]) -> np.ndarray:
        """u(t + h) from u(t) (four evaluations of the remainder N)."""
        nu = remainder(u)
        a = self.half @ u + self.half_phi @ nu
        na = remainder(a)
        b = self.half @ u + self.half_phi @ na
        nb = remainder(b)
        c = self.half @ a + self.half_phi @ (2.0 * nb - nu)
        nc = remainder(c)
        w1, w2, w3 = self.weights
        return self.full @ u + w1 @ nu + w2 @ (na + nb) + w3 @ nc


def etdrk4(linear: np.ndarray, remainder: Callable[[np.ndarray], np.ndarray], y0: np.ndarray, step: float,
           samples: int, every: int = 1) -> np.ndarray:
    """Integrate y' = L y + N(y) from ``y0`` by ETDRK4 at the step ``step`` [s]; the states at
    every ``every``-th step, ``samples`` of them after the start.

    Returns
    -------
    numpy.ndarray
        (n, samples + 1): y at 0, every h, 2 every h, ...

    Raises
    ------
    FloatingPointError
        The state is no longer finite (the time and the sample are in the message).
    """
    stepper = ETDRK4.of(linear, step)
    out = np.empty((y0.size, samples + 1))
    out[:, 0] = u = np.asarray(y0, dtype=float)
    for s in range(1, samples + 1):
        for _ in range(every):
            u = stepper(u, remainder)
        if not np.all(np.isfinite(u)):
            raise FloatingPointError(f"the state is no longer finite at t = {s * every * step:.6g} s (sample {s})")
        out[:, s] = u
    return out

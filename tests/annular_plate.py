"""Kirchhoff plate theory of an annular plate (inner radius a, outer b, thickness h): the exact
bending frequencies with k nodal diameters, each edge free or clamped -- the solutions the
classical tables tabulate (Leissa, Vibration of Plates, NASA SP-160, 1969, section 2.2, after
Vogel & Skinner 1965). A test helper: the independent truth of the disc's plate modes.

w = R(r) cos(k theta), R = A J_k(beta r) + B Y_k(beta r) + C I_k(beta r) + D K_k(beta r),
beta^4 = rho h omega^2 / D_plate; a free edge has no radial moment
R'' + nu (R'/r - k^2 R / r^2) = 0 and no Kirchhoff shear
(R'' + R'/r - k^2 R / r^2)' - (1 - nu) k^2 (R'/r - R/r^2) / r = 0; a clamped edge R = R' = 0.
The frequencies are the beta where the 4 x 4 determinant of the edges' conditions vanishes.
"""

from __future__ import annotations

import functools
import math

import numpy as np
from scipy import special
from scipy.optimize import brentq

_BESSEL = ((special.jv, special.jvp), (special.yv, special.yvp), (special.iv, special.ivp), (special.kv, special.kvp))


def _edge(beta: np.ndarray, r: float, k: int, nu: float, edge: str) -> list[np.ndarray]:
    """The edge's two conditions on (J, Y, I, K) at each beta: two arrays (..., 4)."""
    x = np.asarray(beta, dtype=float)[..., None]
    d = [np.stack([f(k, x * r) for f, _ in _BESSEL], axis=-1)[..., 0, :]]
    d += [np.stack([fp(k, x * r, n) for _, fp in _BESSEL], axis=-1)[..., 0, :] * x ** n for n in (1, 2, 3)]
    r0, r1, r2, r3 = d
    if edge == "clamped":
        return [r0, r1]
    moment = r2 + nu * (r1 / r - k * k * r0 / r ** 2)
    shear = (r3 + r2 / r - r1 / r ** 2 - k * k * (r1 / r ** 2 - 2 * r0 / r ** 3)
             - (1 - nu) * k * k * (r1 / r - r0 / r ** 2) / r)
    return [moment, shear]


def _determinant(beta, a: float, b: float, k: int, nu: float, inner: str, outer: str):
    m = np.stack(_edge(beta, a, k, nu, inner) + _edge(beta, b, k, nu, outer), axis=-2)  # (..., 4 conditions, 4)
    return np.linalg.det(m / np.linalg.norm(m, axis=-2, keepdims=True))


@functools.lru_cache(maxsize=None)
def frequencies(a: float, b: float, h: float, youngs_modulus: float, poisson_ratio: float, density: float, k: int,
                inner: str = "free", outer: str = "free", largest: float = 200.0) -> np.ndarray:
    """The bending frequencies [Hz] with k nodal diameters, (beta b)^2 up to ``largest``."""
    stiffness = youngs_modulus * h ** 3 / (12 * (1 - poisson_ratio ** 2))
    grid = np.linspace(0.3, math.sqrt(largest), 4000) / b
    values = _determinant(grid, a, b, k, poisson_ratio, inner, outer)
    found = []
    for x0, x1, d0, d1 in zip(grid[:-1], grid[1:], values[:-1], values[1:]):
        if d0 * d1 < 0:
            root = brentq(lambda x: float(_determinant(x, a, b, k, poisson_ratio, inner, outer)), x0, x1, xtol=1e-14)
            if abs(float(_determinant(root, a, b, k, poisson_ratio, inner, outer))) < 1e-6:  # a root, not a pole
                found.append(root)
    return np.array([x * x * math.sqrt(stiffness / (density * h)) / (2 * math.pi) for x in found])

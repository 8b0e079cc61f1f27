"""A foreign squeal model along one parameter: its eigenvalues in a band tracked, every onset and
end of instability refined, on the full model or on a reduced one whose error is measured.

Tracking: at each value of the parameter the eigenvalues in the band
(:func:`brakefe.analysis.quadratic.quadratic_roots`); consecutive points' eigenvalues are paired by
the assignment of least total distance |lambda_i - lambda_j| (:func:`scipy.optimize.
linear_sum_assignment`), an eigenvalue left unpaired starts a branch of its own. A branch whose
real part changes sign between two points has an onset (to > 0) or an end (to <= 0) there, refined
by Brent's method on Re lambda(p), lambda(p) the model's eigenvalue nearest the branch's
interpolation at p, to :data:`REFINE_TOL` of the sweep's span (a real part within the solver's
neutral tolerance of |lambda| -- QZ's :data:`NEUTRAL_TOL`, the sparse walk's larger one -- is
neutral: round-off does not make an onset).

Reduction (:func:`reduce_foreign`): the classical modal basis or a POD basis of eigenvector
snapshots at a few values of the parameter (:mod:`brakefe.rom.reductors.projection`); its error is
measured at check values of the parameter against full solves: for the in-band eigenvalues
lambda_i of the full model and every eigenvalue lambda^r_j of the reduced one,

    max_i min_j |lambda_i - lambda^r_j| / max_i |lambda_i|,

and the largest principal angle between the span of the full eigenvectors (real and imaginary
parts) and the basis.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg as sla
from scipy.optimize import brentq, linear_sum_assignment

from brakefe.analysis.quadratic import NEUTRAL_TOL, QuadraticRoots, quadratic_roots
from brakefe.fom.foreign import ForeignModel, ForeignModelError
from brakefe.rom.reductors.projection import modal_basis, pod_basis, project

__all__ = ["REFINE_TOL", "ReductionCheck", "ReducedForeign", "eigenvalue_error", "reduce_foreign", "pod_at", "Crossing",
           "QuadraticSweep", "sweep_quadratic", "REDUCTIONS", "NEUTRAL_TOL", "growth"]


def growth(lam: np.ndarray | complex, neutral: float = NEUTRAL_TOL) -> np.ndarray | float:
    """Re lambda - neutral |lambda|: > 0 for a growing root (NaN stays NaN); ``neutral`` the
    solver's (:attr:`brakefe.analysis.quadratic.QuadraticRoots.neutral`: QZ's
    :data:`NEUTRAL_TOL`, the sparse walk's larger one), the continuous form of
    :attr:`~brakefe.analysis.quadratic.QuadraticRoots.unstable` that onsets are refined on."""
    return np.real(lam) - neutral * np.abs(lam)

#: Onsets and ends are refined to this share of the sweep's span.
REFINE_TOL = 1e-9
#: Bases offered.
REDUCTIONS = ("modal", "pod")


def eigenvalue_error(full: np.ndarray, reduced: np.ndarray) -> float:
    """max_i min_j |lambda_i - lambda^r_j| / max_i |lambda_i| (0 with no full eigenvalue; inf
    with no reduced one)."""
    if full.size == 0:
        return 0.0
    if reduced.size == 0:
        return math.inf
    return float(np.abs(full[:, None] - reduced[None, :]).min(axis=1).max() / np.abs(full).max())


@dataclass(frozen=True)
class ReductionCheck:
    """A reduced model against the full one at one set of parameter values.

    Attributes
    ----------
    values
        The parameter values.
    eigenvalue_error
        The relative metric of the module docstring.
    subspace_angle
        Largest principal angle [rad] between the full eigenvectors' span and the basis.
    eigenvalues
        The number of full eigenvalues in the band.
    """

    values: dict
    eigenvalue_error: float
    subspace_angle: float
    eigenvalues: int


@dataclass(frozen=True, eq=False)
class ReducedForeign:
    """A reduced foreign model with its measured error.

    Attributes
    ----------
    kind
        ``"modal"`` or ``"pod"``.
    basis
        V (n, r), orthonormal columns.
    model
        The projected model (r DOFs, the coefficient functions kept).
    checks
        The error at the check values.
    snapshot_values
        POD: the snapshots' values of the swept parameter (:func:`reduce_foreign`), or their
        parameter values (dicts, :func:`pod_at`).
    singular_values
        POD: every singular value of the snapshots, relative to the largest.
    """

    kind: str
    basis: np.ndarray
    model: ForeignModel
    checks: tuple[ReductionCheck, ...]
    snapshot_values: tuple = ()
    singular_values: np.ndarray = field(default_factory=lambda: np.zeros(0))

    @property
    def error(self) -> float:
        """The largest eigenvalue error over the checks."""
        return max((c.eigenvalue_error for c in self.checks), default=math.nan)

    def record(self) -> dict:
        """As JSON."""
        return {"kind": self.kind, "dimension": int(self.basis.shape[1]), "full_dimension": int(self.basis.shape[0]),
                "error": self.error, "snapshot_values": list(self.snapshot_values),
                "checks": [{"values": c.values, "eigenvalue_error": c.eigenvalue_error,
                            "subspace_angle_rad": c.subspace_angle, "eigenvalues": c.eigenvalues}
                           for c in self.checks]}


def check_reduction(model: ForeignModel, basis: np.ndarray, reduced: ForeignModel, values: dict,
                    band_hz: tuple[float, float], full: QuadraticRoots | None = None) -> ReductionCheck:
    """The :class:`ReductionCheck` of ``reduced`` (on ``basis``) at ``values``, against ``full``,
    the full model's eigenvalues in the band there (default: solved here)."""
    full = quadratic_roots(model, values, band_hz) if full is None else full
    lam_r = quadratic_roots(reduced, values).eigenvalues
    # the span of the full eigenvectors' real and imaginary parts: the POD of one snapshot
    angle = float(np.max(sla.subspace_angles(basis, pod_basis([full.vectors])[0]))) if full.eigenvalues.size else 0.0
    return ReductionCheck(dict(values), eigenvalue_error(full.eigenvalues, lam_r), angle, int(full.eigenvalues.size))


def reduce_foreign(model: ForeignModel, kind: str, band_hz: tuple[float, float], parameter: str | None = None,
                   span: tuple[float, float] | None = None, snapshots: int = 5, modes: int = 50,
                   tol: float = 1e-10, checks: list[dict] | None = None) -> ReducedForeign:
    """The reduced model of ``kind`` (``"modal"``: ``modes`` real modes; ``"pod"``: eigenvectors in
    the band at ``snapshots`` values of ``parameter`` evenly over ``span``, compressed to ``tol``)
    and its error at ``checks`` (default: POD, the midpoints between the snapshots; modal, the
    ends and the middle of ``span``, or the nominal values without one).

    Raises
    ------
    ForeignModelError
        An unknown kind or parameter, or a POD without a parameter span or with fewer than two
        snapshots.
    """
    if kind not in REDUCTIONS:
        raise ForeignModelError(f"reduction {kind!r}: one of {REDUCTIONS}")
    if parameter is not None and parameter not in model.parameters:
        raise ForeignModelError(f"{model.path}: no parameter {parameter!r}; the model's are {sorted(model.parameters)}")
    grid = np.linspace(*span, snapshots) if span is not None else None
    if kind == "modal":
        basis = modal_basis(model, modes)
        if checks is None:
            checks = [model.values()] if grid is None else \
                [model.values(**{parameter: float(p)}) for p in (span[0], 0.5 * (span[0] + span[1]), span[1])]
    else:
        if parameter is None or grid is None or snapshots < 2:
            raise ForeignModelError("a POD basis needs the parameter, its span and at least two snapshots")
        if checks is None:
            checks = [model.values(**{parameter: float(p)}) for p in 0.5 * (grid[1:] + grid[:-1])]
        pod = pod_at(model, band_hz, [model.values(**{parameter: float(p)}) for p in grid], tol, checks)
        return dataclasses.replace(pod, snapshot_values=tuple(float(p) for p in grid))
    reduced = project(model, basis)
    return ReducedForeign(kind, basis, reduced, tuple(check_reduction(model, basis, reduced, v, band_hz)
                                                      for v in checks))


def pod_at(model: ForeignModel, band_hz: tuple[float, float], points: list[dict], tol: float = 1e-10,
           checks: list[dict] = ()) -> ReducedForeign:
    """The POD reduction of the eigenvectors in the band at the parameter values ``points``
    (any number of parameters varied), compressed to ``tol``, with its error at ``checks``."""
    vectors = [quadratic_roots(model, p, band_hz).vectors for p in points]
    basis, singular = pod_basis(vectors, tol)
    reduced = project(model, basis)
    found = tuple(check_reduction(model, basis, reduced, v, band_hz) for v in checks)
    return ReducedForeign("pod", basis, reduced, found, tuple(dict(p) for p in points), singular)


@dataclass(frozen=True)
class Crossing:
    """An onset (the real part turns positive) or an end of instability along the parameter.

    Attributes
    ----------
    kind
        ``"onset"`` or ``"end"``.
    value
        The parameter's value, refined.
    frequency_hz
        Im(lambda) / 2 pi there [Hz].
    branch
        The tracked branch.
    """

    kind: str
    value: float
    frequency_hz: float
    branch: int


@dataclass(frozen=True, eq=False)
class QuadraticSweep:
    """The eigenvalues of a model along one parameter.

    Attributes
    ----------
    parameter
        Its name.
    values
        The sweep's values (P,).
    branches
        (P, B) complex: each branch's eigenvalue at each value (NaN where it is not in the band).
    crossings
        Every onset and end, by value.
    band_hz
        The band.
    neutral
        The relative real part below which a root is neutral (the solver's:
        :func:`growth`).
    """

    parameter: str
    values: np.ndarray
    branches: np.ndarray
    crossings: tuple[Crossing, ...]
    band_hz: tuple[float, float]
    neutral: float = NEUTRAL_TOL

    def record(self) -> dict:
        """As JSON (``stability.json``)."""
        unstable = np.nan_to_num(growth(self.branches, self.neutral), nan=-math.inf) > 0
        return {"parameter": self.parameter, "values": self.values.tolist(), "band_hz": list(self.band_hz),
                "crossings": [{"kind": c.kind, self.parameter: c.value, "frequency_hz": c.frequency_hz,
                               "branch": c.branch} for c in self.crossings],
                "unstable_at_each_value": unstable.sum(axis=1).tolist()}


def _track(points: list[np.ndarray]) -> np.ndarray:
    """Branches (P, B) from the eigenvalues at each point, paired by least total distance."""
    branches: list[list[complex]] = []
    last: list[int] = []  # branch of each eigenvalue at the previous point
    nan = complex(math.nan, math.nan)
    for k, lam in enumerate(points):
        now = [-1] * lam.size
        if k and last and lam.size:
            prev = points[k - 1]
            rows, cols = linear_sum_assignment(np.abs(prev[:, None] - lam[None, :]))
            for i, j in zip(rows, cols):
                now[j] = last[i]
        for j in range(lam.size):
            if now[j] < 0:
                branches.append([nan] * len(points))
                now[j] = len(branches) - 1
            branches[now[j]][k] = complex(lam[j])
        last = now
    return np.array(branches, dtype=complex).T.reshape(len(points), len(branches))


def sweep_quadratic(model: ForeignModel, parameter: str, values: np.ndarray, band_hz: tuple[float, float],
                    fixed: dict | None = None) -> QuadraticSweep:
    """Track the eigenvalues of ``model`` in ``band_hz`` along ``parameter`` over ``values`` (the
    other parameters at ``fixed``, default nominal) and refine every onset and end (module
    docstring)."""
    if parameter not in model.parameters:
        raise ForeignModelError(f"{model.path}: no parameter {parameter!r}; the model's are {sorted(model.parameters)}")
    values = np.asarray(values, dtype=float)
    base = model.values(**(fixed or {}))

    solved = [quadratic_roots(model, {**base, parameter: float(p)}, band_hz) for p in values]
    neutral = max(r.neutral for r in solved)  # one solver for one model: QZ's or the sparse walk's

    def roots(p: float) -> np.ndarray:
        return quadratic_roots(model, {**base, parameter: float(p)}, band_hz).eigenvalues

    branches = _track([r.eigenvalues for r in solved])
    xtol = REFINE_TOL * max(float(np.ptp(values)), 1e-300)
    crossings = []
    for b in range(branches.shape[1]):
        lam = branches[:, b]
        for i in range(values.size - 1):
            a, c = lam[i], lam[i + 1]
            ga, gc = growth(a, neutral), growth(c, neutral)
            if not (np.isfinite(a) and np.isfinite(c)) or (ga > 0) == (gc > 0):
                continue
            p0, p1 = values[i], values[i + 1]

            def nearest(p: float) -> complex:
                guess = a + (c - a) * (p - p0) / (p1 - p0)
                found = roots(p)
                return complex(found[np.argmin(np.abs(found - guess))]) if found.size else complex(guess)

            def rate(p: float) -> float:  # the tracked values at the bracket's ends
                return ga if p == p0 else gc if p == p1 else float(growth(nearest(p), neutral))

            p = brentq(rate, p0, p1, xtol=xtol) if ga != 0 and gc != 0 else (p0 if ga == 0 else p1)
            crossings.append(Crossing("onset" if gc > 0 else "end", float(p),
                                      float(nearest(p).imag / (2 * math.pi)), b))
    crossings.sort(key=lambda x: (x.value, x.frequency_hz))
    return QuadraticSweep(parameter, values, branches, tuple(crossings), tuple(band_hz), neutral)

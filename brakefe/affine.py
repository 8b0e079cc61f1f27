"""The reduced stiffness as an affine parametric operator (the idea of pyMOR's LincombOperator):

    K(p) = sum_i theta_i(p) K_i,    theta_i(p) = product of the named parameters of term i

with the mass the identity (mass-normalised bases). Each term is a named matrix and the names of
the parameters it is proportional to, e.g. the lining ``k``, friction ``mu k``, the structure
(no parameter). Sweeping a parameter, splitting a model into symmetry blocks, truncating or
transforming a basis, derivatives with respect to a parameter: all act on every term alike, so a
new physical term (damping, another support) is one more term, not one more code path.

:data:`PARAMETERS` names the parameters a brakefe model can depend on, each with the case field
it comes from; a sweep or a study addresses them by either name (``k`` or
``analysis.lining_stiffness_scale``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Iterable, Mapping, NamedTuple

import numpy as np

from brakefe.params import Case, field_value

__all__ = ["Parameter", "PARAMETERS", "FIELD_PARAMETERS", "TERM_FACTORS", "parameter_name", "case_values", "Term",
           "coefficient", "AffineOperator"]


class Parameter(NamedTuple):
    """A model parameter: its short name, the case field it comes from (None: not a case field),
    its unit and meaning, and older spellings that still work."""

    name: str
    field: str | None
    unit: str
    meaning: str
    aliases: tuple[str, ...] = ()


#: Every parameter a brakefe reduced model can depend on.
PARAMETERS: dict[str, Parameter] = {p.name: p for p in (
    Parameter("mu", None, "-", "friction coefficient"),
    Parameter("k", "analysis.lining_stiffness_scale", "-", "lining stiffness scale (Eq. 12)",
              ("lining_stiffness",)),
    Parameter("k_h", "supports.hydraulic_stiffness", "N/m", "hydraulic cylinder stiffness",
              ("hydraulic_stiffness",)),
    Parameter("k_bz", "supports.backing_plate_stiffness_z", "N/m", "backing-plate pad stiffness, z"),
    Parameter("k_bt", "supports.backing_plate_stiffness_theta", "N/m",
              "backing-plate pad stiffness, theta"),
    Parameter("k_a", "supports.anchor_stiffness", "N/m", "anchor (abutment) stiffness of a shoe end"),
    Parameter("k_adj", "supports.adjuster_stiffness", "N/m", "adjuster link stiffness of a duo-servo brake"),
    Parameter("k_p", "caliper.piston_stiffness", "N/m", "a disc brake's piston on the inboard pad, axial"),
    Parameter("k_f", "caliper.finger_stiffness", "N/m", "a disc brake's caliper fingers on the outboard pad, axial"),
    Parameter("k_ab", "caliper.abutment_stiffness", "N/m", "each pad ear on its abutment, tangential and radial"),
    Parameter("zeta_d", "damping.drum_modal_ratio", "-", "modal damping ratio of the drum"),
    Parameter("zeta_s", "damping.shoe_modal_ratio", "-", "modal damping ratio of the shoes"),
    Parameter("dphi_dv", "damping.friction_slope_per_mu", "s/m",
              "friction-velocity slope per unit friction, phi'(V) = (d mu / d v) / mu"),
    Parameter("dmu_dv", "damping.friction_velocity_slope", "s/m", "absolute friction-velocity slope"),
)}


#: The parameter of each case field that is one (``"analysis.lining_stiffness_scale"`` -> ``"k"``).
FIELD_PARAMETERS: dict[str, str] = {p.field: p.name for p in PARAMETERS.values() if p.field}


def parameter_name(text: str) -> str:
    """The short name of a parameter given by short name, case field or alias.

    Raises
    ------
    KeyError
        With the names allowed.
    """
    for p in PARAMETERS.values():
        if text in (p.name, p.field, *p.aliases):
            return p.name
    allowed = ", ".join(f"{p.name} ({p.field})" if p.field else p.name for p in PARAMETERS.values())
    raise KeyError(f"{text!r}: not a parameter of the reduced model; allowed: {allowed}")


@dataclass(frozen=True, eq=False)
class Term:
    """One term theta(p) K of an affine operator.

    Attributes
    ----------
    name
        What it is (``"structure"``, ``"modal"``, ``"lining"``, ``"friction"``, ...).
    matrix
        K_i, shape (N, N).
    factors
        Names of the parameters whose product is theta_i (empty: theta_i = 1).
    symmetric
        Whether K_i is symmetric (all but friction).
    """

    name: str
    matrix: np.ndarray
    factors: tuple[str, ...] = ()
    symmetric: bool = True

    def coefficient(self, values: Mapping[str, float]) -> float:
        """theta_i at ``values`` (every factor must be given)."""
        return coefficient(self.factors, values)


def coefficient(factors: Iterable[str], values: Mapping[str, float]) -> float:
    """The product of the parameters ``factors`` at ``values``."""
    out = 1.0
    for f in factors:
        out *= float(values[f])
    return out


@dataclass(frozen=True, eq=False)
class AffineOperator:
    """K(p) = sum_i theta_i(p) K_i over named terms (names unique, matrices of one size)."""

    terms: tuple[Term, ...]

    def __post_init__(self) -> None:
        names = [t.name for t in self.terms]
        if len(set(names)) != len(names):
            raise ValueError(f"terms: names must be unique, got {names}")
        sizes = {t.matrix.shape for t in self.terms}
        if len(sizes) != 1 or any(len(s) != 2 or s[0] != s[1] for s in sizes):
            raise ValueError(f"terms: square matrices of one size expected, got {sorted(sizes)}")
        unknown = sorted(set(self.parameters) - set(PARAMETERS))
        if unknown:
            raise ValueError(f"terms: unknown parameter(s) {unknown}; known: {sorted(PARAMETERS)}")

    @property
    def n(self) -> int:
        """Size N of the operator."""
        return int(self.terms[0].matrix.shape[0])

    @property
    def parameters(self) -> tuple[str, ...]:
        """The parameters it depends on, in order of first use."""
        return tuple(dict.fromkeys(f for t in self.terms for f in t.factors))

    def has(self, name: str) -> bool:
        """Whether a term is called ``name``."""
        return any(t.name == name for t in self.terms)

    def term(self, name: str) -> Term:
        """The term called ``name`` (KeyError if none)."""
        for t in self.terms:
            if t.name == name:
                return t
        raise KeyError(f"no term {name!r}; terms: {[t.name for t in self.terms]}")

    def assemble(self, values: Mapping[str, float]) -> np.ndarray:
        """sum_i theta_i(values) K_i (a new array)."""
        out = np.zeros((self.n, self.n))
        for t in self.terms:
            c = t.coefficient(values)
            if c != 0.0:
                out += c * t.matrix
        return out

    def derivative(self, parameter: str, values: Mapping[str, float]) -> np.ndarray:
        """dK/dp at ``values``: each term's theta_i differentiated (a product of parameters)."""
        out = np.zeros((self.n, self.n))
        for t in self.terms:
            if parameter in t.factors:
                rest = list(t.factors)
                rest.remove(parameter)
                out += coefficient(rest, values) * t.matrix
        return out

    def transformed(self, t: np.ndarray) -> "AffineOperator":
        """The operator in the basis ``t`` (N x m): every term t^T K_i t."""
        return AffineOperator(tuple(Term(x.name, t.T @ x.matrix @ t, x.factors, x.symmetric)
                                    for x in self.terms))

    def restricted(self, index: np.ndarray | slice) -> "AffineOperator":
        """The operator on the coordinates ``index`` (a selection or slice)."""
        if isinstance(index, slice):
            return AffineOperator(tuple(Term(x.name, x.matrix[index, index], x.factors, x.symmetric)
                                        for x in self.terms))
        ix = np.ix_(index, index)
        return AffineOperator(tuple(Term(x.name, x.matrix[ix], x.factors, x.symmetric)
                                    for x in self.terms))

    def matrices(self) -> Iterable[np.ndarray]:
        """Every K_i."""
        return (t.matrix for t in self.terms)


#: Term names of a reduced model and the parameters they are proportional to (the paper's Eq. 10
#: split by physics). "modal" (diag omega^2) or "structure" (a full projected stiffness) carry
#: no parameter; "supports" is a parameter-free support matrix of models read from files,
#: "springs" the case's own springs (``supports.springs``, each with its stiffness).
TERM_FACTORS = {
    "modal": (), "structure": (), "supports": (),
    "lining": ("k",), "friction": ("mu", "k"), "hydraulic": ("k_h",),
    "backing_z": ("k_bz",), "backing_theta": ("k_bt",), "anchor": ("k_a",), "adjuster": ("k_adj",),
    "piston": ("k_p",), "finger": ("k_f",), "abutment": ("k_ab",),
    "springs": (),
}


def case_values(case: Case) -> dict[str, float]:
    """The nominal value of every parameter that is a case field
    (:data:`brakefe.affine.PARAMETERS`), read from ``case``; ``dphi_dv`` is the slope of
    the case's friction law per unit mu (the linear law's field, or the Stribeck curve's)."""
    out = {name: float(field_value(case, f)) for f, name in FIELD_PARAMETERS.items()}
    out["dphi_dv"] = case.damping.slope_per_mu()  # the case's friction law, linear or Stribeck
    return out

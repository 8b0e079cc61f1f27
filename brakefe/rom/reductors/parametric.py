"""A parametric basis: the whole brake's coupled modes made valid away from the nominal case.

The coupled modes of the default model (:mod:`brakefe.rom.reductors.whole_brake`) depend on every case
field that reaches the whole brake's stiffness: the lining stiffness k, the support springs, the
Young's moduli of drum and shoe, every elastic constant of the lining. A study that varies such a
field on the nominal modes analyses another model than a separate run at that point would (the
lining-stiffness sweep of the paper's Fig. 9: up to 22 % in mu_cr,min). Here the stiffness is
split into exact affine pieces,

    K(case) = sum_i theta_i(case) K_i + k r_lin A1 + mu k r_lin B1 + sum_s k_s C_s,

(:class:`AffineBrake`: the drum block times E_d / E_d0, the shoes' steel times E_s / E_s0, the
lining region as the sum over the nine entries D_ab of its (orthotropic, cylindrical) Voigt
stiffness of D_ab times its stiffness at a unit entry -- the element stiffness is linear in D
at every quadrature point --, the lining springs k_n = E_r A_n / h times r_lin = E_r / E_r0), and
the nominal coupled modes X are enriched, for every field f a study varies, with their
first-order corrections (K0 - sigma M)^-1 (dK / df) X, and with the exact modes of snapshot
cases; each source's new directions are compressed by POD on its own scale (``POD_TOL``), and
everything is projected once (:func:`parametric_basis`). A model at any case of the study is then
Rayleigh-Ritz on that space: the lowest N Ritz vectors of K(case) at mu = 0, per half-turn class,
and every term projected on them (:meth:`ProjectedBrake.reduction`) -- the same construction as
a separate run's model (its own N lowest coupled modes, :func:`coupled_mode_model`), in a space
that holds them to the accuracy that :mod:`brakefe.study.verified` measures and controls.

:func:`exact_reduction` is that separate run's model without meshing or assembly: the coupled
modes of K(case) solved anew (the ``--exact`` path, and the truth the error is measured
against).
"""

from __future__ import annotations

import dataclasses
import logging
from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp

from brakefe.affine import PARAMETERS, TERM_FACTORS, AffineOperator, Term, case_values, coefficient
from brakefe.fe.eigen import m_orthonormalise
from brakefe.fe.components import COMPONENTS
from brakefe.fe.elasticity import Constitutive, assemble, constitutive_for
from brakefe.fe.modal import stiffness_shift
from brakefe.fe.solver import factorise
from brakefe.fom.contact import ContactGrid, phase_correlation
from brakefe.fom.system import FullOrderSystem
from brakefe.params import Case, field_value, with_overrides
from brakefe.rom.coupled_modes import coupled_mode_model, coupled_modes, shoe_phases
from brakefe.rom.damping import DampingBasis, coupled_damping_basis, damping_terms, friction_sums, rotor_component
from brakefe.rom.model import ReducedModel, lining_terms, support_terms
from brakefe.rom.reduction import ContactModes, Reduction, contact_modes
from brakefe.rom.symmetry import COUPLED_CLASS_LABELS

__all__ = ["SPRING_FIELDS", "MATERIAL_FIELDS", "VARIABLE_FIELDS", "POD_TOL", "ROWS", "REST", "AffineBrake", "affine_brake",
           "ClassSpace", "ProjectedBrake", "class_solvers", "combined_stiffness", "parametric_basis",
           "piece_coefficients", "spring_ratio", "exact_reduction"]

_log = logging.getLogger(__name__)

#: The support term of each support parameter (``"k_h"`` -> ``"hydraulic"``): every term scaled by
#: one stiffness parameter of a case field (:data:`brakefe.affine.TERM_FACTORS`).
_SUPPORT_TERMS = {factors[0]: name for name, factors in TERM_FACTORS.items()
                  if len(factors) == 1 and factors[0] != "k" and PARAMETERS[factors[0]].field}
#: Spring fields (case field -> model parameter): they scale a term of the model (the lining's k
#: and each support's stiffness).
SPRING_FIELDS = {PARAMETERS[name].field: name for name in ("k", *_SUPPORT_TERMS)}
#: Material fields: they change a component's stiffness (the lining's radial modulus also the springs).
MATERIAL_FIELDS = ("drum_material.youngs_modulus", "shoe_material.youngs_modulus",
                   *(f"lining_material.{f}" for f in (
                       "youngs_modulus_r", "youngs_modulus_theta", "youngs_modulus_z", "shear_modulus_rtheta",
                       "shear_modulus_rz", "shear_modulus_thetaz", "poisson_ratio_rtheta", "poisson_ratio_rz",
                       "poisson_ratio_thetaz")))
#: Every case field a parametric basis can vary.
VARIABLE_FIELDS = (*SPRING_FIELDS, *MATERIAL_FIELDS)
#: The precision of a projection's contact rows (M x r: the largest arrays of a study basis,
#: 130 MB of the nominal map's 140 MB in float64). They give the shoe phases and the friction
#: damping's sums, to which 1e-7 is nothing; the stiffness terms stay float64.
ROWS = np.float32
#: Relative POD tolerance of the enrichment directions (singular values below POD_TOL x the
#: largest are dropped).
POD_TOL = 1e-6
#: The Voigt entries an orthotropic (or isotropic) stiffness can have: the normal block and the
#: three shears.
_VOIGT = ((0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2), (3, 3), (4, 4), (5, 5))


def _unit_entry(a: int, b: int) -> np.ndarray:
    e = np.zeros((6, 6))
    e[a, b] = e[b, a] = 1.0
    return e


@dataclass(frozen=True, eq=False)
class AffineBrake:
    """The whole brake's stiffness as exact affine pieces in the case fields a study varies.

    Attributes
    ----------
    system
        The nominal whole brake (its ``structure`` is the sum of the pieces at the nominal case).
    pieces
        Structural pieces on the free DOFs by name [N/m per unit coefficient] (:func:`affine_brake`):
        the drum's block ``drum``; where a shoe material varies ``shoe.steel`` and ``shoe.lining``,
        or the nine ``shoe.lining.ab`` (unit Voigt entry ab of the lining's stiffness); ``rest``.
    nominal
        The nominal case.
    """

    system: FullOrderSystem
    pieces: dict
    nominal: Case

    def coefficients(self, case: Case) -> dict[str, float]:
        """theta_i of every structural piece at ``case`` (:func:`piece_coefficients`)."""
        return piece_coefficients(tuple(self.pieces), self.nominal, case)

    def spring_ratio(self, case: Case) -> float:
        """r_lin at ``case`` (:func:`spring_ratio`)."""
        return spring_ratio(self.nominal, case)

    def structure(self, case: Case) -> sp.csc_matrix:
        """The structural stiffness of ``case`` [N/m]."""
        theta = self.coefficients(case)
        return sp.csc_matrix(sum(theta[n] * k for n, k in self.pieces.items()))

    def system_at(self, case: Case) -> FullOrderSystem:
        """The whole brake at ``case``."""
        r = self.spring_ratio(case)
        return dataclasses.replace(self.system, structure=self.structure(case), a1=r * self.system.a1,
                                   b1=r * self.system.b1, values=case_values(case))

    def derivative(self, field: str) -> sp.csc_matrix:
        """dK / d field at the nominal case and mu = 0 [N/m per unit of the field]."""
        system = self.system
        if field in SPRING_FIELDS:
            name = SPRING_FIELDS[field]
            return sp.csc_matrix(system.a1 if name == "k" else system.supports[_SUPPORT_TERMS[name]])
        nominal = float(field_value(self.nominal, field))
        h = 1e-4 * abs(nominal)
        up, down = (with_overrides(self.nominal, [f"{field}={nominal + s * h!r}"]) for s in (1, -1))
        theta_up, theta_down = self.coefficients(up), self.coefficients(down)
        out = sum(((theta_up[n] - theta_down[n]) / (2 * h)) * k for n, k in self.pieces.items())
        if field == "lining_material.youngs_modulus_r":
            out = out + (self.nominal.analysis.lining_stiffness_scale / nominal) * system.a1
        return sp.csc_matrix(out)


#: The piece of every structural stiffness no varied field reaches (coefficient 1).
REST = "rest"


def _material(case: Case, name: str):
    """The material section of a piece ``component.group[.ab]`` (or of the single group of a
    component piece ``component``), or None for :data:`REST`."""
    if name == REST:
        return None
    component, _, rest = name.partition(".")
    materials = COMPONENTS[component].materials
    group = rest.partition(".")[0] if rest else next(iter(materials))
    return getattr(case, materials[group])


def piece_coefficients(names, nominal: Case, case: Case) -> dict[str, float]:
    """theta_i of the structural pieces ``names`` (:class:`AffineBrake`) at ``case``: E / E0 of
    an isotropic material's piece, the Voigt entry D_ab of an orthotropic one's unit piece
    ``component.group.ab``, 1 for :data:`REST` and for an orthotropic material's whole piece
    (assembled as it is: no field of it varies)."""
    out = {}
    for name in names:
        material = _material(case, name)
        if material is None:
            out[name] = 1.0
        elif name.count(".") == 2:
            a, b = int(name[-2]), int(name[-1])
            out[name] = float(constitutive_for(material).stiffness[a, b])
        elif hasattr(material, "youngs_modulus"):
            out[name] = material.youngs_modulus / _material(nominal, name).youngs_modulus
        else:  # an orthotropic material no field varies: assembled as it is
            out[name] = 1.0
    return out


def spring_ratio(nominal: Case, case: Case) -> float:
    """r_lin = E_r / E_r0: the lining springs' change with the lining's radial modulus."""
    return case.lining_material.youngs_modulus_r / nominal.lining_material.youngs_modulus_r


def affine_brake(case: Case, system: FullOrderSystem, fields) -> AffineBrake:
    """The pieces of ``system`` (the whole brake of ``case``) that the ``fields`` need: the block
    of the rotor component (:func:`~brakefe.rom.damping.rotor_component`) always (the damping splits by component;
    named by the component, its one material's E / E0 its coefficient), each volume group of a
    component whose material a field varies assembled on its own (``component.group``, or the
    nine unit Voigt entries ``component.group.ab`` of an orthotropic material a field varies),
    and the rest (:data:`REST`) where those do not cover the brake."""
    other = [f for f in fields if f not in VARIABLE_FIELDS]
    if other:
        raise ValueError(f"fields {other}: a parametric basis varies only {VARIABLE_FIELDS}")
    parts = system.assembly.parts
    s = system.structure.tocsr()
    varied = {f.partition(".")[0] for f in fields if f in MATERIAL_FIELDS}

    def on_parts(name: str, block) -> sp.csc_matrix:
        """``block(i)`` on the DOFs of every part i of component ``name``, zero elsewhere."""
        return sp.csc_matrix(sp.block_diag([block(i) if p.component == name else
                                            sp.csr_matrix((system.part_free[i].size,) * 2)
                                            for i, p in enumerate(parts)]))

    def on_group(component: str, group: str, material: Constitutive) -> sp.csc_matrix:
        mesh = system.meshes[component]
        region = dataclasses.replace(mesh, regions={group: mesh.regions[group]})
        k = sp.csr_matrix(assemble(region, {group: material})[0])
        return on_parts(component, lambda i: k[system.part_free[i]][:, system.part_free[i]])

    rotor = rotor_component(system.assembly)
    pieces = {rotor: on_parts(rotor, lambda i: s[system.part_dofs(i), system.part_dofs(i)])}
    for component in system.assembly.components:
        materials = COMPONENTS[component].materials
        if component == rotor or not varied & set(materials.values()):
            continue
        for group, section in materials.items():
            material = constitutive_for(getattr(case, section))
            if section in varied and material.cylindrical:
                for a, b in _VOIGT:
                    pieces[f"{component}.{group}.{a}{b}"] = on_group(
                        component, group, Constitutive(material.density, _unit_entry(a, b), True))
            else:
                pieces[f"{component}.{group}"] = on_group(component, group, material)
    covered = {n.partition(".")[0] for n in pieces}
    if covered != set(system.assembly.components):
        pieces[REST] = sp.csc_matrix(s - sum(pieces.values()))
    return AffineBrake(system, pieces, case)


def combined_stiffness(pieces: dict, a1, supports: dict, theta: dict, ratio: float, values: dict,
                       mu: float = 0.0, b1=None):
    """K = sum_i theta_i K_i + r_lin k (A1 + mu B1) + sum_s k_s C_s of pieces given on any basis
    (projected, dense; or the FE DOFs of a class, sparse) at piece coefficients ``theta``,
    spring ratio r_lin and parameter values (``b1`` only where ``mu`` is not 0)."""
    k = sum(theta[n] * p for n, p in pieces.items()) + (ratio * values["k"]) * a1
    if mu:
        k = k + (mu * ratio * values["k"]) * b1
    for name, c in supports.items():
        k = k + coefficient(TERM_FACTORS[name], values) * c  # the case's own springs: a factor of 1
    return k


@dataclass(frozen=True, eq=False)
class ClassSpace:
    """One half-turn class of the whole brake on its FE DOFs, with a study's basis in it: what the
    residuals of a model on that basis need in the full FE space
    (:mod:`brakefe.analysis.onset_error`).

    Attributes
    ----------
    sign
        +1 in-phase, -1 anti-phase, 0 the whole brake (no symmetry).
    t
        The class's orthonormal basis on the free DOFs (sparse, (n_dofs, n_c)), None for the
        whole brake.
    basis
        The study basis in class coordinates, M-orthonormal, (n_c, r_c): the rows of a
        :class:`ProjectedBrake`'s coordinates of this class, in order.
    pieces, a1, b1, supports, mass
        The structural pieces, lining springs at k = 1, friction per unit mu, supports per unit
        stiffness and mass on the class's DOFs (sparse) [N/m, kg].
    solve
        (K0 - sigma M)^-1 on the class (the nominal brake at mu = 0, sigma a small negative shift).
    """

    sign: int
    t: sp.spmatrix | None
    basis: np.ndarray
    pieces: dict
    a1: sp.csr_matrix
    b1: sp.csr_matrix
    supports: dict
    mass: sp.csr_matrix
    solve: object

    def lift(self, coordinates: np.ndarray) -> np.ndarray:
        """Class-coordinate vectors to the free DOFs of the whole brake."""
        return coordinates if self.t is None else self.t @ coordinates

    def apply(self, theta: dict, ratio: float, values: dict, x: np.ndarray, mu: float = 0.0) -> np.ndarray:
        """K(case, mu) x on the class's DOFs [N] (:func:`combined_stiffness` of the pieces applied
        to ``x``: no sum of sparse matrices is formed)."""
        return combined_stiffness({n: p @ x for n, p in self.pieces.items()}, self.a1 @ x,
                                  {n: c @ x for n, c in self.supports.items()}, theta, ratio, values, mu,
                                  self.b1 @ x if mu else None)


@dataclass(frozen=True, eq=False)
class ProjectedBrake:
    """The pieces of an :class:`AffineBrake` (one contact grid) projected on a basis V with
    M-orthonormal columns, each in one half-turn class.

    Attributes
    ----------
    pieces
        V^T K_i V of every structural piece, (r, r).
    a1, b1
        V^T A1 V and V^T B1 V (the lining springs at k = 1 and the nominal modulus).
    supports
        V^T C_s V per unit stiffness by name.
    drum_mass
        The drum's share of the mass, V^T M_drum V.
    rotor_radial, stator_radial, tangential, axial
        Contact rows on V, (M, r).
    grid
        The contact grid.
    classes
        Half-turn class of each column (+1, -1; 0 without symmetry), (r,).
    n_modes
        Ritz vectors a model keeps (the N of a separate run).
    """

    pieces: dict
    a1: np.ndarray
    b1: np.ndarray
    supports: dict
    drum_mass: np.ndarray
    rotor_radial: np.ndarray
    stator_radial: np.ndarray
    tangential: np.ndarray
    axial: np.ndarray
    grid: ContactGrid
    classes: np.ndarray
    n_modes: int

    @property
    def size(self) -> int:
        """r: the dimension of the basis."""
        return int(self.classes.size)

    @property
    def rotor(self) -> str:
        """The rotor component's piece (the one whole component: :func:`affine_brake`)."""
        return next(n for n in self.pieces if "." not in n and n != REST)

    def ritz(self, theta: dict, ratio: float, values: dict) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The lowest ``n_modes`` Ritz pairs at mu = 0: omega^2 (n,), coordinates Q (r, n) and
        their classes, for piece coefficients ``theta``, spring ratio and parameter values."""
        k = combined_stiffness(self.pieces, self.a1, self.supports, theta, ratio, values)
        found = []
        for sign in np.unique(self.classes):
            idx = np.flatnonzero(self.classes == sign)
            block = k[np.ix_(idx, idx)]
            w, y = sla.eigh(0.5 * (block + block.T))
            found.append((w[:self.n_modes], idx, y[:, :self.n_modes], sign))
        omega2 = np.concatenate([f[0] for f in found])
        order = np.argsort(omega2, kind="stable")[:self.n_modes]
        q = np.zeros((self.size, order.size))
        classes = np.empty(order.size, dtype=int)
        start = 0
        for w, idx, y, sign in found:
            cols = np.flatnonzero((order >= start) & (order < start + w.size))
            q[np.ix_(idx, cols)] = y[:, order[cols] - start]
            classes[cols] = sign
            start += w.size
        return omega2[order], q, classes

    def ritz_at(self, nominal: Case, case: Case) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """:meth:`ritz` at ``case`` (a case of the study whose nominal case is ``nominal``)."""
        return self.ritz(piece_coefficients(tuple(self.pieces), nominal, case), spring_ratio(nominal, case),
                         case_values(case))

    def reduction(self, nominal: Case, case: Case, ritz: tuple | None = None
                  ) -> tuple[Reduction, np.ndarray, np.ndarray]:
        """The model of ``case`` (a case of the study whose nominal case is ``nominal``) on its
        lowest ``n_modes`` Ritz vectors (``ritz``: :meth:`ritz_at` there, if at hand), as a
        separate run builds it on its coupled modes (with the case's damping terms): the
        reduction (contact data, no reconstruction), the frequencies [Hz] and the shoe phase of
        each Ritz vector."""
        theta = piece_coefficients(tuple(self.pieces), nominal, case)
        ratio, values = spring_ratio(nominal, case), case_values(case)
        omega2, q, classes = self.ritz(theta, ratio, values) if ritz is None else ritz

        def on(a: np.ndarray) -> np.ndarray:
            p = q.T @ a @ q
            return 0.5 * (p + p.T)

        structure = on(sum(theta[n] * p for n, p in self.pieces.items()))
        terms = (Term("structure", structure), *lining_terms(on(ratio * self.a1), q.T @ (ratio * self.b1) @ q),
                 *support_terms({name: on(c) for name, c in self.supports.items()}))
        drum_mass, drum_stiffness = on(self.drum_mass), on(theta[self.rotor] * self.pieces[self.rotor])
        tangential, axial = self.tangential @ q, self.axial @ q
        slope, slip = friction_sums(tangential, axial, self.grid.area)
        damping = damping_terms(case, DampingBasis(drum_mass, drum_stiffness, np.eye(q.shape[1]) - drum_mass,
                                                   structure - drum_stiffness, slope, slip))
        model = ReducedModel(AffineOperator(terms),
                             tuple((COUPLED_CLASS_LABELS[int(c)], i + 1) for i, c in enumerate(classes)),
                             values, damping=AffineOperator(damping) if damping else None)
        contact = ContactModes(self.grid, self.rotor_radial @ q, self.stator_radial @ q, tangential, axial)
        freqs = np.sqrt(np.maximum(omega2, 0.0)) / (2 * np.pi)
        phases = (np.zeros(q.shape[1], dtype=int) if np.unique(self.grid.interface).size != 2 else
                  phase_correlation(contact.rotor_radial, contact.stator_radial, self.grid,
                                    np.eye(q.shape[1]))[0])
        return Reduction(model, contact), freqs, phases

    def arrays(self, prefix: str) -> dict:
        """Its arrays for the cache, named ``prefix + name`` (the contact rows in :data:`ROWS`)."""
        out = {f"{prefix}piece_{n}": p for n, p in self.pieces.items()}
        out.update({f"{prefix}support_{n}": c for n, c in self.supports.items()})
        for name in ("a1", "b1", "drum_mass", "classes"):
            out[prefix + name] = getattr(self, name)
        for name in ("rotor_radial", "stator_radial", "tangential", "axial"):
            out[prefix + name] = np.asarray(getattr(self, name), dtype=ROWS)
        out[prefix + "n_modes"] = np.array(self.n_modes)
        return out

    def as_cached(self) -> "ProjectedBrake":
        """The projection as the cache gives it back (its contact rows in :data:`ROWS`): what a
        build goes on with, so that a cold and a warm study compute the same numbers."""
        return ProjectedBrake.from_arrays(self.arrays(""), "", self.grid)

    @classmethod
    def from_arrays(cls, d, prefix: str, grid: ContactGrid) -> "ProjectedBrake":
        """The inverse of :meth:`arrays` (KeyError if an array is missing)."""
        pieces = {k[len(prefix) + 6:]: np.asarray(d[k]) for k in d if k.startswith(prefix + "piece_")}
        supports = {k[len(prefix) + 8:]: np.asarray(d[k]) for k in d if k.startswith(prefix + "support_")}
        if not any("." not in n and n != REST for n in pieces):
            raise KeyError("no rotor piece")
        return cls(pieces, *(np.asarray(d[prefix + n]) for n in ("a1", "b1")), supports,
                   *(np.asarray(d[prefix + n]) for n in ("drum_mass", "rotor_radial", "stator_radial", "tangential",
                                                          "axial")),
                   grid, np.asarray(d[prefix + "classes"], dtype=int), int(d[prefix + "n_modes"]))


def _class_parts(system: FullOrderSystem, classes: np.ndarray):
    """(sign, T) per half-turn class of ``system`` (T None: the whole system, sign 0)."""
    if system.split is not None and np.all(classes != 0):
        return [(1, system.split.in_phase), (-1, system.split.anti_phase)]
    return [(0, None)]


def _reduce(a: sp.spmatrix, t) -> sp.csr_matrix:
    return sp.csr_matrix(a if t is None else t.T @ (a @ t))


def _pod(directions: np.ndarray, x: np.ndarray, mc: sp.spmatrix, tol: float) -> np.ndarray:
    """The directions M-orthogonal to ``x`` (M-orthonormal columns), compressed: the principal
    components of their M-Gram matrix above ``tol`` x the largest singular value, M-orthonormal."""
    w = np.array(directions)
    for _ in range(2):
        w -= x @ (x.T @ (mc @ w))
    g = w.T @ (mc @ w)
    s, u = sla.eigh(0.5 * (g + g.T))
    keep = s > (tol ** 2) * max(s.max(initial=0.0), 1e-300)
    z = w @ (u[:, keep] / np.sqrt(s[keep]))
    for _ in range(2):  # round-off of the compression
        z -= x @ (x.T @ (mc @ z))
    q, _, _ = m_orthonormalise(z, mc @ z)
    return q


#: Merging the compressed directions of all sources, those within this of the others' span are
#: dropped (numerical dependence).
DEPENDENT_TOL = 1e-8


def parametric_basis(brake: AffineBrake, modes: np.ndarray, classes: np.ndarray, fields: dict,
                     snapshots: list[tuple[np.ndarray, np.ndarray]],
                     systems: list[tuple[FullOrderSystem, int, sp.spmatrix | None]],
                     tol: float = POD_TOL, solvers: list | None = None, with_spaces: bool = False
                     ) -> tuple[list[ProjectedBrake], dict, list[ClassSpace]]:
    """Enrich the nominal coupled modes for a study and project every system on the result.

    Parameters
    ----------
    brake
        The affine pieces of the nominal brake.
    modes
        The nominal coupled modes (M-orthonormal up to their precision, e.g. the cached float32
        ones: one inverse-iteration step restores float64 accuracy), (n_dofs, N).
    classes
        Their half-turn classes (+1, -1; 0 without symmetry).
    fields
        Case field -> half range of the study (for the record; the corrections of each field are
        compressed on their own scale).
    snapshots
        Exact coupled modes at other cases and their classes, ``(modes (n_dofs, n), classes (n,))``
        each.
    systems
        (system, modes kept, extra stiffness change dK or None) per projection to make: the
        nominal grid's system first; e.g. the doubled contact grid with dK its lining change,
        whose corrections only its projection gets.
    tol
        POD tolerance.

    solvers
        The nominal factorisations per class, (sign, t, solve) as :func:`class_solvers` gives
        them (None: made here).
    with_spaces
        Also the :class:`ClassSpace` of every class of the first system (else none).

    Returns
    -------
    One :class:`ProjectedBrake` per entry of ``systems``, facts (``size`` per system,
    ``directions`` before compression), and with ``with_spaces`` the :class:`ClassSpace` of every
    class of the first system (its basis and operators on the FE DOFs, for residuals).
    """
    system = brake.system
    k0 = system.stiffness(0.0)
    derivatives = {f: brake.derivative(f) for f in fields}
    bases = [[] for _ in systems]
    facts = {"directions": 0}
    spaces = []
    for sign, t, solve in (class_solvers(system, classes) if solvers is None else solvers):
        kc, mc = _reduce(k0, t), _reduce(system.mass, t)
        pick = classes == sign if t is not None else slice(None)
        x = np.asarray(modes[:, pick], dtype=float)
        x = x if t is None else t.T @ x
        # one inverse-iteration step and Rayleigh-Ritz: the nominal modes to float64 accuracy
        v = np.column_stack([x, solve.matmat(mc @ x)])
        v, _, _ = m_orthonormalise(v, mc @ v)
        w, y = sla.eigh(v.T @ (kc @ v))
        x = v @ y[:, :x.shape[1]]
        # every source of directions compressed on its own scale, then merged: only directions
        # that others already hold (to DEPENDENT_TOL) are dropped
        dirs = [_pod(solve.matmat(_reduce(d, t) @ x), x, mc, tol) for d in derivatives.values()]
        for snap, snap_classes in snapshots:
            s = snap[:, snap_classes == sign] if t is not None else snap
            dirs.append(_pod(np.asarray(s if t is None else t.T @ s, dtype=float), x, mc, tol))
        common = np.column_stack(dirs) if dirs else np.zeros((x.shape[0], 0))
        facts["directions"] += common.shape[1]
        for i, (sys_i, _, dk) in enumerate(systems):
            extra = [] if dk is None else [_pod(solve.matmat(_reduce(dk, t) @ x), x, mc, tol)]
            both = np.column_stack([common, *extra])
            v = np.column_stack([x, _pod(both, x, mc, DEPENDENT_TOL)]) if both.shape[1] else x
            bases[i].append((sign, t, v))
        if with_spaces:
            spaces.append(ClassSpace(sign, t, bases[0][-1][2],
                                     {n: _reduce(p, t) for n, p in brake.pieces.items()},
                                     _reduce(system.a1, t), _reduce(system.b1, t),
                                     {n: _reduce(c, t) for n, c in system.supports.items()}, mc, solve))
    out = []
    for (sys_i, n_keep, _), parts in zip(systems, bases):
        out.append(_project(brake, sys_i, parts, n_keep))
    facts["size"] = [p.size for p in out]
    return out, facts, spaces


def class_solvers(system: FullOrderSystem, classes: np.ndarray) -> list[tuple[int, sp.spmatrix | None, object]]:
    """(sign, T, (K0 - sigma M)^-1) per half-turn class of ``system`` at mu = 0 (the whole system,
    sign 0, where ``classes`` are not all +1 / -1): sigma the coupled modes' own small negative
    shift (:func:`brakefe.fe.modal.stiffness_shift`: the brake may keep zero modes)."""
    out = []
    k0 = system.stiffness(0.0)
    for sign, t in _class_parts(system, classes):
        kc, mc = _reduce(k0, t), _reduce(system.mass, t)
        out.append((sign, t, factorise(sp.csc_matrix(kc - stiffness_shift(kc, mc, True) * mc))[0]))
    return out


def _project(brake: AffineBrake, system: FullOrderSystem, parts: list, n_keep: int) -> ProjectedBrake:
    """Project the pieces of ``brake`` with the lining of ``system`` on the class bases ``parts``
    ((sign, T, V in class coordinates) each). Every operator commutes with the half-turn, so
    the projections are block-diagonal by class: each block from the class's vectors lifted
    to the free DOFs (T V), the same vectors the contact rows are taken on."""
    lifted = [v if t is None else t @ v for _, t, v in parts]
    sizes = [v.shape[1] for v in lifted]
    edges = np.cumsum([0] + sizes)
    own = system.component_dofs(rotor_component(system.assembly))  # the damping basis' share, as rom.damping takes it
    drum_mass = system.mass.tocsr()[own][:, own]

    def blocks(apply) -> np.ndarray:
        out = np.zeros((edges[-1],) * 2)
        for v, lo, hi in zip(lifted, edges[:-1], edges[1:]):
            out[lo:hi, lo:hi] = v.T @ apply(v)
        return out

    def sym(a: sp.spmatrix) -> np.ndarray:
        p = blocks(lambda v: a @ v)
        return 0.5 * (p + p.T)

    def on_drum(v: np.ndarray) -> np.ndarray:
        out = np.zeros_like(v)
        out[own] = drum_mass @ v[own]
        return out

    dm = blocks(on_drum)
    rows = {n: np.column_stack([np.asarray(getattr(system, n) @ v) for v in lifted])
            for n in ("rotor_radial", "stator_radial", "tangential", "axial")}
    classes = np.concatenate([np.full(size, sign) for (sign, _, _), size in zip(parts, sizes)])
    return ProjectedBrake(
        pieces={n: sym(k) for n, k in brake.pieces.items()}, a1=sym(system.a1), b1=blocks(lambda v: system.b1 @ v),
        supports={n: sym(c) for n, c in system.supports.items()}, drum_mass=0.5 * (dm + dm.T),
        **rows, grid=system.grid, classes=classes, n_modes=n_keep)


def exact_reduction(brake: AffineBrake, case: Case, n_modes: int
                    ) -> tuple[Reduction, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The model of ``case`` on its own ``n_modes`` coupled modes, solved anew (no meshing or
    assembly): what a separate run builds, for the ``--exact`` path and as the truth of the
    error control. Returns the reduction (contact data, no reconstruction), the frequencies [Hz],
    the shoe phases, and the modes (n_dofs, n) with their classes (snapshots)."""
    at = brake.system_at(case)
    omega2, psi, info = coupled_modes(at, n_modes)
    model = coupled_mode_model(at, psi, info["classes"])  # its values: the case's (system_at)
    damping = damping_terms(case, coupled_damping_basis(at, psi, model.operator.term("structure").matrix))
    if damping:
        model = dataclasses.replace(model, damping=AffineOperator(damping))
    contact = contact_modes(at, psi)
    freqs = np.sqrt(np.maximum(omega2, 0.0)) / (2 * np.pi)
    return Reduction(model, contact), freqs, shoe_phases(at, psi), psi, info["classes"]

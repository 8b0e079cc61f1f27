"""The model stage of ``brakefe run``: the reduced model of ``analysis.basis`` and what the checks
and outputs need (meshes, component sizes, the doubled-grid model, the whole-brake reference).

``analysis.basis = "whole_brake"`` (the default): the whole FE brake on its coupled modes,
cached (:mod:`brakefe.rom.reductors.whole_brake`); ``"paper"``: the paper's component modes
(:mod:`brakefe.rom.model`), checked against the whole brake when ``analysis.full_order_modes``.
"""

from __future__ import annotations

import dataclasses
import os

from dataclasses import dataclass

from brakefe.fe.components import COMPONENTS, case_components
from brakefe.fe.store import get_modes
from brakefe.params import Case
from brakefe.rom.model import ReducedModel
from brakefe.rom.reduction import Reduction
from brakefe.rom.reductors.component_modes import reduce_components
from brakefe.rom.reductors.whole_brake import Reference, doubled_case, reference_model

#: A squeal frequency is trusted up to this fraction of the lowest top component frequency
#: (the paper: the cut-off at least twice the squeal frequency). The trust band is the model
#: stage's (:attr:`ModelStage.band_hz`); :mod:`brakefe.study.trust` applies it.
CUTOFF_RULE = 0.5

__all__ = ["CUTOFF_RULE", "ModelStage", "model_stage"]


@dataclass(frozen=True, eq=False)
class ModelStage:
    """The model ``brakefe run`` analyses, and what its checks and outputs need.

    Attributes
    ----------
    basis
        ``"whole_brake"`` or ``"paper"``.
    reduction
        The reduced model (nominal values) with its contact data and reconstruction.
    doubled
        The reduction with the lining on the doubled contact grid (paper: the same component
        modes; whole brake: a Ritz basis of its own, ``nested_size(N)`` vectors).
    top_hz
        Highest frequency of the basis [Hz]: the whole brake's highest coupled mode, or the lowest
        top component frequency; the trust band ends at CUTOFF_RULE x top_hz.
    meshes
        Component meshes by name.
    components
        Per component: nodes, elements, DOFs, mass [kg] (and frequencies for component modes).
    component_modes
        The component modes (paper basis), else None.
    reference
        The whole-brake model (the model itself, or the reference the paper's basis is checked
        against), else None.
    """

    basis: str
    reduction: Reduction
    doubled: Reduction
    top_hz: float
    meshes: dict
    components: dict
    component_modes: dict | None
    reference: Reference | None

    @property
    def model(self) -> ReducedModel:
        """The reduced model."""
        return self.reduction.model

    @property
    def band_hz(self) -> tuple[float, float]:
        """The trust band [Hz]."""
        return 0.0, CUTOFF_RULE * self.top_hz

    def whole_system(self, case: Case):
        """The whole FE brake of ``case`` (the stage's own) on the stage's meshes
        (:func:`brakefe.fom.system.full_order_system`), assembled once per stage: the run's
        full-order residuals and its lining map's basis share it."""
        from brakefe.fom.system import full_order_system

        if "_whole_system" not in self.__dict__:
            built = None if self.reference is None else self.reference.system
            self.__dict__["_whole_system"] = full_order_system(case, self.meshes) if built is None else built
        return self.__dict__["_whole_system"]

    def whole_solvers(self, case: Case) -> list:
        """(K0 - sigma M)^-1 per half-turn class of :meth:`whole_system` at mu = 0
        (:func:`brakefe.rom.reductors.parametric.class_solvers`, the classes of the whole
        brake's coupled modes): those that solved the coupled modes where the stage built them,
        else factorised once per stage."""
        from brakefe.rom.reductors.parametric import class_solvers
        from brakefe.rom.symmetry import coupled_classes

        if "_whole_solvers" not in self.__dict__:
            made = self.reference.solvers if self.reference.system is self.whole_system(case) else None
            if made is None:  # the model came from the cache: factorise here
                made = class_solvers(self.whole_system(case), coupled_classes(self.reference.model))
            self.__dict__["_whole_solvers"] = made
        return self.__dict__["_whole_solvers"]

    def with_parameters(self, **values: float) -> "ModelStage":
        """The stage with other nominal values of model parameters (:data:`brakefe.affine.
        PARAMETERS`, short names or case fields) in every model it holds: the same bases, so
        equal to a new stage of the changed case only where its bases do not depend on them
        (component modes do not depend on k or a support stiffness; the whole brake's coupled
        modes do, damping aside).

        Raises
        ------
        ModelError
            For a parameter a model does not have (e.g. a damping ratio of an undamped model).
        """
        return self._with_models(lambda m: m.with_parameters(**values))

    def undamped(self) -> "ModelStage":
        """The stage without damping in any of its models: the stage of the same case with every
        damping field zero (damping is a separate operator on the same bases)."""
        return self._with_models(lambda m: dataclasses.replace(m, damping=None))

    def _with_models(self, change) -> "ModelStage":
        """The stage with ``change(model)`` in place of every model it holds."""
        def changed(r: Reduction) -> Reduction:
            return dataclasses.replace(r, model=change(r.model))

        ref = self.reference
        if ref is not None:
            ref = dataclasses.replace(ref, reduction=changed(ref.reduction), doubled=changed(ref.doubled))
        return dataclasses.replace(self, reduction=changed(self.reduction), doubled=changed(self.doubled),
                                   reference=ref)


def _components(meshes: dict, masses: dict, modes: dict | None) -> dict:
    out = {}
    for name, mesh in meshes.items():
        row = {"n_nodes": mesh.n_nodes, "n_elements": mesh.n_elements, "element": mesh.element.name,
               "n_dofs": 3 * mesh.n_nodes,
               "mass_kg": float(masses[name])}
        if modes is not None:
            row["frequencies_hz"] = modes[name].frequencies_hz.tolist()
            if COMPONENTS[name].clamp is None:  # free-free: its rigid-body modes
                row["n_rigid_body_modes"] = modes[name].n_rigid
        out[name] = row
    return out


def model_stage(case: Case, cache: str | os.PathLike[str] | None = None) -> ModelStage:
    """Build (or load from the cache) the model of ``case.analysis.basis``, with the damping
    terms of ``case`` if it has any (:mod:`brakefe.rom.damping`)."""
    a = case.analysis
    if a.basis == "whole_brake":
        ref = reference_model(case, directory=cache)
        rec = ref.reduction.reconstruction
        meshes = dict(rec.meshes)
        return ModelStage("whole_brake", ref.reduction, ref.doubled, float(ref.frequencies_hz[-1]), meshes,
                          _components(meshes, ref.masses, None), None, ref)
    modes = {c: get_modes(case, c, directory=cache) for c in case_components(case)}
    reduction = reduce_components(case, modes)
    doubled = reduce_components(doubled_case(case), modes)
    top = min(m.frequencies_hz[-1] for m in modes.values())
    ref = reference_model(case, directory=cache) if a.full_order_modes else None
    meshes = {c: m.mesh for c, m in modes.items()}
    return ModelStage("paper", reduction, doubled, float(top), meshes,
                      _components(meshes, {c: m.mass for c, m in modes.items()}, modes), modes, ref)

"""The full-order residual of every instability (brakefe.study.full_order) against the direct sparse
solve of the whole FE brake (coarse whole brake, 42k DOFs, 120 coupled modes): small where the
whole brake has the root, large where a reduced model made one up.

Independent truth: the complex eigenvalues of the whole FE brake at each onset by sparse
shift-invert Arnoldi (:func:`brakefe.fom.system.full_order_eigenvalues`).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from conftest import WHOLE_BRAKE

from brakefe.affine import AffineOperator, Term
from brakefe.analysis.stability import stability_analysis
from brakefe.fom.system import full_order_eigenvalues
from brakefe.study.full_order import full_order_residuals
from brakefe.study.stage import model_stage

pytestmark = pytest.mark.slow

MU = np.linspace(0.0, 0.5, 201)


def test_a_root_of_the_whole_brake_has_a_small_residual_an_invented_one_a_large_one(whole_brake_cache):
    st = model_stage(WHOLE_BRAKE, whole_brake_cache)
    true = stability_analysis(st.model, MU).instabilities
    assert len(true) >= 5
    residuals, _ = full_order_residuals(WHOLE_BRAKE, st, [(x.mu_cr, x.frequency_hz) for x in true],
                                        whole_brake_cache)
    system = st.whole_system(WHOLE_BRAKE)
    for x, r in zip(true, residuals):
        # the whole brake has a growing root at the model's frequency just above the onset
        s = full_order_eigenvalues(system, min(1.02 * x.mu_cr + 0.002, 0.5), x.frequency_hz, n=8)
        lam = 1j * np.sqrt(s)
        assert any(l.real > 0 and abs(abs(l.imag) / (2 * np.pi * x.frequency_hz) - 1) < 5e-3 for l in lam), x
        assert r < 0.1, (x.modes, r)  # measured 7.8e-3 - 6.6e-2
    # cached: the same numbers without assembling anything
    again, took = full_order_residuals(WHOLE_BRAKE, st, [(x.mu_cr, x.frequency_hz) for x in true], whole_brake_cache)
    assert again == residuals and took == 0.0
    # a model with twice the friction: the pairs it merges that the whole brake does not have at
    # all (no instability of the true model at their frequency) are made up; their residual in
    # the whole brake is more than twice the largest of the real ones (measured 2.4x)
    m = st.model
    wrong = dataclasses.replace(m, operator=AffineOperator(tuple(
        Term(t.name, 2.0 * t.matrix if t.name == "friction" else t.matrix, t.factors, t.symmetric)
        for t in m.operator.terms)))
    made_up = [x for x in stability_analysis(wrong, MU).instabilities
               if all(abs(x.frequency_hz / y.frequency_hz - 1) > 0.01 for y in true)]
    assert len(made_up) >= 3
    # the residuals of the wrong model's squeal modes (its undamped model is itself)
    wrong_stage = dataclasses.replace(st, reduction=dataclasses.replace(st.reduction, model=wrong))
    wrong_residuals, _ = full_order_residuals(WHOLE_BRAKE, wrong_stage,
                                              [(x.mu_cr, x.frequency_hz) for x in made_up], whole_brake_cache)
    assert min(wrong_residuals) > 2 * max(residuals), (wrong_residuals, residuals)

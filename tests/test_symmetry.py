"""Half-turn symmetry: the two exact blocks of a two-shoe brake and the analysis that uses them."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import scipy.linalg as sla
from conftest import ROM_CASE as CASE
from conftest import rom_model as _model
from conftest import rom_modes as _modes
from conftest import rom_reduction as _reduction

import brakefe.analysis.stability as stability
from brakefe.affine import AffineOperator
from brakefe.params import with_overrides
from brakefe.rom.reductors.component_modes import reduce_components
from brakefe.rom.symmetry import half_turn_blocks

SUPPORTED = ("supports.hydraulic_stiffness=1e6", "supports.backing_plate_stiffness_theta=1e5",
             "supports.backing_plate_stiffness_z=1e5")


def test_blocks_are_orthonormal_and_split_k_exactly():
    model = _model(overrides=SUPPORTED)
    blocks = half_turn_blocks(model)
    assert blocks is not None and [b.name for b in blocks] == ["in_phase", "anti_phase"]
    t = np.hstack([b.basis for b in blocks])
    np.testing.assert_allclose(t.T @ t, np.eye(model.n), atol=1e-15)
    for mu, k, k_h in ((0.0, 1.0, 1e6), (0.3, 0.8, 3e6)):
        whole = model.stiffness(mu, k, k_h)
        split = t.T @ whole @ t
        n0 = blocks[0].model.n
        scale = np.abs(whole).max()
        assert np.abs(split[:n0, n0:]).max() < 1e-12 * scale
        assert np.abs(split[n0:, :n0]).max() < 1e-12 * scale
        for i, b in enumerate(blocks):
            rows = slice(0, n0) if i == 0 else slice(n0, None)
            np.testing.assert_allclose(b.model.stiffness(mu, k, k_h), split[rows, rows],
                                       atol=1e-12 * scale)
        s_whole = np.sort_complex(sla.eigvals(whole))
        s_split = np.sort_complex(np.concatenate([sla.eigvals(b.model.stiffness(mu, k, k_h))
                                                  for b in blocks]))
        np.testing.assert_allclose(s_split, s_whole, atol=1e-9 * np.abs(s_whole).max())


def test_the_split_reads_the_parts_from_the_labels_not_their_names():
    """Parts renamed and their coordinates reordered: the same two blocks (the twin parts are
    the two that carry the same modes, whatever they are called)."""
    model = _model(overrides=SUPPORTED)
    names = {"drum": "rotor", "shoe1": "stator_a", "shoe2": "stator_b"}
    part = np.array([c for c, _ in model.labels])
    order = np.concatenate([np.flatnonzero(part == "shoe2"), np.flatnonzero(part == "drum"),
                            np.flatnonzero(part == "shoe1")])
    t = np.eye(model.n)[:, order]
    renamed = dataclasses.replace(model, operator=model.operator.transformed(t),
                                  labels=tuple((names[model.labels[i][0]], model.labels[i][1]) for i in order))
    blocks, reference = half_turn_blocks(renamed), half_turn_blocks(model)
    assert blocks is not None
    assert [b.model.n for b in blocks] == [b.model.n for b in reference]
    assert {c for b in blocks for c, _ in b.model.labels} == {"rotor", "stator_a+stator_b_in_phase",
                                                              "stator_a+stator_b_anti_phase"}
    for b, r in zip(blocks, reference):
        s, s_ref = (np.sort_complex(sla.eigvals(x.model.stiffness(0.3, 1.0, 1e6))) for x in (b, r))
        np.testing.assert_allclose(s, s_ref, atol=1e-9 * np.abs(s_ref).max())


def test_block_names_are_the_shoe_phases_of_fig_8():
    model = _model()
    for b in half_turn_blocks(model):
        s, v = stability.static_order(b.model)
        moving = s.real > 1e-6 * s.real.max()
        phase, corr = _reduction().phases(b.basis @ v[:, moving])
        shoes_move = np.abs(corr) > 0
        assert shoes_move.sum() > 10
        expected = 1 if b.name == "in_phase" else -1
        np.testing.assert_allclose(corr[shoes_move], expected, atol=1e-6)


def test_split_analysis_equals_the_whole_matrix_analysis(monkeypatch):
    model = _model(overrides=SUPPORTED)
    mu = np.linspace(0, 0.5, 101)
    split = stability.stability_analysis(model, mu)
    monkeypatch.setattr(stability, "half_turn_blocks", lambda m: None)
    whole = stability.stability_analysis(model, mu)
    assert len(split.instabilities) >= 2
    assert [x.modes for x in split.instabilities] == [x.modes for x in whole.instabilities]
    for a, b in zip(split.instabilities, whole.instabilities):
        assert a.mu_cr == pytest.approx(b.mu_cr, rel=1e-9)
        assert a.frequency_hz == pytest.approx(b.frequency_hz, rel=1e-9)
    np.testing.assert_allclose(split.static_frequencies_hz, whole.static_frequencies_hz, rtol=1e-9,
                               atol=1e-6)
    np.testing.assert_allclose(split.eigenvalues, whole.eigenvalues,
                               atol=1e-8 * np.abs(whole.eigenvalues).max())
    parallel = stability.stability_analysis(model, np.linspace(0, 0.5, 250), workers=2)
    serial = stability.stability_analysis(model, np.linspace(0, 0.5, 250), workers=1)
    np.testing.assert_array_equal(parallel.eigenvalues, serial.eigenvalues)


def test_asymmetric_brakes_are_analysed_whole():
    turned = with_overrides(CASE, ["placement.shoe_angles_deg=[0.0, 170.0]"])
    model = reduce_components(turned, {"drum": _modes("drum", 20), "shoe": _modes("shoe", 20)}).model
    assert half_turn_blocks(model) is None
    symmetric = _model()
    unlabelled = dataclasses.replace(symmetric, labels=tuple(("q", i + 1) for i in range(symmetric.n)))
    assert half_turn_blocks(unlabelled) is None
    b1 = symmetric.b1.copy()
    b1[0, -1] += 1e-6 * np.abs(b1).max()  # one friction term breaks the symmetry
    terms = tuple(dataclasses.replace(t, matrix=b1) if t.name == "friction" else t
                  for t in symmetric.operator.terms)
    broken = dataclasses.replace(symmetric, operator=AffineOperator(terms))
    assert half_turn_blocks(broken) is None

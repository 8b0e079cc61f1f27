"""The trust rule that sets the headline, on hand-built instabilities (no FE model: the fast suite).

Each decision of :func:`brakefe.study.trust.check_rows` and :func:`~brakefe.study.trust.headline`
(contact grid doubled within CONTACT_TOL, the trust band, the gap rule, every other model within
BASIS_MU_TOL, the headline the converged pair of smallest mu_cr) and of the matching rule of
:mod:`brakefe.analysis.matching` (same shoe phase where known, frequency within FREQ_TOL of ours,
then the closest mu_cr) is tried on both sides of its threshold, so that inverting a comparison,
swapping a tolerance or dropping a check fails a test here. Thresholds are crossed by a tenth of
the tolerance, never at round-off.
"""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from brakefe.analysis.matching import FREQ_TOL, Compared, closest, find, pair_phase, record_phase, unmatched
from brakefe.analysis.stability import Instability, StabilityResult
from brakefe.study.trust import (BASIS_MU_TOL, CHECK_STRIDE, CONTACT_TOL, GAP_RULE, check_grid, check_rows,
                                 headline, study_rule)

#: The trust band's top [Hz] of the hand-built model.
BAND = 3000.0
#: Static frequencies [Hz]: modes 1/2 1 % apart (well resolved), 3/4 also, 5/6 and 7/8 likewise.
F0 = np.array([1000.0, 1010.0, 1500.0, 1515.0, 2000.0, 2020.0, 2500.0, 2525.0])
#: Shoe phase of each static mode: 1/2 in phase, 3/4 anti-phase, the rest in phase.
PHASES = np.array([1, 1, -1, -1, 1, 1, 1, 1])


def result(*instabilities: Instability, f0: np.ndarray = F0) -> StabilityResult:
    """A stability result holding only what the checks read: the static frequencies and the
    instabilities."""
    return StabilityResult(mu=np.zeros(1), eigenvalues=np.zeros((1, f0.size), dtype=complex),
                           static_frequencies_hz=np.asarray(f0, dtype=float), zero_modes=(),
                           instabilities=tuple(instabilities))


def same(ins: Instability, mu_factor: float = 1.0, f_factor: float = 1.0, modes=None) -> Instability:
    """``ins`` as another model finds it: its mu_cr and frequency scaled, its mode numbers those
    of that model (another basis numbers its modes otherwise)."""
    return Instability(modes or ins.modes, ins.mu_cr * mu_factor, ins.frequency_hz * f_factor)


OURS = Instability((1, 2), 0.20, 1005.0)


def rows_of(ours, doubled=None, others=None, band=BAND, f0=F0, phases=PHASES):
    """check_rows of ``ours`` (an instability or a list), the doubled grid and the other models
    holding the same instabilities unless given (instabilities, or None: not compared)."""
    ours = list(ours) if isinstance(ours, (list, tuple)) else [ours]
    doubled = ours if doubled is None else doubled
    others = {"nested_basis": ours} if others is None else others
    return check_rows(result(*ours, f0=f0), phases, Compared(result(*doubled, f0=f0), phases), band,
                      {k: None if v is None else Compared(result(*v, f0=f0), phases) for k, v in others.items()})


# -- check_rows: each check -------------------------------------------------------------------

def test_a_pair_that_passes_every_check_is_converged_and_its_row_records_each_check():
    (row,) = rows_of(OURS, doubled=[same(OURS, 1.02)], others={"nested_basis": [same(OURS, 0.97, modes=(4, 5))]})
    assert row["converged"] is True
    assert {**row, "converged": None, "checks": None} == {**OURS.as_dict(), "converged": None, "checks": None}
    c = row["checks"]
    assert c["contact_mesh_doubled_mu_cr"] == pytest.approx(1.02 * OURS.mu_cr, rel=1e-12)
    assert c["contact_mesh_relative_change"] == pytest.approx(0.02, rel=1e-9)
    assert c["in_trust_band"] is True and c["resolved_by_mesh"] is True
    assert c["static_gap_hz"] == pytest.approx(10.0, rel=1e-12)
    assert c["nested_basis"]["modes"] == [4, 5]  # the record found in the other model, by its numbers
    assert c["nested_basis"]["mu_cr"] == pytest.approx(0.97 * OURS.mu_cr, rel=1e-12)


@pytest.mark.parametrize("factor, converged", [
    (1 + 0.9 * CONTACT_TOL, True), (1 - 0.9 * CONTACT_TOL, True),
    (1 + 1.1 * CONTACT_TOL, False), (1 - 1.1 * CONTACT_TOL, False),  # either way: |change|
])
def test_contact_grid_doubled_must_move_mu_cr_by_at_most_contact_tol(factor, converged):
    (row,) = rows_of(OURS, doubled=[same(OURS, factor)])
    assert row["converged"] is converged
    assert row["checks"]["contact_mesh_relative_change"] == pytest.approx(abs(factor - 1), rel=1e-9)


def test_contact_tolerance_is_tighter_than_the_other_models_tolerance():
    """7 % off: within BASIS_MU_TOL in another basis, beyond CONTACT_TOL with the grid doubled (a
    rule that swapped the two would accept the second or refuse the first)."""
    assert CONTACT_TOL < 0.07 < BASIS_MU_TOL
    assert rows_of(OURS, others={"nested_basis": [same(OURS, 1.07)]})[0]["converged"] is True
    assert rows_of(OURS, doubled=[same(OURS, 1.07)])[0]["converged"] is False


@pytest.mark.parametrize("doubled", [
    [],  # the doubled grid has no instability at all
    [same(OURS, f_factor=1 + 1.2 * FREQ_TOL)],  # one at another frequency
    [same(OURS, modes=(3, 4))],  # the same numbers on another class of modes: anti-phase
])
def test_a_pair_the_doubled_grid_does_not_have_is_not_converged(doubled):
    (row,) = rows_of(OURS, doubled=doubled)
    assert row["converged"] is False
    assert row["checks"]["contact_mesh_doubled_mu_cr"] is None
    assert row["checks"]["contact_mesh_relative_change"] is None


def test_an_onset_at_zero_friction_is_converged_only_if_the_doubled_grid_has_it_there_too():
    """A damped mode may grow from mu = 0 on: no relative change can be formed, the twin at 0
    counts as no change, a twin elsewhere fails the check."""
    zero = Instability((1, 2), 0.0, 1005.0)
    (row,) = rows_of(zero)
    assert row["converged"] is True and row["checks"]["contact_mesh_relative_change"] == 0.0
    (row,) = rows_of(zero, doubled=[Instability((1, 2), 0.01, 1005.0)])
    assert row["converged"] is False and row["checks"]["contact_mesh_relative_change"] is None


@pytest.mark.parametrize("band, inside", [(1.1 * 1005.0, True), (1005.0, True), (0.9 * 1005.0, False)])
def test_only_a_pair_in_the_trust_band_can_be_converged(band, inside):
    """The band is [0, CUTOFF_RULE x f_top], closed: a pair at its top is in it."""
    (row,) = rows_of(OURS, band=band)
    assert row["checks"]["in_trust_band"] is inside and row["converged"] is inside


@pytest.mark.parametrize("share, resolved", [(1.1, True), (0.9, False)])
def test_the_two_modes_must_be_gap_rule_of_the_squeal_frequency_apart(share, resolved):
    gap = share * GAP_RULE * OURS.frequency_hz
    f0 = F0.copy()
    f0[1] = f0[0] + gap
    (row,) = rows_of(OURS, f0=f0)
    assert row["checks"]["static_gap_hz"] == pytest.approx(gap, rel=1e-9)
    assert row["checks"]["resolved_by_mesh"] is resolved and row["converged"] is resolved


def test_the_gap_is_that_of_the_pairs_own_modes():
    """Modes 1 and 3 merge (mode 2 between them, 0.01 % from mode 1): their gap is 1 - 3."""
    f0 = np.array([1000.0, 1000.1, 1030.0, 1500.0])
    pair = Instability((1, 3), 0.2, 1015.0)
    (row,) = rows_of(pair, f0=f0, phases=np.ones(4, dtype=int))
    assert row["checks"]["static_gap_hz"] == pytest.approx(30.0, rel=1e-9)
    assert row["converged"] is True


def test_a_single_growing_mode_needs_no_gap():
    """A damped model's single growing mode (modes (i, i)) has no pair for the mesh to resolve."""
    single = Instability((2, 2), 0.2, 1010.0)
    (row,) = rows_of(single)
    assert row["checks"]["static_gap_hz"] == 0.0
    assert row["checks"]["resolved_by_mesh"] is True and row["converged"] is True


@pytest.mark.parametrize("factor, converged", [
    (1 + 0.9 * BASIS_MU_TOL, True), (1 - 0.9 * BASIS_MU_TOL, True),
    (1 + 1.1 * BASIS_MU_TOL, False), (1 - 1.1 * BASIS_MU_TOL, False),
])
def test_every_other_model_must_have_the_pair_within_basis_mu_tol(factor, converged):
    (row,) = rows_of(OURS, others={"nested_basis": [same(OURS, factor)]})
    assert row["converged"] is converged
    assert row["checks"]["nested_basis"]["mu_cr"] == pytest.approx(factor * OURS.mu_cr, rel=1e-12)


def test_every_other_model_counts_and_one_not_compared_passes():
    good, bad = [same(OURS, 1.01)], [same(OURS, 1 + 2 * BASIS_MU_TOL)]
    assert rows_of(OURS, others={"richer_basis": good, "full_order": good})[0]["converged"] is True
    assert rows_of(OURS, others={"richer_basis": good, "full_order": bad})[0]["converged"] is False
    assert rows_of(OURS, others={"richer_basis": bad, "full_order": good})[0]["converged"] is False
    (row,) = rows_of(OURS, others={"richer_basis": good, "full_order": []})  # it lacks the pair
    assert row["converged"] is False and row["checks"]["full_order"] is None
    (row,) = rows_of(OURS, others={"richer_basis": None})  # nothing to compare with
    assert row["converged"] is True and row["checks"]["richer_basis"] is None
    (row,) = rows_of(OURS, others={})  # the checks of the contact grid, band and gap alone
    assert row["converged"] is True and set(row["checks"]) == {
        "contact_mesh_doubled_mu_cr", "contact_mesh_relative_change", "in_trust_band", "static_gap_hz",
        "resolved_by_mesh"}


def test_another_model_must_have_the_pair_in_its_own_shoe_phase():
    """Our 3/4 pair is anti-phase; another model has an in-phase pair (its modes 1/2) at the same
    frequency and mu_cr, and an anti-phase one (3/4) 3 % off: only the latter is ours."""
    ours = Instability((3, 4), 0.25, 1507.0)
    decoy = Instability((1, 2), 0.25, 1507.0)
    (row,) = rows_of(ours, others={"nested_basis": [decoy, same(ours, 1.03, 1.03)]})
    assert row["converged"] is True and row["checks"]["nested_basis"]["modes"] == [3, 4]
    (row,) = rows_of(ours, others={"nested_basis": [decoy]})
    assert row["converged"] is False and row["checks"]["nested_basis"] is None


# -- the headline ---------------------------------------------------------------------------

def test_the_headline_is_the_converged_pair_of_smallest_mu_cr():
    rows = [{"modes": [1, 2], "mu_cr": 0.10, "converged": False},
            {"modes": [5, 6], "mu_cr": 0.30, "converged": True},
            {"modes": [3, 4], "mu_cr": 0.20, "converged": True},
            {"modes": [7, 8], "mu_cr": 0.05, "converged": False}]
    assert headline(rows) is rows[2]
    assert headline([{**r, "converged": False} for r in rows]) is None
    assert headline([]) is None


def test_no_flagged_pair_becomes_the_headline_whichever_check_flags_it():
    """Five pairs, by mu_cr: out of the band, modes too close, moved by the doubled grid, missing
    in the nested basis, and two converged ones; the headline is the lower converged one, and
    the next once that one fails a check."""
    f0 = F0.copy()
    f0[5] = f0[4] + 0.5 * GAP_RULE * 2010.0  # 5/6 too close for the mesh
    out_of_band = Instability((7, 8), 0.05, 1.1 * BAND)
    too_close = Instability((5, 6), 0.08, 2010.0)
    moved = Instability((3, 4), 0.10, 1507.0)
    missing = Instability((1, 2), 0.12, 1250.0)  # no pair of the nested basis near 1250 Hz
    lower, upper = Instability((1, 2), 0.20, 1005.0), Instability((7, 8), 0.30, 2512.0)
    ours = [out_of_band, too_close, moved, missing, lower, upper]
    doubled = [out_of_band, too_close, same(moved, 1 + 3 * CONTACT_TOL), missing, lower, upper]
    nested = [out_of_band, too_close, moved, lower, upper]
    rows = rows_of(ours, doubled=doubled, others={"nested_basis": nested}, f0=f0)
    assert [r["converged"] for r in rows] == [False, False, False, False, True, True]
    assert [r["checks"]["in_trust_band"] for r in rows] == [False] + [True] * 5
    assert [r["checks"]["resolved_by_mesh"] for r in rows] == [True, False, True, True, True, True]
    top = headline(rows)
    assert top["modes"] == [1, 2] and top["mu_cr"] == pytest.approx(0.20, rel=1e-12)
    rows = rows_of(ours, doubled=doubled, others={"nested_basis": [x for x in nested if x is not lower]}, f0=f0)
    assert headline(rows)["mu_cr"] == pytest.approx(0.30, rel=1e-12)


# -- the matching rule ----------------------------------------------------------------------

def test_the_match_is_the_closest_mu_cr_among_the_pairs_near_in_frequency():
    """Among the candidates within FREQ_TOL in frequency, the closest mu_cr wins, not the
    closest frequency; a candidate beyond FREQ_TOL never wins, however close its mu_cr."""
    f, mu = 1000.0, 0.20
    candidates = [(1001.0, 0.30, 1), (1040.0, 0.21, 1), (1000 * (1 + 1.2 * FREQ_TOL), 0.20, 1)]
    assert closest(f, mu, 1, candidates) == 1
    assert closest(f, mu, 1, candidates[2:]) is None
    assert closest(f, mu, 1, []) is None


@pytest.mark.parametrize("share, near", [(0.9, True), (-0.9, True), (1.1, False), (-1.1, False)])
def test_frequencies_match_within_freq_tol_of_ours_either_way(share, near):
    f = 1000.0
    assert (closest(f, 0.2, 1, [(f * (1 + share * FREQ_TOL), 0.2, 1)]) == 0) is near


@pytest.mark.parametrize("ours, theirs, match", [
    (1, 1, True), (-1, -1, True), (1, -1, False), (-1, 1, False),
    (0, 1, True), (0, -1, True), (1, 0, True), (-1, 0, True),  # unknown (mixed) on either side
])
def test_phases_must_agree_where_both_are_known(ours, theirs, match):
    assert (closest(1000.0, 0.2, ours, [(1000.0, 0.2, theirs)]) == 0) is match


def test_found_means_the_match_has_mu_cr_within_tolerance_of_ours():
    """The tolerance is relative to our mu_cr: 0.2 and 0.221 are 10.5 % apart of ours (10 % of
    theirs), 0.2 and 0.181 are 9.5 % of ours (10.5 % of theirs)."""
    other = lambda mu: Compared(result(Instability((1, 2), mu, 1005.0)), PHASES)  # noqa: E731
    assert find(OURS, 1, other(0.221), 0.10)[0] is False
    ok, best = find(OURS, 1, other(0.181), 0.10)
    assert ok is True and best["mu_cr"] == pytest.approx(0.181, rel=1e-12)
    assert find(OURS, 1, Compared(result(), PHASES), 0.10) == (False, None)  # no candidate at all
    assert find(OURS, 1, None, 0.10) == (True, None)  # nothing to compare with


def test_pair_phase_is_the_phase_both_modes_share():
    assert pair_phase(PHASES, (1, 2)) == 1 and pair_phase(PHASES, (3, 4)) == -1
    assert pair_phase(PHASES, (2, 3)) == 0  # in phase and anti-phase: mixed
    assert pair_phase(np.array([0, 0]), (1, 2)) == 0
    assert pair_phase(None, (1, 2)) == 0
    assert pair_phase(["anti-phase", "in-phase", "anti-phase"], (1, 3)) == -1
    assert record_phase({"phases": ["in-phase", "in-phase"]}) == 1
    assert record_phase({"phases": ["in-phase", "anti-phase"]}) == 0


def test_unmatched_lists_the_other_models_pairs_below_f_max_that_are_none_of_ours():
    mine = result(Instability((1, 2), 0.2, 1005.0), Instability((3, 4), 0.3, 1507.0))
    theirs = result(Instability((1, 2), 0.9, 1010.0),  # ours by frequency and phase: mu_cr not compared
                    Instability((3, 4), 0.3, 1005.0),  # at our 1/2's frequency but anti-phase
                    Instability((5, 6), 0.2, 1200.0),  # at no frequency of ours
                    Instability((7, 8), 0.1, 2800.0))  # above f_max: not listed
    only = unmatched(Compared(theirs, PHASES), mine, PHASES, 2500.0)
    assert [x["modes"] for x in only] == [[3, 4], [5, 6]]
    assert only[0]["phases"] == ["anti-phase", "anti-phase"] and only[1]["phases"] == ["in-phase", "in-phase"]
    assert unmatched(None, mine, PHASES, 2500.0) is None


def test_checks_match_pairs_by_frequency_shoe_phase_and_mu_cr():
    def result(*pairs):
        return StabilityResult(np.zeros(1), np.zeros((1, 4)), np.zeros(4), (), tuple(pairs))

    ours = Instability((1, 2), 0.20, 2900.0)
    other = result(Instability((1, 2), 0.21, 2950.0), Instability((3, 4), 0.19, 2920.0))
    # modes 1, 2 of the other model in phase, 3, 4 anti-phase; ours anti-phase
    phases = np.array([1, 1, -1, -1])
    ok, best = find(ours, -1, Compared(other, phases), BASIS_MU_TOL)
    assert ok and best["modes"] == [3, 4]
    ok, best = find(ours, 1, Compared(other, phases), BASIS_MU_TOL)
    assert ok and best["modes"] == [1, 2]
    ok, best = find(Instability((1, 2), 0.30, 2900.0), -1, Compared(other, phases), BASIS_MU_TOL)
    assert not ok and best["modes"] == [3, 4]  # right class and frequency, mu_cr 37 % off
    assert find(ours, -1, None, BASIS_MU_TOL) == (True, None)
    only = unmatched(Compared(other, phases), result(ours), np.array([1, 1, 0, 0]), 5000.0)
    assert [x["modes"] for x in only] == [[3, 4]] and only[0]["phases"] == ["anti-phase"] * 2


# -- the grids and the studies' rule --------------------------------------------------------

@pytest.mark.parametrize("n", [501, 503])
def test_check_models_are_tracked_on_every_stride_th_friction_value_and_the_end(n):
    mu = np.linspace(0.0, 0.5, n)
    grid = check_grid(mu)
    np.testing.assert_array_equal(grid, np.unique(np.concatenate([mu[::CHECK_STRIDE], mu[-1:]])))
    assert grid[0] == mu[0] and grid[-1] == mu[-1] and np.all(np.diff(grid) > 0)
    assert grid.size == -(-(n - 1) // CHECK_STRIDE) + 1


def test_parameter_studies_count_as_the_trust_rule_counts():
    assert study_rule(SimpleNamespace(band_hz=(0.0, BAND))) == {"f_max": BAND, "min_gap": GAP_RULE}

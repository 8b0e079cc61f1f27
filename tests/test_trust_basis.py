"""The basis check of ``analysis.basis = "paper"``: its richer basis is richer, for every kind of
brake (issue #40, item 1: a disc brake's "richer basis" set the drum's and the shoes' mode counts,
which a disc brake does not read, so it was the nominal model checked against itself)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from brakefe.fe.components import case_components, component
from brakefe.fom.brake import brake_assembly
from brakefe.params import Case, load_case, with_overrides
from brakefe.study.stage import model_stage
from brakefe.study.trust import checked_instabilities, richer_case, trust_summary
from brakefe.analysis.stability import stability_analysis

GEOMETRY = Path(__file__).resolve().parents[1] / "geometry"
RICHER = 14

#: Coarse meshes, few modes, the paper's basis without the whole-brake reference.
CASES = {
    "drum": with_overrides(Case(), ["mesh.drum_size=0.04", "mesh.shoe_size=0.02", "modal.drum_modes=10",
                                    "modal.shoe_modes=10", "contact.n_theta=24", "contact.n_z=4"]),
    "disc": with_overrides(load_case(GEOMETRY / "disc_brake.toml"),
                           ["mesh.disc_size=0.03", "mesh.pad_size=0.02", "modal.disc_modes=10",
                            "modal.pad_modes=8", "contact.n_theta=12", "contact.n_r=4"]),
}


@pytest.mark.parametrize("kind", [pytest.param("drum", marks=pytest.mark.slow), "disc"])
def test_the_richer_basis_has_more_modes_of_every_component(kind, tmp_path):
    """The richer-basis check's model, as ``brakefe run`` builds it, has ``basis_check_modes``
    modes of each component: more than the nominal model has (a disc brake's was the nominal one,
    26 = 10 + 2 x 8 coordinates, not 42; the drum's was right: 14 s, in the full suite; the disc 8 s)."""
    case = with_overrides(CASES[kind], ["analysis.basis=paper", "analysis.full_order_modes=0",
                                        f"analysis.basis_check_modes={RICHER}"])
    st = model_stage(case, cache=tmp_path)
    mu = np.linspace(0.0, 0.5, 11)
    checks = checked_instabilities(case, st, stability_analysis(st.model, mu), mu, cache=tmp_path)
    richer = checks.others["richer_basis"].result.static_frequencies_hz.size
    rotor, stator = (component(name) for name in case_components(case))
    parts = len(brake_assembly(case).parts)  # the rotor and two stators
    assert st.model.n == rotor.n_modes(case) + (parts - 1) * stator.n_modes(case)
    assert richer == RICHER * parts > st.model.n
    rich = richer_case(case)
    for c in (rotor, stator):
        assert c.n_modes(rich) == RICHER > c.n_modes(case), c.name
    assert rich.analysis.basis_check_modes == 0  # not checked in turn
    summary = trust_summary(st, case, checks, stability_analysis(st.model, mu))
    assert summary["richer_basis_modes"] == RICHER
    # neither coarse brake is the one the gap rule was measured on (tests/test_gap_rule.py)
    assert summary["gap_rule"]["measured_for_this_brake"] is False and summary["gap_rule"]["differs"]

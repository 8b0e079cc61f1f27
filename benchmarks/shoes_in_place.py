"""Shoes that are not alike: the trusted critical friction with one shoe's lining worn (issue 24,
one file per shoe in place).

Run:  python benchmarks/shoes_in_place.py [--coarse] [--wear 0.001,0.002,0.003]

The nominal case (``--coarse``: the slow tests' coarse whole brake) evaluated as ``brakefe run``
evaluates a case (:func:`brakefe.study.evaluation.evaluate`), first as built (two shoes alike,
solved in the half-turn symmetry's halves), then with both shoes given in place (each written
where its part sits, ``brakefe mesh --part``; two components, solved whole: the same brake, so
the same instabilities), then with the second shoe's lining worn by each ``--wear`` [m] (the
lining thinner by it and the shoe moved out by it to stay on the drum; the first shoe nominal).
Prints each variant's headline and converged instabilities, and writes
``benchmarks/results/shoes_in_place[_coarse].json``.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import tempfile
import time
from pathlib import Path

from brakefe.fe.imported import write_component_mesh
from brakefe.fom.brake import placed_mesh
from brakefe.params import IN_PLACE_SHOES, Case, with_overrides
from brakefe.study.evaluation import evaluate
from brakefe.study.stage import model_stage
from result_file import write_result
from lining_profiles import COARSE, _values
from variants import machine

RESULTS = Path(__file__).parent / "results"
GROUPS = {"steel": "steel", "lining": "lining", "friction_surface": "friction_surface"}


def in_place(base: Case, shoes: tuple[Case, Case], folder: Path) -> Case:
    """``base`` with shoe ``i`` the built shoe of ``shoes[i]`` written where part ``shoe<i+1>``
    sits (Abaqus, mm) and given in place."""
    given = {}
    for i, (section, source) in enumerate(zip(IN_PLACE_SHOES, shoes), start=1):
        path = write_component_mesh(placed_mesh(source, f"shoe{i}"), folder / f"{section}.inp", units="mm")
        given[section] = type(getattr(base, section))(mesh=str(path), units="mm", groups=GROUPS)
    return dataclasses.replace(base, **given)


def _row(name: str, case: Case) -> dict:
    t0 = time.perf_counter()
    result = evaluate(case, model_stage(case))
    top = result.headline or {}
    row = {"variant": name, "mu_cr_min": top.get("mu_cr"), "modes": top.get("modes"),
           "frequency_hz": top.get("frequency_hz"), "phases": top.get("phases"),
           "converged": [{k: r[k] for k in ("modes", "mu_cr", "frequency_hz", "phases")} for r in result.converged],
           "seconds": time.perf_counter() - t0}
    print(json.dumps(row), flush=True)
    return row


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--coarse", action="store_true", help="the coarse whole brake instead of the nominal one")
    parser.add_argument("--wear", type=_values, default=[0.001, 0.002, 0.003], help="wear of the second lining [m]")
    args = parser.parse_args()
    base = with_overrides(Case(), COARSE) if args.coarse else Case()
    machine_text = machine()
    print(machine_text, "coarse" if args.coarse else "nominal", flush=True)
    rows = [_row("built", base)]
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp) / "alike"
        folder.mkdir()
        rows.append(_row("in place, alike", in_place(base, (base, base), folder)))
        for wear in args.wear:
            worn = with_overrides(base, [f"lining.thickness={base.lining.thickness - wear!r}",
                                         f"shoe.table_outer_radius={base.shoe.table_outer_radius + wear!r}"])
            folder = Path(tmp) / f"worn_{wear * 1e3:g}"
            folder.mkdir()
            rows.append(_row(f"shoe 2 worn {wear * 1e3:g} mm", in_place(base, (base, worn), folder)))
    name = "shoes_in_place_coarse.json" if args.coarse else "shoes_in_place.json"
    write_result(RESULTS / name, {"rows": rows})


if __name__ == "__main__":
    main()

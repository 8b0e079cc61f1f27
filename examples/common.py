"""What the examples share: ``--fast`` (coarse meshes, few modes: a smoke test the test suite runs,
not the paper's numbers) and ``--out`` (where the figure goes)."""

import argparse
from pathlib import Path

from brakefe.params import Case, with_overrides

#: The fast variant: every stage runs, in seconds.
FAST = ["mesh.drum_size=0.03", "mesh.shoe_size=0.02", "modal.drum_modes=16", "modal.shoe_modes=16",
        "contact.n_theta=24", "contact.n_z=4"]


def parser(description: str) -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(description=description)
    p.add_argument("--fast", action="store_true",
                   help="coarse meshes and 16 modes per component (a smoke test, not the paper's numbers)")
    p.add_argument("--out", type=Path, default=Path(__file__).with_name("output"),
                   help="folder of the figure (default: examples/output)")
    return p


def case(args: argparse.Namespace) -> Case:
    """The paper's nominal case, or its fast variant."""
    return with_overrides(Case(), FAST) if args.fast else Case()

"""A squeal model of n DOFs written as a foreign model: a chain of unit masses with a circulatory
(friction-like) coupling whose lowest modes flutter as mu grows.

Run:  python examples/foreign_chain/chain.py [--n 120] [--out chain]
then: brakefe cea chain/chain.toml --sweep mu=0:1:21 --reduce pod --snapshots 5 --band 0:160 --out chain_cea

Masses 1 kg, springs to ground at 100-141 Hz (seeded) and between neighbours at 300 Hz, damping
2e-6 K + 0.5 M [1/s], and B = 0.05 k_c (R - R^T), R a seeded random sparse matrix (5 % of its
entries): a skew-symmetric stiffness like that of friction in a brake, entering as mu B.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np
import scipy.io as sio
import scipy.sparse as sp

MODEL = ('[parameters]\nmu = 0.3\n[mass]\nM = "M.mtx"\n[damping]\nC = "C.mtx"\n'
         '[stiffness]\nK = "K.mtx"\nB = { file = "B.mtx", coefficient = "mu" }\n')


def chain_matrices(n: int, seed: int = 0) -> dict[str, sp.csr_matrix]:
    """M, C, K and B of the chain of ``n`` masses (module docstring) [SI]."""
    rng = np.random.default_rng(seed)
    ground = (2 * math.pi * 100) ** 2 * (1 + rng.random(n))
    kc = (2 * math.pi * 300) ** 2
    k = sp.diags(ground + 2 * kc) - kc * sp.eye(n, k=1) - kc * sp.eye(n, k=-1)
    r = sp.random(n, n, density=0.05, random_state=seed)
    return {name: sp.csr_matrix(a) for name, a in
            {"M": sp.eye(n), "C": 2e-6 * k + 0.5 * sp.eye(n), "K": k, "B": 0.05 * kc * (r - r.T)}.items()}


def write_chain(folder: Path, n: int, seed: int = 0) -> Path:
    """The chain's matrices (MatrixMarket) and model file in ``folder``; returns the model file."""
    folder.mkdir(parents=True, exist_ok=True)
    for name, a in chain_matrices(n, seed).items():
        sio.mmwrite(str(folder / f"{name}.mtx"), sp.coo_matrix(a))
    (folder / "chain.toml").write_text(MODEL)
    return folder / "chain.toml"


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=120, help="masses (DOFs)")
    parser.add_argument("--out", type=Path, default=Path("chain"), help="folder to write")
    args = parser.parse_args()
    print(f"wrote {write_chain(args.out, args.n)}")

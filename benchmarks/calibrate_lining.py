"""Calibrate the ASSUMED in-plane lining moduli against the paper's 50th free-shoe mode (8522 Hz).

Run:  python benchmarks/calibrate_lining.py [--moduli 2e9,4e9,...]

Table 2 gives only the lining's radial modulus (2.1e8 Pa). For each in-plane modulus
E_theta = E_z = E (shear G_thetaz = E / (2 (1 + nu_thetaz))), the free shoe's 50 modes are computed
at the default mesh; the 50th frequency is interpolated to 8522 Hz.
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

from brakefe.fe.store import get_modes
from brakefe.params import Case, with_overrides

PAPER_50TH_HZ = 8522.0


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--moduli", default="2e9,4e9,6e9,8e9")
    args = parser.parse_args()
    base = Case()
    nu = base.lining_material.poisson_ratio_thetaz
    rows = []
    print(f"{os.cpu_count()} cores; shoe mesh {base.mesh.shoe_size * 1e3:g} mm")
    print(f"{'E_inplane [Pa]':>15} {'f_7 [Hz]':>9} {'f_50 [Hz]':>10} {'time [s]':>9}")
    iso = with_overrides(base, ["lining_material.model=isotropic"])
    f_iso = get_modes(iso, "shoe").frequencies_hz
    print(f"{'isotropic 2.1e8':>15} {f_iso[6]:9.1f} {f_iso[-1]:10.1f}")
    for e in (float(v) for v in args.moduli.split(",")):
        case = with_overrides(base, [
            f"lining_material.youngs_modulus_theta={e}", f"lining_material.youngs_modulus_z={e}",
            f"lining_material.shear_modulus_thetaz={e / (2 * (1 + nu))}",
        ])
        start = time.perf_counter()
        f = get_modes(case, "shoe").frequencies_hz
        rows.append((e, f[-1]))
        print(f"{e:15.3e} {f[6]:9.1f} {f[-1]:10.1f} {time.perf_counter() - start:9.1f}")
    e, f50 = np.array(rows).T
    if f50.min() <= PAPER_50TH_HZ <= f50.max():
        print(f"50th mode = {PAPER_50TH_HZ:.0f} Hz at E_inplane = {np.interp(PAPER_50TH_HZ, f50, e):.3e} Pa")


if __name__ == "__main__":
    main()

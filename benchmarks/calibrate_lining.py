"""Calibrate the ASSUMED in-plane lining moduli against the paper's 50th free-shoe mode (8522 Hz).

Run:  python benchmarks/calibrate_lining.py [--points E:G,E:G,...]

Table 2 gives only the lining's radial modulus (2.1e8 Pa). For each pair of an in-plane modulus
E_theta = E_z = E (in-plane shear G_thetaz = E / (2 (1 + nu_thetaz))) and a transverse shear modulus
G_rtheta = G_rz = G, the free shoe's 50 modes are computed at the default mesh. The in-plane
modulus saturates (the steel governs: 12 GPa still gave 8406 Hz); the transverse shear, which
couples the lining to the table, moves the 50th mode most.
"""

from __future__ import annotations

import argparse
import os
import time

from brakefe.fe.store import get_modes
from brakefe.params import Case, with_overrides

PAPER_50TH_HZ = 8522.0


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--points", default="4e9:2e8,6e9:2e8,8e9:2e8,1.2e10:2e8,6e9:3e8,6e9:4e8")
    args = parser.parse_args()
    base = Case()
    nu = base.lining_material.poisson_ratio_thetaz
    print(f"{os.cpu_count()} cores; shoe mesh {base.mesh.shoe_size * 1e3:g} mm")
    print(f"{'E_inplane [Pa]':>15} {'G_transverse':>13} {'f_7 [Hz]':>9} {'f_50 [Hz]':>10}")
    iso = with_overrides(base, ["lining_material.model=isotropic"])
    f_iso = get_modes(iso, "shoe").frequencies_hz
    print(f"{'isotropic':>15} {'':>13} {f_iso[6]:9.1f} {f_iso[-1]:10.1f}")
    for point in args.points.split(","):
        e, g = (float(v) for v in point.split(":"))
        case = with_overrides(base, [
            f"lining_material.youngs_modulus_theta={e}", f"lining_material.youngs_modulus_z={e}",
            f"lining_material.shear_modulus_thetaz={e / (2 * (1 + nu))}",
            f"lining_material.shear_modulus_rtheta={g}", f"lining_material.shear_modulus_rz={g}",
        ])
        start = time.perf_counter()
        f = get_modes(case, "shoe").frequencies_hz
        print(f"{e:15.3e} {g:13.3e} {f[6]:9.1f} {f[-1]:10.1f}  ({time.perf_counter() - start:.0f} s)")
    f = get_modes(base, "shoe").frequencies_hz
    print(f"nominal case: f_50 = {f[-1]:.1f} Hz (paper {PAPER_50TH_HZ:.0f} Hz)")


if __name__ == "__main__":
    main()

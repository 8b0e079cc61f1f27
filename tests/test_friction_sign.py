"""The sign of friction against first principles: a drum turning counter-clockwise (seen from +z)
drags the shoe pressed against it counter-clockwise, with a tangential force mu times the normal
force of each contact element (Coulomb), and the drum the other way.

The eigenvalues of a brake that is mirror symmetric (as the nominal one) are the same at mu and
-mu, so they cannot tell a sign error; the static friction loads below can, on any brake: a radial
push of one shoe into the drum, the moment about the axis of the friction forces it causes on the
shoe and on the drum, each against the hand derivation M = +-mu r_d sum_n k_n delta cos(theta_n -
theta_c) (k_n = E_lin A_n / h_lin, theta_n the element's angle, theta_c the push direction).
"""

from __future__ import annotations

import functools

import numpy as np
import pytest

from brakefe.fe.mesh import mesh_component
from brakefe.fom.contact import contact_grid
from brakefe.fom.brake import brake_assembly
from brakefe.fom.system import full_order_system
from brakefe.params import Case, with_overrides

#: Coarse meshes; shoes not half a turn apart, and three bolt holes: no mirror symmetry.
CASE = with_overrides(Case(), ["mesh.drum_size=0.03", "mesh.shoe_size=0.02", "contact.n_theta=24",
                               "contact.n_z=4", "placement.shoe_angles_deg=[10.0, 170.0]",
                               "drum.bolt_hole_count=3"])
MU, DELTA = 0.3, 1e-6


@functools.lru_cache(maxsize=None)
def _system(rotation):
    case = with_overrides(CASE, [f"placement.rotation={rotation}"])
    return case, full_order_system(case, {c: mesh_component(case, c) for c in ("drum", "shoe")})


def _moments(case, system, shoe):
    """Friction moments about z [N m] on the pushed shoe and on the drum, from the FE operator,
    and the hand-derived moment on the shoe."""
    component, node, direction = system.dof_map()
    u = np.zeros(system.n_dofs)
    # shoe frame: the shoe centred on +x; a rigid radial push by DELTA into the drum
    u[(component == shoe + 1) & (direction == 0)] = DELTA
    force = -((system.stiffness(MU) - system.stiffness(0.0)) @ u)  # -mu k B1 u [N]

    def moment(c, nodes):
        f = np.zeros((nodes.shape[0], 3))
        pick = component == c
        f[node[pick], direction[pick]] = force[pick]
        return float(np.sum(nodes[:, 0] * f[:, 1] - nodes[:, 1] * f[:, 0]))

    grid = contact_grid(brake_assembly(case))
    mine = grid.interface == shoe
    k_n = system.k * grid.modulus[mine] * grid.area[mine] / grid.thickness[mine]
    expected = MU * CASE.drum.inner_radius * np.sum(k_n * DELTA * np.cos(grid.local_theta[mine]))
    return moment(shoe + 1, system.meshes["shoe"].nodes), moment(0, system.meshes["drum"].nodes), expected


@pytest.mark.parametrize("rotation, sign", [("ccw", 1.0), ("cw", -1.0)])
@pytest.mark.parametrize("shoe", [0, 1])
def test_friction_drags_the_shoe_with_the_drum(rotation, sign, shoe):
    case, system = _system(rotation)
    on_shoe, on_drum, expected = _moments(case, system, shoe)
    assert expected > 0
    # 1e-6: the FE interpolates displacements on the second-order facets of the meshed surfaces,
    # the hand derivation takes them on the exact cylinder (measured 1.3e-7 and 4.8e-7)
    assert on_shoe == pytest.approx(sign * expected, rel=1e-6)
    assert on_drum == pytest.approx(-on_shoe, rel=1e-6)  # action and reaction


@pytest.mark.slow
def test_this_brake_is_not_mirror_symmetric():
    """On this brake mu and -mu give different spectra, so a sign error would show in the
    instabilities too (the lowest 12 coupled frequencies at mu = +-0.3 differ)."""
    import scipy.sparse.linalg as spla

    _, system = _system("ccw")

    def lowest(mu):
        s = spla.eigs(system.stiffness(mu), k=12, M=system.mass, sigma=(2 * np.pi * 500) ** 2,
                      return_eigenvectors=False)
        return np.sort_complex(s)

    plus, minus = lowest(MU), lowest(-MU)
    assert np.max(np.abs(plus - minus) / np.abs(plus)) > 1e-4

"""Shared fixtures: meshes are built once per session (gmsh is the slow part of these tests)."""

from __future__ import annotations

import functools

import pytest

from brakefe.params import Case, with_overrides

#: The nominal case and two perturbed cases (geometry changed in every group of fields).
CASES = {
    "nominal": Case(),
    "perturbed_a": with_overrides(
        Case(),
        [
            "drum.ring_thickness=0.014", "drum.cap_outer_radius=0.174", "drum.bolt_hole_count=4",
            "drum.bolt_hole_diameter=0.02", "drum.bolt_hole_pitch_radius=0.12",
            "drum.bolt_hole_phase_deg=45", "shoe.arc_deg=110", "lining.arc_deg=100",
        ],
    ),
    "perturbed_b": with_overrides(
        Case(),
        [
            "drum.inner_radius=0.14", "drum.ring_width=0.12", "drum.cap_outer_radius=0.15",
            "drum.cap_inner_radius=0.06", "drum.bolt_hole_pitch_radius=0.1",
            "shoe.table_width=0.09", "shoe.rib_height=0.028", "lining.width=0.08",
            "lining.thickness=0.009", "shoe.table_outer_radius=0.131",
        ],
    ),
}


@functools.lru_cache(maxsize=None)
def component_mesh(case_name: str, component: str):
    from brakefe.fe.mesh import mesh_component

    return mesh_component(CASES[case_name], component)


@functools.lru_cache(maxsize=None)
def skfem_mesh(case_name: str, component: str):
    from brakefe.fe.skfem_adapter import to_skfem

    return to_skfem(component_mesh(case_name, component))


#: The coarse whole brake of the whole-brake and parametric tests (42k DOFs): 40 x 8 contact
#: elements per shoe (the coarse grid 24 x 4 of other tests does not converge under doubling on
#: these meshes: mu_cr of its in-band pairs moves by 35-45 %).
WHOLE_BRAKE = with_overrides(Case(), ["mesh.drum_size=0.03", "mesh.shoe_size=0.02", "contact.n_theta=40",
                                      "contact.n_z=8", "analysis.full_order_modes=120"])


@pytest.fixture(scope="session")
def whole_brake_cache(tmp_path_factory):
    """One cache for the coarse whole brake's reference (built once per session, ~20 s)."""
    return tmp_path_factory.mktemp("whole_brake_cache")


@pytest.fixture(params=list(CASES))
def case_name(request):
    return request.param


#: Coarse meshes for the modal tests: fast, yet with every feature of the nominal geometry.
COARSE = with_overrides(
    CASES["nominal"],
    ["mesh.drum_size=0.02", "mesh.shoe_size=0.012", "modal.drum_modes=20", "modal.shoe_modes=20"],
)


@functools.lru_cache(maxsize=None)
def coarse_mesh(component: str):
    from brakefe.fe.mesh import mesh_component

    return mesh_component(COARSE, component)

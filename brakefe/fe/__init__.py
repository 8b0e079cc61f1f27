"""Finite-element stages: meshing (gmsh) and component modal analysis (scikit-fem).

* :mod:`~brakefe.fe.builders` -- parametric geometry of the drum and the shoe (and of the test
  solids: ring, box), meshed with gmsh into second-order tetrahedra with their physical groups
  (frames and groups: :mod:`brakefe.fe.mesh`);
* :mod:`~brakefe.fe.component_mesh` -- the mesh of one component: :class:`ComponentMesh` (tagged
  solid elements) and :class:`MeshError`;
* :mod:`~brakefe.fe.components` -- one description of each brake component: everything the FE stages
  need to know about it;
* :mod:`~brakefe.fe.eigen` -- lowest eigenpairs of K x = lambda M x by block shift-invert Lanczos;
* :mod:`~brakefe.fe.elasticity` -- 3-D linear elasticity: constitutive matrices, stiffness K and
  consistent mass M;
* :mod:`~brakefe.fe.elements` -- the finite elements (tetra10, hexahedra of 8, 20 and 27 nodes,
  their faces): reference cells, node orders, shape functions, quadrature rules;
* :mod:`~brakefe.fe.hexahedra` -- hexahedral meshes: a structured ring and tetra10 meshes
  subdivided into hexahedra;
* :mod:`~brakefe.fe.gmsh_io` -- gmsh: the session, mesh extraction into
  :class:`~brakefe.fe.mesh.ComponentMesh`, and mesh files (``.msh`` gmsh 4.1 with physical groups,
  ``.vtu``). The only module that talks to gmsh;
* :mod:`~brakefe.fe.load_patterns` -- smooth load patterns on a lining/drum interface, for residual-
  flexibility vectors;
* :mod:`~brakefe.fe.measure` -- measures of meshes and of the analytic solids they approximate:
  volumes, areas, Jacobians;
* :mod:`~brakefe.fe.mesh` -- second-order tetrahedral meshes of the drum and the shoe: the entry
  point;
* :mod:`~brakefe.fe.modal` -- component modal analysis: clamped drum, free-free shoe, mass-
  normalised modes;
* :mod:`~brakefe.fe.modal_convergence` -- mesh-convergence study of component frequencies under
  h-refinement;
* :mod:`~brakefe.fe.nodal_diameters` -- the nodal diameters of a rotor's mode shape (its motion's
  share in each circumferential order);
* :mod:`~brakefe.fe.node_sets` -- named node sets of the components (a mesh's own, box rules, the
  built shapes'): where the supports hold them;
* :mod:`~brakefe.fe.pardiso` -- intel MKL PARDISO for sparse systems (symmetric positive definite,
  or real non-symmetric), called directly through ctypes;
* :mod:`~brakefe.fe.skfem_adapter` -- the scikit-fem view of a
  :class:`~brakefe.fe.mesh.ComponentMesh`: ``skfem.MeshTet2`` with the volume groups as subdomains
  and the surface groups as named boundaries;
* :mod:`~brakefe.fe.solver` -- sparse factorisation for shift-invert: MKL PARDISO where the ``mkl``
  wheel provides it, else SuperLU on a METIS nested-dissection ordering;
* :mod:`~brakefe.fe.store` -- content-addressed cache of component modes;
* :mod:`~brakefe.fe.surface` -- interpolation of FE fields at points on a cylindrical surface group
  of a component mesh.

Every public name of the modules is importable from the package itself (imported on first
use), e.g. ``from brakefe.fe import build_drum_mesh``.
"""

from brakefe.lazy import lazy_exports

#: Public name -> its module.
_EXPORTS = {
    "build_drum_mesh": "builders",
    "build_shoe_mesh": "builders",
    "build_ring_mesh": "builders",
    "build_box_mesh": "builders",
    "ComponentMesh": "component_mesh",
    "MeshError": "component_mesh",
    "Component": "components",
    "COMPONENTS": "components",
    "component": "components",
    "check_mesh_sizes": "components",
    "estimated_elements": "components",
    "MAX_ELEMENTS": "components",
    "ELEMENTS_PER_H3": "components",
    "MAX_SIZE_PER_WALL": "components",
    "LanczosResult": "eigen",
    "EigenError": "eigen",
    "block_lanczos": "eigen",
    "m_orthonormalise": "eigen",
    "Constitutive": "elasticity",
    "isotropic": "elasticity",
    "cylindrical_orthotropic": "elasticity",
    "constitutive_for": "elasticity",
    "assemble": "elasticity",
    "ReferenceElement": "elements",
    "element": "elements",
    "element_for_nodes": "elements",
    "jacobians": "elements",
    "simplex_rule": "elements",
    "vtk_order": "elements",
    "boundary_faces": "elements",
    "SOLIDS": "elements",
    "FACES": "elements",
    "gmsh_session": "gmsh_io",
    "write_mesh": "gmsh_io",
    "read_msh": "gmsh_io",
    "interface_loads": "load_patterns",
    "footprint_patterns": "load_patterns",
    "drum_volumes": "measure",
    "shoe_volumes": "measure",
    "drum_areas": "measure",
    "shoe_areas": "measure",
    "mesh_volumes": "measure",
    "mesh_areas": "measure",
    "min_jacobian": "measure",
    "mesh_component": "mesh",
    "ComponentModes": "modal",
    "ModalError": "modal",
    "solve_modes": "modal",
    "rigid_body_modes": "modal",
    "component_materials": "modal",
    "component_modes": "modal",
    "component_residuals": "modal",
    "residual_vectors": "modal",
    "stiffness_shift": "modal",
    "ConvergenceStudy": "modal_convergence",
    "convergence_study": "modal_convergence",
    "observed_rate": "modal_convergence",
    "shoe_node_sets": "node_sets",
    "NodeSets": "node_sets",
    "harmonic_shares": "nodal_diameters",
    "nodal_diameters": "nodal_diameters",
    "ring_mesh": "hexahedra",
    "subdivide": "hexahedra",
    "BACKING_PAD_HALF_WIDTH": "node_sets",
    "BACKING_PAD_ANGLES": "node_sets",
    "PardisoError": "pardiso",
    "Pardiso": "pardiso",
    "available": "pardiso",
    "to_skfem": "skfem_adapter",
    "factorise": "solver",
    "fill_reducing_order": "solver",
    "FORMAT_VERSION": "store",
    "CacheWarning": "store",
    "cache_dir": "store",
    "cached_code_files": "store",
    "modal_inputs": "store",
    "modal_key": "store",
    "canonical_json": "store",
    "entry_path": "store",
    "load_entry": "store",
    "cached": "store",
    "residual_inputs": "store",
    "save_modes": "store",
    "write_entry": "store",
    "load_modes": "store",
    "save_residuals": "store",
    "load_residuals": "store",
    "get_modes": "store",
    "mesh_arrays": "store",
    "mesh_from_arrays": "store",
    "read_npz": "store",
    "software": "store",
    "CacheEntry": "store",
    "cache_entries": "store",
    "clear_cache": "store",
    "ContactError": "surface",
    "surface_interpolation": "surface",
    "cylindrical_rows": "surface",
}

__all__ = list(_EXPORTS)
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)

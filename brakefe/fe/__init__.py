"""Finite-element stages: meshing (gmsh) and component modal analysis (scikit-fem)."""

"""Mode shapes as ParaView files (meshio VTU), written atomically."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from brakefe.fe.modal import ComponentModes
from brakefe.fe.elements import vtk_order
from brakefe.atomic import atomic_savez, atomic_write_vtu

__all__ = ["mode_field_names", "write_modes_vtu", "write_modes_npz"]


def mode_field_names(modes: ComponentModes) -> list[str]:
    """Point-data names, one per mode: ``mode_01_344.5Hz`` (1-based, frequency in Hz)."""
    width = len(str(modes.n_modes))
    return [f"mode_{i + 1:0{width}d}_{f:.1f}Hz" for i, f in enumerate(modes.frequencies_hz)]


def write_modes_vtu(modes: ComponentModes, path: str | os.PathLike[str]) -> Path:
    """Write the mesh with every mode shape as a point-data vector [m/sqrt(kg)]."""
    import meshio

    mesh = modes.mesh
    point_data = {
        name: modes.displacement(i) for i, name in enumerate(mode_field_names(modes))
    }
    return atomic_write_vtu(path, meshio.Mesh(
        mesh.nodes, [(mesh.element.name, vtk_order(mesh.elements))], point_data=point_data,
        cell_data={"region": [mesh.region_ids()]},
    ))


def write_modes_npz(modes: ComponentModes, path: str | os.PathLike[str]) -> Path:
    """Write ``frequencies_hz`` (n_modes,) and ``shapes`` (n_nodes, 3, n_modes) [m/sqrt(kg)]."""
    return atomic_savez(
        path,
        frequencies_hz=modes.frequencies_hz,
        shapes=modes.shapes.reshape(modes.mesh.n_nodes, 3, modes.n_modes),
        n_rigid=np.array(modes.n_rigid),
        mass_kg=np.array(modes.mass),
    )

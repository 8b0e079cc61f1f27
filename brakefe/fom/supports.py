"""Where the hydraulic cylinders and the backing plate hold the shoes (paper, section 2, Eq. 9).

The paper says only that the cylinders' axial compliance is modelled by springs between the shoe
ends and that springs in z and theta connect the shoes to the ground at their rest points on the
backing plate. ASSUMED here (and in ``geometry/README.md``):

* each hydraulic cylinder is one spring of stiffness ``k_h`` between the facing rib end faces of
  two neighbouring shoes, acting along the chord between the face centres; a face moves as the
  mean displacement of its nodes (a rigid piston on the web end);
* each shoe rests on the backing plate at three pads on the rib's inner edge, at shoe angles
  ``-gamma_s/3, 0, +gamma_s/3``; each pad has a z spring and a theta spring to ground, acting on
  the mean displacement of the rib nodes within 3 degrees of the pad angle.
"""

from __future__ import annotations

import numpy as np

from brakefe.params import Case

__all__ = ["rib_end_face_nodes", "backing_pad_nodes", "BACKING_PAD_HALF_WIDTH"]

#: Half-width [rad] of the rib patch that forms one backing-plate pad.
BACKING_PAD_HALF_WIDTH = np.radians(3.0)


def _polar(nodes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    return np.hypot(nodes[:, 0], nodes[:, 1]), np.arctan2(nodes[:, 1], nodes[:, 0])


def rib_end_face_nodes(case: Case, nodes: np.ndarray, end: int) -> np.ndarray:
    """Nodes (shoe frame) on the rib's end face at shoe angle ``end * gamma_s / 2`` (end = +-1)."""
    s = case.shoe
    r, t = _polar(nodes)
    tip = end * np.radians(s.arc_deg) / 2
    r_top = s.table_outer_radius - s.table_thickness
    on = (
        (np.abs(t - tip) < 1e-7)
        & (r <= r_top + 1e-9)
        & (r >= s.rib_inner_radius - 1e-9)
        & (np.abs(nodes[:, 2]) <= s.rib_width / 2 + 1e-9)
    )
    found = np.flatnonzero(on)
    if found.size < 3:
        raise ValueError(f"shoe mesh: rib end face at {np.degrees(tip):.2f} deg has {found.size} nodes")
    return found


def backing_pad_nodes(case: Case, nodes: np.ndarray) -> list[np.ndarray]:
    """Node sets (shoe frame) of the three backing-plate pads on the rib's inner edge."""
    s = case.shoe
    r, t = _polar(nodes)
    inner = np.abs(r - s.rib_inner_radius) < 1e-7
    pads = []
    for angle in np.radians(s.arc_deg) / 3 * np.array([-1.0, 0.0, 1.0]):
        found = np.flatnonzero(inner & (np.abs(t - angle) <= BACKING_PAD_HALF_WIDTH))
        if found.size < 3:
            raise ValueError(f"shoe mesh: backing pad at {np.degrees(angle):.1f} deg has {found.size} nodes")
        pads.append(found)
    return pads

"""What a person looks at, drawn from what it is given: figures, tables, mode-shape files,
rendered views, the 3-D viewer, the report.

* :mod:`~brakefe.output.matrices` -- the whole brake's matrices as files another FE or eigenvalue
  code can read;
* :mod:`~brakefe.output.plot` -- figures (matplotlib's object API on an Agg canvas, no pyplot),
  written atomically as PNG;
* :mod:`~brakefe.output.render` -- mode shapes on the FE meshes for ParaView (meshio VTU) and the
  boundary surface they are drawn on (the pictures: :mod:`brakefe.output.views`);
* :mod:`~brakefe.output.report` -- ``report.html``: one self-contained page (pictures and animations
  embedded) of a ``brakefe run``;
* :mod:`~brakefe.output.tables` -- tables a person reads: stability JSON and text, written
  atomically;
* :mod:`~brakefe.output.viewer` -- ``squeal/viewer.html``: the squeal modes in 3-D, in any browser,
  offline;
* :mod:`~brakefe.output.views` -- pictures a person can read without ParaView: the brake as
  analysed, and each squeal mode deformed in two views and animated over one period;
* :mod:`~brakefe.output.vtu` -- mode shapes as ParaView files (meshio VTU), written atomically.

Every public name of the modules is importable from the package itself (imported on first
use), e.g. ``from brakefe.output import write_assembly``.
"""

from brakefe.lazy import lazy_exports

#: Public name -> its module.
_EXPORTS = {
    "write_assembly": "matrices",
    "PALETTE": "plot",
    "plot_convergence": "plot",
    "plot_mu_sweep": "plot",
    "plot_stiffness_map": "plot",
    "plot_stability_map": "plot",
    "plot_uq": "plot",
    "merge_fields": "render",
    "write_shape_vtu": "render",
    "boundary_triangles": "render",
    "write_report": "report",
    "stability_dict": "tables",
    "stability_text": "tables",
    "onset_text": "tables",
    "end_text": "tables",
    "write_stability_json": "tables",
    "write_stability_csv": "tables",
    "write_sweep_csv": "tables",
    "write_map_csv": "tables",
    "sweep_record": "tables",
    "map_record": "tables",
    "write_complex_modes_csv": "tables",
    "complex_modes_text": "tables",
    "write_viewer": "viewer",
    "BrakeViews": "views",
    "DRAWN_SHARE": "views",
    "FRAMES": "views",
    "ANIMATION_SCALE": "views",
    "peak_phase": "views",
    "mode_field_names": "vtu",
    "write_modes_vtu": "vtu",
    "write_modes_npz": "vtu",
}

__all__ = list(_EXPORTS)
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)

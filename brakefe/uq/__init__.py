"""Robustness studies: the probability of squeal under scatter of the case's inputs (``brakefe uq``).

* :mod:`brakefe.uq.distributions` -- what may be varied and how (``section.key=DIST``);
* :mod:`brakefe.uq.sampling` -- the sample values, reproducible from the seed alone;
* :mod:`brakefe.uq.sample` -- one sample, evaluated as ``brakefe run`` evaluates its case;
* :mod:`brakefe.uq.engine` -- the samples as Dask tasks, on a local or an existing cluster;
* :mod:`brakefe.uq.statistics` -- probability of instability, quantiles, sensitivities;
* :mod:`brakefe.uq.study` -- the study folder: resume, samples.csv, uq.json, figures, page.

Every public name of the modules is importable from the package itself (imported on first
use), e.g. ``from brakefe.uq import Distribution``.
"""

from brakefe.lazy import lazy_exports

#: Public name -> its module.
_EXPORTS = {
    "Distribution": "distributions",
    "parse_vary": "distributions",
    "KINDS": "distributions",
    "RETRIES": "engine",
    "cluster_client": "engine",
    "run_tasks": "engine",
    "Sample": "sample",
    "evaluate": "sample",
    "memory_estimate": "sample",
    "BYTES_PER_ELEMENT": "sample",
    "probabilities": "sampling",
    "METHODS": "sampling",
    "wilson_interval": "statistics",
    "running_probability": "statistics",
    "summarise": "statistics",
    "QUANTILES": "statistics",
    "Study": "study",
    "StudyStopped": "study",
    "run_study": "study",
    "BAND_WIDTH_HZ": "study",
    "STOP_AFTER": "study",
    "CHECKS_PER_ROUND": "study",
}

__all__ = list(_EXPORTS)
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)

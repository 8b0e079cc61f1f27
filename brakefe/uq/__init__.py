"""Robustness studies: the probability of squeal under scatter of the case's inputs (``brakefe uq``).

* :mod:`brakefe.uq.distributions` -- what may be varied and how (``section.key=DIST``);
* :mod:`brakefe.uq.sampling` -- the sample values, reproducible from the seed alone;
* :mod:`brakefe.uq.sample` -- one sample, evaluated as ``brakefe run`` evaluates its case;
* :mod:`brakefe.uq.engine` -- the samples as Dask tasks, on a local or an existing cluster;
* :mod:`brakefe.uq.statistics` -- probability of instability, quantiles, sensitivities;
* :mod:`brakefe.uq.study` -- the study folder: resume, samples.csv, uq.json, figures, page.
"""

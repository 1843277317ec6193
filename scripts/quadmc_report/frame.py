"""One tidy pandas DataFrame per quadmc results file, for analysts.

    import sys; sys.path.insert(0, "scripts")
    from quadmc_report.frame import read_frame
    df = read_frame("results/factor-ablation.h5")
    df[df.status == "ok"].groupby("variant")["energy_J"].describe()
    df.attrs["units"]["energy_J"]          # 'J'

One row per flown run (rows a shard or an interrupted run never flew are left out). Columns, in
this order: ``run_id``, ``sample_id``, ``variant_id``, ``variant`` and ``status`` (categoricals of
their names), ``message`` (empty when ok), ``reference`` (True for the reference variant's
runs), ``wall_time_s``, one 0/1 column per factor toggle (``gyro`` ... ``rotor_inertia``), one
column per sampled parameter (the value the flight used; a choice of non-numbers gives a
categorical of the chosen values written as JSON) and one float column per metric, in the file's
order. ``df.attrs`` holds ``units`` (column -> units; parameters and metrics), ``definitions``
(metric -> definition), ``pointers`` (parameter -> JSON pointer), ``study`` (the study as run, a
dict) and ``file``. A parameter named like a column before it (a toggle, e.g. the
``rotor_inertia`` grid of studies/inertia-sweep.json) or like a metric is prefixed ``param:``
(``param:rotor_inertia``).

Only pandas, numpy and h5py are needed (no matplotlib, no scipy).
"""

from __future__ import annotations

import json

import numpy as np

from . import io as rio

TRAJECTORY_NOTE = "trajectories: quadmc_report.io.load(path).trajectories[sample][variant]"


def _param_column(res: "rio.Results", name: str):
    """The parameter as the flight used it: numbers stay float; a choice of objects or strings
    becomes a categorical of their JSON text."""
    import pandas as pd

    values = res.resolved_param(name)
    if all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values):
        return np.asarray(values, dtype=float)
    return pd.Categorical([json.dumps(v, sort_keys=True) if not isinstance(v, str) else v
                           for v in values])


def to_frame(res: "rio.Results"):
    """The DataFrame of an already loaded Results (see the module docstring)."""
    import pandas as pd

    variant_names = list(res.variant_names)
    status_names = [res.status_names[k] for k in sorted(res.status_names)]
    status_text = [res.status_name(c) for c in res.status]
    for extra in sorted(set(status_text) - set(status_names)):
        status_names.append(extra)
    ref = res.reference_variant()
    cols = {
        "run_id": res.run_id.astype(np.int64),
        "sample_id": res.sample_id.astype(np.int64),
        "variant_id": res.variant_id.astype(np.int64),
        "variant": pd.Categorical([variant_names[v] for v in res.variant_id],
                                  categories=variant_names),
        "status": pd.Categorical(status_text, categories=status_names),
        "message": list(res.message),
        "reference": res.variant_id == ref if ref is not None else np.zeros(res.n_runs, bool),
        "wall_time_s": res.wall_time_s,
    }
    for t in rio.TOGGLES:
        cols[t] = (res.factors[t].astype(np.int8) if t in res.factors
                   else np.zeros(res.n_runs, np.int8))
    units, pointers = {"wall_time_s": "s"}, {}
    for name in res.params:
        key = name if name not in res.metrics and name not in cols else f"param:{name}"
        cols[key] = _param_column(res, name)
        pointers[key] = res.param_pointers.get(name, "")
        units[key] = ""
    for name in res.metrics:
        cols[name] = res.metrics[name]
        units[name] = res.metric_units.get(name, "")
    df = pd.DataFrame(cols)
    df.attrs.update({"units": units, "definitions": dict(res.metric_definitions),
                     "pointers": pointers, "study": res.study, "file": res.path})
    return df


def read_frame(path: str):
    """One row per flown run of the results file at `path`, as a pandas DataFrame (see the
    module docstring for the columns and ``df.attrs``). Raises quadmc_report.io.FormatError
    for a file that is not a quadmc results file."""
    return to_frame(rio.load(path, with_trajectories=False))

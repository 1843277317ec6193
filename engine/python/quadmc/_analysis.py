"""The report's analyses on a results file or on the tidy DataFrame (quadmc.read)."""

import os
from typing import Optional, Sequence, Union

__all__ = ["analyse", "effects"]

Source = Union[str, os.PathLike, "pandas.DataFrame"]  # noqa: F821


def analyse(path: Union[str, os.PathLike], **options):
    """The whole report analysis of a results file (quadmc_report.analysis.analyse: effects,
    variance shares, sensitivity, failures, wind checks); ``options`` are its n_boot, seed,
    level and thresholds."""
    if not isinstance(path, (str, os.PathLike)):
        raise TypeError("analyse takes the path of a results file")
    from quadmc_report import analysis, io
    return analysis.analyse(io.load(os.fspath(path)), **options)


def _frame_effects(df, metrics, n_boot, seed, level):
    import numpy as np
    from quadmc_report import io as rio
    from quadmc_report import statistics as st

    need = {"sample_id", "variant_id", "variant", "status", "reference"}
    if not need <= set(df.columns):
        raise ValueError(f"effects: the DataFrame lacks the columns {sorted(need - set(df.columns))}"
                         " (give quadmc.read's frame, filtered by rows if you like)")
    ids = sorted(int(v) for v in df["variant_id"].unique())
    by_id = df.drop_duplicates("variant_id").set_index("variant_id")
    factors = [{t: int(by_id.loc[v, t]) for t in rio.TOGGLES if t in df.columns} for v in ids]
    design = st.design_of(factors)
    ref_rows = by_id.index[by_id["reference"].astype(bool)]
    reference = ids.index(int(ref_rows[0])) if len(ref_rows) else None
    ok = df[df["status"] == "ok"]
    full = ok.groupby("sample_id")["variant_id"].nunique()
    ok = ok[ok["sample_id"].isin(full[full == len(ids)].index)]
    units = df.attrs.get("units", {})
    if metrics is None:
        metrics = [c for c in df.columns if c in df.attrs.get("definitions", {})]
    rows = []
    variant_names = [str(by_id.loc[v, "variant"]) for v in ids]
    for m in metrics:
        y = ok.pivot(index="sample_id", columns="variant_id", values=m).reindex(columns=ids)
        r, _, _ = st.factor_effects(np.asarray(y, float), design, reference, m, units.get(m, ""),
                                    variant_names, n_boot, seed, level)
        rows.extend(r)
    return rows


def effects(source: Source, metrics: Optional[Sequence[str]] = None, n_boot: int = 2000,
            seed: int = 20261213, level: float = 0.95):
    """The factor-effects table of the report as a pandas DataFrame: one row per metric and
    term (main effect, 2-factor interaction, or variant minus reference when the variants are
    not a full factorial), with the bootstrap interval, p-value and variance share.

    ``source``: a results file (the report's own analysis: grid studies resample within grid
    points) or quadmc.read's DataFrame, possibly with rows filtered out (plain paired
    bootstrap over its complete samples). ``metrics``: the metrics (default: all)."""
    import dataclasses
    import pandas as pd
    if isinstance(source, (str, os.PathLike)):
        rows = analyse(source, n_boot=n_boot, seed=seed, level=level).effects
        if metrics is not None:
            rows = [r for r in rows if r.metric in set(metrics)]
    elif isinstance(source, pd.DataFrame):
        rows = _frame_effects(source, metrics, n_boot, seed, level)
    else:
        raise TypeError("effects takes a results file path or quadmc.read's DataFrame, not "
                        f"{type(source).__name__}")
    return pd.DataFrame([dataclasses.asdict(r) for r in rows])

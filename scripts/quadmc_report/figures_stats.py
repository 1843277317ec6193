"""Figures of the statistics: effect bars, variance shares, metric distributions, Sobol or
rank-correlation maps (PNG, matplotlib Agg backend, units on every axis)."""

from __future__ import annotations

from typing import Dict, Optional

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from . import analysis  # noqa: E402
from .figures_common import heatmap, save as _save, unit as _unit  # noqa: E402


def _grid(n: int, ncols: int = 3, h: float = 2.8, w: float = 4.6):
    nrows = max(1, int(np.ceil(n / ncols)))
    fig, axes = plt.subplots(nrows, ncols, figsize=(w * ncols, h * nrows), squeeze=False,
                             layout="constrained")
    flat = [ax for row in axes for ax in row]
    for ax in flat[n:]:
        ax.axis("off")
    return fig, flat


def effects(a, outdir: str) -> Optional[str]:
    """Effect bars with their bootstrap intervals, one panel per metric."""
    by_metric: Dict[str, list] = {}
    for e in a.effects:
        if np.isfinite(e.effect):
            by_metric.setdefault(e.metric, []).append(e)
    metrics = [m for m in sorted(by_metric) if any(e.effect != 0 for e in by_metric[m])]
    headline = [m for m in analysis.HEADLINE_METRICS if m in metrics]
    if len(metrics) > 9 and headline:  # the rest are in the (collapsed) tables
        metrics = headline
    if not metrics:
        return None
    fig, axes = _grid(len(metrics), h=0.22 * max(len(by_metric[m]) for m in metrics) + 1.3)
    for ax, m in zip(axes, metrics):
        rows = by_metric[m][::-1]
        pos = np.arange(len(rows))
        eff = np.array([e.effect for e in rows])
        lo = np.array([e.ci_low for e in rows])
        hi = np.array([e.ci_high for e in rows])
        colors = ["tab:red" if e.significant() else "tab:gray" for e in rows]
        ax.barh(pos, eff, color=colors)
        ok = np.isfinite(lo) & np.isfinite(hi)
        if ok.any():
            # A percentile interval need not contain the mean (skewed or near-constant data):
            # clip the error bar at the mean rather than fail.
            xerr = [np.maximum(eff[ok] - lo[ok], 0), np.maximum(hi[ok] - eff[ok], 0)]
            ax.errorbar(eff[ok], pos[ok], xerr=xerr, fmt="none", ecolor="black", capsize=3,
                        lw=1)
        ax.set_yticks(pos, [e.term for e in rows], fontsize=7)
        ax.axvline(0, color="black", lw=0.6)
        ax.set_xlabel(f"effect on {m}{_unit(rows[0].units)}", fontsize=8)
        ax.tick_params(axis="x", labelsize=7)
    level = a.settings["level"]
    fig.suptitle(f"Effects (mean paired difference) with {level:.0%} bootstrap intervals; "
                 "red: interval excludes 0", fontsize=10)
    return _save(fig, outdir, "effects.png")


def variance_shares(a, outdir: str) -> Optional[str]:
    metrics = [m for m in sorted(a.shares) if all(np.isfinite(v) for v in a.shares[m].values())]
    if not metrics:
        return None
    terms = sorted({t for m in metrics for t in a.shares[m]},
                   key=lambda t: -sum(a.shares[m].get(t, 0) for m in metrics))
    fig, ax = plt.subplots(figsize=(9, 0.35 * len(metrics) + 1.8))
    left = np.zeros(len(metrics))
    cmap = plt.get_cmap("tab20")
    for i, t in enumerate(terms):
        vals = np.array([a.shares[m].get(t, 0.0) for m in metrics]) * 100
        ax.barh(metrics, vals, left=left, color=cmap(i % 20), label=t)
        left += vals
    ax.set_xlabel("share of total variance [%]")
    ax.set_ylabel("metric")
    ax.set_xlim(0, 100)
    ax.tick_params(axis="y", labelsize=7)
    ax.legend(fontsize=7, bbox_to_anchor=(1.01, 1), loc="upper left")
    ax.set_title("ANOVA variance shares")
    return _save(fig, outdir, "variance_shares.png")


def distributions(a, outdir: str) -> Optional[str]:
    """Distribution of each metric per variant (successful runs), box plot with the points."""
    res = a.res
    ok_run = res.status == 0
    metrics = [m for m in sorted(res.metrics) if np.isfinite(res.metrics[m][ok_run]).any()]
    headline = [m for m in analysis.HEADLINE_METRICS if m in metrics]
    if len(metrics) > 9 and headline:  # the rest: variant_means.csv and the collapsed table
        metrics = headline
    if not metrics:
        return None
    fig, axes = _grid(len(metrics), h=3.2)
    rng = np.random.Generator(np.random.PCG64(0))  # jitter only
    for ax, m in zip(axes, metrics):
        data = []
        for v in range(res.n_variants):
            vals = res.metrics[m][ok_run & (res.variant_id == v)]
            data.append(vals[np.isfinite(vals)])
        keep = [i for i, d in enumerate(data) if d.size]
        if not keep:
            ax.axis("off")
            continue
        ax.boxplot([data[i] for i in keep], positions=range(len(keep)), widths=0.6,
                   showfliers=False)
        for j, i in enumerate(keep):
            d = data[i][: 400]
            ax.plot(j + rng.uniform(-0.15, 0.15, d.size), d, ".", ms=2, alpha=0.5,
                    color="tab:blue")
        ax.set_xticks(range(len(keep)), [res.variant_names[i] for i in keep], rotation=35,
                      ha="right", fontsize=6)
        ax.set_ylabel(f"{m}{_unit(res.metric_units.get(m, ''))}", fontsize=8)
        ax.set_xlabel("variant", fontsize=7)
        ax.tick_params(axis="y", labelsize=7)
    fig.suptitle("Metric distributions per variant (successful runs)", fontsize=10)
    return _save(fig, outdir, "distributions.png")


def sensitivity(a, outdir: str) -> Optional[str]:
    """Sobol S1/ST bars (saltelli design) or a Spearman rank-correlation map, for the variant
    with the most factors on."""
    variant = analysis.sensitivity_variant(a)
    if variant is None:
        return None
    grid = a.sensitivity[0]["grid"] if a.sensitivity else ""
    rows = [r for r in a.sensitivity if r["variant"] == variant and r["grid"] == grid]
    params = sorted({r["parameter"] for r in rows})
    metrics = sorted({r["metric"] for r in rows})
    if a.sensitivity_method == "sobol":
        top = sorted(metrics, key=lambda m: -max(r["ST"] for r in rows if r["metric"] == m))[:6]
        fig, axes = _grid(len(top), ncols=2, h=3.0, w=5.5)
        for ax, m in zip(axes, top):
            rm = {r["parameter"]: r for r in rows if r["metric"] == m}
            x = np.arange(len(params))
            for off, key, color in ((-0.2, "S1", "tab:blue"), (0.2, "ST", "tab:orange")):
                val = np.array([rm[p][key] if p in rm else np.nan for p in params])
                lo = np.array([rm[p][key + "_low"] if p in rm else np.nan for p in params])
                hi = np.array([rm[p][key + "_high"] if p in rm else np.nan for p in params])
                ax.bar(x + off, val, width=0.4, color=color, label=key)
                ax.errorbar(x + off, val, yerr=[np.maximum(val - lo, 0), np.maximum(hi - val, 0)],
                            fmt="none", ecolor="black", capsize=2, lw=0.8)
            ax.set_xticks(x, params, rotation=30, ha="right", fontsize=7)
            ax.set_ylabel(f"Sobol index of {m} [-]", fontsize=8)
            ax.axhline(0, color="black", lw=0.5)
        axes[0].legend(fontsize=7)
        where = f", grid point {grid}" if grid else ""
        fig.suptitle(f"Sobol indices, variant {variant}{where} (bootstrap intervals)",
                     fontsize=10)
        return _save(fig, outdir, "sobol.png")
    grid = np.full((len(metrics), len(params)), np.nan)
    for r in rows:
        grid[metrics.index(r["metric"]), params.index(r["parameter"])] = r["rho"]
    fig, ax = plt.subplots(figsize=(1.1 * len(params) + 4, 0.32 * len(metrics) + 2))
    im = heatmap(ax, grid, metrics, params, cmap="RdBu_r", vmin=-1, vmax=1)
    ax.set_xlabel("varied parameter")
    ax.set_ylabel("metric")
    fig.colorbar(im, ax=ax, label="Spearman rank correlation rho [-]")
    ax.set_title(f"Rank correlations, variant {variant}", fontsize=10)
    return _save(fig, outdir, "spearman.png")



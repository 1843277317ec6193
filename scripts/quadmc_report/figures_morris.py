"""The Morris screening figure: mu* against sigma per parameter (Morris 1991, Campolongo et al.
2007), one panel per metric, for the reference variant and for each factor contrast."""

from __future__ import annotations

from typing import List, Optional

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .figures_common import save as _save, unit as _unit  # noqa: E402

MAX_PANELS = 6


def shown(a) -> List[str]:
    """The variant (the reference, else the first) and the contrasts the figure shows."""
    labels = list(dict.fromkeys(r["of"] for r in a.morris))
    ref = a.res.reference_variant()
    first = a.res.variant_names[ref] if ref is not None else (labels[0] if labels else None)
    return [x for x in labels if x == first] + \
        [x for x in labels if any(r["of"] == x and r["kind"] == "contrast" for r in a.morris)]


def metrics_shown(a) -> List[str]:
    from .analysis import HEADLINE_METRICS
    names = list(dict.fromkeys(r["metric"] for r in a.morris))
    headline = [m for m in HEADLINE_METRICS if m in names]
    return (headline + [m for m in names if m not in HEADLINE_METRICS])[:MAX_PANELS]


def _panel(ax, rows, metric, label):
    mu_star = np.array([r["mu_star"] for r in rows])
    sigma = np.array([r["sigma"] for r in rows])
    xerr = [np.maximum(mu_star - [r["mu_star_lo"] for r in rows], 0),
            np.maximum(np.array([r["mu_star_hi"] for r in rows]) - mu_star, 0)]
    yerr = [np.maximum(sigma - [r["sigma_lo"] for r in rows], 0),
            np.maximum(np.array([r["sigma_hi"] for r in rows]) - sigma, 0)]
    ax.errorbar(mu_star, sigma, xerr=xerr, yerr=yerr, fmt="o", ms=3, lw=0.6, capsize=1.5)
    top = np.argsort(-np.nan_to_num(mu_star))[:6]
    for i in top:
        ax.annotate(rows[i]["parameter"], (mu_star[i], sigma[i]), fontsize=6,
                    xytext=(3, 2), textcoords="offset points")
    hi = np.nanmax(np.concatenate([mu_star, sigma, [1e-300]]))
    ax.plot([0, hi], [0, hi], color="grey", lw=0.5, ls="--")  # sigma = mu*: strongly non-linear
    units = _unit(rows[0]["units"])
    ax.set_xlabel(f"mu* of {metric} {units}".strip(), fontsize=7)
    ax.set_ylabel(f"sigma {units}".strip(), fontsize=7)
    ax.set_title(label, fontsize=8)
    ax.tick_params(labelsize=6)


def make(a, outdir: str) -> Optional[str]:
    if not a.morris:
        return None
    labels, metrics = shown(a), metrics_shown(a)
    fig, axes = plt.subplots(len(labels), len(metrics), squeeze=False,
                             figsize=(3.0 * len(metrics) + 0.5, 2.8 * len(labels) + 0.6))
    for i, label in enumerate(labels):
        for j, metric in enumerate(metrics):
            rows = [r for r in a.morris if r["of"] == label and r["metric"] == metric]
            if rows:
                _panel(axes[i][j], rows, metric, label)
            else:
                axes[i][j].axis("off")
    fig.suptitle("Morris screening: mu* (mean |elementary effect|) against sigma, bootstrap "
                 "intervals over trajectories", fontsize=9)
    fig.tight_layout()
    return _save(fig, outdir, "morris.png")

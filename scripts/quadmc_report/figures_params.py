"""Figures of the effects against the parameters (parameters.py): per grid point with the
intervals over its samples, against each dispersed parameter with the smoother, and the map of
how much each parameter modulates each effect. Each returns (path, caption) or None."""

from __future__ import annotations

from typing import Dict, List

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from . import parameters as pm  # noqa: E402
from .figures_common import heatmap, save, unit  # noqa: E402

MAX_METRICS = 4
MAX_TERMS = 3
MAX_PARAMS = 4


def _top_terms(a, metric: str) -> List[str]:
    """The metric's terms the figures show: main effects or variants, most influential first."""
    rows = [e for e in a.effects if e.metric == metric and e.kind != "interaction"]
    return [e.term for e in rows][:MAX_TERMS]


def _metrics(a, have) -> List[str]:
    from .analysis import HEADLINE_METRICS
    return [m for m in HEADLINE_METRICS if m in have][:MAX_METRICS]


def grid_effects(a, outdir: str):
    cells = a.grid_cells
    if not cells:
        return None
    gnames = list(cells[0].point)
    metrics = _metrics(a, {c.metric for c in cells})
    panels = [(m, t) for m in metrics for t in _top_terms(a, m)
              if any(c.metric == m and c.term == t for c in cells)]
    if not panels:
        return None
    ncols = min(3, len(panels))
    nrows = int(np.ceil(len(panels) / ncols))
    fig, axes = plt.subplots(nrows, ncols, figsize=(4.6 * ncols, 3.4 * nrows), squeeze=False,
                             layout="constrained")
    flat = [ax for r in axes for ax in r]
    for ax in flat[len(panels):]:
        ax.axis("off")
    units = a.res.metric_units
    for ax, (m, t) in zip(flat, panels):
        mine = [c for c in cells if c.metric == m and c.term == t]
        if len(gnames) == 1:
            x = np.arange(len(mine))
            mean = np.array([c.mean for c in mine])
            lo, hi = np.array([c.low for c in mine]), np.array([c.high for c in mine])
            ok = np.isfinite(lo)
            ax.plot(x, mean, "o-", color="tab:blue")
            if ok.any():
                ax.errorbar(x[ok], mean[ok], yerr=[mean[ok] - lo[ok], hi[ok] - mean[ok]],
                            fmt="none", ecolor="black", capsize=3, lw=1)
            ax.set_xticks(x, [c.point[gnames[0]] for c in mine], fontsize=7)
            ax.set_xlabel(gnames[0], fontsize=8)
            ax.set_ylabel(f"effect{unit(units.get(m, ''))}", fontsize=8)
            ax.axhline(0, color="black", lw=0.5)
            ax.grid(alpha=0.3)
        else:
            r_lab = list(dict.fromkeys(c.point[gnames[0]] for c in mine))
            c_lab = list(dict.fromkeys(c.point[gnames[1]] for c in mine))
            val = np.full((len(r_lab), len(c_lab)), np.nan)
            text = [["" for _ in c_lab] for _ in r_lab]
            for i, rl in enumerate(r_lab):
                for j, cl in enumerate(c_lab):
                    sel = [c for c in mine if c.point[gnames[0]] == rl and c.point[gnames[1]] == cl]
                    n = sum(c.n for c in sel)
                    if not n:
                        continue
                    val[i, j] = sum(c.mean * c.n for c in sel) / n
                    lo = sum(c.low * c.n for c in sel) / n
                    hi = sum(c.high * c.n for c in sel) / n
                    half = (hi - lo) / 2
                    text[i][j] = (f"{val[i, j]:.3g}" + (f"\n±{half:.2g}" if np.isfinite(half)
                                                         else ""))
            lim = np.nanmax(np.abs(val)) or 1.0
            im = heatmap(ax, val, r_lab, c_lab, text, cmap="RdBu_r", vmin=-lim, vmax=lim,
                         fontsize=6)
            ax.set_ylabel(gnames[0], fontsize=8)
            ax.set_xlabel(gnames[1], fontsize=8)
            fig.colorbar(im, ax=ax, label=f"effect{unit(units.get(m, ''))}", shrink=0.8)
        ax.set_title(f"{m}: {t}", fontsize=8)
    n_per = sorted({c.n for c in cells})
    others = f"; averaged over {', '.join(gnames[2:])}" if len(gnames) > 2 else ""
    level = a.settings["level"]
    fig.suptitle(f"Paired effect per grid point, {level:.0%} t intervals over the samples of "
                 f"each point{others}", fontsize=10)
    per = f"{n_per[0]}" if len(n_per) == 1 else f"{n_per[0]}-{n_per[-1]}"
    return save(fig, outdir, "grid_effects.png"), (
        f"Paired effect (variant minus reference, or a factor on minus off) of {len(panels)} "
        f"metric/term pair(s) at each grid point of {', '.join(gnames)}: mean over the point's "
        f"{per} random sample(s) and its Student t interval (none with one sample). Grid "
        "points are fixed settings: they are not resampled.")


def effect_vs_parameters(a, outdir: str):
    infos = [p for p in a.param_infos if p.kind != "grid" and np.ptp(p.values) > 0]
    if not infos:
        return None
    metrics = _metrics(a, {m.metric for m in a.modulations})[:3]
    rows = []
    for m in metrics:
        terms = _top_terms(a, m)
        if not terms:
            continue
        eff, names = pm.per_sample_terms(a, m)
        j = names.index(terms[0])
        ranked = [x.parameter for x in a.modulations if x.metric == m and x.term == terms[0]]
        chosen = sorted(infos, key=lambda p: ranked.index(p.name) if p.name in ranked else 99)
        rows.append((m, terms[0], eff[:, j], chosen[:MAX_PARAMS]))
    if not rows:
        return None
    panels = [(m, t, d, p) for m, t, d, chosen in rows for p in chosen]
    ncols = min(4, len(panels))
    nrows = int(np.ceil(len(panels) / ncols))
    fig, axes = plt.subplots(nrows, ncols, figsize=(3.5 * ncols, 2.9 * nrows), squeeze=False,
                             layout="constrained")
    flat = [ax for r in axes for ax in r]
    for ax in flat[len(panels):]:
        ax.axis("off")
    eta = {(x.metric, x.term, x.parameter): x for x in a.modulations}
    for ax, (m, t, d, p) in zip(flat, panels):
        ok = np.isfinite(d)
        if p.labels is not None:
            labs = list(dict.fromkeys(sorted(p.labels, key=lambda s: (len(s), s))))
            for k, lab in enumerate(labs):
                sel = ok & (np.asarray(p.labels, dtype=object) == lab)
                mean, lo, hi = pm.t_interval(d[sel], a.settings["level"])
                ax.plot(np.full(sel.sum(), k) + np.linspace(-0.12, 0.12, sel.sum()),
                        d[sel], ".", ms=3, alpha=0.6, color="tab:blue")
                if np.isfinite(lo):
                    ax.errorbar([k], [mean], yerr=[[mean - lo], [hi - mean]], fmt="o",
                                color="tab:red", capsize=4)
            ax.set_xticks(range(len(labs)), labs, fontsize=7)
        else:
            x = p.values[ok]
            ax.plot(x, d[ok], ".", ms=3, alpha=0.6, color="tab:blue")
            if p.kind == "circular":
                grid = np.linspace(-np.pi, np.pi, 181)
            else:
                grid = np.linspace(x.min(), x.max(), 120)
            sub = pm.ParamInfo(p.name, p.kind, x)
            ax.plot(grid, pm.smoother(sub, grid) @ d[ok], color="tab:red", lw=1.6,
                    label="smoother")
            if p.kind == "circular":
                ax.set_xticks([-np.pi, -np.pi / 2, 0, np.pi / 2, np.pi],
                              ["-180", "-90", "0", "90", "180"], fontsize=7)
        e = eta.get((m, t, p.name))
        tag = f"eta^2 = {e.eta2:.2f}, p = {e.p_value:.2g}" if e else ""
        xl = {"circular": f"{p.name} [deg, circular]", "choice": f"{p.name} (choice)"}
        ax.set_xlabel(xl.get(p.kind, p.name), fontsize=8)
        ax.set_title(tag, fontsize=8)
        ax.axhline(0, color="black", lw=0.5)
        ax.grid(alpha=0.3)
        ax.tick_params(labelsize=7)
        ax.set_ylabel(f"{m}: {t}{unit(a.res.metric_units.get(m, ''))}", fontsize=7)
    fig.suptitle("Paired effect per sample against each dispersed parameter (red: local-linear "
                 "smoother, circular for the wind direction; choices: mean and t interval)",
                 fontsize=10)
    return save(fig, outdir, "effect_vs_parameters.png"), (
        f"The most influential term of {len(rows)} headline metric(s) per sample (one dot per "
        "sample), against the dispersed parameters that modulate it most (eta^2: share of the "
        "effect's sample-to-sample variation that follows the parameter).")


def modulation_map(a, outdir: str):
    mods = a.modulations
    if not mods:
        return None
    metrics = _metrics(a, {m.metric for m in mods})
    keys = [(m, t) for m in metrics for t in _top_terms(a, m)
            if any(x.metric == m and x.term == t for x in mods)]
    params = list(dict.fromkeys(p.name for p in a.param_infos))
    if not keys or not params:
        return None
    val = np.full((len(keys), len(params)), np.nan)
    text = [["" for _ in params] for _ in keys]
    for x in mods:
        if (x.metric, x.term) in keys and x.parameter in params:
            i, j = keys.index((x.metric, x.term)), params.index(x.parameter)
            val[i, j] = x.eta2
            text[i][j] = f"{x.eta2:.2f}" + ("*" if x.p_value < 0.05 else "")
    fig, ax = plt.subplots(figsize=(1.3 * len(params) + 3.5, 0.32 * len(keys) + 1.6),
                           layout="constrained")
    kinds = {p.name: p.kind for p in a.param_infos}
    im = heatmap(ax, val, [f"{m}: {t}" for m, t in keys],
                 [f"{p} ({kinds[p]})" for p in params], text, vmin=0, vmax=1)
    fig.colorbar(im, ax=ax, label="eta^2 [-]")
    ax.set_title("How much each parameter modulates each effect (eta^2; * permutation p < 0.05)",
                 fontsize=9)
    return save(fig, outdir, "modulation.png"), (
        f"eta^2 of {len(keys)} effect(s) on {len(params)} parameter(s): 0 = the effect does not "
        "change with the parameter, 1 = it follows the parameter entirely (grid and choice "
        "parameters by category, others through the smoother).")


def make(a, outdir: str) -> Dict[str, tuple]:
    out = {}
    for key, fn in (("grid_effects", grid_effects), ("effect_vs_parameters", effect_vs_parameters),
                    ("modulation", modulation_map)):
        got = fn(a, outdir)
        if got:
            out[key] = got
    return out

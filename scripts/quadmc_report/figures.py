"""Figures of the report (PNG, matplotlib Agg backend, units on every axis)."""

from __future__ import annotations

import os
from typing import Dict, List, Optional

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from . import analysis  # noqa: E402
from . import paper  # noqa: E402
from . import wind  # noqa: E402
from .io import base_config  # noqa: E402

DPI = 110
DEFAULT_UNITS = {"t": "s", "position": "m", "velocity_body": "m/s", "euler": "rad",
                 "omega_body": "rad/s", "rotor_speed": "rad/s", "rotor_speed_cmd": "rad/s",
                 "motor_current": "A", "motor_voltage": "V", "wind_inertial": "m/s",
                 "desired_velocity": "m/s"}
COLORS = {"simplified": "tab:blue", "no_friction": "tab:orange", "full": "tab:green"}


def _save(fig, outdir: str, name: str) -> str:
    path = os.path.join(outdir, name)
    fig.savefig(path, dpi=DPI, bbox_inches="tight")
    plt.close(fig)
    return path


def _unit(units: str) -> str:
    return f" [{units}]" if units else " [-]"


def _duration(study: dict) -> float:
    scen = base_config(study).get("scenario", {})
    return float(scen.get("duration", paper.FIG4_GUSTS["duration_s"])) \
        if isinstance(scen, dict) else paper.FIG4_GUSTS["duration_s"]


def gusts(a, outdir: str) -> str:
    """Fig. 4: eq (18) recomputed from the study (and from the trajectory sample's dispersed
    wind when it differs); the engine's stored wind where it can be compared (stored |wind|
    divided by the eq (19) altitude factor)."""
    spec, sample_spec = a.wind_spec, a.sample_wind_spec
    t = np.linspace(0.0, _duration(a.res.study), 2001)
    fig, ax = plt.subplots(figsize=(7, 3.6))
    ax.plot(t, wind.gust_speed(t, spec), color="tab:blue", lw=2,
            label="eq (18), Python, study base")
    if sample_spec is not None and (sample_spec.gusts, sample_spec.initial_speed) != (
            spec.gusts, spec.initial_speed):
        ax.plot(t, wind.gust_speed(t, sample_spec), color="tab:green", lw=1.5,
                label=f"eq (18), Python, sample {a.trajectory_sample}")
    if a.wind_check is not None:
        sig = a.res.trajectories[a.wind_check["sample"]][a.wind_check["variant"]]
        y = sig["position"][:, 1]
        ok = y > 0.05
        speed = np.linalg.norm(sig["wind_inertial"], axis=1)
        ax.plot(sig["t"][ok], speed[ok] / wind.profile_factor(y[ok], sample_spec), "--",
                color="tab:red", lw=1.2,
                label=f"engine: stored |wind| / (y/y0)^p ({a.wind_check['variant']})")
    ax.set_xlabel("time t [s]")
    ax.set_ylabel("gust speed |V_w| at y0 [m/s]")
    ax.set_title("Gust sequence, eq (18) (paper Fig. 4)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    return _save(fig, outdir, "fig4_gusts.png")


def profile(a, outdir: str) -> str:
    """Fig. 5: eq (19) with the paper's V_0y = 3 m/s and the study's y0 and p."""
    spec = a.wind_spec
    y = np.linspace(0.0, paper.FIG5_PROFILE["valid_below_m"], 500)
    v = paper.FIG5_PROFILE["V_0y_m_s"] * wind.profile_factor(y, spec)
    fig, ax = plt.subplots(figsize=(4.8, 4.2))
    ax.plot(v, y, color="tab:blue", lw=2)
    ax.set_xlabel("wind speed V_wy [m/s]")
    ax.set_ylabel("altitude y [m]")
    ax.set_title(f"Wind profile, eq (19): V_0y = {paper.FIG5_PROFILE['V_0y_m_s']:g} m/s, "
                 f"y0 = {spec.profile_ref_altitude:g} m, p = {spec.profile_exponent:g}",
                 fontsize=9)
    ax.grid(alpha=0.3)
    return _save(fig, outdir, "fig5_profile.png")


def _paper_variants(a) -> List[str]:
    res = a.res
    have = a.res.trajectories.get(a.trajectory_sample, {})
    chosen = []
    for factors, name in ((paper.SIMPLIFIED_FACTORS, "simplified"),
                          (paper.E1_FACTORS, "no_friction"), (paper.E2_FACTORS, "full")):
        v = paper.find_variant(res, factors, (name,))
        if v is not None and res.variant_names[v] in have:
            chosen.append(res.variant_names[v])
    return chosen or sorted(have)[:4]


def _trajectory_grid(a, outdir, name, title, rows) -> Optional[str]:
    """rows: list of (signal, labels, scale, unit override) -> one subplot row per signal."""
    sample = a.trajectory_sample
    if sample is None:
        return None
    signals = a.res.trajectories[sample]
    variants = _paper_variants(a)
    rows = [r for r in rows if all(r[0] in signals[v] and "t" in signals[v] for v in variants)]
    if not variants or not rows:
        return None
    fig, axes = plt.subplots(len(rows), 3, figsize=(12, 3.0 * len(rows)), squeeze=False,
                             layout="constrained")
    for i, (sig, labels, scale, unit) in enumerate(rows):
        for j in range(3):
            ax = axes[i][j]
            for v in variants:
                data = signals[v][sig]
                if data.ndim == 1 or data.shape[1] <= j:
                    continue
                ax.plot(signals[v]["t"], data[:, j] * scale, lw=1.1, label=v,
                        color=COLORS.get(v))
            ax.set_xlabel("time t [s]")
            units = unit or a.res.trajectory_units.get(sig, DEFAULT_UNITS.get(sig, ""))
            ax.set_ylabel(f"{labels[j]}{_unit(units)}")
            ax.grid(alpha=0.3)
    axes[0][0].legend(fontsize=8)
    fig.suptitle(f"{title} (sample {sample})")
    return _save(fig, outdir, name)


def velocities(a, outdir: str) -> Optional[str]:
    """Fig. 7: body linear and angular velocities of the paper's three models."""
    return _trajectory_grid(a, outdir, "fig7_velocities.png",
                            "Linear and angular velocities (paper Fig. 7)",
                            [("velocity_body", ["V_X", "V_Y", "V_Z"], 1.0, None),
                             ("omega_body", ["Omega_X", "Omega_Y", "Omega_Z"], 1.0, None)])


def coordinates(a, outdir: str) -> Optional[str]:
    """Fig. 8: inertial coordinates and Euler angles (shown in degrees)."""
    return _trajectory_grid(a, outdir, "fig8_coordinates.png",
                            "Coordinates and angles (paper Fig. 8)",
                            [("position", ["x", "y (altitude)", "z"], 1.0, None),
                             ("euler", ["roll gamma", "pitch theta", "yaw psi"],
                              180.0 / np.pi, "deg")])


def rotor_speeds(a, outdir: str) -> Optional[str]:
    """Rotor speeds of the three models: what Table I integrates."""
    sample = a.trajectory_sample
    if sample is None:
        return None
    signals = a.res.trajectories[sample]
    variants = [v for v in _paper_variants(a) if "rotor_speed" in signals[v]]
    if not variants:
        return None
    fig, axes = plt.subplots(2, 2, figsize=(11, 6), squeeze=False, layout="constrained")
    for k in range(4):
        ax = axes[k // 2][k % 2]
        for v in variants:
            ax.plot(signals[v]["t"], signals[v]["rotor_speed"][:, k], lw=1.0, label=v,
                    color=COLORS.get(v))
        ax.set_xlabel("time t [s]")
        ax.set_ylabel(f"rotor {k + 1} speed w_{k + 1} [rad/s]")
        ax.grid(alpha=0.3)
    axes[0][0].legend(fontsize=8)
    fig.suptitle(f"Rotor speeds (sample {sample})")
    return _save(fig, outdir, "rotor_speeds.png")


def rotor_speed_differences(a, outdir: str) -> Optional[str]:
    """w_k(reference) - w_k(variant) for the paper's variants: the integrand of Table I."""
    sample = a.trajectory_sample
    if sample is None or a.reference is None:
        return None
    signals = a.res.trajectories[sample]
    ref = a.res.variant_names[a.reference]
    others = [v for v in _paper_variants(a) if v != ref and "rotor_speed" in signals[v]]
    if ref not in signals or "rotor_speed" not in signals[ref] or not others:
        return None
    w_ref = signals[ref]["rotor_speed"]
    fig, axes = plt.subplots(2, 2, figsize=(11, 6), squeeze=False, layout="constrained")
    for k in range(4):
        ax = axes[k // 2][k % 2]
        for v in others:
            w = signals[v]["rotor_speed"]
            if w.shape != w_ref.shape:
                continue
            ax.plot(signals[v]["t"], w_ref[:, k] - w[:, k], lw=1.0, label=f"{ref} - {v}",
                    color=COLORS.get(v))
        ax.set_xlabel("time t [s]")
        ax.set_ylabel(f"w_{k + 1} difference [rad/s]")
        ax.grid(alpha=0.3)
    axes[0][0].legend(fontsize=8)
    fig.suptitle(f"Rotor-speed differences from {ref}, the integrand of Table I (sample {sample})")
    return _save(fig, outdir, "rotor_speed_differences.png")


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
    im = ax.imshow(grid, cmap="RdBu_r", vmin=-1, vmax=1, aspect="auto")
    ax.set_xticks(range(len(params)), params, rotation=30, ha="right", fontsize=7)
    ax.set_yticks(range(len(metrics)), metrics, fontsize=7)
    ax.set_xlabel("varied parameter")
    ax.set_ylabel("metric")
    fig.colorbar(im, ax=ax, label="Spearman rank correlation rho [-]")
    ax.set_title(f"Rank correlations, variant {variant}", fontsize=10)
    return _save(fig, outdir, "spearman.png")


def make_all(a, outdir: str) -> Dict[str, str]:
    figdir = os.path.join(outdir, "figures")
    os.makedirs(figdir, exist_ok=True)
    out = {}
    for key, fn in (("fig4_gusts", gusts), ("fig5_profile", profile),
                    ("fig7_velocities", velocities), ("fig8_coordinates", coordinates),
                    ("rotor_speeds", rotor_speeds),
                    ("rotor_speed_differences", rotor_speed_differences), ("effects", effects),
                    ("variance_shares", variance_shares), ("distributions", distributions),
                    ("sensitivity", sensitivity)):
        path = fn(a, figdir)
        if path:
            out[key] = path
    return out

"""Figures of the flights: wind (Figs. 4-5), trajectories (Figs. 7-8), rotor speeds (PNG,
matplotlib Agg backend, units on every axis). Each returns (path, caption) or None; the
caption counts what the figure shows."""

from __future__ import annotations

import os
from typing import Dict, List, Optional

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from . import paper  # noqa: E402
from . import wind  # noqa: E402
from .figures_common import save as _save, unit as _unit, variant_style  # noqa: E402
from .io import base_config  # noqa: E402

DEFAULT_UNITS = {"t": "s", "position": "m", "velocity_body": "m/s", "euler": "rad",
                 "omega_body": "rad/s", "rotor_speed": "rad/s", "rotor_speed_cmd": "rad/s",
                 "motor_current": "A", "motor_voltage": "V", "wind_inertial": "m/s",
                 "desired_velocity": "m/s", "velocity_inertial": "m/s"}
MAX_TRAJECTORY_VARIANTS = 6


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
    drawn = "the Python recomputation and, dashed, the engine's stored wind" \
        if a.wind_check is not None else "the Python recomputation (no stored wind to compare)"
    return _save(fig, outdir, "fig4_gusts.png"), f"Gust speed of eq (18) from this study: {drawn}."


def _profile_exponents(a) -> List[float]:
    """The study's profile exponents: its grid or choice values, or the 5th, 50th and 95th
    percentiles of a dispersed one, or the base value."""
    res = a.res
    for name, pointer in res.param_pointers.items():
        if pointer == "/wind/profile_exponent" and res.params[name].size:
            values = res.choices(name)
            if values and all(isinstance(v, (int, float)) for v in values):
                return sorted({float(v) for v in values})
            return [float(q) for q in np.percentile(res.params[name], [5, 50, 95])]
    return [a.wind_spec.profile_exponent]


def profile(a, outdir: str):
    """Fig. 5: eq (19) with this study's reference altitude and exponent(s), scaled to the
    study's largest eq (18) speed (the paper drew V_0y = 3 m/s)."""
    spec = a.wind_spec
    t = np.linspace(0.0, _duration(a.res.study), 2001)
    v0 = float(np.max(wind.gust_speed(t, spec)))
    top = max(paper.FIG5_PROFILE["valid_below_m"], 2 * spec.profile_ref_altitude)
    y = np.linspace(0.0, top, 500)
    fig, ax = plt.subplots(figsize=(4.8, 4.2))
    exps = _profile_exponents(a)
    for i, p in enumerate(exps):
        s = wind.WindSpec(**{**spec.__dict__, "profile_exponent": p})
        ax.plot(v0 * wind.profile_factor(y, s), y, lw=2, label=f"p = {p:.3g}", **variant_style(i))
    ax.set_xlabel("wind speed V_w(y) [m/s]")
    ax.set_ylabel("altitude y [m]")
    ax.set_title(f"Wind profile, eq (19): V(y0) = {v0:.3g} m/s, y0 = "
                 f"{spec.profile_ref_altitude:g} m", fontsize=9)
    ax.grid(alpha=0.3)
    if len(exps) > 1:
        ax.legend(fontsize=8)
    what = (f"{len(exps)} profile exponents of the study" if len(exps) > 1
            else f"the study's exponent p = {exps[0]:.3g}")
    return _save(fig, outdir, "fig5_profile.png"), (
        f"Altitude profile of the wind, eq (19), for {what}, at the study's largest gust "
        f"speed {v0:.3g} m/s.")


def trajectory_variants(a) -> List[str]:
    """The variants drawn in the trajectory figures: the reference, the variant with the most
    factors on, then the others in the file's order, at most MAX_TRAJECTORY_VARIANTS."""
    res = a.res
    have = a.res.trajectories.get(a.trajectory_sample, {})
    order = list(range(res.n_variants))
    factors = res.variant_factors()
    most = max(order, key=lambda v: (sum(factors[v].values()), -v)) if order else None
    first = [v for v in (a.reference, most) if v is not None]
    ranked = first + [v for v in order if v not in first]
    names = [res.variant_names[v] for v in dict.fromkeys(ranked) if res.variant_names[v] in have]
    return names[:MAX_TRAJECTORY_VARIANTS]


def _style(a, name: str) -> dict:
    """The variant's colour and line style; the reference drawn wider, so that a variant that
    flies on top of it leaves it visible as a halo."""
    names = a.res.variant_names
    ref = names[a.reference] if a.reference is not None else None
    return {**variant_style(names.index(name) if name in names else len(names)),
            "lw": 2.4 if name == ref else 1.1}


def rotation_from_euler(euler: np.ndarray) -> np.ndarray:
    """(n, 3, 3) body-to-inertial rotations R_y(psi) R_z(theta) R_x(gamma) (MODEL.md eq 2),
    for files written before velocity_inertial was stored."""
    g, th, ps = euler[:, 0], euler[:, 1], euler[:, 2]
    one, zero = np.ones_like(g), np.zeros_like(g)

    def mat(rows):
        return np.stack([np.stack(r, axis=-1) for r in rows], axis=-2)

    rx = mat([[one, zero, zero], [zero, np.cos(g), -np.sin(g)], [zero, np.sin(g), np.cos(g)]])
    rz = mat([[np.cos(th), -np.sin(th), zero], [np.sin(th), np.cos(th), zero],
              [zero, zero, one]])
    ry = mat([[np.cos(ps), zero, np.sin(ps)], [zero, one, zero], [-np.sin(ps), zero, np.cos(ps)]])
    return ry @ rz @ rx


def inertial_velocity(signals: Dict[str, np.ndarray]) -> Optional[np.ndarray]:
    """The stored velocity_inertial, else the body velocity rotated by the stored angles."""
    if "velocity_inertial" in signals:
        return signals["velocity_inertial"]
    if {"velocity_body", "euler"} <= set(signals):
        return np.einsum("nij,nj->ni", rotation_from_euler(signals["euler"]),
                         signals["velocity_body"])
    return None


def _trajectory_grid(a, outdir, name, title, rows):
    """rows: list of (signal, labels, scale, unit override) -> one subplot row per signal.
    The signal "velocity_inertial" is drawn with desired_velocity (black, dashed)."""
    sample = a.trajectory_sample
    if sample is None:
        return None
    signals = a.res.trajectories[sample]
    variants = trajectory_variants(a)

    def get(v, sig):
        return inertial_velocity(signals[v]) if sig == "velocity_inertial" else \
            signals[v].get(sig)

    rows = [r for r in rows if all(get(v, r[0]) is not None and "t" in signals[v]
                                   for v in variants)]
    if not variants or not rows:
        return None
    fig, axes = plt.subplots(len(rows), 3, figsize=(12, 2.8 * len(rows)), squeeze=False,
                             layout="constrained")
    desired_drawn = False
    for i, (sig, labels, scale, unit) in enumerate(rows):
        for j in range(3):
            ax = axes[i][j]
            for v in variants:
                data = get(v, sig)
                ax.plot(signals[v]["t"], data[:, j] * scale, label=v, **_style(a, v))
            if sig == "velocity_inertial" and "desired_velocity" in signals[variants[0]]:
                ax.plot(signals[variants[0]]["t"], signals[variants[0]]["desired_velocity"][:, j],
                        color="black", lw=1.0, ls=(0, (4, 2)), label="desired", zorder=0)
                desired_drawn = True
            ax.set_xlabel("time t [s]")
            units = unit or a.res.trajectory_units.get(sig, DEFAULT_UNITS.get(sig, ""))
            ax.set_ylabel(f"{labels[j]}{_unit(units)}")
            ax.grid(alpha=0.3)
    axes[0][0].legend(fontsize=7)
    fig.suptitle(f"{title} (sample {sample})")
    extra = "; black dashed: the desired velocity" if desired_drawn else ""
    return _save(fig, outdir, name), (
        f"{len(variants)} variant(s) of sample {sample}: {', '.join(variants)} (one colour and "
        f"line style each{extra}).")


def velocities(a, outdir: str):
    """Fig. 7: inertial velocity against the desired one, body linear and angular velocities."""
    return _trajectory_grid(a, outdir, "fig7_velocities.png",
                            "Velocities (paper Fig. 7: body V and Omega)",
                            [("velocity_inertial", ["v_x inertial", "v_y inertial (up)",
                                                    "v_z inertial"], 1.0, "m/s"),
                             ("velocity_body", ["V_X", "V_Y", "V_Z"], 1.0, None),
                             ("omega_body", ["Omega_X", "Omega_Y", "Omega_Z"], 1.0, None)])


def coordinates(a, outdir: str):
    """Fig. 8: inertial coordinates and Euler angles (shown in degrees)."""
    return _trajectory_grid(a, outdir, "fig8_coordinates.png",
                            "Coordinates and angles (paper Fig. 8)",
                            [("position", ["x", "y (altitude)", "z"], 1.0, None),
                             ("euler", ["roll gamma", "pitch theta", "yaw psi"],
                              180.0 / np.pi, "deg")])


def _rotor_panels(a, outdir, name, title, curves):
    fig, axes = plt.subplots(2, 2, figsize=(11, 5.6), squeeze=False, layout="constrained")
    for k in range(4):
        ax = axes[k // 2][k % 2]
        for label, v, t, w in curves:
            ax.plot(t, w[:, k], label=label, **_style(a, v))
        ax.set_xlabel("time t [s]")
        ax.set_ylabel(title[1].format(k=k + 1))
        ax.grid(alpha=0.3)
    axes[0][0].legend(fontsize=7)
    fig.suptitle(f"{title[0]} (sample {a.trajectory_sample})")
    return _save(fig, outdir, name)


def rotor_speeds(a, outdir: str):
    """Rotor speeds of the drawn variants: what Table I integrates."""
    sample = a.trajectory_sample
    if sample is None:
        return None
    signals = a.res.trajectories[sample]
    variants = [v for v in trajectory_variants(a) if "rotor_speed" in signals[v]]
    if not variants:
        return None
    path = _rotor_panels(a, outdir, "rotor_speeds.png", ("Rotor speeds", "rotor {k} speed "
                         "w_{k} [rad/s]"), [(v, v, signals[v]["t"], signals[v]["rotor_speed"])
                                            for v in variants])
    return path, f"Rotor speeds of {len(variants)} variant(s): {', '.join(variants)}."


def rotor_speed_differences(a, outdir: str):
    """w_k(reference) - w_k(variant): the integrand of the e_rotor metrics (Table I)."""
    sample = a.trajectory_sample
    if sample is None or a.reference is None:
        return None
    signals = a.res.trajectories[sample]
    ref = a.res.variant_names[a.reference]
    if ref not in signals or "rotor_speed" not in signals[ref]:
        return None
    w_ref = signals[ref]["rotor_speed"]
    others = [v for v in trajectory_variants(a) if v != ref and "rotor_speed" in signals[v]
              and signals[v]["rotor_speed"].shape == w_ref.shape]
    if not others:
        return None
    path = _rotor_panels(a, outdir, "rotor_speed_differences.png",
                         (f"Rotor-speed differences from {ref}", "w_{k} difference [rad/s]"),
                         [(f"{ref} - {v}", v, signals[v]["t"], w_ref - signals[v]["rotor_speed"])
                          for v in others])
    return path, (f"Rotor-speed differences of {len(others)} variant(s) from the reference "
                  f"{ref}: the e_rotor metrics integrate their squares.")


STATS_CAPTIONS = {
    "effects": "Effects with their bootstrap intervals over samples; red where the interval "
               "excludes 0.",
    "variance_shares": "Share of each metric's variance explained by each term.",
    "distributions": "Distribution of each metric per variant (successful runs).",
    "sensitivity": "Sensitivity of the metrics to the sampled parameters.",
}


def _any_wind(a) -> bool:
    return any(f.get("wind") for f in a.res.variant_factors())


def make_all(a, outdir: str):
    """({figure key: PNG path}, {figure key: caption}) of every figure that applies."""
    from . import figures_morris, figures_params, figures_stats
    figdir = os.path.join(outdir, "figures")
    os.makedirs(figdir, exist_ok=True)
    paths, captions = {}, {}
    flights = [("fig7_velocities", velocities), ("fig8_coordinates", coordinates),
               ("rotor_speeds", rotor_speeds),
               ("rotor_speed_differences", rotor_speed_differences)]
    if _any_wind(a):
        flights = [("fig4_gusts", gusts), ("fig5_profile", profile)] + flights
    for key, fn in flights:
        got = fn(a, figdir)
        if got:
            paths[key], captions[key] = got
    for key, (path, caption) in figures_params.make(a, figdir).items():
        paths[key], captions[key] = path, caption
    for key, fn in (("effects", figures_stats.effects),
                    ("variance_shares", figures_stats.variance_shares),
                    ("distributions", figures_stats.distributions),
                    ("sensitivity", figures_stats.sensitivity)):
        path = fn(a, figdir)
        if path:
            paths[key], captions[key] = path, STATS_CAPTIONS[key]
    morris_path = figures_morris.make(a, figdir)
    if morris_path:
        paths["morris"], captions["morris"] = morris_path, (
            "Morris screening: each parameter's mu* (mean absolute elementary effect: how much "
            "it matters) against sigma (spread of its effects: non-linearity or interactions; "
            "above the dashed line sigma > mu*), with percentile bootstrap intervals over "
            "trajectories; top row the reference variant, then each variant's difference from "
            "it (the factor's effect screened).")
    if "effects" in captions and a.strata is not None:
        captions["effects"] += " Grid study: the bootstrap resamples within each grid point."
    return paths, captions

"""The systematic wind model recomputed in Python from the study JSON: gust sequence, eq (18),
and altitude profile, eq (19) (MODEL.md section 5). This is an independent re-implementation of
the C++ (engine/src/model), used for Figs. 4-5 and to check the stored wind_inertial signal."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import List, Tuple

import numpy as np

from . import paper
from .io import base_config


@dataclass
class WindSpec:
    initial_speed: float = paper.FIG4_GUSTS["V_w0_m_s"]
    gusts: List[Tuple[float, float, float]] = field(  # (start s, peak m/s, duration s)
        default_factory=lambda: [(g["t0_s"], g["Vm_m_s"], g["d_s"])
                                 for g in paper.FIG4_GUSTS["steps"]])
    max_speed: float = paper.VEHICLE["max_admissible_wind_m_s"]
    direction: float = 0.0
    profile_ref_altitude: float = paper.FIG5_PROFILE["y0_m"]
    profile_exponent: float = paper.FIG5_PROFILE["p"]
    turbulence: bool = False


def wind_spec(study: dict) -> WindSpec:
    """WindSpec from the study's base config; fields not given keep the paper's defaults."""
    w = base_config(study).get("wind", {})
    spec = WindSpec()
    if not isinstance(w, dict):
        return spec
    spec.initial_speed = float(w.get("initial_speed", spec.initial_speed))
    if "gusts" in w:
        spec.gusts = [(float(g.get("start", 0.0)), float(g.get("peak", 0.0)),
                       float(g.get("duration", 1.0))) for g in w["gusts"]]
    spec.max_speed = float(w.get("max_speed", spec.max_speed))
    spec.direction = float(w.get("direction", spec.direction))
    spec.profile_ref_altitude = float(w.get("profile_ref_altitude", spec.profile_ref_altitude))
    spec.profile_exponent = float(w.get("profile_exponent", spec.profile_exponent))
    turb = w.get("turbulence", {})
    spec.turbulence = bool(turb.get("enabled", False)) if isinstance(turb, dict) else False
    return spec


def gust_speed(t, spec: WindSpec) -> np.ndarray:
    """Eq (18) as MODEL.md states it: V_w0 before the first step; during step (t0, Vm, d) the
    speed goes from the speed at t0 to Vm along V0 + (Vm - V0)/2 (1 - cos(pi (t - t0)/d)); after
    it holds Vm until the next step. Never above max_speed."""
    t = np.asarray(t, dtype=float)
    v = np.full(t.shape, spec.initial_speed)
    steps = sorted(spec.gusts, key=lambda s: s[0])
    v0 = spec.initial_speed
    for i, (t0, vm, d) in enumerate(steps):
        t_next = steps[i + 1][0] if i + 1 < len(steps) else np.inf
        active = (t >= t0) & (t < t_next) if np.isfinite(t_next) else (t >= t0)
        tau = np.clip((t - t0) / d, 0.0, 1.0)
        v = np.where(active, v0 + 0.5 * (vm - v0) * (1.0 - np.cos(np.pi * tau)), v)
        # The next step starts from wherever this one is at its start (it may interrupt it).
        tau_next = min(max((t_next - t0) / d, 0.0), 1.0) if np.isfinite(t_next) else 1.0
        v0 = v0 + 0.5 * (vm - v0) * (1.0 - np.cos(np.pi * tau_next))
    return np.minimum(v, spec.max_speed)


def profile_factor(y, spec: WindSpec) -> np.ndarray:
    """Eq (19): (max(y, 0)/y0)^p; zero at and below the ground."""
    y = np.maximum(np.asarray(y, dtype=float), 0.0)
    return (y / spec.profile_ref_altitude) ** spec.profile_exponent


def check_stored_wind(t, position, wind_inertial, spec: WindSpec, min_altitude: float = 0.05):
    """Compare |wind_inertial| stored by the engine with eq (18)*(19) recomputed here, where the
    vehicle is above min_altitude (the profile is singular in relative terms at the ground).
    Returns (max abs difference m/s, number of points compared) or None if not comparable."""
    if spec.turbulence or wind_inertial is None or position is None:
        return None
    t = np.asarray(t, dtype=float)
    y = np.asarray(position)[:, 1]
    speed = np.linalg.norm(np.asarray(wind_inertial), axis=1)
    mask = y > min_altitude
    if not np.any(mask) or not np.any(speed > 0):
        return None
    expected = gust_speed(t, spec) * profile_factor(y, spec)
    return float(np.max(np.abs(speed[mask] - expected[mask]))), int(mask.sum())

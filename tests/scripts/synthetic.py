"""A small writer of synthetic quadmc results files in the documented layout (schemas/results.md),
so the report's tests do not depend on the C++ engine. Metrics come from a caller-supplied
function of (sample, factors, parameters), so the tests know the true answers."""

from __future__ import annotations

import itertools
import json
from typing import Callable, Dict, List, Optional, Sequence, Tuple

import h5py
import numpy as np

TOGGLES = ("gyro", "centripetal", "drag", "wind", "rotor_inertia")
# Status codes of schemas/results.md (index = code).
STATUS_NAMES = ["ok", "diverged", "tilt_exceeded", "crashed", "timeout", "error"]
METRICS = ["e_rotor1", "e_rotor2", "e_rotor3", "e_rotor4", "int_sq_position_dev",
           "int_sq_velocity_dev", "int_sq_roll_dev", "int_sq_pitch_dev", "int_sq_yaw_dev",
           "rms_velocity_error", "rms_altitude_error_hover", "final_position_error",
           "max_tilt_deg", "yaw_drift_deg", "int_rotor_speed_sq", "energy_J",
           "saturation_fraction", "failure_time"]
UNITS = {"e_rotor1": "rad^2/s", "e_rotor2": "rad^2/s", "e_rotor3": "rad^2/s",
         "e_rotor4": "rad^2/s", "int_sq_position_dev": "m^2 s", "int_sq_velocity_dev": "m^2/s",
         "int_sq_roll_dev": "rad^2 s", "int_sq_pitch_dev": "rad^2 s", "int_sq_yaw_dev": "rad^2 s",
         "rms_velocity_error": "m/s", "rms_altitude_error_hover": "m",
         "final_position_error": "m", "max_tilt_deg": "deg", "yaw_drift_deg": "deg",
         "int_rotor_speed_sq": "rad^2/s", "energy_J": "J", "saturation_fraction": "1",
         "failure_time": "s"}


def factorial_variants(toggles: Sequence[str]) -> List[Tuple[str, Dict[str, int]]]:
    out = []
    for bits in itertools.product([0, 1], repeat=len(toggles)):
        f = {t: 0 for t in TOGGLES}
        f.update({t: b for t, b in zip(toggles, bits)})
        on = [t for t in toggles if f[t]]
        out.append(("+".join(on) if on else "simplified", f))
    return out


PAPER_VARIANTS = [
    ("simplified", {t: 0 for t in TOGGLES}),
    ("no_friction", {"gyro": 1, "centripetal": 1, "drag": 0, "wind": 0, "rotor_inertia": 0}),
    ("full", {"gyro": 1, "centripetal": 1, "drag": 1, "wind": 1, "rotor_inertia": 0}),
]


def fig4_gust(t):
    """Eq (18) for the paper's Fig. 4 steps written out branch by branch (independent of
    quadmc_report.wind): 0.5 -> 1 over [0,7], 1 -> 4.5 over [9,14], 4.5 -> 0 over [16,18],
    0 -> 1 over [19,24]."""
    t = np.asarray(t, dtype=float)
    c = lambda t0, d: 0.5 * (1 - np.cos(np.pi * np.clip((t - t0) / d, 0, 1)))  # noqa: E731
    return np.select([t < 9, t < 16, t < 19], [0.5 + 0.5 * c(0, 7), 1 + 3.5 * c(9, 5),
                                               4.5 - 4.5 * c(16, 2)], 0 + 1 * c(19, 5))


def trajectory(factors: Dict[str, int], duration: float = 25.0, dt: float = 0.01):
    """Smooth, plausible signals whose size depends on the factors (only shapes and units
    matter to the report)."""
    t = np.arange(0.0, duration + dt / 2, dt)
    k = 1.0 + 0.1 * factors["gyro"] + 0.2 * factors["drag"] + 0.3 * factors["wind"]
    y = np.minimum(t / 2.0, 1.0) + np.where(t > 5, 0.5 * (t - 5), 0.0)
    pos = np.stack([np.where(t > 5, 1 - np.cos(t - 5), 0) * k, y, np.sin(t) * 0.1 * k], axis=1)
    vel = np.gradient(pos, dt, axis=0)
    euler = np.stack([0.05 * k * np.sin(t), 0.04 * k * np.cos(t), 0.01 * k * t / duration], 1)
    omega = np.gradient(euler, dt, axis=0)
    w = 330.0 + 10.0 * k * np.stack([np.sin(t + p) for p in (0, 1, 2, 3)], axis=1)
    wind = np.zeros((t.size, 3))
    if factors["wind"]:
        wind[:, 0] = fig4_gust(t) * (np.maximum(y, 0) / 1.0) ** 0.1
    return {"t": t, "position": pos, "velocity_body": vel, "euler": euler, "omega_body": omega,
            "rotor_speed": w, "rotor_speed_cmd": w + 1.0, "motor_current": w / 100.0,
            "motor_voltage": w / 40.0, "wind_inertial": wind,
            "desired_velocity": np.stack([np.sin(t), 0.5 + 0 * t, np.cos(t)], axis=1)}


def default_metrics(sample: int, factors: Dict[str, int], params: Dict[str, float],
                    rng: np.random.Generator) -> Dict[str, float]:
    """Every metric: the Table I pattern for e_rotor (e1 of rotors 2,4 twice 1,3, e2 large and
    even), other metrics a linear response in the factors plus noise."""
    a, b, c, d = (factors[t] for t in ("gyro", "centripetal", "drag", "wind"))
    out = {}
    e1 = np.array([9.3, 20.9, 9.5, 20.6]) * 1e3
    for k in range(4):
        val = a * b * e1[k] * (1 - c * d) + c * d * 621.5e3 * (1 + 0.001 * k)
        out[f"e_rotor{k + 1}"] = val * (1 + 0.01 * rng.standard_normal()) if val else 0.0
    for j, m in enumerate(METRICS[4:]):
        out[m] = 1.0 + 2 * a + 0.5 * b + 0.1 * a * b + 0.3 * (j % 3) * d + \
            0.1 * rng.standard_normal()
    out["failure_time"] = float("nan")
    return out


def write(path, *, n_samples: int = 10, variants=None,
          metric_fn: Callable = default_metrics, params: Optional[Dict[str, tuple]] = None,
          failures: Optional[Dict[Tuple[int, int], Tuple[int, str]]] = None,
          trajectory_samples: Sequence[int] = (0,), study: Optional[dict] = None,
          format_version: int = 1, seed: int = 7,
          extra_metrics: Optional[Dict[str, str]] = None,
          study_warnings: Optional[list] = None,
          design: Optional[Tuple[List[str], np.ndarray]] = None) -> str:
    """params: name -> (pointer, per-sample values). failures: (sample, variant) -> (status,
    message); failed runs get NaN metrics. extra_metrics: name -> units of metrics beyond
    METRICS that metric_fn returns (e.g. the controller's command_chatter). study_warnings: the
    root attribute of that name (a list of {pointer, message}); None leaves it out, as in files
    written before numerics version 3. design: (column names, samples x k unit-cube points),
    written as /design/unit_point as the engine's morris design does."""
    names = METRICS + list(extra_metrics or {})
    units = {**UNITS, **(extra_metrics or {})}
    variants = variants if variants is not None else factorial_variants(
        ("gyro", "centripetal", "drag", "wind"))
    params = params or {}
    failures = failures or {}
    rng = np.random.Generator(np.random.PCG64(seed))
    nv = len(variants)
    n = n_samples * nv
    run_id = np.arange(n)
    sample_id, variant_id = run_id // nv, run_id % nv
    status = np.zeros(n, dtype=np.int32)
    message = [""] * n
    metrics = {m: np.zeros(n) for m in names}
    for r in range(n):
        s, v = int(sample_id[r]), int(variant_id[r])
        values = metric_fn(s, variants[v][1], {k: p[1][s] for k, p in params.items()}, rng)
        for m in names:
            metrics[m][r] = values.get(m, float("nan"))
        if (s, v) in failures:
            status[r], message[r] = failures[(s, v)][0], failures[(s, v)][1]
            for m in names:
                metrics[m][r] = np.nan
    study = study if study is not None else {
        "name": "synthetic", "description": "synthetic results for the report tests",
        "seed": seed, "base": {"scenario": {"duration": 25.0}},
        "sampling": {"design": "random", "samples": n_samples},
        "factors": {"variants": {name: f for name, f in variants}, "reference": variants[0][0]}}
    text = json.dumps(study, sort_keys=True)
    with h5py.File(path, "w") as f:
        f.attrs.update({"format": "quadmc-results", "format_version": format_version,
                        "engine_version": "0.0-synthetic", "git_commit": "0" * 40,
                        "created_utc": "2026-12-13T00:00:00Z", "study_json": text,
                        "study_sha256": "0" * 64, "seed": np.uint64(seed),
                        "study_name": study.get("name", ""), "shard": "0/1", "complete": 1,
                        "sample_count": np.uint64(n_samples), "variant_count": np.uint64(nv)})
        if study_warnings is not None:
            f.attrs["study_warnings"] = json.dumps(study_warnings)
        g = f.create_group("runs")
        g.attrs["reference_variant"] = variants[0][0]
        g.attrs["row_order"] = "run_id = sample_id * variant_count + variant_id"
        g["run_id"], g["sample_id"], g["variant_id"] = run_id, sample_id, variant_id
        g["status"] = status
        g["status"].attrs["names"] = np.array(STATUS_NAMES, dtype=object)
        g["status"].attrs["not_run"] = -1
        g["done"] = np.ones(n, dtype=np.uint8)
        g["wall_time_s"] = rng.uniform(0.01, 0.02, n)
        g["message"] = np.array([m.encode() for m in message], dtype="S256")  # fixed length
        vt = np.dtype([("name", "S64")] + [(t, np.uint8) for t in TOGGLES] +
                      [("reference", np.uint8)])
        g["variants"] = np.array([(name.encode(),) + tuple(f[t] for t in TOGGLES) + (int(i == 0),)
                                  for i, (name, f) in enumerate(variants)], dtype=vt)
        fg = f.create_group("factors")
        for t in TOGGLES:
            fg[t] = np.array([variants[v][1][t] for v in variant_id], dtype=np.int8)
        pg = f.create_group("params")
        for name, (pointer, values) in params.items():
            pg[name] = np.asarray(values, dtype=float)[sample_id]
            pg[name].attrs["pointer"] = pointer
        mg = f.create_group("metrics")
        for m in names:
            mg[m] = metrics[m]
            mg[m].attrs["units"] = units[m]
            mg[m].attrs["definition"] = f"synthetic {m}"
        if design is not None:
            dg = f.create_group("design")
            dg.attrs["columns"] = np.array(design[0], dtype=object)
            dg["unit_point"] = np.asarray(design[1], dtype=float)
        tg = f.create_group("trajectories")
        for s in trajectory_samples:
            sg = tg.create_group(f"sample_{s}")
            for name, fac in variants:
                vg = sg.create_group(name)
                for t in TOGGLES:
                    vg.attrs[t] = np.int8(fac[t])
                for sig, data in trajectory(fac).items():
                    vg[sig] = data
    return str(path)

"""Morris screening: elementary effects (Morris 1991) and their statistics mu, mu* (Campolongo,
Cariboni & Saltelli 2007) and sigma, with bootstrap intervals over trajectories.

The engine's morris design (engine/include/quadmc/study/morris.hpp) writes every sample's
unit-cube point to /design/unit_point: coordinate (l + 1/2) / p for level l of p. The report
turns it back into the grid coordinate x = l / (p - 1); sample t (k + 1) + i is point i of
trajectory t, and the one coordinate j that changes from point i to i + 1 gives the elementary
effect EE_j = (y_{i+1} - y_i) / (x_{i+1,j} - x_{i,j}), in metric units per unit of grid
coordinate (delta = p / (2 (p - 1)) for even p). Pure functions of arrays and a seed
(tests/scripts/test_morris.py).
"""

from __future__ import annotations

from typing import Dict, List

import numpy as np

from . import statistics as st


def grid_levels(u: np.ndarray, levels: int) -> np.ndarray:
    """Level index of each unit-cube coordinate (l + 1/2) / p; refuses a point off the grid."""
    lv = np.rint(u * levels - 0.5)
    if not np.allclose((lv + 0.5) / levels, u, rtol=0, atol=1e-12) or \
            np.any(lv < 0) or np.any(lv >= levels):
        raise ValueError("the design's points are not on the morris grid of "
                         f"{levels} levels")
    return lv.astype(np.int64)


def elementary_effects(u: np.ndarray, y: np.ndarray, levels: int) -> np.ndarray:
    """(r, k) elementary effects of r trajectories of k + 1 points each (rows of `u`, samples x k
    unit-cube points, and `y`, one value per sample in the same order); NaN where a point's
    value is not finite."""
    n, k = u.shape
    if n % (k + 1):
        raise ValueError(f"{n} samples are not whole trajectories of {k + 1} points")
    r = n // (k + 1)
    x = (grid_levels(u, levels) / (levels - 1)).reshape(r, k + 1, k)
    dx = np.diff(x, axis=1)  # (r, k steps, k coordinates)
    dy = np.diff(np.asarray(y, dtype=float).reshape(r, k + 1), axis=1)
    moved = dx != 0
    if not np.all(moved.sum(axis=2) == 1) or not np.all(moved.sum(axis=1) == 1):
        raise ValueError("each step of a morris trajectory must move exactly one parameter, "
                         "each parameter once")
    ee = np.full((r, k), np.nan)
    t, i, j = np.nonzero(moved)
    ee[t, j] = dy[t, i] / dx[t, i, j]
    return ee


def _stats(ee: np.ndarray) -> Dict[str, np.ndarray]:
    """mu, mu* and sigma over the finite effects of axis -2 (trajectories) of `ee` (..., r, k);
    sigma with n - 1 in the denominator, as Morris and SALib."""
    ok = np.isfinite(ee)
    n = ok.sum(axis=-2)
    z = np.where(ok, ee, 0.0)
    with np.errstate(invalid="ignore", divide="ignore"):
        mu = z.sum(axis=-2) / n
        mu_star = np.abs(z).sum(axis=-2) / n
        dev = np.where(ok, ee - np.expand_dims(mu, -2), 0.0)
        var = (dev ** 2).sum(axis=-2) / (n - 1)
    return {"mu": mu, "mu_star": mu_star, "sigma": np.sqrt(np.where(n > 1, var, np.nan)),
            "n": n}


KEYS = ("mu", "mu_star", "sigma")
_CHUNK = 250  # bootstrap replicates evaluated at once (memory: chunk x r x k doubles)


def screen(ee: np.ndarray, n_boot: int, seed: int, level: float) -> Dict[str, np.ndarray]:
    """mu, mu*, sigma per parameter (column of `ee`) and percentile bootstrap intervals over
    the trajectories (rows resampled whole: a trajectory's effects share its base point)."""
    out = _stats(ee)
    r, k = ee.shape
    if r < 2 or n_boot < 1:
        for key in KEYS:
            out[key + "_lo"] = out[key + "_hi"] = np.full(k, np.nan)
        return out
    idx = st.bootstrap_indices(r, n_boot, seed)
    boot = {key: np.empty((n_boot, k)) for key in KEYS}
    for first in range(0, n_boot, _CHUNK):
        part = _stats(ee[idx[first:first + _CHUNK]])
        for key in KEYS:
            boot[key][first:first + _CHUNK] = part[key]
    for key in KEYS:
        out[key + "_lo"], out[key + "_hi"] = st.percentile_ci(boot[key], level)
    return out


def analyse(res, n_boot: int, seed: int, level: float) -> List[dict]:
    """One row per (variant or factor contrast, metric, parameter) of a morris results file:
    the parameters screened within each variant, and the effect of each variant against the
    reference (its paired difference) screened the same way. Grid points each hold the whole
    design: their trajectories are pooled (an elementary effect at a fixed grid value is still
    one of the parameter). Empty for other files."""
    sampling = res.study.get("sampling", {}) if isinstance(res.study, dict) else {}
    if res.design_points is None or not isinstance(sampling, dict) or \
            sampling.get("design") != "morris":
        return []
    levels = int(sampling.get("levels", 4))
    u = res.design_points
    names = list(res.design_columns)
    ref = res.reference_variant()
    rows = []
    for metric in res.metrics:
        y = np.full((u.shape[0], res.n_variants), np.nan)
        ok = res.status == 0
        y[res.sample_id[ok], res.variant_id[ok]] = res.metrics[metric][ok]
        columns = [(res.variant_names[v], "variant", y[:, v]) for v in range(res.n_variants)]
        if ref is not None:
            columns += [(f"{res.variant_names[v]} - {res.variant_names[ref]}", "contrast",
                         y[:, v] - y[:, ref]) for v in range(res.n_variants) if v != ref]
        for label, kind, values in columns:
            ee = elementary_effects(u, values, levels)
            if not np.any(np.isfinite(ee)):
                continue
            s = screen(ee, n_boot, seed, level)
            for j, pname in enumerate(names):
                rows.append({"metric": metric, "units": res.metric_units.get(metric, ""),
                             "of": label, "kind": kind, "parameter": pname,
                             "trajectories": int(s["n"][j]),
                             **{key: float(s[key][j]) for key in
                                ("mu", "mu_lo", "mu_hi", "mu_star", "mu_star_lo", "mu_star_hi",
                                 "sigma", "sigma_lo", "sigma_hi")}})
    return rows

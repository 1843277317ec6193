"""Effects against parameters: how each factor's paired effect changes over the study's
parameters (docs/report.md, "Effects against parameters").

Per sample, the paired effect d_s of a term (a factor's main effect, or a variant minus the
reference) is computed from that sample's runs only. Then, per parameter:

* grid parameters: the mean of d over the random samples at each grid point, with a Student t
  interval over those samples (the grid points are fixed settings, not random draws, so they
  are never resampled; one sample per point gives no interval);
* choice parameters: the same per chosen value, a category (never its index as a number);
* continuous parameters: a local-linear Gaussian-kernel smoother of d against the value, the
  wind direction (pointer /wind/direction) on the circle (kernel and local slope in the angular
  difference, so -pi and pi are neighbours).

Every parameter gets the same measure of how much it modulates an effect: eta^2 =
Var(smoothed d) / Var(d), the share of the sample-to-sample variation of the effect that
follows the parameter (for categories the correlation ratio of one-way ANOVA), with a
permutation p-value (the smoother applied to d with the parameter values shuffled).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Dict, List, Optional, Sequence

import numpy as np
from scipy import stats as sps

from . import statistics as st

# Smoother bandwidths: a Gaussian kernel with sd BANDWIDTH_FRACTION x the parameter's range;
# on the circle, sd CIRCULAR_BANDWIDTH rad of angular difference. Wide enough for a trend at the
# 30-250 samples of a study, narrow enough to show one bump over the range.
BANDWIDTH_FRACTION = 0.15
CIRCULAR_BANDWIDTH = np.pi / 6
PERMUTATIONS = 499
CIRCULAR_POINTERS = ("/wind/direction",)


@dataclass
class ParamInfo:
    name: str
    kind: str  # grid | choice | circular | continuous
    values: np.ndarray  # per kept sample (float; the index of the choice for non-numbers)
    labels: Optional[List[str]] = None  # per kept sample, categories only


def _spec(res, name) -> dict:
    for sp in res.study.get("parameters", []) if isinstance(res.study, dict) else []:
        if isinstance(sp, dict) and sp.get("name") == name:
            return sp
    return {}


def _label(v) -> str:
    if isinstance(v, float):
        return f"{v:g}"
    if isinstance(v, dict):
        return ", ".join(f"{k}={x:g}" if isinstance(x, (int, float)) else f"{k}={x}"
                         for k, x in v.items())
    return str(v)


def param_infos(res, pairing) -> List[ParamInfo]:
    """The study's parameters at the kept samples, each with its kind."""
    rows = np.array([np.flatnonzero(res.sample_id == s)[0] for s in pairing.samples], dtype=int)
    out = []
    for name in res.params:
        spec = _spec(res, name)
        raw = res.params[name][rows] if rows.size else np.zeros(0)
        if "grid" in spec or "choice" in spec:
            resolved = res.resolved_param(name)
            labels = [_label(resolved[r]) for r in rows]
            out.append(ParamInfo(name, "grid" if "grid" in spec else "choice", raw, labels))
        elif res.param_pointers.get(name, "") in CIRCULAR_POINTERS:
            out.append(ParamInfo(name, "circular", raw))
        else:
            out.append(ParamInfo(name, "continuous", raw))
    return out


def grid_names(infos: Sequence[ParamInfo]) -> List[str]:
    return [p.name for p in infos if p.kind == "grid"]


# --- smoothers as matrices: fitted = S @ d -----------------------------------------------------

def group_matrix(labels: Sequence[str]) -> np.ndarray:
    lab = np.asarray(labels, dtype=object)
    same = (lab[:, None] == lab[None, :]).astype(float)
    return same / same.sum(axis=1, keepdims=True)


def _local_linear(u: np.ndarray, w: np.ndarray) -> np.ndarray:
    """Rows of the local-linear smoother matrix from offsets u[i, j] (sample j seen from
    evaluation point i) and kernel weights w[i, j]: weights that fit a line in u and read it
    at u = 0."""
    s0, s1, s2 = w.sum(1, keepdims=True), (w * u).sum(1, keepdims=True), \
        (w * u * u).sum(1, keepdims=True)
    den = s0 * s2 - s1 * s1
    lin = w * (s2 - u * s1)
    with np.errstate(divide="ignore", invalid="ignore"):
        out = np.where(den > 1e-12 * s0 * s2, lin / den, w / s0)  # too narrow: local mean
    return out


def linear_smoother(x: np.ndarray, at: Optional[np.ndarray] = None) -> np.ndarray:
    at = x if at is None else at
    h = BANDWIDTH_FRACTION * max(float(np.ptp(x)), 1e-300)
    u = x[None, :] - at[:, None]
    return _local_linear(u, np.exp(-0.5 * (u / h) ** 2))


def circular_smoother(theta: np.ndarray, at: Optional[np.ndarray] = None) -> np.ndarray:
    """Local-linear on the circle: kernel exp((cos(du) - 1)/h^2) (a von Mises weight, ~ the
    Gaussian in du for small du) and local slope in sin(du), du the angular difference."""
    at = theta if at is None else at
    du = theta[None, :] - at[:, None]
    w = np.exp((np.cos(du) - 1.0) / CIRCULAR_BANDWIDTH ** 2)
    return _local_linear(np.sin(du), w)


def smoother(p: ParamInfo, at: Optional[np.ndarray] = None) -> np.ndarray:
    if p.labels is not None:
        return group_matrix(p.labels)
    if p.kind == "circular":
        return circular_smoother(p.values, at)
    return linear_smoother(p.values, at)


def eta_squared(S: np.ndarray, d: np.ndarray, n_perm: int = PERMUTATIONS, seed: int = 0):
    """(eta^2, sd of the smoothed effect, permutation p-value) of effect d under smoother S."""
    d = np.asarray(d, dtype=float)
    var = float(np.var(d))
    if d.size < 3 or var == 0:
        return float("nan"), 0.0, float("nan")
    fit = S @ d
    eta = min(float(np.var(fit) / var), 1.0)  # a local-linear fit can overshoot a little
    rng = np.random.Generator(np.random.PCG64(seed))
    perm = np.argsort(rng.random((n_perm, d.size)), axis=1)
    null = np.var(d[perm] @ S.T, axis=1) / var
    p = (1.0 + float(np.sum(null >= eta - 1e-12 * abs(eta)))) / (n_perm + 1.0)
    return eta, float(np.std(fit)), p


# --- per-sample effects ------------------------------------------------------------------------

def per_sample_terms(a, metric: str):
    """(effects (kept samples x terms) with NaN rows where the metric is not finite in every
    variant, term names): main effects of a full factorial, else each variant minus the
    reference."""
    y = a.pairing.table(a.res, a.res.metrics[metric])
    ok = np.all(np.isfinite(y), axis=1)
    if a.design.full_factorial:
        terms = [t for t in a.design.terms(max_order=1)]
        names = [a.design.term_name(t) for t in terms]
        eff = np.full((y.shape[0], len(terms)), np.nan)
        if ok.any():
            eff[ok] = st.per_sample_effects(y[ok], a.design, terms)
        return eff, names
    if a.reference is None:
        return np.zeros((y.shape[0], 0)), []
    others = [v for v in range(y.shape[1]) if v != a.reference]
    eff = y[:, others] - y[:, [a.reference]]
    eff[~ok] = np.nan
    return eff, [a.res.variant_names[v] for v in others]


def t_interval(x: np.ndarray, level: float):
    """(mean, low, high) with the Student t interval; NaN interval below 2 values."""
    x = x[np.isfinite(x)]
    if x.size == 0:
        return float("nan"), float("nan"), float("nan")
    m = float(x.mean())
    if x.size < 2:
        return m, float("nan"), float("nan")
    half = float(sps.t.ppf(0.5 + level / 2, x.size - 1) * x.std(ddof=1) / np.sqrt(x.size))
    return m, m - half, m + half


@dataclass
class Modulation:
    metric: str
    term: str
    parameter: str
    kind: str
    eta2: float
    amplitude: float  # sd of the smoothed effect, in the metric's units
    p_value: float
    n: int


@dataclass
class GridCell:
    metric: str
    term: str
    point: Dict[str, str]  # grid parameter -> value label
    n: int
    mean: float
    low: float
    high: float


def analyse(a, metrics: Sequence[str], level: float, n_perm: int = PERMUTATIONS):
    """(modulations sorted by eta^2 within each metric and term, grid cells, param infos)."""
    infos = param_infos(a.res, a.pairing)
    if not infos:
        return [], [], infos
    gnames = grid_names(infos)
    mods, cells = [], []
    for metric in metrics:
        if metric not in a.res.metrics:
            continue
        eff, terms = per_sample_terms(a, metric)
        ok = np.all(np.isfinite(eff), axis=1) if eff.size else np.zeros(0, bool)
        if ok.sum() < 3:
            continue
        for j, term in enumerate(terms):
            d = eff[ok, j]
            found = []
            for k, p in enumerate(infos):
                sub = ParamInfo(p.name, p.kind, p.values[ok],
                                [p.labels[i] for i in np.flatnonzero(ok)] if p.labels else None)
                if np.ptp(sub.values) == 0:
                    continue
                eta, amp, pv = eta_squared(smoother(sub), d, n_perm, seed=1000 + k)
                found.append(Modulation(metric, term, p.name, p.kind, eta, amp, pv, d.size))
            mods.extend(sorted(found, key=lambda m: -np.nan_to_num(m.eta2)))
            if gnames:
                keys = [tuple(next(p for p in infos if p.name == g).labels[i] for g in gnames)
                        for i in np.flatnonzero(ok)]
                for key in sorted(set(keys), key=lambda k: keys.index(k)):
                    mask = np.array([k == key for k in keys])
                    mean, lo, hi = t_interval(d[mask], level)
                    cells.append(GridCell(metric, term, dict(zip(gnames, key)), int(mask.sum()),
                                          mean, lo, hi))
    return mods, cells, infos

"""The statistics of the report: paired factor effects in a 2^k design, bootstrap intervals,
ANOVA variance shares, Sobol indices (Saltelli/Jansen) and Spearman rank correlations.

Everything is a pure function of arrays and a seed, so it can be tested on synthetic data with
known answers (tests/scripts/test_statistics.py) and used from a notebook.
Plain-words explanations of each statistic: docs/report.md.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np
from scipy import stats as sps

from . import io as rio

DEFAULT_BOOTSTRAP = 2000
DEFAULT_SEED = 20261213
DEFAULT_LEVEL = 0.95


# --- pairing runs by sample -------------------------------------------------------------------

@dataclass
class Pairing:
    """Runs arranged as a (sample x variant) table; only samples whose runs all succeeded."""

    samples: np.ndarray  # sample ids kept, ascending
    excluded: np.ndarray  # sample ids dropped because a run failed or is missing
    failed_runs: np.ndarray  # indices (into the Results arrays) of runs with status != ok
    row_of_run: np.ndarray  # for each run: row in the table, -1 when its sample is excluded

    def table(self, res: "rio.Results", values: np.ndarray) -> np.ndarray:
        out = np.full((self.samples.size, res.n_variants), np.nan)
        keep = self.row_of_run >= 0
        out[self.row_of_run[keep], res.variant_id[keep]] = values[keep]
        return out


def pair_by_sample(res: "rio.Results") -> Pairing:
    failed = np.flatnonzero(res.status != rio.STATUS_OK)
    all_samples = np.unique(res.sample_id)
    bad = set(res.sample_id[failed].tolist())
    # A sample with fewer runs than variants (not flown, or lost) cannot be paired either.
    counts = {s: c for s, c in zip(*np.unique(res.sample_id, return_counts=True))}
    bad |= {int(s) for s in all_samples if counts[s] != res.n_variants}
    kept = np.array([s for s in all_samples if int(s) not in bad], dtype=np.int64)
    index = {int(s): i for i, s in enumerate(kept)}
    row = np.array([index.get(int(s), -1) for s in res.sample_id], dtype=np.int64)
    return Pairing(kept, np.array(sorted(bad), dtype=np.int64), failed, row)


# --- bootstrap ---------------------------------------------------------------------------------

def bootstrap_indices(n: int, n_boot: int, seed: int) -> np.ndarray:
    """Resampling indices (n_boot x n), reproducible from the seed (numpy PCG64)."""
    rng = np.random.Generator(np.random.PCG64(seed))
    return rng.integers(0, n, size=(n_boot, n))


def percentile_ci(boot: np.ndarray, level: float) -> Tuple[np.ndarray, np.ndarray]:
    """Percentile interval of bootstrap replicates along axis 0."""
    alpha = (1.0 - level) / 2.0
    return np.quantile(boot, alpha, axis=0), np.quantile(boot, 1.0 - alpha, axis=0)


# Below this many samples a bootstrap interval is not meaningful (with 2 samples it has at
# most 3 distinct values): no interval and no p-value are given.
MIN_SAMPLES_FOR_CI = 5


def stratified_indices(strata: np.ndarray, n_boot: int, seed: int) -> np.ndarray:
    """Resampling indices (n_boot x n) that draw, within each stratum, as many rows as it has
    from its own rows only (grid points are fixed settings: only their random samples vary)."""
    strata = np.asarray(strata)
    rng = np.random.Generator(np.random.PCG64(seed))
    out = np.empty((n_boot, strata.size), dtype=np.int64)
    for g in np.unique(strata):
        rows = np.flatnonzero(strata == g)
        out[:, rows] = rows[rng.integers(0, rows.size, size=(n_boot, rows.size))]
    return out


def mean_with_ci(values: np.ndarray, n_boot: int = DEFAULT_BOOTSTRAP, seed: int = DEFAULT_SEED,
                 level: float = DEFAULT_LEVEL, strata: Optional[np.ndarray] = None):
    """Mean over rows of a (samples x terms) array, percentile bootstrap CI over samples, and the
    two-sided one-sample t-test p-value of mean == 0. With fewer than MIN_SAMPLES_FOR_CI rows the
    interval and p-value are NaN.

    strata (one label per row, e.g. the grid point): the bootstrap resamples within each stratum
    and the t statistic uses the stratified standard error (sum over strata of
    (n_g/N)^2 s_g^2/n_g, N - G degrees of freedom); a stratum with a single row has no
    within-stratum variation to measure, so then there is no interval either."""
    values = np.asarray(values, dtype=float)
    if values.ndim == 1:
        values = values[:, None]
    n = values.shape[0]
    mean = values.mean(axis=0) if n else np.full(values.shape[1], np.nan)
    nan = np.full(values.shape[1], np.nan)
    if n < MIN_SAMPLES_FOR_CI:
        return mean, nan, nan.copy(), nan.copy()
    if strata is not None:
        labels, counts = np.unique(np.asarray(strata), return_counts=True)
        if counts.min() < 2:
            return mean, nan, nan.copy(), nan.copy()
        idx = stratified_indices(np.asarray(strata), n_boot, seed)
        var = sum((c / n) ** 2 * values[np.asarray(strata) == g].var(axis=0, ddof=1) / c
                  for g, c in zip(labels, counts))
        se, df = np.sqrt(var), n - labels.size
    else:
        idx = bootstrap_indices(n, n_boot, seed)
        se, df = values.std(axis=0, ddof=1) / np.sqrt(n), n - 1
    boot = values[idx].mean(axis=1)
    lo, hi = percentile_ci(boot, level)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = mean / se
    p = np.where(se > 0, 2.0 * sps.t.sf(np.abs(t), df=df), np.where(mean == 0, 1.0, 0.0))
    return mean, lo, hi, p


# --- the 2^k factorial design ------------------------------------------------------------------

@dataclass
class Design:
    toggles: List[str]  # factors that vary between variants
    x: np.ndarray  # (variants x toggles) 0/1
    full_factorial: bool

    def terms(self, max_order: Optional[int] = None) -> List[Tuple[int, ...]]:
        k = len(self.toggles)
        top = k if max_order is None else min(k, max_order)
        return [c for m in range(1, top + 1) for c in itertools.combinations(range(k), m)]

    def term_name(self, term: Tuple[int, ...]) -> str:
        return ":".join(self.toggles[i] for i in term)


def design_of(variant_factors: Sequence[Dict[str, int]]) -> Design:
    toggles = [t for t in rio.TOGGLES
               if len({f.get(t, 0) for f in variant_factors}) > 1]
    x = np.array([[f.get(t, 0) for t in toggles] for f in variant_factors], dtype=int)
    x = x.reshape(len(variant_factors), len(toggles))
    combos = {tuple(r) for r in x}
    full = bool(toggles) and len(combos) == len(variant_factors) == 2 ** len(toggles)
    return Design(toggles, x, full)


def contrast_signs(design: Design, terms: Sequence[Tuple[int, ...]]) -> np.ndarray:
    """(variants x terms) +-1 codes: product over the term's factors of (2x - 1)."""
    pm = 2 * design.x - 1
    return np.stack([np.prod(pm[:, list(t)], axis=1) for t in terms], axis=1).astype(float)


def per_sample_effects(y: np.ndarray, design: Design, terms) -> np.ndarray:
    """Effect of each term in each sample from the 2^k contrasts of that sample's runs.

    Main effect = mean(y | factor on) - mean(y | factor off), averaged over the other factors.
    Two-factor interaction = (effect of A with B on) - (effect of A with B off), averaged over the
    rest ("difference of differences"; it is the coefficient of a*b in y = ... + c*a*b with 0/1
    factors). In general the order-m term is 2^m times the +-1 regression coefficient.
    """
    signs = contrast_signs(design, terms)
    coef = y @ signs / y.shape[1]
    scale = np.array([2.0 ** len(t) for t in terms])
    return coef * scale


def factorial_anova(y: np.ndarray, design: Design) -> Dict[str, float]:
    """Variance shares of a 2^k design replicated over samples (samples are blocks).

    Total sum of squares = samples (between-sample variation: parameters, turbulence)
    + one term per factor and interaction (from its contrast) + residual (factor x sample).
    Returns name -> share of the total; main effects and 2-factor interactions individually,
    higher-order interactions summed.
    """
    n, v = y.shape
    terms = design.terms()
    signs = contrast_signs(design, terms)
    coef = y @ signs / v  # (samples x terms) +-1 regression coefficients per sample
    beta = coef.mean(axis=0)
    grand = y.mean()
    ss_total = float(((y - grand) ** 2).sum())
    ss_samples = float(v * ((y.mean(axis=1) - grand) ** 2).sum())
    ss_terms = n * v * beta ** 2
    ss_resid = float(v * ((coef - beta) ** 2).sum())
    out: Dict[str, float] = {}
    higher = 0.0
    for t, ss in zip(terms, ss_terms):
        if len(t) <= 2:
            out[design.term_name(t)] = float(ss)
        else:
            higher += float(ss)
    if len(design.toggles) > 2:
        out["higher-order interactions"] = higher
    out["between samples"] = ss_samples
    out["residual (factor x sample)"] = ss_resid
    if ss_total <= 0:
        return {k: float("nan") for k in out}
    return {k: val / ss_total for k, val in out.items()}


def blocked_oneway_anova(y: np.ndarray) -> Dict[str, float]:
    """Variance shares for designs that are not full factorial: variants, samples, residual."""
    n, v = y.shape
    grand = y.mean()
    ss_total = float(((y - grand) ** 2).sum())
    ss_var = float(n * ((y.mean(axis=0) - grand) ** 2).sum())
    ss_smp = float(v * ((y.mean(axis=1) - grand) ** 2).sum())
    out = {"variant": ss_var, "between samples": ss_smp,
           "residual (variant x sample)": max(ss_total - ss_var - ss_smp, 0.0)}
    if ss_total <= 0:
        return {k: float("nan") for k in out}
    return {k: val / ss_total for k, val in out.items()}


@dataclass
class EffectRow:
    metric: str
    term: str
    kind: str  # main | interaction | variant_vs_reference
    effect: float
    ci_low: float
    ci_high: float
    p_value: float
    share: float
    n_samples: int
    units: str

    def significant(self) -> bool:
        return bool(np.isfinite(self.ci_low) and (self.ci_low > 0 or self.ci_high < 0))


def factor_effects(y_table: np.ndarray, design: Design, reference: Optional[int], metric: str,
                   units: str = "", variant_names: Sequence[str] = (),
                   n_boot: int = DEFAULT_BOOTSTRAP, seed: int = DEFAULT_SEED,
                   level: float = DEFAULT_LEVEL, strata: Optional[np.ndarray] = None
                   ) -> Tuple[List[EffectRow], Dict[str, float], int]:
    """Effect rows (sorted by influence) and variance shares of one metric.

    Full factorial: main effects and 2-factor interactions from the contrasts. Otherwise: each
    variant minus the reference variant, paired by sample.
    """
    finite = np.all(np.isfinite(y_table), axis=1)
    y = y_table[finite]
    strata = None if strata is None else np.asarray(strata)[finite]
    n = y.shape[0]
    rows: List[EffectRow] = []
    if n == 0:
        return rows, {}, 0
    if design.full_factorial:
        terms = design.terms(max_order=2)
        eff = per_sample_effects(y, design, terms)
        mean, lo, hi, p = mean_with_ci(eff, n_boot, seed, level, strata)
        shares = factorial_anova(y, design)
        for j, t in enumerate(terms):
            name = design.term_name(t)
            rows.append(EffectRow(metric, name, "main" if len(t) == 1 else "interaction",
                                  float(mean[j]), float(lo[j]), float(hi[j]), float(p[j]),
                                  shares.get(name, float("nan")), n, units))
    else:
        shares = blocked_oneway_anova(y)
        if reference is not None:
            others = [v for v in range(y.shape[1]) if v != reference]
            diffs = y[:, others] - y[:, [reference]]
            mean, lo, hi, p = mean_with_ci(diffs, n_boot, seed, level, strata)
            for j, v in enumerate(others):
                name = variant_names[v] if v < len(variant_names) else f"variant_{v}"
                rows.append(EffectRow(metric, name, "variant_vs_reference", float(mean[j]),
                                      float(lo[j]), float(hi[j]), float(p[j]),
                                      float("nan"), n, units))
    rows.sort(key=lambda r: -_influence(r))
    return rows, shares, n


def _influence(row: EffectRow) -> float:
    if np.isfinite(row.share):
        return row.share
    return abs(row.effect) if np.isfinite(row.effect) else -1.0


# --- Sobol indices (Saltelli design) -----------------------------------------------------------

@dataclass
class SaltelliLayout:
    """Where A, B and AB_i sit among the samples of a saltelli design.

    interleaved (the engine's order, docs/studies.md): for base row i, samples i(k+2) + m are
    m = 0: A_i, m = 1..k: AB^(m)_i, m = k+1: B_i. blocked: A (N rows), B (N), AB_1 (N), ...
    """

    n_base: int
    order: List[int]  # order[i] = column (parameter) taken from B in AB_i
    interleaved: bool

    def blocks(self, y: np.ndarray):
        """(yA (N,), yB (N,), yAB (k, N)) from a per-sample array (leading axis = sample)."""
        n, k = self.n_base, len(self.order)
        y = np.asarray(y)[: n * (k + 2)]
        if self.interleaved:
            m = y.reshape((n, k + 2) + y.shape[1:])
            return m[:, 0], m[:, k + 1], np.moveaxis(m[:, 1:k + 1], 1, 0)
        b = y.reshape((k + 2, n) + y.shape[1:])
        return b[0], b[1], b[2:]


def _check_layout(p: np.ndarray, layout: SaltelliLayout) -> Optional[SaltelliLayout]:
    a, b, ab = layout.blocks(p)
    k = p.shape[1]
    order = []
    for i in range(k):
        same_a = np.all(ab[i] == a, axis=0)
        same_b = np.all(ab[i] == b, axis=0)
        swapped = [j for j in range(k) if same_b[j] and not same_a[j]]
        if len(swapped) != 1 or int(np.sum(~same_a)) != 1:
            return None
        order.append(swapped[0])
    if sorted(order) != list(range(k)):
        return None
    return SaltelliLayout(layout.n_base, order, layout.interleaved)


def detect_saltelli(p: np.ndarray) -> Optional[SaltelliLayout]:
    """Check that the per-sample parameter matrix (samples x k) is a Saltelli design, interleaved
    or blocked, with every AB_i equal to A except one column taken from B; find which column
    each AB_i swaps (so the order of the parameters in the file does not matter). None if not."""
    n_rows, k = p.shape
    if k == 0 or n_rows % (k + 2) or n_rows // (k + 2) < 2:
        return None
    n = n_rows // (k + 2)
    for interleaved in (True, False):
        found = _check_layout(p, SaltelliLayout(n, list(range(k)), interleaved))
        if found is not None:
            return found
    return None


def sobol_from_blocks(ya: np.ndarray, yb: np.ndarray, yab: np.ndarray):
    """First-order (Saltelli 2010) and total (Jansen 1999) indices.

    ya, yb: (N,) outputs on A and B; yab: (k x N) outputs on AB_i. Arrays may carry a leading
    bootstrap axis: (..., N) and (..., k, N).
    """
    both = np.concatenate([ya, yb], axis=-1)
    var = np.var(both, axis=-1, ddof=1)[..., None]
    # Centre on the mean over A and B first: the S1 estimator is shift-invariant in expectation
    # but its variance grows with mean^2/variance (energies of hundreds of J varying by a few J).
    centre = np.mean(both, axis=-1, keepdims=True)
    ya, yb, yab = ya - centre, yb - centre, yab - centre[..., None, :]
    first = np.mean(yb[..., None, :] * (yab - ya[..., None, :]), axis=-1)
    total = 0.5 * np.mean((ya[..., None, :] - yab) ** 2, axis=-1)
    with np.errstate(divide="ignore", invalid="ignore"):
        return first / var, total / var


def sobol_indices(ya, yb, yab, n_boot: int = DEFAULT_BOOTSTRAP, seed: int = DEFAULT_SEED,
                  level: float = DEFAULT_LEVEL):
    """Indices with percentile bootstrap intervals (resampling the N base rows jointly)."""
    ya, yb, yab = (np.asarray(a, dtype=float) for a in (ya, yb, yab))
    s1, st = sobol_from_blocks(ya, yb, yab)
    idx = bootstrap_indices(ya.size, n_boot, seed)
    b1, bt = sobol_from_blocks(ya[idx], yb[idx], np.moveaxis(yab[:, idx], 0, 1))
    (l1, h1), (lt, ht) = percentile_ci(b1, level), percentile_ci(bt, level)
    return {"S1": s1, "S1_low": l1, "S1_high": h1, "ST": st, "ST_low": lt, "ST_high": ht}


# --- rank correlation --------------------------------------------------------------------------

def spearman_with_ci(x: np.ndarray, y: np.ndarray, level: float = DEFAULT_LEVEL):
    """Spearman's rho, its p-value, and a Fisher-z interval with the Fieller-Hartley-Pearson
    standard error 1.06/sqrt(n-3) (an approximation; adequate for n >= 10)."""
    ok = np.isfinite(x) & np.isfinite(y)
    x, y = x[ok], y[ok]
    n = x.size
    if n < 4 or np.ptp(x) == 0 or np.ptp(y) == 0:
        return float("nan"), float("nan"), float("nan"), float("nan"), n
    rho, p = sps.spearmanr(x, y)
    z = np.arctanh(np.clip(rho, -0.999999, 0.999999))
    half = sps.norm.ppf(0.5 + level / 2) * 1.06 / np.sqrt(n - 3)
    return float(rho), float(p), float(np.tanh(z - half)), float(np.tanh(z + half)), n

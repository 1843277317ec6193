"""Run every analysis of the report on one results file; the output is plain data that the
tables, figures and HTML render (so a notebook can use it too)."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Dict, List, Optional, Sequence

import numpy as np

from . import inert as rinert
from . import io as rio
from . import morris
from . import paper
from . import parameters
from . import probability
from . import statistics as st
from . import wind


@dataclass
class Analysis:
    res: "rio.Results"
    pairing: "st.Pairing"
    design: "st.Design"
    reference: Optional[int]
    effects: List["st.EffectRow"]
    shares: Dict[str, Dict[str, float]]  # metric -> term -> share of variance
    used_samples: Dict[str, int]  # metric -> samples in its paired analysis
    sensitivity_method: Optional[str]  # "sobol" | "spearman" | None
    sensitivity: List[dict]
    table1: Optional["paper.Table1"]
    inertia: List["paper.InertiaComparison"]
    wind_spec: "wind.WindSpec"  # the study's base wind
    sample_wind_spec: Optional["wind.WindSpec"]  # the trajectory sample's (parameters applied)
    wind_check: Optional[dict]
    e_rotor_check: Optional[dict]
    trajectory_sample: Optional[int]
    settings: dict
    notes: List[str] = field(default_factory=list)
    modulations: List["parameters.Modulation"] = field(default_factory=list)
    grid_cells: List["parameters.GridCell"] = field(default_factory=list)
    param_infos: List["parameters.ParamInfo"] = field(default_factory=list)
    probabilities: List["probability.ProbabilityRow"] = field(default_factory=list)
    thresholds: List["probability.Threshold"] = field(default_factory=list)
    strata: Optional[np.ndarray] = None  # grid point of each kept sample (grid studies)
    # Parameters no variant's flight depends on (inert.py): left out of every parameter analysis
    # (res.params and res.param_pointers hold only the others; all_params every one, name ->
    # pointer, for the listing).
    inert: "rinert.InertCheck" = field(default_factory=lambda: rinert.InertCheck())
    all_params: Dict[str, str] = field(default_factory=dict)
    # Morris screening rows (morris.analyse), empty unless the study used the morris design.
    morris: List[dict] = field(default_factory=list)


def _per_sample_params(res: "rio.Results"):
    """(sample ids ascending, samples x params matrix, param names) from each sample's first run."""
    samples, first = np.unique(res.sample_id, return_index=True)
    names = sorted(res.params)
    p = np.stack([res.params[n][first] for n in names], axis=1) if names else \
        np.zeros((samples.size, 0))
    return samples, p, names


def _grid_names(res, names) -> List[str]:
    specs = res.study.get("parameters", []) if isinstance(res.study, dict) else []
    grid = {sp.get("name") for sp in specs if isinstance(sp, dict) and "grid" in sp}
    return [n for n in names if n in grid]


def _saltelli_blocks(res, samples, p, names):
    """For a saltelli study: (layout over the random columns, [(label, first sample, rows)] per
    grid point) -- docs/studies.md: sample = grid_index * rows + row and every grid point sees
    the same design rows. None when the file does not have that structure."""
    if not samples.size or not np.array_equal(samples, np.arange(samples.size)):
        return None
    grid = _grid_names(res, names)
    rand = [i for i, n in enumerate(names) if n not in grid]
    gcols = [names.index(n) for n in grid]
    n_grid = len({tuple(r) for r in p[:, gcols]}) if gcols else 1
    if not rand or samples.size % n_grid:
        return None
    rows = samples.size // n_grid
    layout = st.detect_saltelli(p[:rows][:, rand])
    if layout is None or layout.n_base * (len(rand) + 2) != rows:
        return None
    blocks = []
    for g in range(n_grid):
        block = p[g * rows:(g + 1) * rows]
        if not np.array_equal(block[:, rand], p[:rows][:, rand]) or (
                gcols and np.ptp(block[:, gcols], axis=0).max() > 0):
            return None
        label = ", ".join(f"{names[c]}={block[0, c]:g}" for c in gcols)
        blocks.append((label, g * rows, rows))
    order = [rand[i] for i in layout.order]  # AB_i swaps this column of the full matrix
    return st.SaltelliLayout(layout.n_base, order, layout.interleaved), blocks


def _ordered(res, name) -> bool:
    """False for a choice whose values are not numbers (its stored number is an index)."""
    values = res.choices(name)
    return values is None or all(isinstance(v, (int, float)) and not isinstance(v, bool)
                                 for v in values)


def _sensitivity(res, pairing, level, n_boot, seed, notes):
    if not res.params:
        return None, []
    sampling = res.study.get("sampling", {}) if isinstance(res.study, dict) else {}
    if isinstance(sampling, dict) and sampling.get("design") == "morris":
        return None, []  # screened by elementary effects instead (section "Morris screening")
    samples, p, names = _per_sample_params(res)
    wants_saltelli = isinstance(sampling, dict) and "saltelli" in {
        str(v) for v in sampling.values() if isinstance(v, str)}
    found = _saltelli_blocks(res, samples, p, names) if wants_saltelli else None
    if wants_saltelli and found is None:
        notes.append("The study asks for the saltelli design but the sampled parameters do not "
                      "have its structure (A, AB_i, B rows per base sample, repeated per grid "
                      "point; a sample may be missing); rank correlations are reported "
                      "instead of Sobol indices.")
    rows = []
    for v, vname in enumerate(res.variant_names):
        for metric in sorted(res.metrics):
            y_kept = pairing.table(res, res.metrics[metric])[:, v]
            y = np.full(samples.size, np.nan)
            y[np.searchsorted(samples, pairing.samples)] = y_kept
            if found is not None:
                layout, blocks = found
                for label, first, count in blocks:
                    ya, yb, yab = layout.blocks(y[first:first + count])
                    ok = np.all(np.isfinite(np.vstack([ya, yb, yab])), axis=0)
                    if ok.sum() < 4 or np.var(np.concatenate([ya[ok], yb[ok]])) == 0:
                        continue
                    out = st.sobol_indices(ya[ok], yb[ok], yab[:, ok], n_boot, seed, level)
                    for i, col in enumerate(layout.order):
                        rows.append({"variant": vname, "grid": label, "metric": metric,
                                     "parameter": names[col],
                                     "pointer": res.param_pointers.get(names[col], ""),
                                     "method": "sobol", "n_base": int(ok.sum()),
                                     **{key: float(val[i]) for key, val in out.items()}})
            else:
                for col, pname in enumerate(names):
                    if not _ordered(res, pname):
                        continue  # a choice of strings or objects: a category, not a rank
                    rho, pv, lo, hi, n = st.spearman_with_ci(p[:, col], y, level)
                    if not np.isfinite(rho):
                        continue
                    rows.append({"variant": vname, "grid": "", "metric": metric,
                                 "parameter": pname,
                                 "pointer": res.param_pointers.get(pname, ""),
                                 "method": "spearman", "rho": rho, "rho_low": lo,
                                 "rho_high": hi, "p_value": pv, "n": n})
    method = "sobol" if found is not None else "spearman"
    key = "ST" if method == "sobol" else "rho"
    rows.sort(key=lambda r: (r["variant"], r["grid"], r["metric"], -abs(r[key])))
    return method, rows


def sensitivity_variant(a) -> Optional[str]:
    """The variant whose sensitivity the report shows: the one with the most factors on."""
    names = {r["variant"] for r in a.sensitivity}
    if not names:
        return None
    order = sorted(range(a.res.n_variants), key=lambda v: -sum(a.res.variant_factors()[v].values()))
    return next(a.res.variant_names[v] for v in order if a.res.variant_names[v] in names)


def _trajectory_sample(res) -> Optional[int]:
    return min(res.trajectories) if res.trajectories else None


def _wind_check(res, spec, sample):
    if sample is None:
        return None
    full = paper.find_variant(res, paper.E2_FACTORS, ("full",))
    names = sorted(res.trajectories[sample],
                   key=lambda v: (v != (res.variant_names[full] if full is not None else None), v))
    for vname in names:
        signals = res.trajectories[sample][vname]
        f = res.variant_factors()[res.variant_names.index(vname)] \
            if vname in res.variant_names else {}
        if not f.get("wind") or not {"t", "position", "wind_inertial"} <= set(signals):
            continue
        out = wind.check_stored_wind(signals["t"], signals["position"],
                                     signals["wind_inertial"], spec)
        if out is not None:
            return {"variant": vname, "sample": sample, "max_abs_diff": out[0], "points": out[1]}
    return None


def e_rotor_check(res, sample, reference):
    """Recompute e_rotor1..4 from the stored (decimated) rotor speeds by the trapezoid rule and
    compare with the engine's metrics, which use every integrator step: an independent check of
    the Table I metric. Agreement is to the decimation error (about 1e-3 relative), not bits."""
    if sample is None or reference is None or not all(m in res.metrics for m in paper.E_METRICS):
        return None
    signals = res.trajectories[sample]
    ref = res.variant_names[reference]
    if ref not in signals or "rotor_speed" not in signals[ref]:
        return None
    t, w_ref = signals[ref]["t"], signals[ref]["rotor_speed"]
    # Turbulence moves the rotor speeds within one decimation interval (and the kept points sit
    # at a fixed phase of the control period), so a decimated integral of a variant flown in
    # turbulent wind is not comparable: those variants are skipped, and said so.
    turbulent = wind.wind_spec({"base": res.sample_config(sample)}).turbulence
    factors = res.variant_factors()
    pairs, compared, skipped = [], [], []
    for v, name in enumerate(res.variant_names):
        sig = signals.get(name, {})
        if v == reference or "rotor_speed" not in sig or sig["rotor_speed"].shape != w_ref.shape:
            continue
        if turbulent and factors[v]["wind"]:
            skipped.append(name)
            continue
        run = np.flatnonzero((res.sample_id == sample) & (res.variant_id == v))
        if run.size != 1 or res.status[run[0]] != rio.STATUS_OK:
            continue
        recomputed = np.trapz((w_ref - sig["rotor_speed"]) ** 2, t, axis=0)
        stored = np.array([res.metrics[m][run[0]] for m in paper.E_METRICS])
        pairs.append((recomputed, stored))
        compared.append(name)
    if not compared:
        return None
    # Relative to each value, but never to less than 0.1 % of the largest compared value: a
    # variant that barely differs from the reference (e ~ 1e-5) would otherwise report its
    # decimation noise as a large relative error.
    floor = 1e-3 * max(float(np.max(np.abs(s))) for _, s in pairs)
    worst = max(float(np.max(np.abs(r - s) / np.maximum(np.abs(s), max(floor, 1e-300))))
                for r, s in pairs)
    return {"sample": sample, "variants": compared, "max_rel_diff": worst,
            "points": int(t.size), "skipped_turbulent": skipped}


# Metrics whose effects the report plots against the parameters (the rest are in the CSV files).
HEADLINE_METRICS = ("rms_velocity_error", "final_position_error", "max_tilt_deg", "energy_J",
                    "int_sq_position_dev", "e_rotor1", "command_chatter",
                    "saturated_update_fraction")


def grid_strata(res: "rio.Results", pairing) -> Optional[np.ndarray]:
    """The grid point of each kept sample (an integer label), or None without grid parameters."""
    infos = [p for p in parameters.param_infos(res, pairing) if p.kind == "grid"]
    if not infos or not pairing.samples.size:
        return None
    keys = list(zip(*(p.labels for p in infos)))
    index = {k: i for i, k in enumerate(dict.fromkeys(keys))}
    return np.array([index[k] for k in keys], dtype=np.int64)


def analyse(res: "rio.Results", n_boot: int = st.DEFAULT_BOOTSTRAP, seed: int = st.DEFAULT_SEED,
            level: float = st.DEFAULT_LEVEL,
            thresholds: Sequence["probability.Threshold"] = ()) -> Analysis:
    notes: List[str] = []
    # Inert parameters are not analysed: their values cannot explain any difference between runs,
    # so a correlation or a sensitivity index of one is noise at best.
    inert = rinert.check(res)
    all_params = {n: res.param_pointers.get(n, "") for n in res.params}
    full_res = res
    if inert.inert:
        res = dataclasses.replace(
            res, params={k: v for k, v in res.params.items() if k not in inert.inert},
            param_pointers={k: v for k, v in res.param_pointers.items() if k not in inert.inert})
        for name, why in inert.inert.items():
            notes.append(f"Parameter {name} is not analysed: {why} (the engine's verdict, from "
                         f"{inert.detail}).")
    elif inert.source is None:
        notes.append("Whether a parameter can change any flight was not checked: "
                     f"{inert.detail}. Every parameter is analysed.")
    pairing = st.pair_by_sample(res)
    design = st.design_of(res.variant_factors())
    reference = res.reference_variant()
    if not design.full_factorial:
        notes.append("The variants are not a full 2^k factorial of the toggles, so factor "
                     "effects are reported as each variant minus the reference variant "
                     f"({res.variant_names[reference] if reference is not None else 'none'}), "
                     "paired by sample.")
    strata = grid_strata(res, pairing)
    if strata is not None:
        notes.append("Grid study: the effect intervals resample the random samples within each "
                     "grid point (stratified bootstrap); grid points are fixed settings, never "
                     "resampled. With one sample per grid point there is no interval.")
    effects, shares, used = [], {}, {}
    for metric in sorted(res.metrics):
        y = pairing.table(res, res.metrics[metric])
        rows, sh, n = st.factor_effects(y, design, reference, metric,
                                        res.metric_units.get(metric, ""), res.variant_names,
                                        n_boot, seed, level, strata)
        used[metric] = n
        if n == 0:
            notes.append(f"Metric {metric}: no sample has finite values in every variant; "
                         "not analysed.")
            continue
        effects.extend(rows)
        shares[metric] = sh
    # On the full file: a saltelli design's blocks need every parameter's column; the inert
    # parameters' rows are then dropped.
    method, sens = _sensitivity(full_res, pairing, level, n_boot, seed, notes)
    sens = [r for r in sens if r["parameter"] not in inert.inert]
    if method is not None and not res.params:
        method, sens = None, []
    spec = wind.wind_spec(res.study)
    sample = _trajectory_sample(res)
    sample_spec = wind.wind_spec({"base": res.sample_config(sample)}) \
        if sample is not None else None
    check = _wind_check(res, sample_spec, sample)
    settings = {"bootstrap": n_boot, "seed": seed, "level": level}
    a = Analysis(res, pairing, design, reference, effects, shares, used, method, sens,
                 paper.table1(res, pairing, n_boot, seed),
                 paper.inertia_comparison(res, pairing), spec, sample_spec, check,
                 e_rotor_check(res, sample, reference), sample, settings, notes)
    a.modulations, a.grid_cells, a.param_infos = parameters.analyse(
        a, [m for m in res.metrics if m in HEADLINE_METRICS], level)
    a.thresholds = list(thresholds)
    a.strata = strata
    a.inert = inert
    a.all_params = all_params
    a.probabilities = probability.by_variant(res, a.thresholds, level)
    a.morris = [r for r in morris.analyse(full_res, n_boot, seed, level)
                if r["parameter"] not in inert.inert]
    return a

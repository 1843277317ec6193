"""The report's detail sections (runs, definitions, Table I, effect tables, variance shares,
sensitivity, wind, means, failure probabilities, parameters) as blocks for summary.build:
("p", text) | ("h3", text) | ("table", header, rows) | ("img", figure key) |
("details", summary line, [blocks]) -- collapsed in the HTML, a subsection in Markdown."""

from __future__ import annotations

from collections import Counter
from typing import Dict

import numpy as np

from . import analysis
from . import numbers
from . import paper
from . import statistics as st
from . import tables
from .tables import fmt

MAX_FAILURES_LISTED = 50


def _ci(lo, hi) -> str:
    return numbers.interval_only(lo, hi, na=f"n/a (< {st.MIN_SAMPLES_FOR_CI} samples)")


def no_interval_reason(a) -> str:
    """Why an effect has no interval: too few samples, or one sample per grid point."""
    strata = getattr(a, "strata", None)
    if strata is not None and strata.size and np.bincount(strata).min() < 2 and \
            a.pairing.samples.size >= st.MIN_SAMPLES_FOR_CI:
        return "n/a: one sample per grid point"
    return f"n/a: < {st.MIN_SAMPLES_FOR_CI} samples"


def effect_text(e, a=None) -> str:
    """'+0.0020745 [0.0020740, 0.0020750]': the estimate inside its interval, one precision."""
    na = no_interval_reason(a) if a is not None else f"n/a: < {st.MIN_SAMPLES_FOR_CI} samples"
    return numbers.with_interval(e.effect, e.ci_low, e.ci_high, signed=True, na=na)


def runs(a) -> list:
    res, pr = a.res, a.pairing
    counts = Counter(res.status_name(c) for c in res.status)
    factors = res.variant_factors()
    toggles = list(paper.SIMPLIFIED_FACTORS)
    vrows = [[name] + [factors[v][t] for t in toggles] +
             ["reference" if v == a.reference else ""] for v, name in enumerate(res.variant_names)]
    blocks = [("p", f"{res.n_runs} runs: {np.unique(res.sample_id).size} samples x "
                    f"{res.n_variants} variants. Design: "
                    + ("full 2^%d factorial of %s." % (len(a.design.toggles),
                                                       ", ".join(a.design.toggles))
                       if a.design.full_factorial else "not a full factorial "
                       "(effects are variant minus reference).")),
              ("details", f"{res.n_variants} variants and their factors",
               [("table", ["variant"] + toggles + ["role"], vrows)]),
              ("table", ["status", "runs"], sorted(counts.items()))]
    n_failed = pr.failed_runs.size
    text = (f"**Failed runs: {n_failed}.** Every sample with a failed (or missing) run is "
            f"excluded from the paired analysis: {pr.excluded.size} sample(s) excluded, "
            f"{pr.samples.size} kept.")
    if res.attrs.get("runs_not_done"):
        text += f" {res.attrs['runs_not_done']} run(s) not yet flown (incomplete file) ignored."
    blocks.append(("p", text))
    if n_failed:
        rows = tables.failure_rows(a)
        inner = [("table", tables.FAILURE_HEADER, rows[:MAX_FAILURES_LISTED])]
        if n_failed > MAX_FAILURES_LISTED:
            inner.append(("p", f"... {n_failed - MAX_FAILURES_LISTED} more in failures.csv."))
        inner.append(("p", "Excluded sample ids: " + ", ".join(map(str, pr.excluded[:200]))))
        blocks.append(("details", f"the {n_failed} failed run(s)", inner))
    return blocks


def definitions(a) -> list:
    res = a.res
    kinds = {p.name: p.kind for p in a.param_infos}
    blocks = [("details", f"{len(res.metrics)} metrics: units and definitions",
               [("table", ["metric", "units", "definition (from the file)"],
                 [[m, res.metric_units.get(m, ""), res.metric_definitions.get(m, "")]
                  for m in res.metrics])])]
    pointers = a.all_params or dict(res.param_pointers)
    names = list(pointers) or list(res.params)
    if names:
        def treated(n):
            if n in a.inert.inert:
                return "not analysed: cannot change any variant's flight"
            return kinds.get(n, "")
        blocks.append(("details", f"{len(names)} parameters: pointers and distributions",
                       [("table", ["parameter", "pointer", "distribution", "treated as"],
                         [[n, pointers.get(n, ""), res.param_describe.get(n, ""),
                           treated(n)] for n in names])]))
    if not res.attrs.get("complete", 1):
        blocks.append(("p", "**This file is not complete** (an interrupted run or one shard): "
                            "the statistics cover only the runs in it."))
    return blocks


def decimation(a) -> str:
    outputs = a.res.study.get("outputs", {}) if isinstance(a.res.study, dict) else {}
    d = outputs.get("trajectory_decimation") if isinstance(outputs, dict) else None
    return f", every {d}th step" if d else ""


def table1(a) -> list:
    t = a.table1
    if t is None:
        return [("p", "Not applicable: the file lacks the simplified reference, the "
                      "gyro+centripetal (no friction) variant or the full variant, or e_rotor "
                      "metrics.")]
    rows = tables.table1_rows(t)
    if t.n_samples >= st.MIN_SAMPLES_FOR_CI:
        for k, r in enumerate(rows):
            r[1] = numbers.with_interval(t.e1[k], *t.e1_ci[:, k])
            r[3] = numbers.with_interval(t.e2[k], *t.e2_ci[:, k])
    c = a.e_rotor_check
    check = [] if c is None else [(
        "p", f"Cross-check of the metric: e_rotor1..4 recomputed here from the stored "
             f"rotor speeds of sample {c['sample']} ({c['points']} kept points"
             f"{decimation(a)}, trapezoid rule) differ from the engine's values (every "
             f"integrator step) by at most {100 * c['max_rel_diff']:.2g} % "
             f"({', '.join(c['variants'])}); the agreement is limited by the decimation "
             "(`quadmc rerun` keeps every step)."
             + (f" Not compared (turbulent wind, not resolved by the kept points): "
                f"{', '.join(c['skipped_turbulent'])}." if c["skipped_turbulent"] else ""))]
    blocks = [("p", f"e1 = e_rotor_k of variant **{t.e1_variant}**, e2 = of **{t.e2_variant}**, "
                    f"both against **{t.reference}** (units {t.units or 'as in the file'}; "
                    f"mean over {t.n_samples} sample(s)). The paper's numbers are as printed "
                    "in rows labelled 'e1 * 10^-3' and 'e2 * 10^-3' (the scaling is "
                    "ambiguous; the paper gives no controller gains), so the comparison is of "
                    f"the pattern. Source: {paper.SOURCE}."),
              ("table", tables.TABLE1_HEADER, rows),
              ("table", ["pattern", "ours", "paper", "check", "verdict"],
               [[c.name, c.ours, c.paper, c.rule, "reproduced" if c.passed else "NOT reproduced"]
                for c in t.checks])] + check
    if a.inertia:
        rows = [[c.label, ", ".join(f"{k}={v:g}" for k, v in c.inertia.items()), c.n_samples]
                + list(c.e1) + list(c.e2) + [c.ratio_24_13_e1] for c in a.inertia]
        blocks.append(("p", "Printed inertias (Ixx = Iyy = 0.081, Izz = 0.142: yaw about Y on a "
                            "small inertia) against the remapped symmetric vehicle (Ixx = Izz = "
                            "0.081, Iyy = 0.142), MODEL.md section 7:"))
        blocks.append(("table", ["inertia", "values kg m^2", "samples", "e1 r1", "e1 r2",
                                 "e1 r3", "e1 r4", "e2 r1", "e2 r2", "e2 r3", "e2 r4",
                                 "e1 (2,4)/(1,3)"], rows))
    else:
        blocks.append(("p", "Printed vs remapped inertia: not in this file (run "
                            "studies/inertia-sweep.json for it)."))
    return blocks


def effects(a) -> list:
    """Per-metric effect tables, each collapsed; the most influential term per metric shown."""
    if not a.effects:
        return [("p", "No effects: no metric has a complete paired sample.")]
    by_metric: Dict[str, list] = {}
    for e in a.effects:
        by_metric.setdefault(e.metric, []).append(e)
    level = a.settings["level"]
    top = [[m, rows[0].term, effect_text(rows[0], a), 100 * rows[0].share, rows[0].units]
           for m, rows in by_metric.items()]
    top.sort(key=lambda r: -np.nan_to_num(r[3]))
    blocks = [("details", f"Most influential term of each of the {len(top)} metrics",
               [("table", ["metric", "term", f"effect [{level:.0%} interval]",
                           "variance share %", "units"], top)])]
    for m, rows in by_metric.items():
        blocks.append(("details", f"{m} [{rows[0].units or '-'}]: {len(rows)} terms, "
                                  f"{rows[0].n_samples} samples",
                       [("table", ["term", "kind", f"effect [{level:.0%} interval]", "p",
                                   "share %"],
                         [[e.term, e.kind, effect_text(e, a), e.p_value, 100 * e.share]
                          for e in rows])]))
    return blocks


def shares(a) -> list:
    if not a.shares:
        return []
    terms = sorted({t for s in a.shares.values() for t in s},
                   key=lambda t: -sum(np.nan_to_num(s.get(t, 0)) for s in a.shares.values()))
    rows = [[m] + [100 * a.shares[m].get(t, np.nan) for t in terms] for m in sorted(a.shares)]
    return [("p", "Share of the total variance of each metric (in %) explained by each factor "
                  "and interaction (ANOVA of the 2^k design with samples as blocks; the shares "
                  "of a row sum to 100)."),
            ("img", "variance_shares"),
            ("details", f"Variance shares of {len(rows)} metrics (table)",
             [("table", ["metric"] + terms, rows)])]


def sensitivity(a) -> list:
    if not a.sensitivity_method:
        return [("p", "No varied continuous parameters in this study.")]
    if not a.sensitivity:
        return [("p", "No parameter/metric pair with variation to analyse.")]
    variant = analysis.sensitivity_variant(a)
    grid = a.sensitivity[0]["grid"]
    rows = [r for r in a.sensitivity if r["variant"] == variant and r["grid"] == grid]
    if a.sensitivity_method == "sobol":
        text = ("Sobol indices from the saltelli design: first order S1 (Saltelli 2010) = share "
                "of variance due to the parameter alone; total ST (Jansen 1999) = share including "
                "all its interactions. Percentile bootstrap over the base rows.")
        body = [[r["metric"], r["parameter"],
                 numbers.with_interval(r["S1"], r["S1_low"], r["S1_high"]),
                 numbers.with_interval(r["ST"], r["ST_low"], r["ST_high"]), r["n_base"]]
                for r in rows]
        header = ["metric", "parameter", "S1 [interval]", "ST [interval]", "N"]
    else:
        text = ("Spearman rank correlation of each metric with each sampled parameter (the "
                "study did not use the saltelli design); interval by Fisher z with standard "
                "error 1.06/sqrt(n-3).")
        body = [[r["metric"], r["parameter"],
                 numbers.with_interval(r["rho"], r["rho_low"], r["rho_high"]), r["p_value"],
                 r["n"]] for r in rows]
        header = ["metric", "parameter", "rho [interval]", "p", "n"]
    where = f" at grid point {grid}" if grid else ""
    return [("p", text + f" Shown for variant **{variant}**{where}; all variants (and grid "
                         "points) in sensitivity.csv."),
            ("img", "sensitivity"), ("details", f"{len(body)} rows (table)",
                                     [("table", header, body)])]


def morris_screening(a) -> list:
    """mu*, mu and sigma per parameter (morris.py), ranked by mu*, for the figure's variant and
    contrasts and its metrics; every row in morris.csv."""
    from . import figures_morris
    sampling = a.res.study.get("sampling", {})
    labels, metrics = figures_morris.shown(a), figures_morris.metrics_shown(a)
    rows = sorted((r for r in a.morris if r["of"] in labels and r["metric"] in metrics),
                  key=lambda r: (metrics.index(r["metric"]), labels.index(r["of"]),
                                 -r["mu_star"]))
    body = [[r["metric"], r["of"], r["parameter"],
             numbers.with_interval(r["mu_star"], r["mu_star_lo"], r["mu_star_hi"]),
             numbers.with_interval(r["mu"], r["mu_lo"], r["mu_hi"]),
             numbers.with_interval(r["sigma"], r["sigma_lo"], r["sigma_hi"]), r["trajectories"]]
            for r in rows]
    p = int(sampling.get("levels", 4))
    text = (f"Morris elementary effects: {sampling.get('samples')} trajectories of p = {p} "
            f"levels (grid step delta = {p // 2}/{p - 1}; optimisation pool "
            f"{sampling.get('pool') or 'none'}). mu* = mean |EE| ranks the parameters "
            "(Campolongo et al. 2007), mu = mean EE (its sign: the direction), sigma = their "
            "standard deviation (non-linear or interacting when comparable to mu*). Effects are "
            "in metric units per unit of the parameter's grid coordinate (its quantile from the "
            "first level to the last). Rows 'A - B' screen the factor effect: the elementary "
            "effects of the paired difference between variant A and the reference B. Intervals: "
            "percentile bootstrap over trajectories.")
    return [("p", text), ("img", "morris"),
            ("details", f"{len(body)} rows (table; all variants in morris.csv)",
             [("table", ["metric", "of", "parameter", "mu* [interval]", "mu [interval]",
                         "sigma [interval]", "trajectories"], body)])]


def wind(a) -> list:
    s = a.wind_spec
    blocks = [("p", "Gust sequence eq (18) recomputed in Python from the study "
                    f"(V_w0 = {s.initial_speed:g} m/s, steps (t0, Vm, d) = "
                    + ", ".join(f"({g[0]:g}, {g[1]:g}, {g[2]:g})" for g in s.gusts)
                    + f", V_max = {s.max_speed:g} m/s).")]
    c = a.wind_check
    if c is not None:
        blocks.append(("p", f"Independent check of the engine: stored |wind_inertial| of "
                            f"{c['variant']} (sample {c['sample']}) against eq (18) x eq (19) "
                            f"recomputed here at the stored altitude: max |difference| = "
                            f"{c['max_abs_diff']:.3g} m/s over {c['points']} points "
                            "(above 0.05 m)."))
    else:
        blocks.append(("p", "Engine wind not compared: no stored trajectory with the wind "
                            "factor on and wind_inertial, or turbulence is on."))
    return [("img", "fig4_gusts"), ("img", "fig5_profile")] + blocks


def means(a) -> list:
    rows = tables.variant_mean_rows(a)
    names = a.res.variant_names
    by_metric: Dict[str, list] = {}
    for m, units, v, mean, sd, n in rows:
        by_metric.setdefault(m, []).append(mean)
    body = [[m, a.res.metric_units.get(m, "")] + numbers.row(vals)
            for m, vals in by_metric.items()]
    return [("img", "distributions"),
            ("details", f"Mean of each metric per variant ({len(names)} variants; sd and "
                        "counts in variant_means.csv)",
             [("table", ["metric", "units"] + names, body)])]


def failure_probabilities(a) -> list:
    """Per event and variant: k of n runs, the estimate and its Clopper-Pearson interval."""
    rows = [r for r in a.probabilities if r.event != "failed (status not ok)" or
            any(x.events for x in a.probabilities if x.event == r.event)]
    if not rows:
        n = min((r.runs for r in a.probabilities), default=0)
        if not n:
            return []
        hi = max(r.cp_high for r in a.probabilities)
        return [("p", f"No run failed: per variant 0 of {n} or more runs, so the failure "
                      f"probability of a run is below {100 * hi:.2g} % (upper end of the "
                      f"{a.settings['level']:.0%} Clopper-Pearson interval). Name a threshold "
                      "with `--fail-if \"max_tilt_deg > 20\"` for the probability of exceeding "
                      "it.")]
    level = a.settings["level"]
    body = [[r.event, r.variant, f"{r.events} / {r.runs}",
             numbers.with_interval(r.estimate, r.cp_low, r.cp_high)] for r in rows]
    return [("p", "Probability that a run of each variant fails or exceeds a threshold: events / "
                  "runs, with the exact Clopper-Pearson interval (runs of different samples are "
                  "independent draws; Wilson intervals in failure_probabilities.csv). Threshold "
                  "rows count the runs that flew to the end (status ok)."),
            ("table", ["event", "variant", "runs", f"probability [{level:.0%} interval]"],
             body)]


def parameter_effects(a) -> list:
    """The ranking of parameters by how much they modulate each headline effect, the figures,
    and the per-grid-point table (collapsed)."""
    if not a.modulations and not a.grid_cells:
        return [("p", "No varied parameters: every sample flies the same configuration.")]
    blocks = [("p", "Each sample's paired effect (a factor on minus off, or a variant minus the "
                    "reference) plotted against the study's parameters. Grid points are fixed "
                    "settings: the interval at a point is a Student t interval over that point's "
                    "random samples, never a resample of grid points. Dispersed parameters get "
                    "a local-linear smoother (the wind direction on the circle), choices are "
                    "categories. eta^2 (0-1) is the share of the effect's sample-to-sample "
                    "variation that follows the parameter; p from 499 permutations."),
              ("img", "grid_effects"), ("img", "effect_vs_parameters"), ("img", "modulation")]
    ranked = {}
    for m in a.modulations:
        ranked.setdefault((m.metric, m.term), []).append(m)
    body = []
    for (metric, term), ms in ranked.items():
        units = a.res.metric_units.get(metric, "")
        body.append([metric, term] + ["; ".join(
            f"{x.parameter} {x.eta2:.2f} (p {x.p_value:.2g}, +-{fmt(x.amplitude, 2)} {units})"
            for x in ms)])
    blocks.append(("details", f"Parameters ranked by eta^2 for {len(body)} effect(s)",
                   [("table", ["metric", "term", "parameters by eta^2 (p, sd of the smoothed "
                               "effect)"], body)]))
    if a.grid_cells:
        gnames = list(a.grid_cells[0].point)
        rows = [[c.metric, c.term] + [c.point[g] for g in gnames] +
                [c.n, numbers.with_interval(c.mean, c.low, c.high, signed=True,
                                            na="one sample")] for c in a.grid_cells]
        blocks.append(("details", f"Effect per grid point ({len(rows)} rows, also in "
                                  "grid_effects.csv)",
                       [("table", ["metric", "term"] + gnames + ["samples", "effect [t interval]"],
                         rows)]))
    return blocks

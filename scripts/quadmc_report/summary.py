"""The report's content as a list of sections (paragraphs, tables, figures), rendered to
Markdown here and to HTML in html.py, so both always say the same thing."""

from __future__ import annotations

import os
from collections import Counter
from typing import Dict, List

import numpy as np

from . import analysis
from . import paper
from . import statistics as st
from . import tables
from .tables import fmt

MAX_FAILURES_LISTED = 50


def _ci(lo, hi) -> str:
    if np.isfinite(lo) and np.isfinite(hi):
        return f"[{fmt(lo)}, {fmt(hi)}]"
    return f"n/a (< {st.MIN_SAMPLES_FOR_CI} samples)"


def _header(a) -> list:
    res, s = a.res, a.settings
    at = res.attrs
    rows = [[k, str(at.get(k, ""))] for k in ("format", "format_version", "engine_version",
                                               "git_commit", "created_utc", "study_sha256", "seed")]
    rows.insert(0, ["file", os.path.abspath(res.path)])
    return [("p", f"Study **{res.study.get('name', '?')}**: {res.study.get('description', '')}"),
            ("table", ["item", "value"], rows),
            ("p", f"Intervals are {s['level']:.0%} percentile bootstrap intervals over samples "
                  f"({s['bootstrap']} resamples, numpy PCG64 seed {s['seed']}); "
                  "the p-values are two-sided t-tests of the paired mean against 0.")]


HEADLINE_METRICS = ("rms_velocity_error", "final_position_error", "max_tilt_deg", "energy_J",
                    "int_sq_position_dev", "e_rotor1")


def _findings(a) -> list:
    """A few plain sentences a reader can take away; every number is also in a table below."""
    items = []
    pr = a.pairing
    items.append(f"{a.res.n_runs} runs, {pr.failed_runs.size} failed; {pr.samples.size} "
                 f"sample(s) analysed, {pr.excluded.size} excluded because a run failed.")
    by_metric: Dict[str, list] = {}
    for e in a.effects:
        by_metric.setdefault(e.metric, []).append(e)
    for m in [m for m in HEADLINE_METRICS if m in by_metric]:
        parts = []
        for e in by_metric[m][:2]:
            share = f", {100 * e.share:.0f} % of its variance" if np.isfinite(e.share) else ""
            ci = f" {_ci(e.ci_low, e.ci_high)}" if np.isfinite(e.ci_low) else ""
            parts.append(f"{e.term} {e.effect:+.3g}{ci} {e.units}{share}")
        items.append(f"{m}: " + "; ".join(parts) + ".")
    if a.table1 is not None:
        items.append("Table I pattern: " + ", ".join(
            f"{c.name} {'reproduced' if c.passed else 'NOT reproduced'} ({fmt(c.ours, 3)} vs "
            f"paper {fmt(c.paper, 3)})" for c in a.table1.checks) + ".")
    if a.sensitivity_method == "sobol" and a.sensitivity:
        v = analysis.sensitivity_variant(a)
        for m in [m for m in HEADLINE_METRICS if any(r["metric"] == m for r in a.sensitivity)]:
            g = a.sensitivity[0]["grid"]
            best = max((r for r in a.sensitivity
                        if r["metric"] == m and r["variant"] == v and r["grid"] == g),
                       key=lambda r: r["ST"], default=None)
            if best is not None:
                items.append(f"{m} ({v}): most sensitive to {best['parameter']} "
                             f"(ST = {best['ST']:.2f}, S1 = {best['S1']:.2f}).")
    sat = analysis.saturated_runs(a.res)
    if sat and sat["runs"]:
        mostly = [v for v, (above, flown) in sat["per_variant"].items()
                  if flown and above > flown / 2]
        where = f" (most runs of {', '.join(mostly)})" if mostly else ""
        items.append(f"Motors at a voltage limit for more than "
                     f"{100 * analysis.SATURATION_SENSITIVE:.0f} % of the flight in {sat['runs']} "
                     f"of {sat['of']} runs{where}, for a median {100 * sat['median']:.0f} % of "
                     "it. Flights that long at a limit can depend on round-off at the last bit "
                     "(docs/metrics.md): read their intervals over samples, not single runs.")
    if a.wind_check is not None:
        items.append(f"Engine wind vs eq (18)-(19) recomputed in Python: max difference "
                     f"{a.wind_check['max_abs_diff']:.2g} m/s.")
    if a.e_rotor_check is not None:
        items.append(f"e_rotor metrics vs recomputed from the stored (decimated) rotor speeds: "
                     f"max relative difference {100 * a.e_rotor_check['max_rel_diff']:.2g} %.")
    return [("p", "- " + "\n- ".join(items))]


def _runs(a) -> list:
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
              ("table", ["variant"] + toggles + ["role"], vrows),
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
        blocks.append(("table", tables.FAILURE_HEADER, rows[:MAX_FAILURES_LISTED]))
        if n_failed > MAX_FAILURES_LISTED:
            blocks.append(("p", f"... {n_failed - MAX_FAILURES_LISTED} more in failures.csv."))
        blocks.append(("p", "Excluded sample ids: " + ", ".join(map(str, pr.excluded[:200]))))
    return blocks


def _definitions(a) -> list:
    res = a.res
    blocks = [("table", ["metric", "units", "definition (from the file)"],
               [[m, res.metric_units.get(m, ""), res.metric_definitions.get(m, "")]
                for m in sorted(res.metrics)])]
    if res.params:
        blocks.append(("table", ["parameter", "pointer", "distribution"],
                       [[n, res.param_pointers.get(n, ""), res.param_describe.get(n, "")]
                        for n in sorted(res.params)]))
    if not res.attrs.get("complete", 1):
        blocks.append(("p", "**This file is not complete** (an interrupted run or one shard): "
                            "the statistics cover only the runs in it."))
    return blocks


def _decimation(a) -> str:
    outputs = a.res.study.get("outputs", {}) if isinstance(a.res.study, dict) else {}
    d = outputs.get("trajectory_decimation") if isinstance(outputs, dict) else None
    return f", every {d}th step" if d else ""


def _table1(a) -> list:
    t = a.table1
    if t is None:
        return [("p", "Not applicable: the file lacks the simplified reference, the "
                      "gyro+centripetal (no friction) variant or the full variant, or e_rotor "
                      "metrics.")]
    rows = tables.table1_rows(t)
    if t.n_samples >= st.MIN_SAMPLES_FOR_CI:
        for k, r in enumerate(rows):
            r[1] = f"{fmt(t.e1[k])} {_ci(*t.e1_ci[:, k])}"
            r[3] = f"{fmt(t.e2[k])} {_ci(*t.e2_ci[:, k])}"
    c = a.e_rotor_check
    check = [] if c is None else [(
        "p", f"Cross-check of the metric: e_rotor1..4 recomputed here from the stored "
             f"rotor speeds of sample {c['sample']} ({c['points']} kept points"
             f"{_decimation(a)}, trapezoid rule) differ from the engine's values (every "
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


def _effects(a) -> list:
    if not a.effects:
        return [("p", "No effects: no metric has a complete paired sample.")]
    by_metric: Dict[str, list] = {}
    for e in a.effects:
        by_metric.setdefault(e.metric, []).append(e)
    top = [[m, rows[0].term, rows[0].effect, _ci(rows[0].ci_low, rows[0].ci_high),
            100 * rows[0].share, rows[0].units] for m, rows in sorted(by_metric.items())]
    top.sort(key=lambda r: -np.nan_to_num(r[4]))
    blocks = [("p", "Main effect = mean over samples (and over the other factors' settings) of "
                    "the metric with the factor on minus off; interaction A:B = effect of A with "
                    "B on minus with B off. Sorted by variance share (by |effect| when there is "
                    "no share)."),
              ("p", "Most influential term per metric:"),
              ("table", ["metric", "term", "effect", "interval", "variance share %", "units"],
               top)]
    for m, rows in sorted(by_metric.items()):
        blocks.append(("h3", f"{m} [{rows[0].units or '-'}], {rows[0].n_samples} samples"))
        blocks.append(("table", ["term", "kind", "effect", "interval", "p", "share %"],
                       [[e.term, e.kind, e.effect, _ci(e.ci_low, e.ci_high), e.p_value,
                         100 * e.share] for e in rows]))
    return blocks


def _shares(a) -> list:
    if not a.shares:
        return []
    terms = sorted({t for s in a.shares.values() for t in s},
                   key=lambda t: -sum(np.nan_to_num(s.get(t, 0)) for s in a.shares.values()))
    rows = [[m] + [100 * a.shares[m].get(t, np.nan) for t in terms] for m in sorted(a.shares)]
    return [("p", "Share of the total variance of each metric (in %) explained by each factor "
                  "and interaction (ANOVA of the 2^k design with samples as blocks; the shares "
                  "of a row sum to 100)."),
            ("table", ["metric"] + terms, rows), ("img", "variance_shares")]


def _sensitivity(a) -> list:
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
        body = [[r["metric"], r["parameter"], r["S1"], _ci(r["S1_low"], r["S1_high"]), r["ST"],
                 _ci(r["ST_low"], r["ST_high"]), r["n_base"]] for r in rows]
        header = ["metric", "parameter", "S1", "S1 interval", "ST", "ST interval", "N"]
    else:
        text = ("Spearman rank correlation of each metric with each sampled parameter (the "
                "study did not use the saltelli design); interval by Fisher z with standard "
                "error 1.06/sqrt(n-3).")
        body = [[r["metric"], r["parameter"], r["rho"], _ci(r["rho_low"], r["rho_high"]),
                 r["p_value"], r["n"]] for r in rows]
        header = ["metric", "parameter", "rho", "interval", "p", "n"]
    where = f" at grid point {grid}" if grid else ""
    return [("p", text + f" Shown for variant **{variant}**{where}; all variants (and grid "
                         "points) in sensitivity.csv."),
            ("table", header, body), ("img", "sensitivity")]


def _wind(a) -> list:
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
    blocks += [("img", "fig4_gusts"), ("img", "fig5_profile")]
    return blocks


def _means(a) -> list:
    rows = tables.variant_mean_rows(a)
    names = a.res.variant_names
    by_metric: Dict[str, list] = {}
    for m, units, v, mean, sd, n in rows:
        by_metric.setdefault(m, [m, units])
        by_metric[m].append(mean)
    return [("p", "Mean of each metric per variant over the analysed samples (sd and counts in "
                  "variant_means.csv):"),
            ("table", ["metric", "units"] + names, list(by_metric.values()))]


def build(a, figures: Dict[str, str]) -> List[tuple]:
    """[(title, blocks)], blocks: ("p", text) | ("h3", text) | ("table", header, rows) |
    ("img", figure key)."""
    traj = [("img", k) for k in ("fig7_velocities", "fig8_coordinates", "rotor_speeds",
                                  "rotor_speed_differences")]
    if a.trajectory_sample is None:
        traj = [("p", "No stored trajectories (the study keeps none; `quadmc rerun` writes "
                      "them).")]
    sections = [("quadmc factor-ablation report", _header(a)), ("Key findings", _findings(a)),
                ("Runs and failures", _runs(a)),
                ("Metrics and parameters", _definitions(a)),
                ("Table I: rotor-speed differences", _table1(a)),
                ("Factor effects", _effects(a) + [("img", "effects")]),
                ("Variance shares", _shares(a)),
                ("Continuous parameters", _sensitivity(a)),
                ("Wind model (Figs. 4-5)", _wind(a)),
                ("Trajectories (Figs. 7-8)", traj),
                ("Metric distributions", _means(a) + [("img", "distributions")])]
    if a.notes:
        sections.append(("Notes", [("p", n) for n in a.notes]))
    return [(title, [b for b in blocks if b[0] != "img" or b[1] in figures])
            for title, blocks in sections]


def to_markdown(sections, figures: Dict[str, str], outdir: str) -> str:
    out = []
    for i, (title, blocks) in enumerate(sections):
        out.append(("# " if i == 0 else "## ") + title)
        for b in blocks:
            if b[0] == "p":
                out.append(b[1])
            elif b[0] == "h3":
                out.append("### " + b[1])
            elif b[0] == "table":
                out.append(tables.markdown(b[1], b[2]))
            elif b[0] == "img":
                rel = os.path.relpath(figures[b[1]], outdir)
                out.append(f"![{b[1]}]({rel})")
        out.append("")
    return "\n\n".join(out).rstrip() + "\n"

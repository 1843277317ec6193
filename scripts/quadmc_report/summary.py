"""The report's content as a list of sections (paragraphs, tables, figures), rendered to
Markdown here and to HTML in html.py, so both always say the same thing."""

from __future__ import annotations

import os
from typing import Dict, List

import numpy as np

from . import analysis
from . import control
from . import numbers
from . import probability
from . import sections
from . import tables
from .tables import fmt


def _design(a) -> str:
    """One sentence of what the study varies, from the study itself."""
    res = a.res
    sampling = res.study.get("sampling", {}) if isinstance(res.study, dict) else {}
    kinds: Dict[str, list] = {}
    for p in a.param_infos:
        n_levels = len(set(p.labels)) if p.labels is not None else None
        kinds.setdefault(p.kind, []).append(f"{p.name} ({n_levels} values)" if n_levels
                                            else p.name)
    params = "; ".join(f"{k}: {', '.join(v)}" for k, v in kinds.items()) or "none"
    factors = (f"full 2^{len(a.design.toggles)} factorial of {', '.join(a.design.toggles)}"
               if a.design.full_factorial else
               f"{res.n_variants} variants compared with the reference "
               f"{res.variant_names[a.reference] if a.reference is not None else '(none)'}")
    design = sampling.get("design", "?") if isinstance(sampling, dict) else "?"
    return (f"Design: {np.unique(res.sample_id).size} samples ({design}) x {res.n_variants} "
            f"variants; factors: {factors}; parameters: {params}.")


def _header(a) -> list:
    res, s = a.res, a.settings
    at = res.attrs
    rows = [[k, str(at.get(k, ""))] for k in ("format", "format_version", "engine_version",
                                               "git_commit", "created_utc", "study_sha256", "seed")]
    rows.insert(0, ["file", os.path.abspath(res.path)])
    desc = res.study.get("description", "") if isinstance(res.study, dict) else ""
    return [("p", desc or "(the study has no description)"), ("p", _design(a)),
            ("p", f"Effect intervals are {s['level']:.0%} percentile bootstrap intervals over "
                  f"samples ({s['bootstrap']} resamples, numpy PCG64 seed {s['seed']}); the "
                  "p-values are two-sided t-tests of the paired mean against 0 "
                  "(docs/report.md)."),
            ("details", "file provenance", [("table", ["item", "value"], rows)])]


HEADLINE_METRICS = analysis.HEADLINE_METRICS


def _probability_findings(a) -> list:
    out = []
    level = a.settings["level"]
    events = list(dict.fromkeys(r.event for r in a.probabilities))
    for ev in events:
        rows = [r for r in a.probabilities if r.event == ev]
        k, n = sum(r.events for r in rows), sum(r.runs for r in rows)
        if ev == probability.FAILED and not k:
            continue
        worst = max(rows, key=lambda r: r.estimate if r.runs else -1)
        out.append(f"P({ev}): {k} of {n} runs; highest in {worst.variant}, "
                   f"{numbers.with_interval(worst.estimate, worst.cp_low, worst.cp_high)} "
                   f"({level:.0%} Clopper-Pearson).")
    return out


def _morris_findings(a) -> list:
    """For a morris study: the three parameters of largest mu* of the first headline metric,
    for the reference variant and each factor contrast."""
    from . import figures_morris
    metrics = figures_morris.metrics_shown(a)
    if not metrics:
        return []
    out = []
    for label in figures_morris.shown(a):
        rows = sorted((r for r in a.morris if r["of"] == label and r["metric"] == metrics[0]),
                      key=lambda r: -r["mu_star"])[:3]
        if rows and rows[0]["mu_star"] > 0:
            out.append(f"Morris screening of {metrics[0]} ({label}): largest mu* "
                       + ", ".join(f"{r['parameter']} {fmt(r['mu_star'], 3)} "
                                   f"[{fmt(r['mu_star_lo'], 2)}, {fmt(r['mu_star_hi'], 2)}]"
                                   for r in rows) + f" {rows[0]['units']} per grid unit.")
    return out


def _findings(a) -> list:
    """A few plain sentences a reader can take away; every number is also in a table below."""
    items = []
    pr = a.pairing
    items.append(f"{a.res.n_runs} runs, {pr.failed_runs.size} failed; {pr.samples.size} "
                 f"sample(s) analysed, {pr.excluded.size} excluded because a run failed.")
    items.extend(_probability_findings(a))
    if a.inert.inert:
        items.append("Not analysed, because no variant's flight depends on them: "
                     + "; ".join(f"{n} ({why.split(': ', 1)[-1].split(';')[0]})"
                                 for n, why in a.inert.inert.items()) + ".")
    by_metric: Dict[str, list] = {}
    for e in a.effects:
        by_metric.setdefault(e.metric, []).append(e)
    mods = {}
    for x in a.modulations:
        mods.setdefault((x.metric, x.term), x)  # sorted: the first is the strongest
    for m in [m for m in HEADLINE_METRICS if m in by_metric]:
        parts = []
        for e in by_metric[m][:2]:
            share = f", {100 * e.share:.0f} % of its variance" if np.isfinite(e.share) else ""
            parts.append(f"{e.term} {sections.effect_text(e, a)} {e.units}{share}")
        top = mods.get((m, by_metric[m][0].term))
        if top is not None and top.p_value < 0.05 and top.eta2 >= 0.1:
            parts.append(f"the {by_metric[m][0].term} effect varies most with {top.parameter} "
                         f"(eta^2 {top.eta2:.2f})")
        items.append(f"{m}: " + "; ".join(parts) + ".")
    items.extend(_morris_findings(a))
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
    for sentence in (control.saturation_sentence(a.res), control.chatter_sentence(a.res)):
        if sentence:
            items.append(sentence)
    if a.wind_check is not None:
        items.append(f"Engine wind vs eq (18)-(19) recomputed in Python: max difference "
                     f"{a.wind_check['max_abs_diff']:.2g} m/s.")
    if a.e_rotor_check is not None:
        items.append(f"e_rotor metrics vs recomputed from the stored (decimated) rotor speeds: "
                     f"max relative difference {100 * a.e_rotor_check['max_rel_diff']:.2g} %.")
    return [("p", "- " + "\n- ".join(items))]


def _title(a) -> str:
    name = a.res.study.get("name", "") if isinstance(a.res.study, dict) else ""
    return f"{name or 'quadmc study'}: quadmc report"


def build(a, figures: Dict[str, str]) -> List[tuple]:
    """[(title, blocks)], blocks as in sections.py. Key findings first, then the figures with
    their tables collapsed, then the run lists and definitions; sections that do not apply to
    the study (Table I without its variants, the wind model without wind) are left out."""
    traj = [("img", k) for k in ("fig7_velocities", "fig8_coordinates", "rotor_speeds",
                                  "rotor_speed_differences")]
    if a.trajectory_sample is None:
        traj = [("p", "No stored trajectories (the study keeps none; `quadmc rerun` writes "
                      "them).")]
    probs = sections.failure_probabilities(a)
    sections_ = [(_title(a), _header(a)), ("Key findings", _findings(a)),
                 ("Factor effects", [("img", "effects")] + sections.effects(a))]
    if a.param_infos:
        sections_.append(("Effects against parameters", sections.parameter_effects(a)))
    if probs:
        sections_.append(("Failure probabilities", probs))
    sections_.append(("Trajectories", traj))
    if any(f.get("wind") for f in a.res.variant_factors()):
        sections_.append(("Wind model (Figs. 4-5)", sections.wind(a)))
    if a.table1 is not None:
        sections_.append(("Table I: rotor-speed differences", sections.table1(a)))
    sections_ += [("Variance shares", sections.shares(a))]
    if a.sensitivity_method:
        sections_.append(("Sensitivity to the sampled parameters", sections.sensitivity(a)))
    if a.morris:
        sections_.append(("Morris screening", sections.morris_screening(a)))
    sections_ += [("Metric distributions", sections.means(a)),
                  ("Runs and failures", sections.runs(a)),
                  ("Metrics and parameters", sections.definitions(a))]
    if a.notes:
        sections_.append(("Notes", [("p", n) for n in a.notes]))
    return [(title, _keep(blocks, figures)) for title, blocks in sections_]


def _keep(blocks, figures):
    out = []
    for b in blocks:
        if b[0] == "img" and b[1] not in figures:
            continue
        out.append(("details", b[1], _keep(b[2], figures)) if b[0] == "details" else b)
    return out


def _blocks_md(blocks, figures: Dict[str, str], outdir: str) -> str:
    out = []
    for b in blocks:
        if b[0] == "p":
            out.append(b[1])
        elif b[0] == "h3":
            out.append("### " + b[1])
        elif b[0] == "table":
            out.append(tables.markdown(b[1], b[2]))
        elif b[0] == "img":
            out.append(f"![{b[1]}]({os.path.relpath(figures[b[1]], outdir)})")
        elif b[0] == "details":
            out.append(_blocks_md([("h3", b[1])] + b[2], figures, outdir))
    return "\n\n".join(out)


def to_markdown(sections, figures: Dict[str, str], outdir: str) -> str:
    out = []
    for i, (title, blocks) in enumerate(sections):
        out.append(("# " if i == 0 else "## ") + title)
        out.append(_blocks_md(blocks, figures, outdir))
        out.append("")
    return "\n\n".join(out).rstrip() + "\n"

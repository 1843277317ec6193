"""Tables of the report: CSV files (effects, variance shares, sensitivity, failures) and the
same content as lists of rows for the Markdown and HTML renderers."""

from __future__ import annotations

import csv
import os
from typing import List, Sequence

import numpy as np

from . import paper


def fmt(x, digits: int = 4) -> str:
    if x is None:
        return ""
    if isinstance(x, (int, np.integer)):
        return str(int(x))
    if isinstance(x, (float, np.floating)):
        if not np.isfinite(x):
            return "nan" if np.isnan(x) else ("inf" if x > 0 else "-inf")
        return f"{x:.{digits}g}"
    return str(x)


def display(x, digits: int = 4) -> str:
    """fmt for people: an undefined value (NaN) shows as a dash."""
    text = fmt(x, digits)
    return "-" if text == "nan" else text


def write_csv(path: str, header: Sequence[str], rows: List[Sequence]) -> str:
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(header)
        for r in rows:
            w.writerow([fmt(v, 10) if isinstance(v, (float, np.floating)) else v for v in r])
    return path


EFFECT_HEADER = ["metric", "units", "term", "kind", "effect", "ci_low", "ci_high", "p_value",
                 "variance_share", "n_samples", "significant"]


def effect_rows(a) -> List[list]:
    return [[e.metric, e.units, e.term, e.kind, e.effect, e.ci_low, e.ci_high, e.p_value,
             e.share, e.n_samples, int(e.significant())] for e in a.effects]


def share_rows(a) -> List[list]:
    rows = []
    for metric in sorted(a.shares):
        for term, share in sorted(a.shares[metric].items(), key=lambda kv: -np.nan_to_num(kv[1])):
            rows.append([metric, term, share, a.used_samples.get(metric, 0)])
    return rows


def sensitivity_header(method: str) -> List[str]:
    base = ["variant", "grid", "metric", "parameter", "pointer", "method"]
    if method == "sobol":
        return base + ["S1", "S1_low", "S1_high", "ST", "ST_low", "ST_high", "n_base"]
    return base + ["rho", "rho_low", "rho_high", "p_value", "n"]


def sensitivity_rows(a) -> List[list]:
    header = sensitivity_header(a.sensitivity_method)
    return [[r.get(h, "") for h in header] for r in a.sensitivity]


MEANS_HEADER = ["metric", "units", "variant", "mean", "sd", "n_samples"]


def variant_mean_rows(a) -> List[list]:
    """Mean and sd over the paired (kept) samples of each metric in each variant."""
    rows = []
    for m in sorted(a.res.metrics):
        y = a.pairing.table(a.res, a.res.metrics[m])
        for v, name in enumerate(a.res.variant_names):
            col = y[:, v][np.isfinite(y[:, v])]
            sd = float(col.std(ddof=1)) if col.size > 1 else float("nan")
            mean = float(col.mean()) if col.size else float("nan")
            rows.append([m, a.res.metric_units.get(m, ""), name, mean, sd, int(col.size)])
    return rows


def failure_rows(a) -> List[list]:
    res = a.res
    return [[int(res.run_id[i]), int(res.sample_id[i]), res.variant_names[res.variant_id[i]],
             res.status_name(res.status[i]), res.message[i]] for i in a.pairing.failed_runs]


FAILURE_HEADER = ["run_id", "sample_id", "variant", "status", "message"]


def table1_rows(t: "paper.Table1") -> List[list]:
    rows = []
    for k in range(4):
        rows.append([k + 1, t.e1[k], paper.TABLE1_E1_PRINTED[k], t.e2[k],
                     paper.TABLE1_E2_PRINTED[k], t.e2[k] / t.e1[k] if t.e1[k] else float("nan"),
                     paper.TABLE1_E2_PRINTED[k] / paper.TABLE1_E1_PRINTED[k]])
    return rows


TABLE1_HEADER = ["rotor", "our e1", "paper e1 (printed)", "our e2", "paper e2 (printed)",
                 "our e2/e1", "paper e2/e1"]


MORRIS_HEADER = ["metric", "units", "of", "kind", "parameter", "trajectories", "mu", "mu_lo",
                 "mu_hi", "mu_star", "mu_star_lo", "mu_star_hi", "sigma", "sigma_lo", "sigma_hi"]


def write_all(a, outdir: str) -> List[str]:
    written = [write_csv(os.path.join(outdir, "effects.csv"), EFFECT_HEADER, effect_rows(a)),
               write_csv(os.path.join(outdir, "variance_shares.csv"),
                         ["metric", "term", "share", "n_samples"], share_rows(a))]
    if a.sensitivity_method and a.sensitivity:
        written.append(write_csv(os.path.join(outdir, "sensitivity.csv"),
                                 sensitivity_header(a.sensitivity_method), sensitivity_rows(a)))
    written.append(write_csv(os.path.join(outdir, "failures.csv"), FAILURE_HEADER,
                             failure_rows(a)))
    written.append(write_csv(os.path.join(outdir, "variant_means.csv"), MEANS_HEADER,
                             variant_mean_rows(a)))
    if a.table1 is not None:
        written.append(write_csv(os.path.join(outdir, "table1.csv"), TABLE1_HEADER,
                                 table1_rows(a.table1)))
    written.append(write_csv(
        os.path.join(outdir, "failure_probabilities.csv"),
        ["event", "variant", "events", "runs", "estimate", "clopper_pearson_low",
         "clopper_pearson_high", "wilson_low", "wilson_high"],
        [[r.event, r.variant, r.events, r.runs, r.estimate, r.cp_low, r.cp_high,
          r.wilson_low, r.wilson_high] for r in a.probabilities]))
    if a.morris:
        written.append(write_csv(os.path.join(outdir, "morris.csv"), MORRIS_HEADER,
                                 [[r[h] for h in MORRIS_HEADER] for r in a.morris]))
    if a.modulations:
        written.append(write_csv(
            os.path.join(outdir, "parameter_effects.csv"),
            ["metric", "term", "parameter", "kind", "eta2", "smoothed_sd", "p_value", "n"],
            [[m.metric, m.term, m.parameter, m.kind, m.eta2, m.amplitude, m.p_value, m.n]
             for m in a.modulations]))
    if a.grid_cells:
        names = list(a.grid_cells[0].point)
        written.append(write_csv(
            os.path.join(outdir, "grid_effects.csv"),
            ["metric", "term"] + names + ["n_samples", "effect", "t_low", "t_high"],
            [[c.metric, c.term] + [c.point[g] for g in names] + [c.n, c.mean, c.low, c.high]
             for c in a.grid_cells]))
    return written


def markdown(header: Sequence[str], rows: List[Sequence], digits: int = 4) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for r in rows:
        lines.append("| " + " | ".join(display(v, digits).replace("|", "/") for v in r) + " |")
    return "\n".join(lines)

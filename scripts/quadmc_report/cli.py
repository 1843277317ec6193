"""Command line: scripts/report RESULTS.h5 -o DIR (see --help)."""

from __future__ import annotations

import argparse
import os
import sys

from typing import Sequence

from . import analysis, figures, probability
from . import html as rhtml
from . import io as rio
from . import statistics as st
from . import summary, tables

EPILOG = """examples:
  scripts/report results/paper-table1.h5 -o results/paper-table1/
  scripts/report results/factor-ablation.h5 -o results/factor-ablation/ --bootstrap 5000

  scripts/report results/my-study.h5 -o results/my-study/ --fail-if "max_tilt_deg > 20"

writes in DIR: report.html (self-contained), summary.md, effects.csv, variance_shares.csv,
failure_probabilities.csv, parameter_effects.csv and grid_effects.csv (when parameters vary),
sensitivity.csv (when parameters were sampled), failures.csv, variant_means.csv, table1.csv
(when the Table I variants are present) and figures/*.png. Statistics: docs/report.md."""


def parse_args(argv):
    p = argparse.ArgumentParser(prog="scripts/report", epilog=EPILOG,
                                description="Report of a quadmc results file: factor effects, "
                                            "effects against the parameters, failures.",
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("results", help="quadmc results file (HDF5) written by `quadmc run`")
    p.add_argument("-o", "--output", required=True, help="output directory (created)")
    p.add_argument("--bootstrap", type=int, default=st.DEFAULT_BOOTSTRAP,
                   help="bootstrap resamples (default %(default)s)")
    p.add_argument("--seed", type=int, default=st.DEFAULT_SEED,
                   help="seed of the bootstrap resampling (default %(default)s)")
    p.add_argument("--level", type=float, default=st.DEFAULT_LEVEL,
                   help="confidence level of the intervals (default %(default)s)")
    p.add_argument("--fail-if", action="append", default=[], metavar="'METRIC OP VALUE'",
                   help="count runs beyond a threshold as events, e.g. 'max_tilt_deg > 20' "
                        "(OP: > >= < <=; repeatable): their probability per variant with a "
                        "binomial interval")
    return p.parse_args(argv)


def run(results: str, outdir: str, n_boot: int = st.DEFAULT_BOOTSTRAP,
        seed: int = st.DEFAULT_SEED, level: float = st.DEFAULT_LEVEL,
        fail_if: Sequence[str] = ()) -> dict:
    """Write the whole report; returns {"html", "summary", "tables", "figures", "captions",
    "analysis"}. Raises io.FormatError or probability.ThresholdError before writing anything."""
    res = rio.load(results)
    thresholds = [probability.parse_threshold(t, list(res.metrics)) for t in fail_if]
    a = analysis.analyse(res, n_boot, seed, level, thresholds)
    os.makedirs(outdir, exist_ok=True)
    written = tables.write_all(a, outdir)
    figs, captions = figures.make_all(a, outdir)
    sections = summary.build(a, figs)
    md_path = os.path.join(outdir, "summary.md")
    with open(md_path, "w") as f:
        f.write(summary.to_markdown(sections, figs, outdir))
    html_path = os.path.join(outdir, "report.html")
    with open(html_path, "w") as f:
        f.write(rhtml.render(sections, figs, captions))
    return {"html": html_path, "summary": md_path, "tables": written, "figures": figs,
            "captions": captions, "analysis": a}


def main(argv=None) -> int:
    args = parse_args(sys.argv[1:] if argv is None else argv)
    if not os.path.exists(args.results):
        print(f"report: no such results file: {args.results}", file=sys.stderr)
        return 2
    if not 0 < args.level < 1 or args.bootstrap < 100:
        print("report: --level must be in (0, 1) and --bootstrap at least 100", file=sys.stderr)
        return 2
    try:
        out = run(args.results, args.output, args.bootstrap, args.seed, args.level,
                  args.fail_if)
    except (rio.FormatError, probability.ThresholdError) as exc:
        print(f"report: {args.results}: {exc}", file=sys.stderr)
        return 2
    a = out["analysis"]
    print(f"report: {a.res.n_runs} runs, {a.pairing.failed_runs.size} failed, "
          f"{a.pairing.samples.size} samples analysed")
    print(f"report: wrote {out['html']}, {out['summary']}, {len(out['tables'])} tables, "
          f"{len(out['figures'])} figures")
    return 0

"""quadmc_report: the factor-ablation report of quadmc results files (issue 6).

Modules: io (read and version-check the HDF5 results), statistics (effects, bootstrap, ANOVA,
Sobol, Spearman), paper (the seed paper's printed numbers, Table I checks), wind (eq 18-19 in
Python), analysis (all of it on one file), tables, figures, summary (Markdown), html, cli.
From a notebook: ``from quadmc_report import io, analysis; a = analysis.analyse(io.load(path))``.
"""

__all__ = ["analysis", "cli", "figures", "html", "io", "paper", "statistics", "summary",
           "tables", "wind"]

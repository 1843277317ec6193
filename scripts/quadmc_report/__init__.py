"""quadmc_report: the report of a quadmc study's results files (issues 6, 14).

Modules: io (read and version-check the HDF5 results), frame (one tidy pandas DataFrame per
file: ``read_frame(path)``), statistics (effects, bootstrap, ANOVA, Sobol, Spearman), parameters
(effects against grid, choice, circular and continuous parameters), probability (binomial
failure probabilities), control (saturation against take-off, chatter), numbers (estimates
printed inside their intervals), paper (the seed paper's printed numbers, Table I checks), wind
(eq 18-19 in Python), analysis (all of it on one file), tables, figures, figures_params,
figures_stats, figures_common, sections, summary (Markdown), html, cli.
From a notebook: ``from quadmc_report import io, analysis; a = analysis.analyse(io.load(path))``.
"""

__all__ = ["analysis", "cli", "control", "figures", "figures_common", "figures_params",
           "figures_stats", "frame", "html", "io", "numbers", "paper", "parameters",
           "probability", "sections", "statistics", "summary", "tables", "wind"]

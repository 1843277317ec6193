"""quadmc.report is the report package quadmc_report (scripts/quadmc_report, docs/report.md),
installed beside quadmc: ``quadmc.report.analysis``, ``quadmc.report.frame.read_frame``, ...
(``import quadmc_report`` gives the same package)."""

import sys

import quadmc_report as _report
from quadmc_report import (analysis, cli, control, figures, figures_common,  # noqa: F401
                           figures_params, figures_stats, frame, html, io, numbers, paper,
                           parameters, probability, sections, statistics, summary, tables, wind)

sys.modules[__name__] = _report

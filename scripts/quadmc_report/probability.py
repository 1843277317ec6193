"""Failure probabilities per variant with binomial confidence intervals.

An event is a failed run (status not ok) or a threshold the user names on the command line
(`--fail-if "max_tilt_deg > 20"`). Every run is one Bernoulli trial: runs of different samples
are independent draws of the study's parameters and turbulence, so the count of events among
the n runs of a variant is binomial. The interval is Clopper-Pearson's (exact: the beta quantiles
that invert the binomial test), which never covers less than its level; with 0 events in n runs
its upper end is 1 - ((1 - level)/2)^(1/n). Wilson's score interval, which covers close to the
level on average and is shorter, is also given in failures_by_variant.csv.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from typing import List, Optional, Sequence, Tuple

import numpy as np
from scipy import stats as sps

from . import io as rio

OPS = {">": np.greater, ">=": np.greater_equal, "<": np.less, "<=": np.less_equal}
_THRESHOLD = re.compile(r"^\s*([A-Za-z_][A-Za-z0-9_]*)\s*(>=|<=|>|<)\s*([-+0-9.eE]+)\s*$")


def clopper_pearson(k: int, n: int, level: float = 0.95) -> Tuple[float, float]:
    """Exact (Clopper-Pearson) interval of a binomial proportion k/n."""
    if n <= 0:
        return float("nan"), float("nan")
    a = 1.0 - level
    lo = 0.0 if k == 0 else float(sps.beta.ppf(a / 2, k, n - k + 1))
    hi = 1.0 if k == n else float(sps.beta.ppf(1 - a / 2, k + 1, n - k))
    return lo, hi


def wilson(k: int, n: int, level: float = 0.95) -> Tuple[float, float]:
    """Wilson score interval of a binomial proportion k/n."""
    if n <= 0:
        return float("nan"), float("nan")
    z = float(sps.norm.ppf(0.5 + level / 2))
    p = k / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z / (1 + z * z / n) * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    return max(0.0, centre - half), min(1.0, centre + half)


@dataclass(frozen=True)
class Threshold:
    metric: str
    op: str
    value: float

    @property
    def label(self) -> str:
        return f"{self.metric} {self.op} {self.value:g}"


class ThresholdError(ValueError):
    """A --fail-if expression that cannot be applied to the file."""


def parse_threshold(text: str, metrics: Optional[Sequence[str]] = None) -> Threshold:
    """'max_tilt_deg > 20' -> Threshold; ThresholdError naming what is wrong."""
    m = _THRESHOLD.match(text)
    if not m:
        raise ThresholdError(f"--fail-if {text!r}: expected METRIC OP NUMBER with OP one of "
                             "> >= < <=, e.g. 'max_tilt_deg > 20'")
    try:
        value = float(m.group(3))
    except ValueError:
        raise ThresholdError(f"--fail-if {text!r}: {m.group(3)!r} is not a number") from None
    if metrics is not None and m.group(1) not in metrics:
        raise ThresholdError(f"--fail-if {text!r}: the file has no metric {m.group(1)!r} "
                             f"(it has {', '.join(sorted(metrics))})")
    return Threshold(m.group(1), m.group(2), value)


@dataclass
class ProbabilityRow:
    event: str  # "failed (status not ok)" or a threshold label
    variant: str
    events: int
    runs: int
    estimate: float
    cp_low: float
    cp_high: float
    wilson_low: float
    wilson_high: float


def _row(event, variant, k, n, level) -> ProbabilityRow:
    return ProbabilityRow(event, variant, int(k), int(n), k / n if n else float("nan"),
                          *clopper_pearson(int(k), int(n), level), *wilson(int(k), int(n), level))


FAILED = "failed (status not ok)"


def by_variant(res: "rio.Results", thresholds: Sequence[Threshold] = (),
               level: float = 0.95) -> List[ProbabilityRow]:
    """One row per (event, variant): failed runs among the flown runs, and for each threshold
    the runs beyond it among the flown runs with a finite value of the metric (a failed run has
    no trustworthy metrics: it is counted under "failed", not guessed at here)."""
    rows = []
    for v, name in enumerate(res.variant_names):
        mine = res.variant_id == v
        rows.append(_row(FAILED, name, np.sum(mine & (res.status != rio.STATUS_OK)),
                         np.sum(mine), level))
    for th in thresholds:
        y = res.metrics[th.metric]
        ok = np.isfinite(y) & (res.status == rio.STATUS_OK)
        for v, name in enumerate(res.variant_names):
            mine = ok & (res.variant_id == v)
            rows.append(_row(th.label, name, np.sum(OPS[th.op](y[mine], th.value)),
                             np.sum(mine), level))
    return rows

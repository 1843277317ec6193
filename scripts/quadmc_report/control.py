"""How hard the controller works: time at a voltage limit measured against what take-off alone
costs, and command chatter, for the key findings (docs/report.md, "Saturated runs").

Take-off from the ground saturates the motors for a moment in every flight (the spin-up), so a
fixed share of the flight is the wrong yardstick: the same 0.2 s is 3.4 % of a 6 s flight and
0.8 % of a 25 s one. The yardstick here is the same sample's calm variants (wind factor off):
they fly the same vehicle, take-off and manoeuvre without wind, so their time at a limit is what
take-off (and the manoeuvre) cost in calm air. A run is flagged when it spends more than twice
that at a limit, i.e. more beyond the calm cost than the calm cost itself (and at least
MIN_EXCESS of the flight more, so that a controller that never saturates is not flagged for one
update). A study with no calm variant compares with the sample's least saturated variant.
"""

from __future__ import annotations

from typing import Dict, Optional

import numpy as np

from . import io as rio

# Flagged when above FACTOR x the calm baseline and more than MIN_EXCESS above it.
FACTOR = 2.0
MIN_EXCESS = 1e-3
SATURATION_METRICS = ("saturated_update_fraction", "saturation_fraction")


def baseline(res: "rio.Results", metric: str):
    """(per-run baseline of `metric`, how it was found): the median over the run's sample of
    the flown calm (wind-off) variants, else the sample's minimum over flown variants."""
    y = res.metrics[metric]
    ok = (res.status == rio.STATUS_OK) & np.isfinite(y)
    wind = res.factors.get("wind", np.zeros(res.n_runs, dtype=np.int64))
    calm = ok & (wind == 0)
    use_calm = bool(calm.any())
    out = np.full(res.n_runs, np.nan)
    for s in np.unique(res.sample_id):
        mine = res.sample_id == s
        pool = y[mine & (calm if use_calm else ok)]
        if pool.size:
            out[mine] = np.median(pool) if use_calm else pool.min()
    how = ("the same sample's calm (wind-off) variants" if use_calm
           else "the same sample's least saturated variant (the study has no wind-off variant)")
    return out, how


def saturated_runs(res: "rio.Results") -> Optional[dict]:
    """Runs at a voltage limit for more than FACTOR x their calm baseline: the metric used
    (saturated_update_fraction when the file has it), counts, medians and per variant
    (flagged, flown). None when the file has neither metric."""
    metric = next((m for m in SATURATION_METRICS if m in res.metrics), None)
    if metric is None:
        return None
    y = res.metrics[metric]
    base, how = baseline(res, metric)
    ok = (res.status == rio.STATUS_OK) & np.isfinite(y) & np.isfinite(base)
    above = ok & (y > FACTOR * base) & (y - base > MIN_EXCESS)
    per_variant = {name: (int(above[res.variant_id == v].sum()), int(ok[res.variant_id == v].sum()))
                   for v, name in enumerate(res.variant_names)}
    return {"metric": metric, "baseline_from": how, "runs": int(above.sum()), "of": int(ok.sum()),
            "baseline_median": float(np.median(base[ok])) if ok.any() else float("nan"),
            "median": float(np.median(y[above])) if above.any() else float("nan"),
            "per_variant": per_variant}


def chatter(res: "rio.Results") -> Optional[Dict[str, dict]]:
    """Per variant: median and 95th percentile of command_chatter (rad/s) and the median
    saturated_update_fraction over flown runs; None when the file has neither metric (files
    written before the controller reported them)."""
    names = [m for m in ("command_chatter", "saturated_update_fraction") if m in res.metrics]
    if not names:
        return None
    out = {}
    for v, vname in enumerate(res.variant_names):
        row = {}
        for m in names:
            y = res.metrics[m][(res.variant_id == v) & (res.status == rio.STATUS_OK)]
            y = y[np.isfinite(y)]
            if y.size:
                row[m] = (float(np.median(y)), float(np.percentile(y, 95)))
        out[vname] = row
    return out


def chatter_sentence(res: "rio.Results") -> Optional[str]:
    table = chatter(res)
    if not table:
        return None
    parts = []
    for m, label, scale, unit in (("command_chatter", "command chatter (RMS change of the "
                                   "rotor-speed commands per control update)", 1.0, " rad/s"),
                                  ("saturated_update_fraction", "control updates with a motor "
                                   "at a voltage limit", 100.0, " %")):
        have = {v: r[m] for v, r in table.items() if m in r}
        if not have:
            continue
        lo = min(have, key=lambda v: have[v][0])
        hi = max(have, key=lambda v: have[v][0])
        if lo == hi or have[lo][0] == have[hi][0]:
            parts.append(f"{label}: median {scale * have[lo][0]:.3g}{unit} in every variant")
        else:
            parts.append(f"{label}: median {scale * have[lo][0]:.3g}{unit} ({lo}) to "
                         f"{scale * have[hi][0]:.3g}{unit} ({hi}), 95th percentile up to "
                         f"{scale * max(r[1] for r in have.values()):.3g}{unit}")
    return "Controller effort: " + "; ".join(parts) + "." if parts else None


def saturation_sentence(res: "rio.Results") -> Optional[str]:
    sat = saturated_runs(res)
    if sat is None:
        return None
    unit = "control updates" if sat["metric"] == "saturated_update_fraction" else "flight time"
    if not sat["runs"]:
        return (f"No run spends more than {FACTOR:g} times the calm cost at a voltage limit "
                f"({sat['metric']}, baseline {sat['baseline_from']}: median "
                f"{100 * sat['baseline_median']:.2g} % of the {unit}, take-off).")
    mostly = [v for v, (above, flown) in sat["per_variant"].items() if flown and above > flown / 2]
    windy = [v for v, f in zip(res.variant_names, res.variant_factors()) if f.get("wind")]
    if mostly and set(mostly) == set(windy) and len(windy) > 2:
        where = f" (most runs of each of the {len(windy)} variants with wind on)"
    else:
        where = f" (most runs of {', '.join(mostly)})" if mostly else ""
    return (f"Motors at a voltage limit beyond take-off: {sat['runs']} of {sat['of']} runs"
            f"{where} spend more than {FACTOR:g} times what {sat['baseline_from']} spend "
            f"(median {100 * sat['baseline_median']:.2g} % of the {unit}), a median "
            f"{100 * sat['median']:.2g} % ({sat['metric']}). Flights that long at a limit can "
            "depend on round-off at the last bit (docs/metrics.md): read their intervals over "
            "samples, not single runs.")

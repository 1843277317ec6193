"""The seed paper's printed numbers and the Table I comparison.

Source of every constant below: Shapovalov et al., "Influence of internal and external factors on
a controlled quadrotor flight", section VII, Figs. 4-5 and Table I, as transcribed in the project's
reference file paper.json (MODEL.md section 7). Copied here so the report never reads outside the
repository at run time.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Dict, List, Optional

import numpy as np

from . import io as rio
from . import statistics as st

SOURCE = ("Shapovalov et al., 'Influence of internal and external factors on a controlled "
          "quadrotor flight', section VII and Table I (project reference paper.json)")

VEHICLE = {"mass_kg": 1.0, "Ixx": 0.081, "Iyy": 0.081, "Izz": 0.142, "arm_length_m": 0.24,
           "max_admissible_wind_m_s": 5.0}
REMAPPED_INERTIA = {"Ixx": 0.081, "Iyy": 0.142, "Izz": 0.081}  # MODEL.md section 7
PRINTED_INERTIA = {"Ixx": VEHICLE["Ixx"], "Iyy": VEHICLE["Iyy"], "Izz": VEHICLE["Izz"]}
FIG4_GUSTS = {"V_w0_m_s": 0.5, "duration_s": 25.0,
              "steps": [{"t0_s": 0.0, "Vm_m_s": 1.0, "d_s": 7.0},
                        {"t0_s": 9.0, "Vm_m_s": 4.5, "d_s": 5.0},
                        {"t0_s": 16.0, "Vm_m_s": 0.0, "d_s": 2.0},
                        {"t0_s": 19.0, "Vm_m_s": 1.0, "d_s": 5.0}]}
FIG5_PROFILE = {"V_0y_m_s": 3.0, "y0_m": 1.0, "p": 0.1, "valid_below_m": 51.0}
# Table I, printed in rows labelled "e1 * 10^-3" and "e2 * 10^-3" (the scaling is ambiguous).
TABLE1_E1_PRINTED = [9.32, 20.87, 9.53, 20.58]
TABLE1_E2_PRINTED = [621.81, 620.95, 621.95, 621.44]

E1_FACTORS = {"gyro": 1, "centripetal": 1, "drag": 0, "wind": 0, "rotor_inertia": 0}
E2_FACTORS = {"gyro": 1, "centripetal": 1, "drag": 1, "wind": 1, "rotor_inertia": 0}
SIMPLIFIED_FACTORS = {t: 0 for t in rio.TOGGLES}
E_METRICS = [f"e_rotor{k}" for k in range(1, 5)]
# Thresholds that turn the paper's words into checks: "about twice" and "nearly equal".
TWICE_RANGE = (1.5, 3.0)
E2_SPREAD_MAX = 0.05


def find_variant(res: "rio.Results", factors: Dict[str, int], preferred_names=()) -> Optional[int]:
    for v, f in enumerate(res.variant_factors()):
        if all(f.get(t, 0) == factors[t] for t in rio.TOGGLES):
            return v
    for name in preferred_names:
        if name in res.variant_names:
            return res.variant_names.index(name)
    return None


@dataclass
class PatternCheck:
    name: str
    ours: float
    paper: float
    passed: bool
    rule: str


@dataclass
class Table1:
    e1: np.ndarray  # (4,) mean over samples, per rotor
    e1_ci: np.ndarray  # (2, 4) or NaN
    e2: np.ndarray
    e2_ci: np.ndarray
    n_samples: int
    e1_variant: str
    e2_variant: str
    reference: str
    checks: List[PatternCheck]
    units: str


def _ratio_24_13(e: np.ndarray) -> float:
    den = e[0] + e[2]
    return float((e[1] + e[3]) / den) if den else float("nan")


def _spread(e: np.ndarray) -> float:
    mean = float(np.mean(e))
    return float((e.max() - e.min()) / mean) if mean else float("nan")


def _pattern_checks(e1: np.ndarray, e2: np.ndarray) -> List[PatternCheck]:
    p1, p2 = np.array(TABLE1_E1_PRINTED), np.array(TABLE1_E2_PRINTED)
    with np.errstate(divide="ignore", invalid="ignore"):
        r21 = float(np.min(e2 / e1))
    ratio, spread = _ratio_24_13, _spread
    checks = [
        PatternCheck("e2 / e1, smallest over rotors", r21, float(np.min(p2 / p1)),
                     bool(np.all(e2 > e1)), "e2 > e1 for every rotor"),
        PatternCheck("e1 of rotors 2,4 / rotors 1,3", ratio(e1), ratio(p1),
                     bool(TWICE_RANGE[0] <= ratio(e1) <= TWICE_RANGE[1]),
                     f"'about twice': ratio in [{TWICE_RANGE[0]}, {TWICE_RANGE[1]}]"),
        PatternCheck("spread of e2 (max-min)/mean", spread(e2), spread(p2),
                     bool(spread(e2) <= E2_SPREAD_MAX),
                     f"'nearly equal': spread <= {E2_SPREAD_MAX:.0%}"),
    ]
    return checks


def _rotor_table(res, pairing, variant: int, rows_mask=None, n_boot=st.DEFAULT_BOOTSTRAP,
                 seed=st.DEFAULT_SEED):
    cols = []
    for m in E_METRICS:
        cols.append(pairing.table(res, res.metrics[m])[:, variant])
    y = np.stack(cols, axis=1)
    if rows_mask is not None:
        y = y[rows_mask]
    y = y[np.all(np.isfinite(y), axis=1)]
    mean, lo, hi, _ = st.mean_with_ci(y, n_boot, seed)
    return mean, np.stack([lo, hi]), y.shape[0]


def table1(res: "rio.Results", pairing: "st.Pairing", n_boot=st.DEFAULT_BOOTSTRAP,
           seed=st.DEFAULT_SEED) -> Optional[Table1]:
    """Our e1, e2 per rotor (mean over paired samples) against the printed Table I."""
    if not all(m in res.metrics for m in E_METRICS) or pairing.samples.size == 0:
        return None
    ref = res.reference_variant()
    v1 = find_variant(res, E1_FACTORS, ("no_friction",))
    v2 = find_variant(res, E2_FACTORS, ("full",))
    if ref is None or v1 is None or v2 is None:
        return None
    if any(res.variant_factors()[ref].values()):
        return None  # Table I is measured against the simplified model (all factors off)
    e1, e1_ci, n = _rotor_table(res, pairing, v1, None, n_boot, seed)
    e2, e2_ci, _ = _rotor_table(res, pairing, v2, None, n_boot, seed)
    return Table1(e1, e1_ci, e2, e2_ci, n, res.variant_names[v1], res.variant_names[v2],
                  res.variant_names[ref], _pattern_checks(e1, e2),
                  res.metric_units.get("e_rotor1", ""))


@dataclass
class InertiaComparison:
    label: str  # printed | remapped
    inertia: Dict[str, float]
    n_samples: int
    e1: np.ndarray
    e2: np.ndarray
    ratio_24_13_e1: float


def _inertia_per_sample(res, pairing) -> Optional[Dict[str, np.ndarray]]:
    """Ixx, Iyy, Izz of each paired sample: from parameters at /vehicle/inertia/<axis> (number
    or numeric choice) or /vehicle/inertia (a choice of whole inertia objects), else the base
    config. None when the study does not vary the inertia."""
    base = rio.base_config(res.study).get("vehicle", {})
    base = base.get("inertia", {}) if isinstance(base, dict) else {}
    run_of_row = np.full(pairing.samples.size, -1)
    keep = pairing.row_of_run >= 0
    run_of_row[pairing.row_of_run[keep]] = np.flatnonzero(keep)
    out = {axis: np.full(pairing.samples.size, float(base.get(axis, PRINTED_INERTIA[axis])))
           for axis in ("Ixx", "Iyy", "Izz")}
    varied = False
    for name, pointer in res.param_pointers.items():
        if not pointer.startswith("/vehicle/inertia"):
            continue
        values = res.resolved_param(name)
        per_row = [values[r] for r in run_of_row]
        axis = pointer[len("/vehicle/inertia/"):] if pointer != "/vehicle/inertia" else ""
        if axis in out:
            out[axis] = np.array([float(v) for v in per_row])
            varied = True
        elif not axis and all(isinstance(v, dict) for v in per_row):
            for ax in out:
                out[ax] = np.array([float(v.get(ax, out[ax][i])) for i, v in enumerate(per_row)])
            varied = True
    return out if varied else None


def inertia_comparison(res, pairing) -> List[InertiaComparison]:
    """Table I metrics for the printed inertias vs the remapped symmetric vehicle, when the study
    varied the inertias so that both appear (e.g. studies/inertia-sweep.json)."""
    if not all(m in res.metrics for m in E_METRICS):
        return []
    inertia = _inertia_per_sample(res, pairing)
    v1 = find_variant(res, E1_FACTORS, ("no_friction",))
    v2 = find_variant(res, E2_FACTORS, ("full",))
    if inertia is None or v1 is None:
        return []
    out = []
    for label, target in (("printed", PRINTED_INERTIA), ("remapped", REMAPPED_INERTIA)):
        mask = np.ones(pairing.samples.size, dtype=bool)
        for axis, value in target.items():
            mask &= np.isclose(inertia[axis], value, rtol=1e-9, atol=0)
        if not mask.any():
            continue
        e1, _, n = _rotor_table(res, pairing, v1, mask)
        e2 = _rotor_table(res, pairing, v2, mask)[0] if v2 is not None else np.full(4, np.nan)
        out.append(InertiaComparison(label, dict(target), n, e1, e2, _ratio_24_13(e1)))
    return out if len(out) == 2 else []

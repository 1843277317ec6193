"""Morris screening statistics (scripts/quadmc_report/morris.py) against known answers: the
worked exercise of Saltelli et al. (2008), Sobol's G-function (whose screening ranks the
parameters by a, with mu* known in closed form on the grid), and a synthetic results file
screened per variant and per factor contrast."""

import numpy as np
import pytest

import synthetic
from quadmc_report import cli
from quadmc_report import io as rio
from quadmc_report import morris

# Saltelli, Ratto, Andres, Campolongo, Cariboni, Gatelli, Saisana & Tarantola (2008), Global
# Sensitivity Analysis: The Primer, Exercise 4 (p. 138): six trajectories of two parameters on
# the p = 4 grid (x = l / 3), outputs to two decimals; the published answer is mu = (0.66,
# 0.21), mu* = (1.62, 0.35), sigma = (1.79, 0.41) (SALib's tests check the same values,
# tests/test_analyze_morris.py). The outputs are rounded to 0.01, so the statistics are
# checked to the book's two decimals: absolute 0.011 (mu: the rounded data give 0.65 against
# the book's 0.66, from the book's own rounding of intermediate effects: 0.015).
PRIMER_X = np.array([[0, 1], [0, 3], [2, 3], [0, 1], [2, 1], [2, 3], [2, 0], [2, 2], [0, 2],
                     [1, 3], [3, 3], [3, 1], [1, 3], [1, 1], [3, 1], [1, 2], [1, 0], [3, 0]])
PRIMER_Y = np.array([0.97, 0.71, 2.39, 0.97, 2.30, 2.39, 1.87, 2.40, 0.87, 2.15, 1.71, 1.54,
                     2.15, 2.17, 1.54, 2.20, 1.87, 1.0])
PRIMER_TOL = 0.011
PRIMER_MU_TOL = 0.015


def unit(levels_index, p):
    """The engine's unit-cube coordinate of a level: (l + 1/2) / p."""
    return (np.asarray(levels_index, dtype=float) + 0.5) / p


def test_primer_exercise_gives_the_published_statistics():
    ee = morris.elementary_effects(unit(PRIMER_X, 4), PRIMER_Y, 4)
    s = morris.screen(ee, 500, 1, 0.95)
    np.testing.assert_allclose(s["mu"], [0.66, 0.21], atol=PRIMER_MU_TOL)
    np.testing.assert_allclose(s["mu_star"], [1.62, 0.35], atol=PRIMER_TOL)
    np.testing.assert_allclose(s["sigma"], [1.79, 0.41], atol=PRIMER_TOL)
    # The book's first parameter's effects, Table of the exercise: 2.52, 2.01, 2.30, -0.66,
    # -0.93, -1.30 (rounded); ours from the rounded outputs agree to 0.02.
    np.testing.assert_allclose(ee[:, 0], [2.52, 2.01, 2.30, -0.66, -0.93, -1.30], atol=0.02)
    for key in ("mu", "mu_star", "sigma"):
        assert np.all(s[key + "_lo"] <= s[key]) and np.all(s[key] <= s[key + "_hi"])


def trajectories(rng, r, k, p):
    """Morris trajectories written independently of the engine: base levels in 0..p-1-p/2, a
    random direction and order; level rows (r (k + 1), k)."""
    s = p // 2
    rows = []
    for _ in range(r):
        base = rng.integers(0, p - s, size=k)
        point = np.where(rng.integers(0, 2, size=k) == 1, base, base + s)
        rows.append(point.copy())
        for j in rng.permutation(k):
            point[j] = base[j] + s if point[j] == base[j] else base[j]
            rows.append(point.copy())
    return np.array(rows)


def g_function(x, a):
    return np.prod((np.abs(4 * x - 2) + a) / (1 + a), axis=-1)


G_A = np.array([0, 1, 4.5, 9, 99, 99, 99, 99])


def direct_effects(lv, p, f):
    """Elementary effects by their definition, step by step (the test's own loop)."""
    k = lv.shape[1]
    r = lv.shape[0] // (k + 1)
    out = np.full((r, k), np.nan)
    for t in range(r):
        for i in range(k):
            a, b = lv[t * (k + 1) + i], lv[t * (k + 1) + i + 1]
            j = int(np.flatnonzero(a != b)[0])
            out[t, j] = (f(b / (p - 1)) - f(a / (p - 1))) / ((b[j] - a[j]) / (p - 1))
    return out


def test_g_function_effects_equal_their_definition_and_rank_by_a():
    rng = np.random.Generator(np.random.PCG64(5))
    p, k, r = 4, G_A.size, 2000
    lv = trajectories(rng, r, k, p)
    f = lambda x: g_function(x, G_A)  # noqa: E731
    y = f(lv / (p - 1))
    ee = morris.elementary_effects(unit(lv, p), y, p)
    np.testing.assert_allclose(ee, direct_effects(lv, p, f), rtol=1e-12)
    s = morris.screen(ee, 200, 2, 0.95)
    # Closed form on the p = 4 grid: a step of delta = 2/3 switches |4x - 2| between 2 and 2/3,
    # so |EE_i| = 2 / (1 + a_i) times the other factors, whose grid mean (levels equally likely,
    # independent) is (4/3 + a_j) / (1 + a_j).
    mean_g = (4 / 3 + G_A) / (1 + G_A)
    exact = np.array([2 / (1 + G_A[i]) * np.prod(np.delete(mean_g, i)) for i in range(k)])
    # Bound: 4 standard errors (a 1-in-15000 miss for a correct estimator; the seed is fixed),
    # the standard error read off the 95 % bootstrap interval as half its width / 1.96.
    se = (s["mu_star_hi"] - s["mu_star_lo"]) / (2 * 1.96)
    assert np.all(np.abs(s["mu_star"] - exact) <= 4 * se), (s["mu_star"], exact)
    # The known screening ranking: a = 0, 1, 4.5, 9 in that order, the a = 99 ones negligible.
    assert list(np.argsort(-s["mu_star"][:4])) == [0, 1, 2, 3]
    assert np.all(s["mu_star"][4:] < 0.05 * s["mu_star"][0])
    assert np.all(s["mu_star"][3] > s["mu_star"][4:])


def test_off_grid_points_and_broken_trajectories_are_refused():
    with pytest.raises(ValueError, match="morris grid"):
        morris.elementary_effects(np.full((3, 2), 0.3), np.zeros(3), 4)
    lv = np.array([[0, 0], [2, 0], [2, 2], [0, 0], [2, 2], [2, 0]])  # 2nd: two moves at once
    with pytest.raises(ValueError, match="exactly one parameter"):
        morris.elementary_effects(unit(lv, 4), np.zeros(6), 4)


def test_a_failed_point_loses_only_its_two_effects():
    lv = np.array([[0, 1], [2, 1], [2, 3], [1, 0], [1, 2], [3, 2]])
    y = np.array([1.0, 2.0, np.nan, 0.0, 1.0, 3.0])
    ee = morris.elementary_effects(unit(lv, 4), y, 4)
    assert ee[0, 0] == pytest.approx(1.5) and np.isnan(ee[0, 1])
    s = morris.screen(ee, 50, 1, 0.95)
    assert list(s["n"]) == [2, 1]  # x0 stepped in both trajectories, x1 only in the second


def morris_file(tmp_path, r=60):
    """A synthetic morris results file: G-function of four parameters (a = 0, 1, 9, 99) in the
    reference variant; the drag variant adds 2 x0."""
    rng = np.random.Generator(np.random.PCG64(9))
    p, k = 4, 4
    a = np.array([0.0, 1.0, 9.0, 99.0])
    lv = trajectories(rng, r, k, p)
    x = lv / (p - 1)
    names = [f"x{i}" for i in range(k)]
    variants = [("simplified", {t: 0 for t in synthetic.TOGGLES}),
                ("drag", {**{t: 0 for t in synthetic.TOGGLES}, "drag": 1})]

    def metric_fn(sample, factors, params, rng):
        g = g_function(x[sample], a)
        # The drag variant adds x0 only: the contrast's screening must find x0 alone.
        return {"rms_velocity_error": g + (2.0 * x[sample][0] if factors["drag"] else 0.0)}

    study = {"name": "morris", "seed": 1, "sampling": {"design": "morris", "samples": r,
                                                       "levels": p, "pool": 0},
             "factors": {"variants": dict(variants), "reference": "simplified"}}
    path = synthetic.write(tmp_path / "m.h5", n_samples=lv.shape[0], variants=variants,
                           metric_fn=metric_fn, study=study, trajectory_samples=(),
                           params={n: (f"/p/{n}", x[:, i]) for i, n in enumerate(names)},
                           design=(names, unit(lv, p)))
    return path, names, r


def test_results_file_is_screened_per_variant_and_per_factor_contrast(tmp_path):
    path, names, r = morris_file(tmp_path)
    res = rio.load(path)
    rows = [row for row in morris.analyse(res, 100, 3, 0.95)
            if row["metric"] == "rms_velocity_error"]
    simple = {row["parameter"]: row for row in rows if row["of"] == "simplified"}
    contrast = {row["parameter"]: row for row in rows if row["kind"] == "contrast"}
    assert [n for n, _ in sorted(simple.items(), key=lambda kv: -kv[1]["mu_star"])] == names
    assert contrast["x0"]["mu"] == pytest.approx(2.0)  # d(2 x0)/dx0
    assert contrast["x0"]["sigma"] == pytest.approx(0.0, abs=1e-12)
    for n in names[1:]:
        assert contrast[n]["mu_star"] == pytest.approx(0.0, abs=1e-12)
    assert all(row["trajectories"] == r for row in rows)


def test_report_of_a_morris_file_has_its_section_table_and_figure(tmp_path):
    path, names, _ = morris_file(tmp_path, r=12)
    out = cli.run(path, str(tmp_path / "rep"), n_boot=50)
    assert out["figures"]["morris"].endswith("morris.png")
    assert (tmp_path / "rep" / "morris.csv").stat().st_size > 0
    assert not (tmp_path / "rep" / "sensitivity.csv").exists()  # screened, not rank-correlated
    summary = (tmp_path / "rep" / "summary.md").read_text()
    assert "Morris screening" in summary and "drag - simplified" in summary
    # Key findings name the largest mu*: x0 (a = 0) first in the reference, alone in the contrast.
    assert "Morris screening of rms_velocity_error (simplified): largest mu* x0" in summary
    assert "Morris screening of rms_velocity_error (drag - simplified): largest mu* x0" in summary


def test_engine_morris_file_has_the_design_the_report_screens(tmp_path):
    """A real engine file: /design/unit_point holds the trajectories (one parameter moves per
    step, by p/2 levels), the stored parameter values are the uniform quantiles of the stratum
    centres, and the report screens it. Skipped without a built engine."""
    import glob
    import json
    import os
    import subprocess
    root = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
    candidates = [os.environ.get("QUADMC_BIN", "")] + sorted(
        glob.glob(os.path.join(root, "build", "*", "bin", "quadmc")))
    binary = next((c for c in candidates if c and os.access(c, os.X_OK)), None)
    if binary is None:
        pytest.skip("no quadmc binary (set QUADMC_BIN)")
    study = {"name": "morris-tiny", "seed": 3,
             "base": {"scenario": {"duration": 6.0}, "metrics": {"maneuver_skip": 0.5}},
             "parameters": [
                 {"name": "gust1_peak", "pointer": "/wind/gusts/1/peak",
                  "uniform": {"lower": 2.0, "upper": 5.0}},
                 {"name": "mass", "pointer": "/vehicle/mass",
                  "uniform": {"lower": 0.9, "upper": 1.1}}],
             "sampling": {"design": "morris", "samples": 3, "levels": 4, "pool": 6},
             "factors": {"full_factorial": ["wind"]}}
    path = tmp_path / "tiny.json"
    path.write_text(json.dumps(study))
    h5 = tmp_path / "tiny.h5"
    r = subprocess.run([binary, "run", str(path), "-o", str(h5), "--progress", "none"],
                       capture_output=True, text=True, timeout=600)
    assert h5.exists(), r.stderr
    res = rio.load(str(h5))
    assert res.design_columns == ["gust1_peak", "mass"]
    u = res.design_points
    assert u.shape == (9, 2)
    lv = morris.grid_levels(u, 4)
    for t in range(3):
        steps = np.abs(np.diff(lv[3 * t:3 * t + 3], axis=0))
        assert sorted(steps.max(axis=1).tolist()) == [2, 2]
        assert np.all((steps > 0).sum(axis=1) == 1)
    first = res.variant_id == 0
    for j, (name, lo, hi) in enumerate((("gust1_peak", 2.0, 5.0), ("mass", 0.9, 1.1))):
        want = lo + (hi - lo) * u[res.sample_id[first], j]
        np.testing.assert_allclose(res.params[name][first], want, rtol=1e-15)
    rows = morris.analyse(res, 20, 1, 0.95)
    assert {row["of"] for row in rows} >= {"simplified", "wind - simplified"}
    assert all(row["trajectories"] == 3 for row in rows)


def test_validate_and_plan_state_the_morris_design():
    """`quadmc validate` prints r, p, delta and the spread the optimisation won over the first r
    candidates; `quadmc plan` numbers each sample's trajectory and step. Needs a built engine."""
    import glob
    import os
    import re
    import subprocess
    root = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
    candidates = [os.environ.get("QUADMC_BIN", "")] + sorted(
        glob.glob(os.path.join(root, "build", "*", "bin", "quadmc")))
    binary = next((c for c in candidates if c and os.access(c, os.X_OK)), None)
    if binary is None:
        pytest.skip("no quadmc binary (set QUADMC_BIN)")
    study = os.path.join(root, "studies", "morris-screening.json")
    out = subprocess.run([binary, "validate", study, "--no-estimate"], capture_output=True,
                         text=True, timeout=120).stdout
    assert "morris: 20 trajectories of k + 1 = 19 points, p = 4 levels, delta = 2/3" in out
    m = re.search(r"the 20 most spread of 100 candidates .*spread ([0-9.]+) "
                  r"\(the first 20 candidates: ([0-9.]+)\)", out)
    assert m and float(m.group(1)) > float(m.group(2)), out
    plan = subprocess.run([binary, "plan", study, "--csv"], capture_output=True, text=True,
                          timeout=120).stdout.splitlines()
    assert plan[0].startswith("sample_id,trajectory,step,mass,")
    assert [line.split(",")[1:3] for line in plan[1:3]] == [["0", "0"], ["0", "1"]]
    assert plan[20].split(",")[:3] == ["19", "1", "0"] and len(plan) == 1 + 380

"""The report's own statistics against values computed independently: binomial intervals
(scipy.stats.binomtest), numbers printed inside their intervals, effects against parameters
(grid-point t intervals, the correlation ratio of categories, the circular smoother)."""

import math

import numpy as np
import pytest
from scipy import stats as sps

from quadmc_report import numbers, parameters, probability


@pytest.mark.parametrize("k,n", [(0, 10), (1, 10), (3, 48), (12, 12), (50, 256), (0, 2048)])
@pytest.mark.parametrize("level", [0.9, 0.95, 0.99])
def test_binomial_intervals_match_scipy(k, n, level):
    ref = sps.binomtest(k, n).proportion_ci(confidence_level=level, method="exact")
    assert probability.clopper_pearson(k, n, level) == pytest.approx((ref.low, ref.high),
                                                                     abs=1e-12)
    ref = sps.binomtest(k, n).proportion_ci(confidence_level=level, method="wilson")
    assert probability.wilson(k, n, level) == pytest.approx((ref.low, ref.high), abs=1e-12)


def test_zero_events_upper_bound_is_the_closed_form():
    for n in (5, 48, 2048):
        assert probability.clopper_pearson(0, n, 0.95)[1] == pytest.approx(
            1 - 0.025 ** (1 / n), rel=1e-12)


def test_threshold_parsing_names_what_is_wrong():
    th = probability.parse_threshold("max_tilt_deg > 20", ["max_tilt_deg"])
    assert (th.metric, th.op, th.value, th.label) == ("max_tilt_deg", ">", 20.0,
                                                      "max_tilt_deg > 20")
    assert probability.parse_threshold("energy_J<=1e3").value == 1000.0
    with pytest.raises(probability.ThresholdError, match="no metric 'tilt'"):
        probability.parse_threshold("tilt > 20", ["max_tilt_deg"])
    with pytest.raises(probability.ThresholdError, match="METRIC OP NUMBER"):
        probability.parse_threshold("max_tilt_deg = 20")


def test_estimate_is_never_printed_outside_its_interval():
    # A value near a printed digit's edge: 0.0020745 with [0.002074, 0.002075] printed as +0.00207.
    text = numbers.with_interval(0.0020745, 0.002074, 0.002075, signed=True)
    assert text == "+0.0020745 [0.0020740, 0.0020750]"
    rng = np.random.Generator(np.random.PCG64(3))
    for _ in range(3000):
        scale = 10.0 ** rng.uniform(-9, 9)
        lo, hi = np.sort(rng.normal(size=2)) * scale
        x = rng.uniform(lo, hi)
        text = numbers.with_interval(x, lo, hi)
        body, _, exp = text.partition(" x 1e")
        vals = [float(v) for v in body.strip("()").replace("[", "").replace("]", "")
                .replace(",", "").split()]
        factor = 10.0 ** int(exp) if exp else 1.0
        plo, px, phi = vals[1] * factor, vals[0] * factor, vals[2] * factor
        assert plo <= px <= phi, text
        # one precision per row: every number has the same count of decimals
        decimals = {len(v.split(".")[1]) if "." in v else 0 for v in
                    body.strip("()").replace("[", "").replace("]", "").replace(",", "").split()}
        assert len(decimals) == 1, text
        # and enough digits that the interval's width shows (two significant digits)
        assert phi - plo == pytest.approx(hi - lo, rel=0.11, abs=0), text


def test_a_row_of_means_shares_one_precision():
    assert numbers.row([369.0025, 369.0023, 368.99]) == ["369.0", "369.0", "369.0"]
    assert numbers.row([0.7584, 0.75837, 0.1]) == ["0.7584", "0.7584", "0.1000"]
    assert numbers.row([1.1e6, 2.5e6]) == ["1.100e6", "2.500e6"]


def test_grid_point_interval_is_students_t_over_its_samples():
    x = np.array([1.0, 1.4, 0.7, 1.1, 1.3, 0.9])
    mean, lo, hi = parameters.t_interval(x, 0.95)
    ref = sps.t.interval(0.95, x.size - 1, loc=x.mean(), scale=sps.sem(x))
    assert (mean, lo, hi) == pytest.approx((x.mean(), *ref), rel=1e-12)
    assert math.isnan(parameters.t_interval(x[:1], 0.95)[1])  # one sample: no interval


def test_category_eta_squared_is_the_correlation_ratio():
    rng = np.random.Generator(np.random.PCG64(5))
    labels = np.repeat(["a", "b", "c"], 20)
    d = np.repeat([0.0, 1.0, 3.0], 20) + rng.normal(size=60)
    eta, amp, p = parameters.eta_squared(parameters.group_matrix(labels), d)
    # Independently: SS_between / SS_total from the group means; one-way ANOVA for p.
    means = {g: d[labels == g].mean() for g in "abc"}
    ss_b = sum(20 * (means[g] - d.mean()) ** 2 for g in "abc")
    assert eta == pytest.approx(ss_b / np.sum((d - d.mean()) ** 2), rel=1e-12)
    assert sps.f_oneway(*(d[labels == g] for g in "abc")).pvalue < 1e-6 and p <= 0.01
    null = rng.normal(size=60)  # no group structure: the permutation p-value is not small
    assert parameters.eta_squared(parameters.group_matrix(labels), null)[2] > 0.05


def test_circular_smoother_joins_minus_pi_and_pi():
    rng = np.random.Generator(np.random.PCG64(8))
    theta = rng.uniform(-np.pi, np.pi, 400)
    d = np.cos(theta) + 0.2 * rng.normal(size=400)
    at = np.array([-np.pi + 0.01, np.pi - 0.01, 0.0, np.pi / 2])
    fit = parameters.circular_smoother(theta, at) @ d
    # A kernel of sd h smooths cos into cos * exp(-h^2/2) (its characteristic function).
    shrink = np.exp(-parameters.CIRCULAR_BANDWIDTH ** 2 / 2)
    assert fit == pytest.approx(np.array([-1, -1, 1, 0]) * shrink, abs=0.06)
    # A linear smoother on the raw angle is biased at both ends (one-sided there); the circular
    # one is not: its two ends agree.
    assert abs(fit[0] - fit[1]) < 0.05
    eta = parameters.eta_squared(parameters.circular_smoother(theta), d)[0]
    # var(smoothed cos) / total variance: the kernel's shrink squared times var(cos) = 1/2,
    # over 1/2 + the noise variance 0.04 (a smoother understates eta^2 a little: conservative).
    assert eta == pytest.approx(shrink ** 2 * 0.5 / (0.5 + 0.04), abs=0.06)


def test_linear_smoother_follows_a_trend_and_ignores_noise():
    rng = np.random.Generator(np.random.PCG64(9))
    x = rng.uniform(0, 1, 300)
    d = 2 * x + 0.1 * rng.normal(size=300)
    fit = parameters.linear_smoother(x, np.array([0.0, 0.5, 1.0])) @ d
    assert fit == pytest.approx([0, 1, 2], abs=0.06)  # local-linear: no bias at the ends
    eta, amp, p = parameters.eta_squared(parameters.linear_smoother(x), d)
    assert eta == pytest.approx(np.var(2 * x) / np.var(d), abs=0.03) and p < 0.01
    assert amp == pytest.approx(np.std(2 * x), rel=0.05)


def test_grid_points_are_strata_of_the_bootstrap_not_random_draws():
    """Over a grid, the interval of the overall mean effect reflects only the random samples
    within each point: the stratified bootstrap never moves a row to another point, its interval
    matches the stratified normal interval, and it is much narrower than an (incorrect) plain
    bootstrap that treats the grid points' spread as sampling noise."""
    from quadmc_report import statistics as st
    rng = np.random.Generator(np.random.PCG64(12))
    points, per = 6, 8
    strata = np.repeat(np.arange(points), per)
    d = 10.0 * strata + rng.normal(0, 0.5, strata.size)  # grid points far apart
    idx = st.stratified_indices(strata, 300, 1)
    assert np.array_equal(strata[idx], np.broadcast_to(strata, idx.shape))
    mean, lo, hi, p = st.mean_with_ci(d, 4000, 2, 0.95, strata)
    se = np.sqrt(sum((per / d.size) ** 2 * d[strata == g].var(ddof=1) / per
                     for g in range(points)))
    z = sps.norm.ppf(0.975)
    assert (lo[0], hi[0]) == pytest.approx((mean[0] - z * se, mean[0] + z * se), abs=0.25 * se)
    plain = st.mean_with_ci(d, 4000, 2, 0.95)
    assert (hi - lo)[0] < 0.1 * (plain[2] - plain[1])[0]
    t = mean[0] / se
    assert p[0] == pytest.approx(2 * sps.t.sf(abs(t), d.size - points), rel=1e-9)
    # One sample per grid point: nothing varies within a point, so there is no interval.
    one = st.mean_with_ci(d[::per], 500, 2, 0.95, strata[::per])
    assert np.isnan(one[1][0]) and np.isnan(one[3][0]) and one[0][0] == pytest.approx(
        d[::per].mean())


def test_threshold_events_count_each_operator_and_only_flown_ok_runs():
    """by_variant on hand-made runs: >= and <= include the bound, > and < do not, and a failed run
    (whose metrics may still be finite, as the engine's max_tilt_deg is) counts under "failed"
    only; NaN values are not runs of the threshold's event."""
    from types import SimpleNamespace
    from quadmc_report import io as rio
    y = np.array([1.0, 2.0, 3.0, np.nan, 5.0, 2.0, 9.0, 2.0])
    status = np.array([0, 0, 0, 0, 1, 0, 0, 0], dtype=np.int32)  # run 4 failed (y = 5 finite)
    res = SimpleNamespace(variant_names=["a", "b"], variant_id=np.array([0, 0, 0, 0, 0, 1, 1, 1]),
                          status=status, metrics={"m": y})
    ths = [probability.parse_threshold(f"m {op} 2") for op in (">", ">=", "<", "<=")]
    rows = {(r.event, r.variant): (r.events, r.runs) for r in probability.by_variant(res, ths)}
    assert rows[(probability.FAILED, "a")] == (1, 5) and rows[(probability.FAILED, "b")] == (0, 3)
    # variant a: flown ok with a finite value: 1, 2, 3 (run 3 is NaN, run 4 failed)
    assert rows[("m > 2", "a")] == (1, 3) and rows[("m >= 2", "a")] == (2, 3)
    assert rows[("m < 2", "a")] == (1, 3) and rows[("m <= 2", "a")] == (2, 3)
    # variant b: 2, 9, 2
    assert rows[("m > 2", "b")] == (1, 3) and rows[("m >= 2", "b")] == (3, 3)
    assert rows[("m < 2", "b")] == (0, 3) and rows[("m <= 2", "b")] == (2, 3)
    assert rio.STATUS_OK == 0

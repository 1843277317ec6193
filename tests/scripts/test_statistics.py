"""Statistics of the report against known answers: a synthetic 2^3 design with known effects,
the ANOVA shares it implies, and the Sobol indices of the Ishigami function."""

import itertools

import numpy as np
import pytest
from scipy import stats as sps

from quadmc_report import statistics as st

# Tolerances (each with its reason):
# effect estimates: 4 standard errors of the paired mean (a 1-in-15000 miss for a correct
# estimator; the seed is fixed, so this is a bound on estimator bias, not a flaky check).
SE_BOUND = 4.0
# variance shares: absolute 0.005; the estimator's sampling sd at n=200 samples x 8 runs is
# about 0.001 for the dominant share.
SHARE_TOL = 0.005
# with random per-sample offsets (sd 0.5) their realised variance over 1000 samples has a relative
# sd of 4.5 %, which moves every share by up to ~0.01: absolute 0.02.
BLOCKED_SHARE_TOL = 0.02
# Sobol indices at N = 2^14 base rows (random design, 3 parameters): absolute 0.03, about three
# bootstrap standard errors of the noisiest index (S1 of x1).
SOBOL_N = 2 ** 14
SOBOL_TOL = 0.03

TOGGLES = ("gyro", "centripetal", "drag")


def design3():
    combos = list(itertools.product([0, 1], repeat=3))
    return st.design_of([dict(zip(TOGGLES, c)) for c in combos]), np.array(combos)


def synthetic_y(n=200, sigma=0.1, sample_sd=0.0, seed=11):
    """y = 2a + 0.5b + 0.1ab + noise in a 2^3 design (a = gyro, b = centripetal, c = drag)."""
    design, x = design3()
    rng = np.random.Generator(np.random.PCG64(seed))
    a, b = x[:, 0], x[:, 1]
    y = 2 * a + 0.5 * b + 0.1 * a * b + rng.normal(0, sigma, (n, 8))
    y += rng.normal(0, sample_sd, (n, 1)) if sample_sd else 0
    return design, x, y


def test_design_detection():
    design, _ = design3()
    assert design.full_factorial and design.toggles == list(TOGGLES)
    partial = st.design_of([{"gyro": 0, "drag": 0}, {"gyro": 1, "drag": 0}, {"gyro": 1, "drag": 1}])
    assert not partial.full_factorial


def test_main_effect_matches_brute_force_definition():
    """Contrast formula == mean over samples and other factors' settings of (on - off)."""
    design, x, y = synthetic_y(n=5)
    eff = st.per_sample_effects(y, design, design.terms(2))
    for j in range(3):
        on = [i for i in range(8) if x[i, j] == 1]
        diffs = []
        for i in on:
            partner = [p for p in range(8) if x[p, j] == 0 and
                       all(x[p, m] == x[i, m] for m in range(3) if m != j)][0]
            diffs.append(y[:, i] - y[:, partner])
        assert np.allclose(eff[:, j], np.mean(diffs, axis=0), rtol=0, atol=1e-12)
    # interaction gyro:centripetal = (effect of a with b on) - (effect of a with b off)
    ab = design.terms(2).index((0, 1))
    cell = {tuple(r): i for i, r in enumerate(x)}
    dd = np.mean([y[:, cell[(1, 1, c)]] - y[:, cell[(0, 1, c)]] - y[:, cell[(1, 0, c)]]
                  + y[:, cell[(0, 0, c)]] for c in (0, 1)], axis=0)
    assert np.allclose(eff[:, ab], dd, rtol=0, atol=1e-12)


def test_effects_and_interaction_recovered_within_intervals():
    design, _, y = synthetic_y()
    rows, shares, n = st.factor_effects(y, design, 0, "y", n_boot=2000, seed=3)
    assert n == 200
    truth = {"gyro": 2.05, "centripetal": 0.55, "drag": 0.0, "gyro:centripetal": 0.1,
             "gyro:drag": 0.0, "centripetal:drag": 0.0}
    got = {r.term: r for r in rows}
    assert set(got) == set(truth)
    for term, true in truth.items():
        r = got[term]
        assert r.ci_low <= true <= r.ci_high, (term, r)
        se = (r.ci_high - r.ci_low) / (2 * 1.96)
        assert abs(r.effect - true) < SE_BOUND * se, (term, r.effect, true)
    assert got["gyro"].significant() and got["gyro:centripetal"].significant()
    assert not got["drag"].significant()
    # sorted by influence: gyro, then centripetal, then the interaction
    assert [r.term for r in rows[:3]] == ["gyro", "centripetal", "gyro:centripetal"]


def expected_shares(sigma, sample_sd):
    """With +-1 codes y = const + 1.025 A + 0.275 B + 0.025 AB + e, so the share of a term is
    beta^2 / (sum beta^2 + sigma^2 + sample_sd^2)."""
    betas = {"gyro": 1.025, "centripetal": 0.275, "gyro:centripetal": 0.025}
    total = sum(b ** 2 for b in betas.values()) + sigma ** 2 + sample_sd ** 2
    return {t: b ** 2 / total for t, b in betas.items()}, sample_sd ** 2 / total


def test_variance_shares_match_the_model():
    design, _, y = synthetic_y(sigma=0.1)
    shares = st.factorial_anova(y, design)
    for term, share in expected_shares(0.1, 0.0)[0].items():
        assert shares[term] == pytest.approx(share, abs=SHARE_TOL)
    assert shares["drag"] < SHARE_TOL and shares["between samples"] < SHARE_TOL
    assert sum(shares.values()) == pytest.approx(1.0, abs=1e-12)


def test_between_sample_variation_goes_to_its_own_share():
    design, _, y = synthetic_y(n=1000, sigma=0.1, sample_sd=0.5)
    shares = st.factorial_anova(y, design)
    expected, between = expected_shares(0.1, 0.5)
    for term, share in expected.items():
        assert shares[term] == pytest.approx(share, abs=BLOCKED_SHARE_TOL)
    assert shares["between samples"] == pytest.approx(between, abs=BLOCKED_SHARE_TOL)
    assert sum(shares.values()) == pytest.approx(1.0, abs=1e-12)


def test_bootstrap_is_seeded():
    design, _, y = synthetic_y(n=30)
    a = st.factor_effects(y, design, 0, "y", n_boot=500, seed=5)[0]
    b = st.factor_effects(y, design, 0, "y", n_boot=500, seed=5)[0]
    c = st.factor_effects(y, design, 0, "y", n_boot=500, seed=6)[0]
    assert [(r.ci_low, r.ci_high) for r in a] == [(r.ci_low, r.ci_high) for r in b]
    assert [(r.ci_low, r.ci_high) for r in a] != [(r.ci_low, r.ci_high) for r in c]


def test_rows_with_nan_are_excluded_not_propagated():
    design, _, y = synthetic_y(n=50)
    y[7, 3] = np.nan
    rows, _, n = st.factor_effects(y, design, 0, "y", n_boot=300)
    assert n == 49 and all(np.isfinite(r.effect) for r in rows)


def test_non_factorial_design_reports_paired_difference_to_reference():
    rng = np.random.Generator(np.random.PCG64(2))
    y = np.stack([np.zeros(40), 1.0 + 0.1 * rng.standard_normal(40), 5 + 0 * np.arange(40)], 1)
    design = st.design_of([{"gyro": 0}, {"gyro": 1}, {"gyro": 1, "drag": 1}])
    rows, shares, _ = st.factor_effects(y, design, 0, "m", variant_names=["s", "nf", "full"],
                                        n_boot=500)
    got = {r.term: r for r in rows}
    assert got["full"].effect == 5 and got["full"].kind == "variant_vs_reference"
    assert got["nf"].ci_low < 1.0 < got["nf"].ci_high
    assert sum(shares.values()) == pytest.approx(1.0)


def ishigami(x, a=7.0, b=0.1):
    return np.sin(x[..., 0]) + a * np.sin(x[..., 1]) ** 2 + b * x[..., 2] ** 4 * np.sin(x[..., 0])


def ishigami_analytic(a=7.0, b=0.1):
    """Closed-form Sobol indices of the Ishigami function (Saltelli et al., Global Sensitivity
    Analysis: The Primer, 2008)."""
    pi4 = np.pi ** 4
    v1 = 0.5 * (1 + b * pi4 / 5) ** 2
    v2 = a ** 2 / 8
    v13 = b ** 2 * np.pi ** 8 * 8 / 225
    v = v1 + v2 + v13
    return np.array([v1, v2, 0]) / v, np.array([v1 + v13, v2, v13]) / v


def test_ishigami_analytic_values_are_the_published_ones():
    s1, st_ = ishigami_analytic()
    assert np.allclose(s1, [0.3139, 0.4424, 0.0], atol=5e-5)
    assert np.allclose(st_, [0.5576, 0.4424, 0.2437], atol=5e-5)


def saltelli_matrix(n, k, rng, interleaved=True):
    """Interleaved = the engine's order (docs/studies.md): per base row A_i, AB^(1..k)_i, B_i."""
    a = rng.uniform(-np.pi, np.pi, (n, k))
    b = rng.uniform(-np.pi, np.pi, (n, k))
    ab = [np.where(np.arange(k) == i, b, a) for i in range(k)]
    if interleaved:
        return np.stack([a] + ab + [b], axis=1).reshape(n * (k + 2), k)
    return np.concatenate([a, b] + ab)


def test_sobol_indices_of_ishigami():
    rng = np.random.Generator(np.random.PCG64(2026))
    p = saltelli_matrix(SOBOL_N, 3, rng)
    layout = st.detect_saltelli(p)
    assert layout is not None and layout.n_base == SOBOL_N and layout.order == [0, 1, 2]
    assert layout.interleaved
    ya, yb, yab = layout.blocks(ishigami(p))
    # 99 % intervals for the coverage check: six 95 % intervals all covering would happen only
    # 74 % of the time even for a perfect estimator.
    out = st.sobol_indices(ya, yb, yab, n_boot=400, seed=1, level=0.99)
    s1, st_ = ishigami_analytic()
    assert np.allclose(out["S1"], s1, atol=SOBOL_TOL), out["S1"]
    assert np.allclose(out["ST"], st_, atol=SOBOL_TOL), out["ST"]
    assert np.all((out["S1_low"] <= s1) & (s1 <= out["S1_high"]))
    assert np.all((out["ST_low"] <= st_) & (st_ <= out["ST_high"]))


def test_saltelli_layout_detection_finds_swapped_columns_and_rejects_others():
    rng = np.random.Generator(np.random.PCG64(4))
    p = saltelli_matrix(16, 3, rng)
    assert st.detect_saltelli(p[:, [2, 0, 1]]).order == [1, 2, 0]
    assert st.detect_saltelli(rng.uniform(size=(80, 3))) is None
    assert st.detect_saltelli(p[:-1]) is None
    blocked = st.detect_saltelli(saltelli_matrix(16, 3, rng, interleaved=False))
    assert blocked is not None and not blocked.interleaved and blocked.order == [0, 1, 2]


def test_saltelli_blocks_follow_the_engine_row_order():
    """Row i(k+2) + m: m = 0 A_i, m = 1..k AB^(m)_i, m = k+1 B_i (engine/.../design.hpp)."""
    rng = np.random.Generator(np.random.PCG64(8))
    n, k = 4, 2
    p = saltelli_matrix(n, k, rng)
    layout = st.detect_saltelli(p)
    a, b, ab = layout.blocks(np.arange(n * (k + 2)))
    assert list(a) == [0, 4, 8, 12] and list(b) == [3, 7, 11, 15]
    assert [list(r) for r in ab] == [[1, 5, 9, 13], [2, 6, 10, 14]]


def test_spearman():
    rng = np.random.Generator(np.random.PCG64(9))
    x = rng.uniform(size=200)
    rho, p, lo, hi, n = st.spearman_with_ci(x, np.exp(3 * x))
    assert rho == pytest.approx(1.0) and n == 200
    rho, p, lo, hi, _ = st.spearman_with_ci(x, rng.uniform(size=200))
    assert lo < 0 < hi and p > 0.05


def test_spearman_interval_is_fisher_z_with_the_fieller_hartley_pearson_error():
    rng = np.random.Generator(np.random.PCG64(4))
    x = rng.uniform(size=30)
    y = x + rng.normal(scale=0.3, size=30)
    rho_ref = sps.spearmanr(x, y)[0]
    # two-sided normal quantiles of levels 0.95 and 0.9
    for level, zq in ((0.95, 1.959963984540054), (0.9, 1.6448536269514722)):
        rho, p, lo, hi, n = st.spearman_with_ci(x, y, level)
        half = zq * 1.06 / np.sqrt(30 - 3)
        assert rho == pytest.approx(rho_ref, abs=1e-15) and n == 30
        assert lo == pytest.approx(np.tanh(np.arctanh(rho_ref) - half), abs=1e-12)
        assert hi == pytest.approx(np.tanh(np.arctanh(rho_ref) + half), abs=1e-12)


def test_spearman_interval_covers_the_population_rank_correlation():
    """Bivariate normal samples of n = 12 with Pearson r = 0.6, whose Spearman correlation is
    (6/pi) asin(r/2): the 95 % interval covered it in 95.85 % of 4000 seeded replicates (binomial
    sd 0.3 %); the bounds allow about 5 sd either way. The interval with sqrt(n) for sqrt(n - 3),
    or a one-sided quantile, covers about 91 %."""
    rng = np.random.Generator(np.random.PCG64(3))
    r, n, reps = 0.6, 12, 4000
    rho_s = 6 / np.pi * np.arcsin(r / 2)
    covered = 0
    for _ in range(reps):
        z = rng.multivariate_normal([0, 0], [[1, r], [r, 1]], size=n)
        _, _, lo, hi, _ = st.spearman_with_ci(z[:, 0], z[:, 1])
        covered += lo <= rho_s <= hi
    assert 0.94 <= covered / reps <= 0.975


def test_blocked_oneway_anova_splits_an_additive_table_exactly():
    """y = a_variant + b_sample + e with e's rows and columns summing to 0: the sums of squares are
    n sum (a - mean a)^2 = 4 * 2, v sum (b - mean b)^2 = 3 * 9 and sum e^2 = 4, of 39 in all."""
    a = np.array([0.0, 1.0, 2.0])
    b = np.array([0.0, 0.0, 3.0, 3.0])
    e = np.array([[1.0, -1.0, 0.0], [-1.0, 1.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]])
    y = 5.0 + a[None, :] + b[:, None] + e
    shares = st.blocked_oneway_anova(y)
    assert shares["variant"] == pytest.approx(8 / 39, abs=1e-12)
    assert shares["between samples"] == pytest.approx(27 / 39, abs=1e-12)
    assert shares["residual (variant x sample)"] == pytest.approx(4 / 39, abs=1e-12)
    flat = st.blocked_oneway_anova(np.full((4, 3), 2.0))
    assert all(np.isnan(v) for v in flat.values())


def test_pairing_excludes_every_sample_with_a_failed_run(tmp_path):
    import synthetic
    from quadmc_report import io as rio
    path = synthetic.write(tmp_path / "f.h5", n_samples=6,
                           failures={(2, 5): (1, "diverged"), (4, 0): (4, "timeout")})
    res = rio.load(path)
    pr = st.pair_by_sample(res)
    assert list(pr.excluded) == [2, 4] and list(pr.samples) == [0, 1, 3, 5]
    assert sorted(res.run_id[pr.failed_runs]) == [2 * 16 + 5, 4 * 16]
    assert np.isfinite(pr.table(res, res.metrics["energy_J"])).all()


def test_sobol_first_order_is_stable_under_a_large_offset():
    """Outputs like energy_J sit far from 0 relative to their spread; without centring, the
    Saltelli S1 estimator's variance grows with mean^2/variance (seen on a real file: S1 = 96)."""
    rng = np.random.Generator(np.random.PCG64(2026))
    p = saltelli_matrix(SOBOL_N, 3, rng)
    layout = st.detect_saltelli(p)
    ya, yb, yab = layout.blocks(ishigami(p) + 1000.0)
    out = st.sobol_indices(ya, yb, yab, n_boot=200, seed=1)
    s1, st_ = ishigami_analytic()
    assert np.allclose(out["S1"], s1, atol=SOBOL_TOL), out["S1"]
    assert np.allclose(out["ST"], st_, atol=SOBOL_TOL), out["ST"]


def test_bootstrap_interval_has_the_nominal_width_and_coverage():
    """1000 synthetic studies of 30 samples each (skewed effects, exponential): the 95 % percentile
    interval must be as wide as the normal-theory interval of the same sample (2 z_0.975 s /
    sqrt(n), plug-in s), and cover the true mean in about 95 % of them, both bounded on both sides.
    Measured: width ratio 0.988 (its sd over 1000 trials 0.0013; the skewed law makes it < 1),
    coverage 0.920 (binomial sd 0.0086; the percentile bootstrap undercovers by 2-4 % at n = 30
    for this law). Width band [0.95, 1.03]: an interval at alpha / 10 (99.5 %) has ratio ~1.4, the
    replicates' min..max ~1.6, a 90 % one 0.84. Coverage band [0.895, 0.965] (-3 sd, +5 sd): the
    alpha / 10 and min..max intervals cover 0.98-1.0."""
    from scipy.stats import norm
    rng = np.random.Generator(np.random.PCG64(77))
    trials, n = 1000, 30
    hits, ratios = 0, []
    z = norm.ppf(0.975)
    for i in range(trials):
        x = rng.exponential(1.0, size=n)
        mean, lo, hi, _ = st.mean_with_ci(x, n_boot=500, seed=i)
        assert lo[0] <= mean[0] <= hi[0]
        hits += int(lo[0] <= 1.0 <= hi[0])
        ratios.append((hi[0] - lo[0]) / (2 * z * x.std() / np.sqrt(n)))
    assert 0.95 <= np.mean(ratios) <= 1.03, np.mean(ratios)
    assert 0.895 <= hits / trials <= 0.965, hits / trials


def test_bootstrap_interval_of_normal_data_is_the_textbook_interval():
    """For normal data the percentile interval of the mean tends to mean +- z s / sqrt(n): at
    n = 400 and 4000 replicates each endpoint within 0.15 standard errors (the replicate quantiles'
    own sd is ~0.04 standard errors, measured over 5 seeds: |offset| <= 0.067). A wrong level
    (0.99 or 0.995 for 0.95) moves them by 0.6 and 0.9 standard errors."""
    from scipy.stats import norm
    rng = np.random.Generator(np.random.PCG64(5))
    x = rng.normal(3.0, 2.0, size=400)
    mean, lo, hi, _ = st.mean_with_ci(x, n_boot=4000, seed=1)
    se = x.std() / np.sqrt(x.size)
    z = norm.ppf(0.975)
    assert mean[0] == pytest.approx(x.mean(), abs=1e-12)
    assert lo[0] == pytest.approx(x.mean() - z * se, abs=0.15 * se)
    assert hi[0] == pytest.approx(x.mean() + z * se, abs=0.15 * se)

"""Table I section: variant identification, pattern checks, printed vs remapped inertia."""

import numpy as np
import pytest

import synthetic
from quadmc_report import io as rio
from quadmc_report import paper
from quadmc_report import statistics as st


def test_printed_numbers_are_the_papers():
    # Transcribed from the paper's Table I (MODEL.md section 7).
    assert paper.TABLE1_E1_PRINTED == [9.32, 20.87, 9.53, 20.58]
    assert paper.TABLE1_E2_PRINTED == [621.81, 620.95, 621.95, 621.44]


def test_paper_pattern_passes_on_the_papers_own_numbers():
    checks = paper._pattern_checks(np.array(paper.TABLE1_E1_PRINTED),
                                   np.array(paper.TABLE1_E2_PRINTED))
    assert all(c.passed for c in checks)
    assert checks[1].ours == pytest.approx((20.87 + 20.58) / (9.32 + 9.53))


def test_pattern_fails_when_rotors_are_equal():
    checks = paper._pattern_checks(np.full(4, 10.0), np.array([100.0, 50, 100, 50]))
    assert [c.passed for c in checks] == [True, False, False]


def test_table1_from_paper_study(tmp_path):
    path = synthetic.write(tmp_path / "p.h5", n_samples=1, variants=synthetic.PAPER_VARIANTS)
    res = rio.load(path)
    t = paper.table1(res, st.pair_by_sample(res))
    assert (t.e1_variant, t.e2_variant, t.reference) == ("no_friction", "full", "simplified")
    assert t.n_samples == 1 and np.all(np.isnan(t.e1_ci))
    assert np.allclose(t.e1, res.metrics["e_rotor1"][1:2].tolist() + [
        res.metrics[f"e_rotor{k}"][1] for k in (2, 3, 4)])
    assert all(c.passed for c in t.checks)


def test_inertia_comparison(tmp_path):
    iyy = [0.081, 0.142, 0.081, 0.142]
    izz = [0.142, 0.081, 0.142, 0.081]

    def metrics(sample, factors, params, rng):
        out = synthetic.default_metrics(sample, factors, params, rng)
        if params["Iyy"] == 0.142:  # a symmetric vehicle: rotors 2,4 like 1,3
            for k in (2, 4):
                out[f"e_rotor{k}"] = out[f"e_rotor{k - 1}"]
        return out

    path = synthetic.write(tmp_path / "i.h5", n_samples=4, variants=synthetic.PAPER_VARIANTS,
                           metric_fn=metrics,
                           params={"Iyy": ("/vehicle/inertia/Iyy", iyy),
                                   "Izz": ("/vehicle/inertia/Izz", izz)})
    res = rio.load(path)
    comp = paper.inertia_comparison(res, st.pair_by_sample(res))
    assert [c.label for c in comp] == ["printed", "remapped"]
    assert [c.n_samples for c in comp] == [2, 2]
    assert comp[0].ratio_24_13_e1 == pytest.approx(2.2, abs=0.05)
    assert comp[1].ratio_24_13_e1 == pytest.approx(1.0, abs=1e-12)


def test_inertia_comparison_from_a_choice_of_inertia_objects(tmp_path):
    printed = {"Ixx": 0.081, "Iyy": 0.081, "Izz": 0.142}
    remapped = {"Ixx": 0.081, "Iyy": 0.142, "Izz": 0.081}
    study = {"name": "inertia", "description": "", "seed": 1,
             "parameters": [{"name": "inertia", "pointer": "/vehicle/inertia",
                             "choice": {"values": [printed, remapped], "weights": [1, 1]}}],
             "factors": {"reference": "simplified"}}
    path = synthetic.write(tmp_path / "c.h5", n_samples=3, variants=synthetic.PAPER_VARIANTS,
                           params={"inertia": ("/vehicle/inertia", [0, 1, 1])}, study=study)
    res = rio.load(path)
    assert res.resolved_param("inertia")[3] == remapped  # run 3 = sample 1
    comp = paper.inertia_comparison(res, st.pair_by_sample(res))
    assert [(c.label, c.n_samples) for c in comp] == [("printed", 1), ("remapped", 2)]


def test_inertia_comparison_from_a_grid_of_inertia_objects(tmp_path):
    printed = {"Ixx": 0.081, "Iyy": 0.081, "Izz": 0.142}
    remapped = {"Ixx": 0.081, "Iyy": 0.142, "Izz": 0.081}
    study = {"name": "inertia", "description": "", "seed": 1,
             "parameters": [{"name": "inertia", "pointer": "/vehicle/inertia",
                             "grid": [printed, remapped]}],
             "factors": {"reference": "simplified"}}
    path = synthetic.write(tmp_path / "g.h5", n_samples=2, variants=synthetic.PAPER_VARIANTS,
                           params={"inertia": ("/vehicle/inertia", [0, 1])}, study=study)
    res = rio.load(path)
    comp = paper.inertia_comparison(res, st.pair_by_sample(res))
    assert [(c.label, c.n_samples) for c in comp] == [("printed", 1), ("remapped", 1)]


def test_e_rotor_check_against_stored_rotor_speeds(tmp_path):
    """The report recomputes e_rotor from the kept trajectories: consistent metrics agree,
    metrics off by 10 % are flagged."""
    from quadmc_report import analysis

    def metrics(scale):
        ref = synthetic.trajectory(synthetic.PAPER_VARIANTS[0][1])

        def fn(sample, factors, params, rng):
            out = synthetic.default_metrics(sample, factors, params, rng)
            tr = synthetic.trajectory(factors)
            e = np.trapz((ref["rotor_speed"] - tr["rotor_speed"]) ** 2, ref["t"], axis=0)
            out.update({f"e_rotor{k + 1}": scale * e[k] for k in range(4)})
            return out
        return fn

    for scale, expected in ((1.0, 0.0), (1.1, 0.1 / 1.1)):
        path = synthetic.write(tmp_path / f"e{scale}.h5", n_samples=2,
                               variants=synthetic.PAPER_VARIANTS, metric_fn=metrics(scale))
        res = rio.load(path)
        c = analysis.e_rotor_check(res, 0, res.reference_variant())
        assert c["variants"] == ["no_friction", "full"]
        assert c["max_rel_diff"] == pytest.approx(expected, abs=1e-9)


def test_e_rotor_check_skips_variants_in_turbulent_wind(tmp_path):
    from quadmc_report import analysis
    study = {"name": "t", "description": "", "seed": 1,
             "base": {"wind": {"turbulence": {"enabled": True}}}, "factors": {}}
    path = synthetic.write(tmp_path / "t.h5", n_samples=1, variants=synthetic.PAPER_VARIANTS,
                           study=study)
    res = rio.load(path)
    c = analysis.e_rotor_check(res, 0, res.reference_variant())
    assert c["variants"] == ["no_friction"] and c["skipped_turbulent"] == ["full"]

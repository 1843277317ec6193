"""Eq (18)-(19) in Python against hand-computed values (MODEL.md section 5)."""

import numpy as np
import pytest

import synthetic
from quadmc_report import wind

EXACT = 1e-12  # closed-form values: only round-off


@pytest.mark.parametrize("t, v", [(0.0, 0.5), (3.5, 0.75), (7.0, 1.0), (8.0, 1.0), (11.5, 2.75),
                                  (14.0, 4.5), (15.9, 4.5), (17.0, 2.25), (18.0, 0.0),
                                  (19.0, 0.0), (21.5, 0.5), (24.0, 1.0), (25.0, 1.0)])
def test_fig4_gust_sequence_known_values(t, v):
    assert wind.gust_speed(t, wind.WindSpec()) == pytest.approx(v, abs=EXACT)


def test_gust_sequence_matches_branchwise_formula():
    t = np.linspace(0, 25, 5001)
    assert np.max(np.abs(wind.gust_speed(t, wind.WindSpec()) - synthetic.fig4_gust(t))) < EXACT


def test_interrupted_step_starts_from_current_speed_and_speed_is_capped():
    spec = wind.WindSpec(initial_speed=0.0, gusts=[(0, 4, 4), (2, 0, 2), (10, 9, 1)],
                         max_speed=5.0)
    # At t=2 the first step is half way (2 m/s); the second goes 2 -> 0 over [2, 4].
    assert wind.gust_speed(3.0, spec) == pytest.approx(1.0, abs=EXACT)
    assert wind.gust_speed(12.0, spec) == pytest.approx(5.0, abs=EXACT)


def test_profile():
    spec = wind.WindSpec()
    assert wind.profile_factor([-1.0, 0.0, 1.0, 32.0], spec) == pytest.approx(
        [0.0, 0.0, 1.0, np.sqrt(2.0)], abs=EXACT)


def test_wind_spec_from_study():
    study = {"base": {"wind": {"initial_speed": 1.0, "gusts": [{"start": 1, "peak": 2,
                                                                "duration": 3}],
                               "profile_exponent": 0.2, "turbulence": {"enabled": True}}}}
    spec = wind.wind_spec(study)
    assert spec.gusts == [(1.0, 2.0, 3.0)] and spec.profile_exponent == 0.2 and spec.turbulence
    assert wind.wind_spec({}).gusts == wind.WindSpec().gusts


def test_check_stored_wind_detects_a_difference():
    traj = synthetic.trajectory({t: 1 for t in synthetic.TOGGLES})
    spec = wind.WindSpec()
    diff, n = wind.check_stored_wind(traj["t"], traj["position"], traj["wind_inertial"], spec)
    assert diff < 1e-12 and n > 2000
    spec.gusts[1] = (9.0, 4.0, 5.0)
    assert wind.check_stored_wind(traj["t"], traj["position"], traj["wind_inertial"],
                                  spec)[0] > 0.4


def test_sample_config_applies_the_samples_parameters(tmp_path):
    """A dispersed gust peak reaches the recomputed wind of that sample (the JSON-pointer patch
    the engine applies), so the stored-wind check compares like with like."""
    from quadmc_report import io as rio
    base = {"wind": {"initial_speed": 0.5, "gusts": [{"start": 0, "peak": 1, "duration": 7},
                                                     {"start": 9, "peak": 4.5, "duration": 5}]}}
    study = {"name": "w", "description": "", "seed": 1, "base": base, "factors": {}}
    path = synthetic.write(tmp_path / "w.h5", n_samples=2, variants=synthetic.PAPER_VARIANTS,
                           params={"peak": ("/wind/gusts/1/peak", [3.0, 2.0])}, study=study)
    res = rio.load(path)
    spec = wind.wind_spec({"base": res.sample_config(1)})
    assert spec.gusts[1] == (9.0, 2.0, 5.0)
    assert wind.wind_spec(res.study).gusts[1] == (9.0, 4.5, 5.0)  # the base is untouched
    assert wind.gust_speed(20.0, spec) == pytest.approx(2.0, abs=EXACT)

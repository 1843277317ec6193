"""The vehicle presets (docs/vehicles.md) through the CLI: every preset's hover study is valid,
flies, and holds 1 m; a vehicle too heavy for its rotors is refused and a thin margin warned,
each at its JSON pointer. Needs the engine binary (QUADMC_BIN or a build tree's bin/quadmc)."""

import json
import os
import subprocess

import pytest

from quadmc_report import io as rio
from test_schema import engine as find_engine
from test_schema import validator

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
DATA = os.path.join(ROOT, "tests", "data", "studies", "presets")
PRESETS = ["paper", "crazyflie", "hummingbird", "px4_sih"]

# Altitude held in the hover window [3, 7) s. Measured (docs/vehicles.md, "Flown"): at most
# 0.40 mm RMS from 1 m, 0.95 mm final position error and 0.37 degrees of tilt, in the gusts of
# the full variant (px4_sih and hummingbird); each bound is 5 times that, while a loss of altitude
# hold (a vehicle that sinks, climbs away or oscillates) exceeds it by orders of magnitude.
MAX_RMS_ALTITUDE_ERROR = 0.002  # m
MAX_FINAL_POSITION_ERROR = 0.005  # m
MAX_TILT_DEG = 2.0
# RotorPy's Crazyflie inertia is not a rigid body's by 1 % (Izz 2.89e-5 > 2 x 1.43e-5): quadmc
# flies it as given and warns (docs/vehicles.md).
EXPECTED_WARNINGS = {"crazyflie": ["/base/vehicle/inertia/Iyy"]}

def engine():
    exe = find_engine()
    if exe is None:
        pytest.skip("no quadmc binary (set QUADMC_BIN)")
    return exe


def validate(path, *extra):
    return subprocess.run([engine(), "validate", path, "--no-estimate", *extra],
                          capture_output=True, text=True, timeout=120)


@pytest.mark.parametrize("name", PRESETS)
def test_preset_hover_study_is_valid_and_warns_only_of_its_sources_inertia(name):
    r = validate(os.path.join(DATA, f"hover-{name}.json"), "--warnings-json")
    assert r.returncode == 0, r.stderr
    assert [w["pointer"] for w in json.loads(r.stdout)] == EXPECTED_WARNINGS.get(name, [])


@pytest.mark.parametrize("path", sorted(os.listdir(DATA)))
def test_preset_studies_are_valid_under_the_schema(path):
    with open(os.path.join(DATA, path)) as f:
        assert list(validator().iter_errors(json.load(f))) == []


@pytest.mark.parametrize("name", PRESETS)
def test_canonical_form_holds_the_values_and_reruns_to_itself(name, tmp_path):
    path = os.path.join(DATA, f"hover-{name}.json")
    r = validate(path, "--canonical")
    assert r.returncode == 0, r.stderr
    canonical = json.loads(r.stdout)
    assert "preset" not in canonical["base"]["vehicle"]
    again = tmp_path / "again.json"
    again.write_text(r.stdout)
    r2 = validate(str(again), "--canonical")
    assert r2.returncode == 0, r2.stderr
    assert json.loads(r2.stdout) == canonical


@pytest.mark.parametrize("name", PRESETS)
def test_preset_flies_its_hover_and_holds_altitude(name, tmp_path):
    out = tmp_path / f"{name}.h5"
    r = subprocess.run([engine(), "run", os.path.join(DATA, f"hover-{name}.json"), "-o", str(out),
                        "--progress", "none"], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    res = rio.load(str(out), with_trajectories=False)
    assert res.n_runs == 2
    for run in range(res.n_runs):
        variant = res.variant_names[int(res.variant_id[run])]
        label = f"{name}/{variant}"
        assert res.status_name(int(res.status[run])) == "ok", label
        rms = res.metrics["rms_altitude_error_hover"][run]
        final = res.metrics["final_position_error"][run]
        tilt = res.metrics["max_tilt_deg"][run]
        print(f"{label}: rms_altitude_error_hover {rms:.3g} m, final_position_error "
              f"{final:.3g} m, max_tilt_deg {tilt:.3g}")
        assert rms < MAX_RMS_ALTITUDE_ERROR, label
        assert final < MAX_FINAL_POSITION_ERROR, label
        assert tilt < MAX_TILT_DEG, label


def test_a_vehicle_its_rotors_cannot_lift_is_refused():
    r = validate(os.path.join(DATA, "heavy-crazyflie.json"))
    assert r.returncode == 2
    lines = [l.strip() for l in r.stderr.splitlines()]
    # The motor's top speed and the controller's limit are both 2500 rad/s: either may bind.
    assert any(l.startswith(("/base/motor/voltage_max: ", "/base/vehicle/mass: "))
               and "cannot hover" in l for l in lines), r.stderr


def test_a_thin_thrust_margin_is_warned():
    r = validate(os.path.join(DATA, "laden-crazyflie.json"), "--warnings-json")
    assert r.returncode == 0, r.stderr
    warnings = json.loads(r.stdout)
    assert any(w["pointer"] in ("/base/motor/voltage_max", "/base/vehicle/mass")
               and "thrust-to-weight 1.47" in w["message"] for w in warnings), warnings


def test_a_preset_cannot_be_a_parameter(tmp_path):
    study = tmp_path / "sweep.json"
    study.write_text(json.dumps({"name": "sweep", "parameters": [
        {"pointer": "/vehicle/preset", "choice": {"values": ["paper", "crazyflie"]}}]}))
    r = validate(str(study))
    assert r.returncode == 2
    assert "/parameters/0/pointer: " in r.stderr and "cannot be varied" in r.stderr, r.stderr

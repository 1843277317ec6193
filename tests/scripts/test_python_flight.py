"""quadmc.fly (engine/python): the trajectories and metrics of `quadmc rerun`, bit for bit;
NumPy arrays over the engine's buffers; frames; bad arguments."""

import os

import h5py
import numpy as np
import pytest

from pymodule import ROOT, cli, import_quadmc

quadmc = import_quadmc()
SMOKE = os.path.join(ROOT, "studies", "smoke.json")
PAPER = os.path.join(ROOT, "studies", "paper-table1.json")


def same_bits(a, b) -> bool:
    a, b = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    return a.shape == b.shape and a.tobytes() == b.tobytes()


def rerun_file(tmp_path, study, sample, variant):
    """`quadmc run` then `quadmc rerun --sample --variant`: the results and the rerun's file."""
    results, out = tmp_path / "run.h5", tmp_path / f"rerun_{sample}.h5"
    if not results.exists():
        cli("run", study, "-o", results, "--threads", 1, "--progress", "none")
    cli("rerun", results, "--sample", sample, "--variant", variant, "-o", out)
    return results, out


def assert_equals_rerun(flight, results, rerun, sample, variant):
    with h5py.File(rerun, "r") as f:
        group = f[f"trajectories/sample_{sample}/{variant}"]
        assert set(group) == set(flight.signals)
        for name in group:
            assert same_bits(group[name][()], flight.signals[name]), name
    df = quadmc.read(results)
    row = df[(df.sample_id == sample) & (df.variant == variant)].iloc[0]
    for m in df.attrs["definitions"]:
        assert same_bits(row[m], flight.metrics[m]), m
    assert row.status == flight.status


def test_study_fly_equals_rerun(tmp_path):
    s = quadmc.Study.load(SMOKE)
    variant = list(s.variants)[-1]
    results, rerun = rerun_file(tmp_path, SMOKE, 1, variant)
    flight = quadmc.fly(s, sample=1, variant=variant)
    assert flight.variant == variant and flight.ok
    assert_equals_rerun(flight, results, rerun, 1, variant)
    every = s.fly(sample=1)
    assert list(every) == list(s.variants)
    assert same_bits(every[variant].position, flight.position)


def test_config_fly_equals_rerun_of_the_paper(tmp_path):
    s = quadmc.Study.load(PAPER)
    full = s.variants["full"]
    results, rerun = rerun_file(tmp_path, PAPER, 0, "full")
    flight = quadmc.fly(s.config(0), factors=full, seed=s.seed)
    assert_equals_rerun(flight, results, rerun, 0, "full")
    assert flight.t[-1] == pytest.approx(25.0)


def test_arrays_are_engine_buffers():
    f = quadmc.fly({"scenario": {"duration": 1.0}}, factors=["gyro", "drag"])
    n = f.t.shape[0]
    assert n == 1001  # dt 1 ms, every step and step 0
    for name, width in [("position", 3), ("euler", 3), ("rotor_speed", 4),
                        ("rotor_speed_cmd", 4), ("motor_voltage", 4), ("wind_inertial", 3),
                        ("desired_velocity", 3)]:
        a = f.signals[name]
        assert a.shape == (n, width) and a.dtype == np.float64
        assert not a.flags.owndata and a.base is not None  # the engine's vector, no copy
    assert f.wind is f.signals["wind_inertial"]
    assert f.state.shape == (n, 12)
    assert f.factors["gyro"] and f.factors["drag"] and not f.factors["wind"]
    assert set(f.metrics) >= {"energy_J", "max_tilt_deg"} and f.units["position"] == "m"


def test_decimation_and_seed_sample():
    a = quadmc.fly({"scenario": {"duration": 1.0}}, decimation=10)
    assert a.t.shape[0] == 101
    turb = {"scenario": {"duration": 1.0}, "wind": {"turbulence": {"enabled": True}}}
    x = quadmc.fly(turb, factors="all", seed=3, sample=0)
    y = quadmc.fly(turb, factors="all", seed=3, sample=1)
    z = quadmc.fly(turb, factors="all", seed=3, sample=1)
    assert not same_bits(x.wind, y.wind) and same_bits(y.wind, z.wind)


def test_to_frame():
    f = quadmc.fly({"scenario": {"duration": 0.5}})
    df = f.to_frame()
    assert df.index.name == "t" and len(df) == f.t.shape[0]
    assert {"position_x", "euler_roll", "rotor_speed_4", "wind_inertial_z"} <= set(df.columns)
    assert df.attrs["units"]["position_x"] == "m"
    assert same_bits(df["rotor_speed_2"].to_numpy(), f.rotor_speed[:, 1])


def test_to_xarray_or_clear_import_error():
    f = quadmc.fly({"scenario": {"duration": 0.2}})
    try:
        import xarray  # noqa: F401
    except ImportError:
        with pytest.raises(ImportError, match="xarray"):
            f.to_xarray()
        return
    ds = f.to_xarray()
    assert same_bits(ds["position"].values, f.position)


@pytest.mark.parametrize("kwargs, error", [
    ({"config": 3}, TypeError),
    ({"config": "paper"}, TypeError),
    ({"factors": 7}, TypeError),
    ({"factors": [1]}, TypeError),
    ({"seed": "1"}, TypeError),
    ({"seed": -1}, ValueError),
    ({"seed": 2 ** 64}, ValueError),
    ({"sample": 1.0}, TypeError),
    ({"sample": -2}, ValueError),
    ({"decimation": 0}, ValueError),
    ({"variant": "full"}, ValueError),
])
def test_fly_bad_arguments(kwargs, error):
    kwargs = {"config": {"scenario": {"duration": 0.1}}, **kwargs}
    with pytest.raises(error):
        quadmc.fly(**kwargs)


def test_fly_unknown_factor_names_the_pointer():
    with pytest.raises(quadmc.ValidationError) as e:
        quadmc.fly({"scenario": {"duration": 0.1}}, factors=["gyro", "gyroo"])
    assert e.value.pointer == "/gyroo" and "gyro" in str(e.value)


def test_fly_study_bad_variant_and_sample():
    s = quadmc.Study.load(SMOKE)
    with pytest.raises(ValueError, match="variant"):
        quadmc.fly(s, sample=0)
    with pytest.raises(ValueError, match="not in the study"):
        s.fly(0, variant="nope")
    with pytest.raises(IndexError):
        s.fly(5, variant=list(s.variants)[0])

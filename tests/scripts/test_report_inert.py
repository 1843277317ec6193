"""The report leaves out the parameters no variant's flight depends on and
says so: the verdict comes from the file's study_warnings, else from `quadmc validate
--warnings-json` on the stored study, else the report says it could not check."""

import csv
import json
import os
import subprocess

import numpy as np
import pytest

import synthetic
from quadmc_report import cli
from quadmc_report import inert as rinert
from quadmc_report import io as rio

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
N = 16
MASS = np.linspace(0.9, 1.1, N)
# The gust peak follows the mass exactly: any analysis of it would find the mass's effect.
GUST = 2.0 + 10.0 * (MASS - 0.9)
GUST_WARNING = ('"gust_peak" (/wind/gusts/1/peak) cannot change any variant\'s flight: no '
                'variant has the wind factor on (add "wind" to /factors); its values are '
                'recorded but no metric depends on them')
VARIANTS = synthetic.factorial_variants(("gyro", "centripetal"))


def metrics(sample, factors, params, rng):
    out = synthetic.default_metrics(sample, factors, params, rng)
    # rms_velocity_error's gyro effect grows with the mass (and so, by construction, with the
    # gust peak the flights never feel).
    out["rms_velocity_error"] = 1.0 + factors["gyro"] * 5.0 * (params["mass"] - 0.9) + \
        0.001 * rng.standard_normal()
    return out


def study():
    return {"name": "inert", "seed": 3, "base": {},
            "parameters": [
                {"name": "gust_peak", "pointer": "/wind/gusts/1/peak",
                 "uniform": {"lower": 2.0, "upper": 4.0}},
                {"name": "mass", "pointer": "/vehicle/mass",
                 "uniform": {"lower": 0.9, "upper": 1.1}}],
            "sampling": {"design": "random", "samples": N},
            "factors": {"full_factorial": ["gyro", "centripetal"]}}


def write(path, warnings):
    return synthetic.write(path, n_samples=N, variants=VARIANTS, metric_fn=metrics,
                           params={"gust_peak": ("/wind/gusts/1/peak", GUST),
                                   "mass": ("/vehicle/mass", MASS)},
                           study=study(), study_warnings=warnings)


def report(path, outdir):
    return cli.run(str(path), str(outdir), n_boot=200)


def read_csv(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def assert_not_analysed(out, outdir):
    a = out["analysis"]
    assert set(a.inert.inert) == {"gust_peak"}
    assert "gust_peak" not in a.res.params and "mass" in a.res.params
    assert all(m.parameter != "gust_peak" for m in a.modulations)
    assert any(m.parameter == "mass" for m in a.modulations)
    assert all(r["parameter"] != "gust_peak" for r in a.sensitivity)
    assert any(r["parameter"] == "mass" for r in a.sensitivity)
    for name in ("parameter_effects.csv", "sensitivity.csv"):
        rows = read_csv(os.path.join(outdir, name))
        assert rows and all(r["parameter"] != "gust_peak" for r in rows), name
    with open(out["summary"]) as f:
        text = f.read()
    assert "Not analysed, because no variant's flight depends on them: gust_peak" in text
    assert "not analysed: cannot change any variant's flight" in text  # the parameter table
    assert "no variant has the wind factor on" in text


def test_the_files_warnings_leave_the_inert_parameter_out(tmp_path):
    path = write(tmp_path / "r.h5", [{"pointer": "/parameters/0/pointer",
                                      "message": GUST_WARNING},
                                     {"pointer": "/base/vehicle/inertia/Izz",
                                      "message": "not an inert-parameter warning"}])
    out = report(path, tmp_path / "out")
    assert out["analysis"].inert.source == "file"
    assert_not_analysed(out, tmp_path / "out")


def test_without_any_inert_warning_every_parameter_is_analysed(tmp_path):
    out = report(write(tmp_path / "r.h5", []), tmp_path / "out")
    a = out["analysis"]
    assert a.inert.source == "file" and not a.inert.inert
    # The gust peak copies the mass, so it is (wrongly, but as told) found to modulate too.
    assert {m.parameter for m in a.modulations} == {"gust_peak", "mass"}


def test_an_older_file_asks_the_engine(tmp_path, monkeypatch):
    # A stand-in engine that records its arguments and prints the warning.
    log = tmp_path / "args.json"
    fake = tmp_path / "quadmc"
    fake.write_text("#!/usr/bin/python3\nimport json, sys\n"
                    f"json.dump(sys.argv[1:], open({str(log)!r}, 'w'))\n"
                    f"study = json.load(open(sys.argv[2]))\n"
                    "assert study['name'] == 'inert', study\n"
                    f"print(json.dumps([{{'pointer': '/parameters/0/pointer', "
                    f"'message': {GUST_WARNING!r}}}]))\n")
    fake.chmod(0o755)
    monkeypatch.setenv("QUADMC_BIN", str(fake))
    out = report(write(tmp_path / "r.h5", None), tmp_path / "out")
    assert out["analysis"].inert.source == "engine"
    args = json.loads(log.read_text())
    assert args[0] == "validate" and "--warnings-json" in args
    assert_not_analysed(out, tmp_path / "out")


def test_without_a_verdict_the_report_says_it_did_not_check(tmp_path, monkeypatch):
    monkeypatch.setattr(rinert, "find_engine", lambda: None)
    out = report(write(tmp_path / "r.h5", None), tmp_path / "out")
    a = out["analysis"]
    assert a.inert.source is None and not a.inert.inert
    assert {m.parameter for m in a.modulations} == {"gust_peak", "mass"}
    assert any("was not checked" in n and "QUADMC_BIN" in n for n in a.notes)


def test_a_real_run_stores_the_engines_verdict(tmp_path):
    exe = rinert.find_engine()
    if exe is None:
        pytest.skip("no quadmc binary (set QUADMC_BIN)")
    s = study()
    s["name"] = "inert-real"
    s["base"] = {"scenario": {"duration": 1.0, "maneuver_start": 0.5},
                 "metrics": {"hover_window_start": 0.25, "maneuver_skip": 0.25}}
    s["sampling"]["samples"] = 4
    spath = tmp_path / f"study-{os.getpid()}.json"
    spath.write_text(json.dumps(s))
    res_path = tmp_path / f"r-{os.getpid()}.h5"
    r = subprocess.run([exe, "run", str(spath), "-o", str(res_path), "--progress", "none",
                        "--threads", "1"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert "gust_peak" in r.stderr or "gust_peak" in r.stdout  # run repeats the warning
    res = rio.load(str(res_path))
    check = rinert.check(res)
    assert check.source == "file"
    assert set(check.inert) == {"gust_peak"}
    assert "no variant has the wind factor on" in check.inert["gust_peak"]

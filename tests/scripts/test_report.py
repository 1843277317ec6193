"""The report end to end: on synthetic files (factorial with failures, the paper's three
variants, a saltelli design), on a real file from the engine when it is built, the version
refusal of the command line, and rendering of the HTML in headless Chromium."""

import csv
import os
import shutil
import subprocess
import sys

import numpy as np
import pytest

import synthetic
from quadmc_report import cli

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
REPORT = os.path.join(ROOT, "scripts", "report")
N_BOOT = 300  # enough for the outputs to exist; the statistics tests check the intervals
CHROMIUM = "/usr/bin/chromium"


def read_csv(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def assert_png(path):
    with open(path, "rb") as f:
        assert f.read(8) == b"\x89PNG\r\n\x1a\n", path


@pytest.fixture(scope="module")
def factorial_report(tmp_path_factory):
    d = tmp_path_factory.mktemp("factorial")
    path = synthetic.write(d / "r.h5", n_samples=12,
                           params={"gust_peak": ("/wind/gusts/1/peak",
                                                 np.linspace(3, 5, 12)),
                                   "direction": ("/wind/direction", np.linspace(0, 1, 12)[::-1])},
                           failures={(4, 3): (1, "diverged at t = 12.3 s"),
                                     (7, 0): (4, "wall-time limit 60 s")})
    out = cli.run(path, str(d / "report"), n_boot=N_BOOT)
    return d / "report", out


def test_every_table_and_figure_exists(factorial_report):
    outdir, out = factorial_report
    for name in ("report.html", "summary.md", "effects.csv", "variance_shares.csv",
                 "sensitivity.csv", "failures.csv", "table1.csv", "variant_means.csv"):
        assert (outdir / name).stat().st_size > 0, name
    for name in ("fig4_gusts", "fig5_profile", "fig7_velocities", "fig8_coordinates",
                 "rotor_speeds", "rotor_speed_differences", "effects", "variance_shares",
                 "distributions", "sensitivity"):
        assert name in out["figures"], name
        assert_png(out["figures"][name])
    assert (outdir / "figures" / "spearman.png").exists()


def test_tables_content(factorial_report):
    outdir, out = factorial_report
    effects = read_csv(outdir / "effects.csv")
    metrics = {r["metric"] for r in effects}
    assert "energy_J" in metrics and "failure_time" not in metrics  # all NaN: reported in notes
    energy = [r for r in effects if r["metric"] == "energy_J"]
    assert energy[0]["term"] == "gyro" and float(energy[0]["variance_share"]) > 0.5
    assert len(energy) == 4 + 6  # main effects + two-factor interactions of 4 toggles
    shares = read_csv(outdir / "variance_shares.csv")
    total = sum(float(r["share"]) for r in shares if r["metric"] == "energy_J")
    assert total == pytest.approx(1.0, abs=1e-9)
    failures = read_csv(outdir / "failures.csv")
    assert [(int(r["sample_id"]), r["status"]) for r in failures] == [(4, "diverged"),
                                                                      (7, "timeout")]
    assert all(int(r["n_samples"]) == 10 for r in effects)
    sens = read_csv(outdir / "sensitivity.csv")
    assert {r["method"] for r in sens} == {"spearman"}
    summary = (outdir / "summary.md").read_text()
    assert "**Failed runs: 2.**" in summary and "2 sample(s) excluded" in summary
    assert "max |difference| = 0 m/s" in summary  # the synthetic wind follows eq (18)-(19)


def test_html_is_self_contained(factorial_report):
    outdir, out = factorial_report
    text = (outdir / "report.html").read_text()
    assert text.count("data:image/png;base64,") == len(out["figures"])
    assert "src=\"figures/" not in text and "<script" not in text


def test_saltelli_design_gives_sobol_indices(tmp_path):
    """Metric = Ishigami of three sampled parameters in the engine's saltelli row order."""
    n, k = 256, 3
    rng = np.random.Generator(np.random.PCG64(1))
    a, b = rng.uniform(-np.pi, np.pi, (n, k)), rng.uniform(-np.pi, np.pi, (n, k))
    ab = [np.where(np.arange(k) == i, b, a) for i in range(k)]  # the engine's row order:
    p = np.stack([a] + ab + [b], axis=1).reshape(n * (k + 2), k)  # A_i, AB^(1..k)_i, B_i
    names = ["x1", "x2", "x3"]

    def metrics(sample, factors, params, rng):
        out = synthetic.default_metrics(sample, factors, params, rng)
        x = [params[nm] for nm in names]
        out["energy_J"] = np.sin(x[0]) + 7 * np.sin(x[1]) ** 2 + 0.1 * x[2] ** 4 * np.sin(x[0])
        return out

    study = {"name": "salt", "description": "", "seed": 1,
             "sampling": {"design": "saltelli", "samples": n}, "factors": {}}
    path = synthetic.write(tmp_path / "s.h5", n_samples=p.shape[0],
                           variants=synthetic.PAPER_VARIANTS[:2], metric_fn=metrics,
                           params={nm: (f"/x/{nm}", p[:, i]) for i, nm in enumerate(names)},
                           study=study, trajectory_samples=())
    out = cli.run(path, str(tmp_path / "rep"), n_boot=N_BOOT)
    rows = [r for r in read_csv(tmp_path / "rep" / "sensitivity.csv")
            if r["metric"] == "energy_J" and r["variant"] == "simplified"]
    st_ = {r["parameter"]: float(r["ST"]) for r in rows}
    # N = 256 base rows only: loose (0.15) but separates x1, x2 (~0.5) from x3 (0.24) and 0
    assert st_ == pytest.approx({"x1": 0.5576, "x2": 0.4424, "x3": 0.2437}, abs=0.15)
    assert "sensitivity" in out["figures"] and out["figures"]["sensitivity"].endswith("sobol.png")
    assert "fig7_velocities" not in out["figures"]  # no trajectories kept: said, not drawn


def run_cli(*args, env=None):
    return subprocess.run([REPORT, *map(str, args)], capture_output=True, text=True, env=env,
                          timeout=600)


def test_cli_refuses_unknown_format_version(tmp_path):
    path = synthetic.write(tmp_path / "v99.h5", n_samples=1, format_version=99)
    r = run_cli(path, "-o", tmp_path / "out")
    assert r.returncode == 2 and "unsupported results format_version 99" in r.stderr
    assert not (tmp_path / "out" / "report.html").exists()


def test_cli_says_what_is_missing_without_numpy(tmp_path):
    fake = tmp_path / "bin"
    fake.mkdir()
    stub = fake / "python3"  # an interpreter that sees none of the packages
    stub.write_text(f"#!/bin/sh\nexec {sys.executable} -S -I \"$@\"\n")
    stub.chmod(0o755)
    env = {"PATH": f"{fake}:/bin", "QUADMC_PYTHON": str(stub), "HOME": str(tmp_path)}
    script = tmp_path / "report"
    shutil.copy(REPORT, script)
    text = script.read_text().replace("/usr/bin/python3", str(stub))
    script.write_text(text)
    r = subprocess.run(["/bin/bash", str(script), "x.h5", "-o", "y"], capture_output=True,
                       text=True, env=env, timeout=60)
    assert r.returncode == 3
    assert "missing numpy scipy h5py matplotlib" in r.stderr and "scripts/setup" in r.stderr


def test_report_of_a_real_engine_file(tmp_path):
    binary = os.environ.get("QUADMC_BIN", os.path.join(ROOT, "build", "release", "bin", "quadmc"))
    study = os.path.join(ROOT, "studies", "smoke.json")
    if not os.access(binary, os.X_OK):
        pytest.skip(f"engine binary {binary} not built (set QUADMC_BIN or run scripts/test)")
    if not os.path.exists(study):
        pytest.skip("studies/smoke.json absent (written with the study format, issue 4)")
    # CLI11 answers `quadmc run --help` with the top-level help when `run` does not exist, so
    # look for the subcommand in the list instead.
    probe = subprocess.run([binary, "--help"], capture_output=True, text=True, timeout=60)
    if not any(line.split()[:1] == ["run"] for line in probe.stdout.splitlines()):
        pytest.skip(f"`{binary}` has no `run` subcommand in this build (issue 5)")
    h5 = tmp_path / "smoke.h5"
    r = subprocess.run([binary, "run", study, "-o", str(h5), "--progress", "none"],
                       capture_output=True, text=True, timeout=600)
    # Exit code 1 means some runs failed; the file is still complete and must be reported.
    assert h5.exists(), f"quadmc run wrote no file ({r.returncode}): {r.stderr}"
    out = run_cli(h5, "-o", tmp_path / "rep", "--bootstrap", N_BOOT)
    assert out.returncode == 0, out.stderr
    for name in ("report.html", "summary.md", "effects.csv", "variance_shares.csv"):
        assert (tmp_path / "rep" / name).stat().st_size > 0, name
    for name in ("fig4_gusts.png", "fig5_profile.png", "effects.png", "distributions.png"):
        assert_png(tmp_path / "rep" / "figures" / name)
    # Independent checks of the engine by the report's own Python, on the real file:
    from quadmc_report import analysis
    from quadmc_report import io as rio
    a = analysis.analyse(rio.load(str(h5)), n_boot=N_BOOT)
    if a.wind_check is not None:  # eq (18)-(19) in Python == the C++ wind, to round-off
        assert a.wind_check["max_abs_diff"] < 1e-9, a.wind_check
    # The e_rotor recomputation is limited by the trajectory decimation; `quadmc rerun` keeps
    # every integrator step, and then Python's trapezoid must equal the engine's metric.
    if not any(line.split()[:1] == ["rerun"] for line in probe.stdout.splitlines()):
        return
    rerun = tmp_path / "rerun.h5"
    r = subprocess.run([binary, "rerun", str(h5), "--sample", "0", "-o", str(rerun)],
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    b = analysis.analyse(rio.load(str(rerun)), n_boot=N_BOOT)
    assert b.e_rotor_check is not None and b.e_rotor_check["max_rel_diff"] < 1e-9, \
        b.e_rotor_check


@pytest.mark.skipif(not os.access(CHROMIUM, os.X_OK), reason="chromium not installed")
def test_html_renders_in_headless_chromium(factorial_report, tmp_path):
    import matplotlib.image as mpimg
    outdir, _ = factorial_report
    shot = tmp_path / "shot.png"
    cmd = [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
           "--no-first-run", "--disable-background-networking", "--disable-component-update",
           "--disable-sync", f"--user-data-dir={tmp_path / 'profile'}", f"--screenshot={shot}",
           "--window-size=1200,2000", f"file://{outdir / 'report.html'}"]
    subprocess.run(cmd, capture_output=True, timeout=180)
    assert shot.exists() and shot.stat().st_size > 0, "chromium wrote no screenshot"
    img = mpimg.imread(str(shot))[..., :3]
    assert img.shape[0] >= 1000 and img.shape[1] >= 1000
    assert float(img.std()) > 0.05  # text, tables and plots, not a blank page
    colours = np.unique((img.reshape(-1, 3) * 255).astype(np.uint8), axis=0)
    assert len(colours) > 50  # anti-aliased figures, not only black text on white


def test_cli_runs_from_a_directory_with_stdlib_named_files(tmp_path):
    """quadmc_report has io.py and html.py; run from inside it they must not shadow the
    standard library (the entry runs Python in isolated mode)."""
    path = synthetic.write(tmp_path / "s.h5", n_samples=2, variants=synthetic.PAPER_VARIANTS,
                           trajectory_samples=())
    r = subprocess.run([REPORT, str(path), "-o", str(tmp_path / "out"), "--bootstrap", "100"],
                       capture_output=True, text=True, timeout=600,
                       cwd=os.path.join(ROOT, "scripts", "quadmc_report"))
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "out" / "report.html").exists()


def test_effect_bars_plot_an_interval_that_misses_the_mean(tmp_path):
    """A percentile interval can exclude the mean by round-off when the paired differences are
    equal in every sample up to the last bits (seen on a real file: deterministic no-wind
    variants); the bars must still be drawn."""
    from types import SimpleNamespace
    from quadmc_report import figures
    from quadmc_report import statistics as st
    mean = 14.79
    row = st.EffectRow("e_rotor1", "no_friction", "variant_vs_reference", mean,
                       np.nextafter(mean, 20), np.nextafter(np.nextafter(mean, 20), 20), 0.0,
                       float("nan"), 8, "rad^2/s")
    a = SimpleNamespace(effects=[row], settings={"level": 0.95})
    assert_png(figures.effects(a, str(tmp_path)))


def test_saltelli_design_repeated_over_grid_points(tmp_path):
    """docs/studies.md: sample = grid_index * rows + row, the same design rows at every grid
    point; Sobol indices are computed per grid point (here the output's x2 weight is the grid
    parameter: 7 at the first point, 0 at the second, so x2's index drops to 0)."""
    n, k = 128, 3
    rng = np.random.Generator(np.random.PCG64(3))
    a, b = rng.uniform(-np.pi, np.pi, (n, k)), rng.uniform(-np.pi, np.pi, (n, k))
    ab = [np.where(np.arange(k) == i, b, a) for i in range(k)]
    design = np.stack([a] + ab + [b], axis=1).reshape(n * (k + 2), k)
    p = np.concatenate([design, design])
    weight = np.repeat([7.0, 0.0], design.shape[0])
    names = ["x1", "x2", "x3"]

    def metrics(sample, factors, params, rng):
        out = synthetic.default_metrics(sample, factors, params, rng)
        x = [params[nm] for nm in names]
        out["energy_J"] = np.sin(x[0]) + params["w"] * np.sin(x[1]) ** 2 + \
            0.1 * x[2] ** 4 * np.sin(x[0])
        return out

    study = {"name": "salt-grid", "description": "", "seed": 1,
             "parameters": [{"name": "w", "pointer": "/x/w", "grid": [7.0, 0.0]}] +
                           [{"name": nm, "pointer": f"/x/{nm}", "uniform": {"lower": -3.2,
                                                                             "upper": 3.2}}
                            for nm in names],
             "sampling": {"design": "saltelli", "samples": n}, "factors": {}}
    params = {nm: (f"/x/{nm}", p[:, i]) for i, nm in enumerate(names)}
    params["w"] = ("/x/w", weight)
    path = synthetic.write(tmp_path / "sg.h5", n_samples=p.shape[0],
                           variants=synthetic.PAPER_VARIANTS[:1], metric_fn=metrics,
                           params=params, study=study, trajectory_samples=())
    cli.run(path, str(tmp_path / "rep"), n_boot=N_BOOT)
    rows = [r for r in read_csv(tmp_path / "rep" / "sensitivity.csv")
            if r["metric"] == "energy_J"]
    assert {r["method"] for r in rows} == {"sobol"}
    st2 = {r["grid"]: float(r["ST"]) for r in rows if r["parameter"] == "x2"}
    assert set(st2) == {"w=7", "w=0"}
    assert st2["w=7"] == pytest.approx(0.4424, abs=0.15) and abs(st2["w=0"]) < 1e-9


def test_saturated_runs_are_counted_and_flagged(tmp_path):
    """Runs above the round-off-sensitive saturation (docs/metrics.md) are counted per variant and
    named in the key findings; a file without any gets no such line."""
    from quadmc_report import analysis
    from quadmc_report import io as rio

    def metrics(level_with_wind):
        def fn(sample, factors, params, rng):
            out = synthetic.default_metrics(sample, factors, params, rng)
            out["saturation_fraction"] = level_with_wind if factors["wind"] else 0.008
            return out
        return fn

    path = synthetic.write(tmp_path / "sat.h5", n_samples=6, metric_fn=metrics(0.3),
                           failures={(2, 15): (1, "diverged at t = 3 s")})
    res = rio.load(path)
    sat = analysis.saturated_runs(res)
    wind_variants = [name for name, f in zip(res.variant_names, res.variant_factors())
                     if f["wind"]]
    assert len(wind_variants) == 8
    assert sat["of"] == 16 * 6 - 1  # the failed run is not counted
    assert sat["runs"] == 8 * 6 - 1
    assert sat["median"] == pytest.approx(0.3)
    for name, (above, flown) in sat["per_variant"].items():
        assert above == (flown if name in wind_variants else 0), name
    cli.run(path, str(tmp_path / "report"), n_boot=N_BOOT)
    summary = (tmp_path / "report" / "summary.md").read_text()
    assert ("Motors at a voltage limit for more than 1 % of the flight in 47 of 95 runs "
            "(most runs of " + ", ".join(wind_variants) + "), for a median 30 % of it. "
            "Flights that long at a limit can depend on round-off") in summary

    quiet = synthetic.write(tmp_path / "quiet.h5", n_samples=6, metric_fn=metrics(0.009))
    assert analysis.saturated_runs(rio.load(quiet))["runs"] == 0
    cli.run(quiet, str(tmp_path / "quiet"), n_boot=N_BOOT)
    assert "voltage limit" not in (tmp_path / "quiet" / "summary.md").read_text()

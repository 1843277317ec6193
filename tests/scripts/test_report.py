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


# What a figure must show, measured on the factorial fixture's twelve figures: each is at least
# 487 x 396 px; 8.5-55 % of its pixels differ from the background (the corner's colour) and
# 0.70-47 % are saturated colours (max - min channel > 40: plotted data; axes, text and grid are
# grey, and empty axes have none: 6 % ink, 0 coloured). The bounds keep a factor 2 or more below
# the smallest (on smoke.json's engine file: ink 5.1 %, coloured 0.0029); ink guards against a
# blank image, the coloured fraction against empty axes.
MIN_FIGURE_PX = (400, 300)
MIN_INK = 0.025
MIN_COLOURED = 0.002


def assert_png(path, coloured_data=True, min_px=MIN_FIGURE_PX):
    """Decode the figure and check its size (at least `min_px`, width and height), its ink and
    (unless the figure may be all grey, as the effect bars are when no interval excludes 0) that
    it shows coloured plotted data."""
    from PIL import Image
    with open(path, "rb") as f:
        assert f.read(8) == b"\x89PNG\r\n\x1a\n", path
    with Image.open(path) as im:
        im.load()  # decodes every row: a truncated file raises here
        rgb = np.asarray(im.convert("RGB")).astype(int)
    height, width = rgb.shape[:2]
    assert width >= min_px[0] and height >= min_px[1], (path, width, height)
    ink = float(np.mean(np.any(rgb != rgb[0, 0], axis=-1)))
    coloured = float(np.mean(rgb.max(axis=-1) - rgb.min(axis=-1) > 40))
    assert MIN_INK <= ink <= 0.95, (path, ink)
    assert not coloured_data or coloured >= MIN_COLOURED, (path, coloured, "no plotted data")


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
                 "sensitivity.csv", "failures.csv", "table1.csv", "variant_means.csv",
                 "failure_probabilities.csv", "parameter_effects.csv"):
        assert (outdir / name).stat().st_size > 0, name
    for name in ("fig4_gusts", "fig5_profile", "fig7_velocities", "fig8_coordinates",
                 "rotor_speeds", "rotor_speed_differences", "effects", "variance_shares",
                 "distributions", "sensitivity", "effect_vs_parameters", "modulation"):
        assert name in out["figures"], name
        assert_png(out["figures"][name])
    assert_png(outdir / "figures" / "spearman.png")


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
    # Key findings come before the first figure; the per-metric tables are collapsed.
    assert text.index("Key findings") < text.index("data:image/png")
    assert text.count("<details>") >= 17
    first_figure = text.index("<figure>")
    assert text[:first_figure].count("<table>") <= 1  # only the collapsed provenance table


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


def test_cli_refuses_a_file_that_is_not_hdf5_in_one_line(tmp_path):
    path = tmp_path / "study.json"
    path.write_text('{"name": "not results"}\n')
    r = run_cli(path, "-o", tmp_path / "out")
    assert r.returncode == 2 and "Traceback" not in r.stderr
    assert r.stderr.count("\n") == 1 and "not a quadmc results file" in r.stderr
    assert not (tmp_path / "out").exists()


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
        pytest.skip("studies/smoke.json absent")
    # CLI11 answers `quadmc run --help` with the top-level help when `run` does not exist, so
    # look for the subcommand in the list instead.
    probe = subprocess.run([binary, "--help"], capture_output=True, text=True, timeout=60)
    if not any(line.split()[:1] == ["run"] for line in probe.stdout.splitlines()):
        pytest.skip(f"`{binary}` has no `run` subcommand in this build")
    h5 = tmp_path / "smoke.h5"
    r = subprocess.run([binary, "run", study, "-o", str(h5), "--progress", "none"],
                       capture_output=True, text=True, timeout=600)
    # Exit code 1 means some runs failed; the file is still complete and must be reported.
    assert h5.exists(), f"quadmc run wrote no file ({r.returncode}): {r.stderr}"
    out = run_cli(h5, "-o", tmp_path / "rep", "--bootstrap", N_BOOT)
    assert out.returncode == 0, out.stderr
    for name in ("report.html", "summary.md", "effects.csv", "variance_shares.csv"):
        assert (tmp_path / "rep" / name).stat().st_size > 0, name
    # smoke.json's two samples give no effect interval that excludes 0: grey bars only (measured
    # there: coloured fractions 0.0081, 0.0098, 0 and 0.0029; ink 5.1-16 %).
    for name in ("fig4_gusts.png", "fig5_profile.png", "effects.png", "distributions.png"):
        assert_png(tmp_path / "rep" / "figures" / name, coloured_data=name != "effects.png")
    # Independent checks of the engine by the report's own Python, on the real file:
    from quadmc_report import analysis
    from quadmc_report import io as rio
    a = analysis.analyse(rio.load(str(h5)), n_boot=N_BOOT)
    if a.wind_check is not None:  # eq (18)-(19) in Python == the C++ wind, to round-off
        assert a.wind_check["max_abs_diff"] < 1e-9, a.wind_check
    # The e_rotor recomputation is limited by the trajectory decimation; `quadmc rerun` keeps
    # every integrator step, and then Python's trapezoid must equal the engine's metric.
    if not any(line.split()[:1] == ["rerun"] for line in probe.stdout.splitlines()):
        pytest.skip(f"`{binary}` has no `rerun` subcommand: the e_rotor and velocity checks "
                    "were not made")
    rerun = tmp_path / "rerun.h5"
    r = subprocess.run([binary, "rerun", str(h5), "--sample", "0", "-o", str(rerun)],
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    b = analysis.analyse(rio.load(str(rerun)), n_boot=N_BOOT)
    assert b.e_rotor_check is not None and b.e_rotor_check["max_rel_diff"] < 1e-9, \
        b.e_rotor_check
    # The stored inertial velocity is the body velocity rotated by the stored angles
    # (MODEL.md eq 2, recomputed here), and the angle columns are named.
    import h5py
    from quadmc_report import figures
    with h5py.File(rerun) as f:
        g = f["trajectories/sample_0"]
        for name in g:
            sig = {k: g[name][k][()] for k in ("velocity_body", "euler", "velocity_inertial")}
            assert [c.decode() if isinstance(c, bytes) else c
                    for c in g[name]["euler"].attrs["columns"]] == ["roll", "pitch", "yaw"]
            mine = figures.inertial_velocity({k: sig[k] for k in ("velocity_body", "euler")})
            assert np.max(np.abs(mine - sig["velocity_inertial"])) < 1e-12, name


@pytest.mark.skipif(not os.access(CHROMIUM, os.X_OK), reason="chromium not installed")
def test_html_renders_in_headless_chromium(factorial_report, tmp_path):
    import matplotlib.image as mpimg
    outdir, _ = factorial_report
    shot = tmp_path / "shot.png"
    cmd = [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
           "--no-first-run", "--disable-background-networking", "--disable-component-update",
           "--disable-sync", f"--user-data-dir={tmp_path / 'profile'}", f"--screenshot={shot}",
           "--window-size=1200,2000", f"file://{outdir / 'report.html'}"]
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=180)
    assert r.returncode == 0, f"chromium exited {r.returncode}: {r.stderr[-2000:]}"
    assert shot.exists() and shot.stat().st_size > 0, "chromium wrote no screenshot"
    img = mpimg.imread(str(shot))[..., :3]
    assert img.shape[0] >= 1000 and img.shape[1] >= 1000
    assert float(img.std()) > 0.05  # text, tables and plots, not a blank page
    colours = np.unique((img.reshape(-1, 3) * 255).astype(np.uint8), axis=0)
    assert len(colours) > 50  # anti-aliased figures, not only black text on white


@pytest.mark.skipif(not os.access(CHROMIUM, os.X_OK), reason="chromium not installed")
def test_html_fits_a_1400_px_window(factorial_report, tmp_path):
    """No horizontal overflow at 1400 px: the page's scroll width, measured by Chromium on a
    copy of the report with one line of script added (the report itself has none)."""
    outdir, _ = factorial_report
    probe = tmp_path / "probe.html"
    text = (outdir / "report.html").read_text()
    probe.write_text(text.replace("</body>", "<script>document.title = 'W' + "
                                  "document.documentElement.scrollWidth + 'H' + "
                                  "document.documentElement.scrollHeight;</script></body>"))
    cmd = [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--no-first-run",
           "--disable-background-networking", "--disable-component-update", "--disable-sync",
           f"--user-data-dir={tmp_path / 'profile'}", "--window-size=1400,1000", "--dump-dom",
           f"file://{probe}"]
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=180)
    assert r.returncode == 0, f"chromium exited {r.returncode}: {r.stderr[-2000:]}"
    dom = r.stdout
    import re
    m = re.search(r"<title>W(\d+)H(\d+)</title>", dom)
    assert m, "chromium did not run the probe"
    width, height = int(m.group(1)), int(m.group(2))
    assert width <= 1400, f"page is {width} px wide at a 1400 px window"
    assert height > 2000  # figures laid out, not an empty page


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
    from quadmc_report import figures_stats as figures
    from quadmc_report import statistics as st
    mean = 14.79
    row = st.EffectRow("e_rotor1", "no_friction", "variant_vs_reference", mean,
                       np.nextafter(mean, 20), np.nextafter(np.nextafter(mean, 20), 20), 0.0,
                       float("nan"), 8, "rad^2/s")
    a = SimpleNamespace(effects=[row], settings={"level": 0.95})
    # One bar: the figure's height grows with its rows, 180 px for one (measured).
    assert_png(figures.effects(a, str(tmp_path)), min_px=(MIN_FIGURE_PX[0], 150))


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


def test_saturated_runs_are_measured_against_the_calm_variants(tmp_path):
    """A run is flagged when it spends more than twice as long at a voltage limit as the same
    sample's wind-off variants (take-off); a long flight whose every run saturates only during
    take-off is not flagged, whatever the share of the flight."""
    from quadmc_report import control
    from quadmc_report import io as rio

    def metrics(level_with_wind, calm=0.008):
        def fn(sample, factors, params, rng):
            out = synthetic.default_metrics(sample, factors, params, rng)
            out["saturation_fraction"] = level_with_wind if factors["wind"] else calm
            return out
        return fn

    path = synthetic.write(tmp_path / "sat.h5", n_samples=6, metric_fn=metrics(0.3),
                           failures={(2, 15): (1, "diverged at t = 3 s")})
    res = rio.load(path)
    sat = control.saturated_runs(res)
    wind_variants = [name for name, f in zip(res.variant_names, res.variant_factors())
                     if f["wind"]]
    assert len(wind_variants) == 8 and sat["metric"] == "saturation_fraction"
    assert sat["of"] == 16 * 6 - 1  # the failed run is not counted
    assert sat["runs"] == 8 * 6 - 1
    assert sat["median"] == pytest.approx(0.3) and sat["baseline_median"] == pytest.approx(0.008)
    for name, (above, flown) in sat["per_variant"].items():
        assert above == (flown if name in wind_variants else 0), name
    cli.run(path, str(tmp_path / "report"), n_boot=N_BOOT)
    summary = (tmp_path / "report" / "summary.md").read_text()
    assert ("Motors at a voltage limit beyond take-off: 47 of 95 runs (most runs of each of "
            "the 8 variants with wind on) spend more than 2 times what the same sample's calm "
            "(wind-off) variants spend (median 0.8 % of the flight time), a median 30 %") \
        in summary
    # Take-off alone: 3.4 % of a short flight in every variant (the old fixed 1 % flagged all).
    takeoff = synthetic.write(tmp_path / "takeoff.h5", n_samples=6,
                              metric_fn=metrics(0.0345, calm=0.034))
    assert control.saturated_runs(rio.load(takeoff))["runs"] == 0
    cli.run(takeoff, str(tmp_path / "takeoff"), n_boot=N_BOOT)
    text = (tmp_path / "takeoff" / "summary.md").read_text()
    assert "No run spends more than 2 times the calm cost at a voltage limit" in text
    # Without any calm variant the sample's least saturated variant is the yardstick.
    windy = [(n, f) for n, f in synthetic.factorial_variants(("gyro", "drag"))]
    for _, f in windy:
        f["wind"] = 1
    only = synthetic.write(tmp_path / "windy.h5", n_samples=4, variants=windy,
                           metric_fn=metrics(0.02))
    sat = control.saturated_runs(rio.load(only))
    assert sat["runs"] == 0 and "least saturated" in sat["baseline_from"]


def test_chatter_metrics_in_key_findings_when_the_file_has_them(tmp_path):
    def fn(sample, factors, params, rng):
        out = synthetic.default_metrics(sample, factors, params, rng)
        out["command_chatter"] = 18.0 if factors["wind"] else 0.5
        out["saturated_update_fraction"] = 0.30 if factors["wind"] else 0.004
        return out

    extra = {"command_chatter": "rad/s", "saturated_update_fraction": "1"}
    path = synthetic.write(tmp_path / "ch.h5", n_samples=6, metric_fn=fn, extra_metrics=extra)
    cli.run(path, str(tmp_path / "rep"), n_boot=N_BOOT)
    text = (tmp_path / "rep" / "summary.md").read_text()
    assert "Controller effort: command chatter (RMS change of the rotor-speed commands per " \
           "control update): median 0.5 rad/s (simplified) to 18 rad/s" in text
    assert "control updates with a motor at a voltage limit: median 0.4 % (simplified) to 30 %" \
        in text
    assert "(saturated_update_fraction)" in text  # the per-update metric is preferred
    # An old file (no such metrics) gets no such line, and no error.
    old = synthetic.write(tmp_path / "old.h5", n_samples=6)
    cli.run(old, str(tmp_path / "old"), n_boot=N_BOOT)
    assert "Controller effort" not in (tmp_path / "old" / "summary.md").read_text()


def _grid_study(n_random):
    return {"name": "my-grid", "description": "a grid of my own",
            "base": {"scenario": {"duration": 25.0}},
            "parameters": [{"name": "peak", "pointer": "/wind/gusts/1/peak",
                            "grid": [1.0, 3.0, 5.0]},
                           {"name": "wind_direction", "pointer": "/wind/direction",
                            "grid": [0.0, 1.5707963267948966, 3.141592653589793]},
                           {"name": "mass", "pointer": "/vehicle/mass",
                            "normal": {"mean": 1.0, "sd": 0.05}}],
            "sampling": {"design": "random", "samples": n_random},
            "factors": {"variants": {"simplified": {}, "wind_only": {"wind": 1}},
                        "reference": "simplified"}}


def test_grid_effects_are_per_point_with_t_intervals_over_its_samples(tmp_path):
    """Paired effect per grid point: the mean over the point's random samples and a Student t
    interval over them, checked against pandas + scipy on the file's own numbers."""
    pytest.importorskip("pandas")
    from scipy import stats as sps
    from quadmc_report.frame import read_frame
    n_random, peaks, dirs = 5, [1.0, 3.0, 5.0], [0.0, np.pi / 2, np.pi]
    rng = np.random.Generator(np.random.PCG64(4))
    grid = [(p, d) for p in peaks for d in dirs]
    S = len(grid) * n_random
    peak = np.array([grid[s // n_random][0] for s in range(S)])
    direction = np.array([grid[s // n_random][1] for s in range(S)])
    mass = rng.normal(1.0, 0.05, S)

    def fn(sample, factors, params, rng):
        out = synthetic.default_metrics(sample, factors, params, rng)
        out["energy_J"] = 100 * params["mass"] + factors["wind"] * (
            params["peak"] * np.cos(params["wind_direction"]) + 0.2 * rng.standard_normal())
        return out

    variants = [("simplified", {t: 0 for t in synthetic.TOGGLES}),
                ("wind_only", {**{t: 0 for t in synthetic.TOGGLES}, "wind": 1})]
    path = synthetic.write(tmp_path / "g.h5", n_samples=S, variants=variants, metric_fn=fn,
                           study=_grid_study(n_random),
                           params={"peak": ("/wind/gusts/1/peak", peak),
                                   "wind_direction": ("/wind/direction", direction),
                                   "mass": ("/vehicle/mass", mass)})
    out = cli.run(path, str(tmp_path / "rep"), n_boot=N_BOOT)
    rows = [r for r in read_csv(tmp_path / "rep" / "grid_effects.csv")
            if r["metric"] == "energy_J"]
    assert len(rows) == 9 and {int(r["n_samples"]) for r in rows} == {n_random}
    df = read_frame(path)
    wide = df.pivot(index="sample_id", columns="variant", values="energy_J")
    d = (wide["wind_only"] - wide["simplified"]).to_numpy()
    for r in rows:
        sel = (np.isclose(peak, float(r["peak"])) &
               np.isclose(direction, float(r["wind_direction"]), atol=1e-4))
        x = d[sel]
        lo, hi = sps.t.interval(0.95, x.size - 1, loc=x.mean(), scale=sps.sem(x))
        assert float(r["effect"]) == pytest.approx(x.mean(), rel=1e-9)
        assert (float(r["t_low"]), float(r["t_high"])) == pytest.approx((lo, hi), rel=1e-9)
    assert "grid_effects" in out["figures"] and "modulation" in out["figures"]
    mods = [r for r in read_csv(tmp_path / "rep" / "parameter_effects.csv")
            if r["metric"] == "energy_J"]
    kinds = {r["parameter"]: r["kind"] for r in mods}
    assert kinds == {"peak": "grid", "wind_direction": "grid", "mass": "continuous"}
    # The effect peak*cos(direction) follows the direction most (cos: 1, 0, -1) and the mass
    # not at all (it cancels in the paired difference).
    assert mods[0]["parameter"] == "wind_direction" and float(mods[0]["p_value"]) < 0.01
    assert float(next(r for r in mods if r["parameter"] == "mass")["eta2"]) < 0.2
    html = (tmp_path / "rep" / "report.html").read_text()
    assert "<h1" in html and "my-grid: quadmc report" in html and "a grid of my own" in html


def test_study_without_the_papers_variants_gets_no_paper_sections(tmp_path):
    variants = [("simplified", {t: 0 for t in synthetic.TOGGLES}),
                ("drag", {**{t: 0 for t in synthetic.TOGGLES}, "drag": 1})]
    study = {"name": "drag-only", "description": "drag on and off, no wind",
             "base": {"scenario": {"duration": 25.0}},
             "sampling": {"design": "random", "samples": 6},
             "factors": {"variants": {"simplified": {}, "drag": {"drag": 1}},
                         "reference": "simplified"}}
    path = synthetic.write(tmp_path / "d.h5", n_samples=6, variants=variants, study=study)
    out = cli.run(path, str(tmp_path / "rep"), n_boot=N_BOOT)
    titles = [t for t, _ in __import__("quadmc_report.summary").summary.build(
        out["analysis"], out["figures"])]
    assert titles[0] == "drag-only: quadmc report" and titles[1] == "Key findings"
    assert not any("Table I" in t or "Wind" in t for t in titles)
    assert "fig4_gusts" not in out["figures"] and "fig5_profile" not in out["figures"]
    assert not (tmp_path / "rep" / "table1.csv").exists()
    caption = out["captions"]["fig7_velocities"]
    assert caption.startswith("2 variant(s) of sample 0: simplified, drag")
    assert "desired velocity" in caption  # Fig. 7 draws it beside the inertial velocity


def test_choice_parameter_is_a_category_and_direction_is_circular(tmp_path):
    """A choice of profile exponents enters as categories (its eta^2 is the correlation ratio
    of the per-sample effect over the chosen values); a uniform wind direction on the whole
    circle is smoothed on the circle."""
    pytest.importorskip("pandas")
    n = 60
    rng = np.random.Generator(np.random.PCG64(6))
    choice = rng.integers(0, 3, n).astype(float)  # index of the choice
    direction = rng.uniform(-np.pi, np.pi, n)
    study = {"name": "c", "base": {"scenario": {"duration": 25.0}},
             "parameters": [{"name": "terrain", "pointer": "/wind/profile_exponent",
                             "choice": {"values": ["sea", "town", "city"]}},
                            {"name": "wind_direction", "pointer": "/wind/direction",
                             "uniform": {"lower": -np.pi, "upper": np.pi}}],
             "sampling": {"design": "random", "samples": n},
             "factors": {"variants": {"simplified": {}, "wind_only": {"wind": 1}}}}

    def fn(sample, factors, params, rng):
        out = synthetic.default_metrics(sample, factors, params, rng)
        # non-monotone in the index: sea 0, town 2, city 1
        out["max_tilt_deg"] = 3 + factors["wind"] * ([0.0, 2.0, 1.0][int(params["terrain"])]
                                                     + 0.3 * rng.standard_normal())
        out["energy_J"] = 50 + factors["wind"] * (np.cos(params["wind_direction"])
                                                  + 0.1 * rng.standard_normal())
        return out

    variants = [("simplified", {t: 0 for t in synthetic.TOGGLES}),
                ("wind_only", {**{t: 0 for t in synthetic.TOGGLES}, "wind": 1})]
    path = synthetic.write(tmp_path / "c.h5", n_samples=n, variants=variants, metric_fn=fn,
                           study=study, trajectory_samples=(),
                           params={"terrain": ("/wind/profile_exponent", choice),
                                   "wind_direction": ("/wind/direction", direction)})
    cli.run(path, str(tmp_path / "rep"), n_boot=N_BOOT)
    mods = read_csv(tmp_path / "rep" / "parameter_effects.csv")
    tilt = {r["parameter"]: r for r in mods if r["metric"] == "max_tilt_deg"}
    assert tilt["terrain"]["kind"] == "choice" and tilt["wind_direction"]["kind"] == "circular"
    from quadmc_report.frame import read_frame
    df = read_frame(path)
    wide = df.pivot(index="sample_id", columns="variant", values="max_tilt_deg")
    d = wide["wind_only"] - wide["simplified"]
    terrain = df[df.variant == "simplified"].set_index("sample_id")["terrain"]
    means = d.groupby(terrain).transform("mean")
    eta_ref = float(((means - d.mean()) ** 2).sum() / ((d - d.mean()) ** 2).sum())
    assert float(tilt["terrain"]["eta2"]) == pytest.approx(eta_ref, rel=1e-9)
    assert set(terrain.cat.categories) == {"sea", "town", "city"}
    energy = [r for r in mods if r["metric"] == "energy_J"]
    # cos(direction) carries 0.5 / 0.51 of the effect's variance; the kernel keeps
    # exp(-h^2) = 0.76 of it (test_report_stats.py): eta^2 about 0.75.
    assert energy[0]["parameter"] == "wind_direction" and float(energy[0]["eta2"]) > 0.65


def test_fail_if_threshold_gives_binomial_probabilities(tmp_path):
    from scipy import stats as sps
    path = synthetic.write(tmp_path / "t.h5", n_samples=12,
                           failures={(4, 3): (1, "diverged at t = 12.3 s")})
    r = run_cli(path, "-o", tmp_path / "rep", "--bootstrap", N_BOOT, "--fail-if",
                "max_tilt_deg > 3.5")
    assert r.returncode == 0, r.stderr
    rows = read_csv(tmp_path / "rep" / "failure_probabilities.csv")
    import h5py
    with h5py.File(path) as f:
        tilt, variant, status = (f["metrics/max_tilt_deg"][:], f["runs/variant_id"][:],
                                 f["runs/status"][:])
    for row in rows:
        v = [i for i, (n, _) in enumerate(synthetic.factorial_variants(
            ("gyro", "centripetal", "drag", "wind"))) if n == row["variant"]][0]
        mine = variant == v
        if row["event"] == "failed (status not ok)":
            k, n = int(np.sum(mine & (status != 0))), int(mine.sum())
        else:
            ok = mine & (status == 0)
            k, n = int(np.sum(tilt[ok] > 3.5)), int(ok.sum())
        assert (int(row["events"]), int(row["runs"])) == (k, n)
        ci = sps.binomtest(k, n).proportion_ci(method="exact")
        assert float(row["clopper_pearson_low"]) == pytest.approx(ci.low, abs=1e-9)
        assert float(row["clopper_pearson_high"]) == pytest.approx(ci.high, abs=1e-9)
    summary = (tmp_path / "rep" / "summary.md").read_text()
    assert "P(max_tilt_deg > 3.5)" in summary and "P(failed (status not ok)): 1 of 192" in summary
    bad = run_cli(path, "-o", tmp_path / "bad", "--fail-if", "tilt > 3")
    assert bad.returncode == 2 and "no metric 'tilt'" in bad.stderr
    assert not (tmp_path / "bad").exists()


@pytest.mark.parametrize("study,kinds", [
    ("grid.json", {"gust0_peak": "grid", "wind_direction": "grid", "mass": "continuous"}),
    ("dispersed.json", {"gust0_peak": "continuous", "wind_direction": "circular",
                        "profile_exponent": "choice", "mass": "continuous"})])
def test_report_of_the_test_studies_flown_by_the_engine(tmp_path, study, kinds):
    """tests/data/report: a grid study and a dispersed study flown by the real engine get
    effects against their parameters treated by kind, and no take-off-only saturation flag."""
    binary = os.environ.get("QUADMC_BIN", os.path.join(ROOT, "build", "release", "bin", "quadmc"))
    if not os.access(binary, os.X_OK):
        pytest.skip(f"engine binary {binary} not built (set QUADMC_BIN or run scripts/test)")
    h5 = tmp_path / "r.h5"
    r = subprocess.run([binary, "run", os.path.join(ROOT, "tests", "data", "report", study),
                        "-o", str(h5), "--progress", "none", "--threads", "1"],
                       capture_output=True, text=True, timeout=600)
    assert h5.exists(), r.stderr
    out = cli.run(str(h5), str(tmp_path / "rep"), n_boot=N_BOOT)
    mods = read_csv(tmp_path / "rep" / "parameter_effects.csv")
    assert {r["parameter"]: r["kind"] for r in mods} == kinds
    a = out["analysis"]
    if study == "grid.json":
        cells = [c for c in a.grid_cells if c.metric == "max_tilt_deg" and c.term == "wind_only"]
        assert len(cells) == 12 and {c.n for c in cells} == {6}
        assert all(c.low <= c.mean <= c.high for c in cells)
        assert "grid_effects" in out["figures"]
    else:
        assert "effect_vs_parameters" in out["figures"]
    summary = (tmp_path / "rep" / "summary.md").read_text()
    assert "No run spends more than 2 times the calm cost at a voltage limit" in summary
    assert "black dashed: the desired velocity" in out["captions"]["fig7_velocities"]

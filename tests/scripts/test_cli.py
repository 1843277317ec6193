"""The quadmc executable's own behaviour (engine/app): what `plan` prints, the exit status of
`validate`, `rerun` and a command-line error, and `merge`'s refusal to replace a file. The
engine's end-to-end runs (threads, kills, shards against the single-machine file) are in
tests/engine/runner/cli_test.cpp. Needs the binary: $QUADMC_BIN, else build/release/bin/quadmc;
without it every test here is a counted skip."""

import json
import os
import subprocess

import numpy as np
import pytest

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
BINARY = os.environ.get("QUADMC_BIN", os.path.join(ROOT, "build", "release", "bin", "quadmc"))
SMOKE = os.path.join(ROOT, "studies", "smoke.json")

pytestmark = pytest.mark.skipif(not os.access(BINARY, os.X_OK),
                                reason=f"engine binary {BINARY} not built (set QUADMC_BIN)")


def quadmc(*args, cwd=None):
    return subprocess.run([BINARY, *map(str, args)], capture_output=True, text=True, cwd=cwd,
                          timeout=300)


# Values that need 1, 16 and 17 significant digits to read back, and a subnormal.
GRID = [0.1, 0.30000000000000004, 1.0000000000000002, 4.9e-324, 123456.789]


def grid_study(tmp_path, samples=None):
    study = {"name": "plan", "parameters": [
        {"name": "exponent", "pointer": "/wind/profile_exponent", "grid": GRID}]}
    if samples:
        study["parameters"].append({"name": "mass", "pointer": "/vehicle/mass",
                                    "uniform": {"lower": 0.9, "upper": 1.1}})
        study["sampling"] = {"design": "random", "samples": samples}
    path = tmp_path / "plan.json"
    path.write_text(json.dumps(study))
    return path


def test_plan_prints_every_sample_with_values_that_read_back_exactly(tmp_path):
    r = quadmc("plan", grid_study(tmp_path))
    assert r.returncode == 0, r.stderr
    lines = r.stdout.splitlines()
    assert lines[0] == "sample_id\texponent"
    rows = [line.split("\t") for line in lines[1:]]
    assert [int(row[0]) for row in rows] == list(range(len(GRID)))
    assert [float(row[1]) for row in rows] == GRID  # bit for bit: == on the doubles
    assert rows[0][1] == "0.1" and rows[1][1] == "0.30000000000000004"


def test_plan_csv_has_one_comma_separated_row_per_sample(tmp_path):
    r = quadmc("plan", grid_study(tmp_path, samples=3), "--csv")
    assert r.returncode == 0, r.stderr
    lines = r.stdout.splitlines()
    assert lines[0] == "sample_id,exponent,mass"
    rows = [line.split(",") for line in lines[1:]]
    assert len(rows) == 3 * len(GRID) and all(len(row) == 3 for row in rows)
    assert [int(row[0]) for row in rows] == list(range(3 * len(GRID)))
    masses = np.array([float(row[2]) for row in rows])
    assert np.all((masses >= 0.9) & (masses <= 1.1))


def test_validate_exits_2_naming_each_error_and_0_for_a_valid_study(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"name": "bad", "base": {"vehicle": {"mass": -1.0}}}))
    r = quadmc("validate", bad, "--no-estimate")
    assert r.returncode == 2, (r.stdout, r.stderr)
    assert "/base/vehicle/mass" in r.stderr and "expected a finite number > 0" in r.stderr
    assert "valid" not in r.stdout
    ok = quadmc("validate", SMOKE, "--no-estimate")
    assert ok.returncode == 0, ok.stderr
    assert ok.stdout.startswith(SMOKE + ": valid\n")


def test_a_command_line_error_exits_2_and_help_exits_0():
    r = quadmc("run", SMOKE, "-o", "unused.h5", "--no-such-option")
    assert r.returncode == 2, (r.returncode, r.stderr)
    assert "--no-such-option" in r.stderr
    assert quadmc("plan").returncode == 2  # the study argument is required
    assert quadmc("--help").returncode == 0


@pytest.fixture(scope="module")
def smoke_file(tmp_path_factory):
    out = tmp_path_factory.mktemp("smoke") / "smoke.h5"
    r = quadmc("run", SMOKE, "-o", out, "--threads", 1, "--progress", "none")
    assert r.returncode == 0, r.stderr
    return out


def test_rerun_exits_0_when_identical_and_1_naming_the_metric_that_differs(smoke_file, tmp_path):
    r = quadmc("rerun", smoke_file, "--sample", 1, "-o", tmp_path / "s1.h5")
    assert r.returncode == 0, r.stdout + r.stderr
    assert "4 variants compared, every metric identical bit for bit" in r.stdout
    import h5py
    edited = tmp_path / "edited.h5"
    edited.write_bytes(smoke_file.read_bytes())
    with h5py.File(edited, "r+") as f:
        variants = int(f["runs/variant_id"][:].max()) + 1
        f["metrics/max_tilt_deg"][1 * variants + 2] += 1.0
    r = quadmc("rerun", edited, "--sample", 1, "-o", tmp_path / "e1.h5")
    assert r.returncode == 1, r.stdout + r.stderr
    assert "MISMATCH" in r.stdout and "max_tilt_deg: stored" in r.stdout


def test_merge_refuses_to_replace_a_file_without_force(tmp_path):
    shards = []
    for k in range(2):
        out = tmp_path / f"s{k}.h5"
        r = quadmc("run", SMOKE, "-o", out, "--shard", f"{k}/2", "--threads", 1,
                   "--progress", "none")
        assert r.returncode == 0, r.stderr
        shards.append(out)
    merged = tmp_path / "all.h5"
    merged.write_text("not yet")
    r = quadmc("merge", *shards, "-o", merged)
    assert r.returncode == 2 and "exists: use --force" in r.stderr, r.stderr
    assert merged.read_text() == "not yet"
    r = quadmc("merge", *shards, "-o", merged, "--force")
    assert r.returncode == 0, r.stderr
    assert merged.read_bytes()[:8] == b"\x89HDF\r\n\x1a\n"

"""schemas/study.schema.json agrees with the engine's validator: every shipped study is valid
under both, every bad file in tests/data/studies/ is rejected by both at the expected pointer.
The engine half runs `quadmc validate` when QUADMC_BIN (or a build tree's bin/quadmc) exists;
the same files are checked in C++ by tests/engine/study/files_test.cpp."""

import glob
import json
import os
import subprocess

import jsonschema
import pytest

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
SCHEMA = os.path.join(ROOT, "schemas", "study.schema.json")
STUDIES = sorted(glob.glob(os.path.join(ROOT, "studies", "*.json")))
BAD_DIR = os.path.join(ROOT, "tests", "data", "studies")
with open(os.path.join(BAD_DIR, "index.json")) as f:
    BAD = json.load(f)["files"]


def validator():
    with open(SCHEMA) as f:
        schema = json.load(f)
    jsonschema.Draft202012Validator.check_schema(schema)
    return jsonschema.Draft202012Validator(schema)


def engine():
    candidates = [os.environ.get("QUADMC_BIN", "")] + sorted(
        glob.glob(os.path.join(ROOT, "build*", "bin", "quadmc"))
        + glob.glob(os.path.join(ROOT, "build", "*", "bin", "quadmc")))
    for c in candidates:
        if c and os.access(c, os.X_OK):
            return c
    return None


def pointer(path):
    return "".join("/" + str(p).replace("~", "~0").replace("/", "~1") for p in path)


def test_schema_is_valid_and_shipped_studies_exist():
    validator()
    names = {os.path.basename(s) for s in STUDIES}
    assert {"paper-table1.json", "factor-ablation.json", "wind-sweep.json", "inertia-sweep.json",
            "sensitivity.json", "smoke.json"} <= names


@pytest.mark.parametrize("path", STUDIES, ids=os.path.basename)
def test_shipped_study_is_valid_under_the_schema(path):
    with open(path) as f:
        doc = json.load(f)
    errors = [f"{pointer(e.absolute_path)}: {e.message}" for e in validator().iter_errors(doc)]
    assert errors == []


@pytest.mark.parametrize("path", STUDIES, ids=os.path.basename)
def test_shipped_study_and_its_canonical_form_pass_the_engine(path):
    exe = engine()
    if exe is None:
        pytest.skip("no quadmc binary (set QUADMC_BIN)")
    r = subprocess.run([exe, "validate", path, "--no-estimate"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    # The canonical form (every config field explicit) is valid under the schema too: the
    # schema's config section lists every field the engine writes, and no more.
    r = subprocess.run([exe, "validate", path, "--canonical"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    errors = [f"{pointer(e.absolute_path)}: {e.message}"
              for e in validator().iter_errors(json.loads(r.stdout))]
    assert errors == []


def test_every_bad_file_has_an_index_entry():
    files = {os.path.basename(p) for p in glob.glob(os.path.join(BAD_DIR, "*.json"))}
    assert files - {"index.json"} == set(BAD)


@pytest.mark.parametrize("name", sorted(BAD))
def test_bad_file_is_rejected_by_the_schema_near_the_expected_pointer(name):
    want = BAD[name]["pointer"]
    with open(os.path.join(BAD_DIR, name)) as f:
        text = f.read()
    try:
        doc = json.loads(text)
    except json.JSONDecodeError:
        assert want == ""  # only the malformed file may fail to parse
        return
    errors = list(validator().iter_errors(doc))
    assert errors, "the schema accepted a bad file"
    # The schema reports at the pointer or at its immediate parent (additionalProperties and
    # required are reported at the object holding the key).
    paths = [pointer(e.absolute_path) for e in errors]
    parent = want[:want.rfind("/")]
    assert want in paths or parent in paths, paths


@pytest.mark.parametrize("name", sorted(BAD))
def test_bad_file_is_rejected_by_the_engine_with_the_expected_pointer(name):
    exe = engine()
    if exe is None:
        pytest.skip("no quadmc binary (set QUADMC_BIN)")
    r = subprocess.run([exe, "validate", os.path.join(BAD_DIR, name), "--no-estimate"],
                       capture_output=True, text=True)
    assert r.returncode == 2
    want = BAD[name]
    label = want["pointer"] or "(file)"
    lines = [l.strip() for l in r.stderr.splitlines()]
    assert any(l.startswith(label + ": ") and want["message"] in l for l in lines), r.stderr


def test_plan_csv_lists_every_sample_in_index_order():
    exe = engine()
    if exe is None:
        pytest.skip("no quadmc binary (set QUADMC_BIN)")
    path = os.path.join(ROOT, "studies", "wind-sweep.json")
    r = subprocess.run([exe, "plan", path, "--csv"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    rows = [line.split(",") for line in r.stdout.strip().splitlines()]
    assert rows[0] == ["sample_id", "gust1_peak", "wind_direction", "profile_exponent"]
    assert len(rows) == 1 + 4 * 5 * 3
    # Cartesian product, first listed parameter slowest, last fastest.
    values = [[float(x) for x in row[1:]] for row in rows[1:]]
    assert [int(row[0]) for row in rows[1:]] == list(range(60))
    assert [v[0] for v in values[:15]] == [1.0] * 15 and values[15][0] == 2.5
    assert [v[2] for v in values[:3]] == [0.1, 0.2, 0.3]
    assert values[3][1] > values[0][1]

"""quadmc.Config, quadmc.Study and their errors (engine/python): round trips, the CLI's
validation with JSON pointers, and bad argument types as TypeError/ValueError."""

import json
import os

import pytest

from pymodule import ROOT, cli, import_quadmc, study_dict, write_study

quadmc = import_quadmc()


def test_config_defaults_round_trip(tmp_path):
    c = quadmc.Config()
    d = c.to_dict()
    assert quadmc.Config(d) == c
    assert quadmc.Config.from_json(c.to_json()) == c
    # The defaults are the CLI's: a study with an empty base runs every default field.
    d_study = study_dict()
    d_study["base"] = {}
    path = write_study(tmp_path, d_study)
    assert json.loads(cli("validate", path, "--canonical").stdout)["base"] == d


def test_config_overrides_and_pointers():
    c = quadmc.Config({"vehicle": {"mass": 1.2}})
    assert c["/vehicle/mass"] == 1.2
    assert c.with_values({"/vehicle/mass": 1.3})["/vehicle/mass"] == 1.3
    assert c["/vehicle/mass"] == 1.2  # immutable
    with pytest.raises(AttributeError):
        c.x = 1


def test_config_error_carries_pointer_value_expected():
    with pytest.raises(quadmc.ValidationError) as e:
        quadmc.Config({"vehicle": {"mass": -1}})
    assert e.value.pointer == "/vehicle/mass"
    assert float(e.value.value) == -1
    assert "> 0" in e.value.expected
    assert isinstance(e.value, ValueError)


def test_config_unknown_key_names_the_closest():
    with pytest.raises(quadmc.ValidationError) as e:
        quadmc.Config({"vehicle": {"mas": 1.0}})
    assert e.value.pointer == "/vehicle/mas"
    assert "mass" in str(e.value)


def test_config_error_lists_every_issue():
    with pytest.raises(quadmc.ValidationError) as e:
        quadmc.Config({"vehicle": {"mass": "x", "arm_length": "y"}})
    assert {i.pointer for i in e.value.issues} >= {"/vehicle/mass", "/vehicle/arm_length"}


def test_config_same_errors_as_cli(tmp_path):
    d = study_dict(base={"vehicle": {"mass": 0}})
    path = write_study(tmp_path, d)
    r = cli("validate", path, check=False)
    assert r.returncode == 2
    with pytest.raises(quadmc.ValidationError) as e:
        quadmc.Study.load(path)
    for i in e.value.issues:
        assert f"{i.pointer}: {i.message}" in r.stderr


@pytest.mark.parametrize("bad", [42, "text", [1, 2], 1.5])
def test_config_bad_types(bad):
    with pytest.raises(TypeError):
        quadmc.Config(bad)


def test_config_nan_refused():
    with pytest.raises(ValueError):
        quadmc.Config({"vehicle": {"mass": float("nan")}})


def test_config_bad_json_text():
    with pytest.raises(quadmc.ValidationError) as e:
        quadmc.Config.from_json('{"vehicle": {')
    assert "line" in str(e.value)


def test_study_load_and_dict_round_trip():
    s = quadmc.Study.load(os.path.join(ROOT, "studies", "smoke.json"))
    assert s.name == "smoke" and s.sample_count == 2 and len(s.variants) == 4
    again = quadmc.Study.from_dict(s.to_dict())
    assert again.to_dict() == s.to_dict()
    assert quadmc.Study.from_json(s.to_json()).to_dict() == s.to_dict()
    canonical = json.loads(cli("validate", os.path.join(ROOT, "studies", "smoke.json"),
                               "--canonical").stdout)
    assert s.to_dict() == canonical


def test_study_base_may_be_a_config():
    d = study_dict(base=quadmc.Config({"scenario": {"duration": 6.0}}))
    assert quadmc.Study.from_dict(d).config(0)["/scenario/duration"] == 6.0


def test_study_plan_matches_cli():
    path = os.path.join(ROOT, "studies", "smoke.json")
    df = quadmc.Study.load(path).plan()
    lines = cli("plan", path, "--csv").stdout.strip().splitlines()
    assert lines[0].split(",") == ["sample_id"] + list(df.columns)
    for k, line in enumerate(lines[1:]):
        assert [float(x) for x in line.split(",")[1:]] == list(df.loc[k])


def test_study_errors_carry_pointers(tmp_path):
    d = study_dict(sampling={"design": "nope", "samples": 2})
    with pytest.raises(quadmc.ValidationError) as e:
        quadmc.Study.from_dict(d)
    assert e.value.pointer == "/sampling/design"
    issues = quadmc.validate(d)
    assert issues and issues[0].pointer == "/sampling/design" and issues[0].severity == "error"


def test_study_warnings_as_issues():
    d = study_dict(parameters=[{"name": "unused", "pointer": "/wind/profile_exponent",
                                "uniform": {"lower": 0.1, "upper": 0.2}}],
                   base={"wind": {"profile_exponent": 0.1}})
    s = quadmc.Study.from_dict(d)
    issues = s.validate()
    assert all(isinstance(i, quadmc.Issue) for i in issues)
    assert [i.to_dict() for i in s.warnings] == [i.to_dict() for i in issues
                                                 if i.pointer != "(resources)"]


def test_study_estimate():
    s = quadmc.Study.load(os.path.join(ROOT, "studies", "smoke.json"))
    e = s.estimate(threads=1, budget_s=0.5)
    assert e.per_run_s > 0 and e.total_s > 0 and e.memory_bytes > 0 and e.disk_bytes > 0
    assert e.errors == []
    e = s.estimate(timed=False)
    assert e.per_run_s is None and e.memory_bytes > 0


@pytest.mark.parametrize("call", [
    lambda q: q.Study.load(3),
    lambda q: q.Study.from_dict([1]),
    lambda q: q.Study.from_json({"a": 1}),
    lambda q: q.Study.load(os.path.join(ROOT, "studies", "smoke.json")).estimate(threads="2"),
    lambda q: q.Study.load(os.path.join(ROOT, "studies", "smoke.json")).config(sample=1.5),
    lambda q: q.validate(3.0),
])
def test_study_bad_types(call):
    with pytest.raises(TypeError):
        call(quadmc)


def test_study_bad_values():
    s = quadmc.Study.load(os.path.join(ROOT, "studies", "smoke.json"))
    with pytest.raises(ValueError):
        s.config(sample=-1)
    with pytest.raises(IndexError):
        s.config(sample=2)
    with pytest.raises(ValueError):
        s.estimate(budget_s=0)
    with pytest.raises(quadmc.ValidationError):
        quadmc.Study.from_json("not json")


def test_import_is_lazy_and_documented():
    import subprocess
    import sys
    from pymodule import PYTHON_DIR
    code = ("import sys, quadmc; print(int('pandas' in sys.modules), "
            "int('matplotlib' in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True,
                         text=True, env={**os.environ, "PYTHONPATH": PYTHON_DIR}).stdout
    assert out.split() == ["0", "0"]
    for name in quadmc.__all__:
        obj = getattr(quadmc, name)
        if callable(obj):
            assert obj.__doc__, name
    assert quadmc.report.frame.read_frame.__doc__

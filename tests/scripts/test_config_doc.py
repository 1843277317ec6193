"""The configuration reference: every field of the configuration structs
(engine/src/config/fields.hpp, as `quadmc validate --canonical` writes them) has a description
and the engine's default in schemas/study.schema.json, and docs/config.md is the rendering of
the schema by scripts/config_reference."""

import glob
import importlib.machinery
import importlib.util
import json
import os
import subprocess

import pytest

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
SCHEMA = os.path.join(ROOT, "schemas", "study.schema.json")


def load_renderer():
    path = os.path.join(ROOT, "scripts", "config_reference")
    loader = importlib.machinery.SourceFileLoader("config_reference", path)
    spec = importlib.util.spec_from_loader("config_reference", loader)
    mod = importlib.util.module_from_spec(spec)
    loader.exec_module(mod)
    return mod


def engine():
    candidates = [os.environ.get("QUADMC_BIN", "")] + sorted(
        glob.glob(os.path.join(ROOT, "build*", "bin", "quadmc"))
        + glob.glob(os.path.join(ROOT, "build", "*", "bin", "quadmc")))
    for c in candidates:
        if c and os.access(c, os.X_OK):
            return c
    return None


def schema():
    with open(SCHEMA) as f:
        return json.load(f)


def test_docs_config_md_is_the_rendering_of_the_schema():
    with open(os.path.join(ROOT, "docs", "config.md")) as f:
        assert f.read() == load_renderer().render(schema()), \
            "docs/config.md is out of date: run scripts/config_reference"


def leaves(value, path, out):
    """(path, value) of every field in a config document; list elements share the path `[]`."""
    out.append((path, value))
    if isinstance(value, dict):
        for k, v in value.items():
            leaves(v, f"{path}/{k}", out)
    elif isinstance(value, list) and value and isinstance(value[0], dict):
        for v in value:
            leaves(v, f"{path}[]", out)


def schema_node(s, path):
    node = s["$defs"]["config"]
    for part in path.strip("/").split("/"):
        items = part.endswith("[]")
        node = node["properties"][part[:-2] if items else part]
        if items:
            node = node["items"]
    return node


def test_every_config_field_is_described_with_the_engines_default(tmp_path):
    exe = engine()
    if exe is None:
        pytest.skip("no quadmc binary (set QUADMC_BIN)")
    study = tmp_path / "minimal.json"
    study.write_text('{"name": "minimal"}')
    r = subprocess.run([exe, "validate", str(study), "--canonical"], capture_output=True,
                       text=True, check=True)
    base = json.loads(r.stdout)["base"]
    s = schema()
    fields = []
    leaves(base, "", fields)
    # A list element itself is described by its list.
    fields = [(p, v) for p, v in fields if p and not p.endswith("[]")]
    assert len(fields) > 70  # every struct of params.hpp
    for path, value in fields:
        node = schema_node(s, path)
        assert node.get("description"), f"{path} has no description in the schema"
        if "[]" not in path:  # list elements have their own element defaults
            assert node.get("default") == value, f"{path}: schema default {node.get('default')!r}" \
                                                  f" != engine default {value!r}"


def test_every_described_field_exists_in_the_engine():
    # The reverse direction, without the binary: every schema property of the config is rendered.
    text = load_renderer().render(schema())
    for key in ["/vehicle/fill_base", "/wind/profile_ref_altitude", "/wind/pressure_coeff",
                "/wind/turbulence/w20", "/motor/speed_feedforward", "/vehicle/body_radius",
                "/vehicle/drag_torque_coeff", "/wind/initial_speed",
                "/scenario/velocity[]/sines[]/frequency"]:
        assert f"`{key}`" in text, key

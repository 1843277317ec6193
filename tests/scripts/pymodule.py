"""Where the tests of the Python module find it and the CLI: the build tree of QUADMC_BIN
(build/<preset>/bin/quadmc -> build/<preset>/python), else build/release."""

import json
import os
import subprocess
import sys

import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.abspath(os.path.join(HERE, "..", ".."))
BIN = os.environ.get("QUADMC_BIN", os.path.join(ROOT, "build", "release", "bin", "quadmc"))
PYTHON_DIR = os.environ.get("QUADMC_PYTHONPATH",
                            os.path.join(os.path.dirname(os.path.dirname(BIN)), "python"))


def import_quadmc():
    """The compiled quadmc package of the build tree (skips when it was not built)."""
    if not os.path.isdir(os.path.join(PYTHON_DIR, "quadmc")):
        pytest.skip(f"the Python module is not built in {PYTHON_DIR} (QUADMC_BUILD_PYTHON; set "
                    "QUADMC_BIN or QUADMC_PYTHONPATH)")
    if PYTHON_DIR not in sys.path:
        sys.path.insert(0, PYTHON_DIR)
    import quadmc
    return quadmc


def cli(*args, check=True):
    """Run the quadmc CLI of the same build tree."""
    if not os.path.exists(BIN):
        pytest.skip(f"engine binary {BIN} not built (set QUADMC_BIN)")
    return subprocess.run([BIN, *map(str, args)], check=check, capture_output=True, text=True)


def study_dict(name="smoke.json", **changes):
    """A shipped study as a dict, with top-level sections updated by `changes`."""
    with open(os.path.join(ROOT, "studies", name), encoding="utf-8") as f:
        d = json.load(f)
    d.pop("$schema", None)
    for k, v in changes.items():
        if isinstance(v, dict) and isinstance(d.get(k), dict):
            d[k] = {**d[k], **v}
        else:
            d[k] = v
    return d


def write_study(tmp_path, d, name="study.json"):
    path = tmp_path / name
    path.write_text(json.dumps(d))
    return path

"""The examples/ notebooks run from top to bottom (nbconvert --execute, Debian jupyter-nbconvert
and python3-ipykernel) against the built module; their outputs are not committed."""

import json
import os
import subprocess
import sys

import pytest

from pymodule import PYTHON_DIR, ROOT, import_quadmc

NOTEBOOKS = ["fly-paper-case.ipynb", "factor-ablation.ipynb"]


@pytest.mark.parametrize("name", NOTEBOOKS)
def test_notebook_runs(tmp_path, name):
    import_quadmc()
    source = os.path.join(ROOT, "examples", name)
    with open(source, encoding="utf-8") as f:
        nb = json.load(f)
    assert all(not c.get("outputs") and c.get("execution_count") is None
               for c in nb["cells"] if c["cell_type"] == "code"), "commit notebooks without outputs"
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([PYTHON_DIR, os.path.join(ROOT, "scripts")]),
           "MPLBACKEND": "Agg"}
    r = subprocess.run([sys.executable, "-m", "nbconvert", "--to", "notebook", "--execute",
                        "--ExecutePreprocessor.timeout=300", "--output-dir", str(tmp_path), source],
                       cwd=os.path.join(ROOT, "examples"), env=env, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr[-3000:]
    with open(tmp_path / name, encoding="utf-8") as f:
        done = json.load(f)
    errors = [o for c in done["cells"] for o in c.get("outputs", []) if o.get("output_type") == "error"]
    assert not errors

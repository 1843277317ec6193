"""Parameters that cannot change any variant's flight (docs/report.md "Inert
parameters"): the engine's own verdict, never a rule of ours.

The verdict comes from the validation warnings of the study as run:

1. the results file's root attribute ``study_warnings`` (written by ``quadmc run`` since
   numerics version 3, schemas/results.md): the warnings of the very engine that flew the runs;
2. for an older file, ``quadmc validate --warnings-json`` on the stored canonical study
   (``study_json``), with the binary named by QUADMC_BIN, else build*/bin/quadmc of this
   checkout, else ``quadmc`` on PATH;
3. without either, nothing is known: every parameter is analysed and the report says the check
   could not be made.

An inert parameter's warning points at ``/parameters/N/pointer`` (N = its index in the canonical
study's ``parameters``) and says it "cannot change any variant's flight".
"""

from __future__ import annotations

import glob
import json
import os
import re
import shutil
import subprocess
import tempfile
from dataclasses import dataclass, field
from typing import Dict, List, Optional

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
INERT_TEXT = "cannot change any variant's flight"
_POINTER = re.compile(r"^/parameters/(\d+)/pointer$")


@dataclass
class InertCheck:
    inert: Dict[str, str] = field(default_factory=dict)  # parameter name -> the engine's reason
    source: Optional[str] = None  # "file" | "engine" | None (not checked)
    detail: str = ""  # why it could not be checked, or the binary used


def find_engine() -> Optional[str]:
    env = os.environ.get("QUADMC_BIN", "")
    candidates = [env] + sorted(glob.glob(os.path.join(ROOT, "build", "*", "bin", "quadmc"))) + \
        sorted(glob.glob(os.path.join(ROOT, "build*", "bin", "quadmc")))
    which = shutil.which("quadmc")
    if which:
        candidates.append(which)
    for c in candidates:
        if c and os.path.isfile(c) and os.access(c, os.X_OK):
            return c
    return None


def _from_warnings(study: dict, warnings: List[dict]) -> Dict[str, str]:
    specs = study.get("parameters", []) if isinstance(study, dict) else []
    out: Dict[str, str] = {}
    for w in warnings:
        if not isinstance(w, dict):
            continue
        m = _POINTER.match(str(w.get("pointer", "")))
        msg = str(w.get("message", ""))
        if not m or INERT_TEXT not in msg:
            continue
        i = int(m.group(1))
        if i < len(specs) and isinstance(specs[i], dict) and specs[i].get("name"):
            out[specs[i]["name"]] = msg
    return out


def _ask_engine(study_json: str, exe: str) -> List[dict]:
    with tempfile.TemporaryDirectory(prefix="quadmc-report-") as d:
        path = os.path.join(d, "study.json")
        with open(path, "w") as f:
            f.write(study_json)
        r = subprocess.run([exe, "validate", path, "--no-estimate", "--allow-large",
                            "--warnings-json"], capture_output=True, text=True, timeout=120)
    if r.returncode != 0:
        raise RuntimeError(f"{exe} validate exited {r.returncode}: {r.stderr.strip()[:300]}")
    return json.loads(r.stdout)


def check(res) -> InertCheck:
    """The inert parameters of a loaded results file (io.Results)."""
    if not res.params:
        return InertCheck(source="file", detail="no parameters")
    stored = res.attrs.get("study_warnings")
    if stored is not None:
        try:
            warnings = json.loads(str(stored))
        except json.JSONDecodeError as exc:
            return InertCheck(detail=f"the file's study_warnings is not JSON ({exc})")
        return InertCheck(_from_warnings(res.study, warnings), "file", "the file's study_warnings")
    exe = find_engine()
    if exe is None:
        return InertCheck(detail="the file predates study_warnings and no quadmc binary was "
                                 "found (set QUADMC_BIN)")
    try:
        warnings = _ask_engine(str(res.attrs.get("study_json", "{}")), exe)
    except (OSError, RuntimeError, ValueError, subprocess.TimeoutExpired) as exc:
        return InertCheck(detail=f"`quadmc validate` failed on the stored study: {exc}")
    return InertCheck(_from_warnings(res.study, warnings), "engine",
                      f"`{exe} validate --warnings-json` on the stored study")

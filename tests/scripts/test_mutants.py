"""The mutation catalogue (tests/mutation/mutants.json, docs/testing.md) still fits the code: every
mutant's snippet is in its file exactly once, so `scripts/mutate` mutates what the catalogue says
(a snippet the code moved away from would only show when someone runs the harness)."""

import json
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def test_every_mutant_snippet_is_in_its_file_exactly_once():
    catalogue = json.loads((ROOT / "tests/mutation/mutants.json").read_text())
    mutants = catalogue["mutants"]
    assert len(mutants) >= 30
    ids = [m["id"] for m in mutants]
    assert len(ids) == len(set(ids)), "duplicate mutant ids"
    problems = []
    for m in mutants:
        path = ROOT / m["file"]
        if not path.is_file():
            problems.append(f"{m['id']}: no file {m['file']}")
            continue
        count = path.read_text().count(m["original"])
        if count != 1:
            problems.append(f"{m['id']}: snippet found {count} times in {m['file']}")
        if m["original"] == m["replacement"]:
            problems.append(f"{m['id']}: replacement equals the original")
    assert not problems, "\n".join(problems)

"""Mutation harness (docs/testing.md): apply each mutant of tests/mutation/mutants.json to a scratch
copy of the tree, build what its tests need, run them, and print a kill table.

A mutant is killed when one of its tests fails (or times out); it survives when all pass. Before
any mutant, every listed test runs once on the unmutated copy: a test that fails there makes the
table meaningless and is reported. A mutant whose snippet is not in its file (the code moved on)
is reported as "snippet not found", never silently skipped. Run through scripts/mutate."""

import argparse
import json
import os
import shutil
import subprocess
import sys
import time

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
CATALOGUE = os.path.join(ROOT, "tests", "mutation", "mutants.json")
PYTHON = "/usr/bin/python3" if os.access("/usr/bin/python3", os.X_OK) else sys.executable


def log(msg):
    print(msg, flush=True)


def copy_tree(dest):
    """The working tree's files (tracked and untracked, not ignored), as they are now."""
    files = subprocess.run(["git", "ls-files", "-co", "--exclude-standard", "-z"], cwd=ROOT,
                           check=True, capture_output=True).stdout.decode().split("\0")
    src_dir = os.path.join(dest, "src")
    # Refreshed in place (unchanged files keep their timestamps), so the build tree is reused.
    for f in filter(None, files):
        a, b = os.path.join(ROOT, f), os.path.join(src_dir, f)
        if not os.path.isfile(a):
            continue
        if os.path.exists(b) and open(a, "rb").read() == open(b, "rb").read():
            continue
        os.makedirs(os.path.dirname(b), exist_ok=True)
        shutil.copy2(a, b)
    return src_dir


def configure(src):
    build = os.path.join(src, "build", "release")
    if not os.path.exists(os.path.join(build, "build.ninja")):
        r = subprocess.run(["cmake", "-S", src, "-B", build, "-G", "Ninja",
                            "-DCMAKE_BUILD_TYPE=Release", "-DQUADMC_LTO=OFF",
                            "-DQUADMC_BUILD_BENCH=OFF"], capture_output=True, text=True)
        if r.returncode != 0:
            sys.exit("configure failed:\n" + r.stdout[-3000:] + r.stderr[-3000:])
    return build


def parse_test(spec):
    """"test_model:Filter.*" (a GoogleTest binary and filter) or "pytest:ARGS"."""
    kind, _, arg = spec.partition(":")
    if kind == "pytest":
        return ("pytest", None, arg)
    return ("gtest", kind, arg or "*")


def build(build_dir, targets, jobs):
    if not targets:
        return True, ""
    r = subprocess.run(["cmake", "--build", build_dir, "-j", str(jobs), "--target", *sorted(targets)],
                       capture_output=True, text=True)
    return r.returncode == 0, (r.stdout + r.stderr)[-4000:]


def run_test(src, build_dir, spec, timeout):
    kind, binary, arg = parse_test(spec)
    env = dict(os.environ, QUADMC_BIN=os.path.join(build_dir, "bin", "quadmc"))
    env.pop("QUADMC_UPDATE_GOLDEN", None)
    env.pop("QUADMC_TOL_SCALE", None)
    if kind == "gtest":
        # Stop at the first failure: one failing test kills the mutant.
        cmd = [os.path.join(build_dir, "tests", binary), f"--gtest_filter={arg}",
               "--gtest_fail_fast"]
    else:
        cmd = [PYTHON, "-m", "pytest", "-q", "-x", "-p", "no:cacheprovider", *arg.split()]
    t0 = time.time()
    try:
        r = subprocess.run(cmd, cwd=src, env=env, capture_output=True, text=True, timeout=timeout)
        ok = r.returncode == 0
        detail = failed_names(r.stdout + r.stderr, kind)
        # A filter that selects nothing "passes" and would let every mutant survive.
        if kind == "gtest" and "[==========] 0 tests from 0 test suites ran" in r.stdout:
            ok, detail = False, "the filter matches no test"
        if kind == "pytest" and (r.returncode == 5 or " deselected" in r.stdout
                                 and " passed" not in r.stdout):
            ok, detail = False, "the selection matches no test"
        elif kind == "pytest" and ok and " passed" not in r.stdout:
            ok, detail = False, "every selected test was skipped"  # would let every mutant live
    except subprocess.TimeoutExpired:
        ok, detail = False, "timeout"
    return ok, detail, time.time() - t0


def failed_names(out, kind):
    names = []
    for line in out.splitlines():
        if kind == "gtest" and line.startswith("[  FAILED  ] ") and "," not in line \
                and "listed below" not in line:
            names.append(line[13:].split(" (")[0])
        elif kind == "pytest" and line.startswith("FAILED "):
            names.append(line[7:].split(" - ")[0].split("::")[-1])
    return ", ".join(dict.fromkeys(names)) or "(exit code)"


def targets_of(tests, file=""):
    """The build targets a mutant's tests need: each GoogleTest binary, and the quadmc executable
    when a pytest command tests a mutant of the engine (the tests run $QUADMC_BIN)."""
    kinds = [parse_test(t) for t in tests]
    targets = {binary for kind, binary, _ in kinds if kind == "gtest"}
    if file.startswith("engine/") and any(kind == "pytest" for kind, _, _ in kinds):
        targets.add("quadmc")
    return targets


def main(argv=None):
    ap = argparse.ArgumentParser(prog="scripts/mutate", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--only", help="comma-separated mutant ids (default: all)")
    ap.add_argument("--list", action="store_true", help="list the catalogue and exit")
    ap.add_argument("--scratch", default=os.environ.get("QUADMC_MUTATE_DIR",
                                                        os.path.join(ROOT, "build", "mutate")),
                    help="scratch directory (default build/mutate: a copy at the same depth as "
                         "the tree reuses a shared compiler cache)")
    ap.add_argument("--jobs", type=int, default=int(os.environ.get("QUADMC_JOBS", "2")))
    ap.add_argument("--timeout", type=float, default=600.0, help="seconds per test command")
    ap.add_argument("--table", help="also write the kill table (markdown) to this file")
    args = ap.parse_args(argv)
    args.scratch = os.path.abspath(args.scratch)  # tests run from the copy: paths must be absolute

    mutants = json.load(open(CATALOGUE))["mutants"]
    if args.only:
        want = set(args.only.split(","))
        unknown = want - {m["id"] for m in mutants}
        if unknown:
            sys.exit(f"unknown mutant id(s): {', '.join(sorted(unknown))}")
        mutants = [m for m in mutants if m["id"] in want]
    if args.list:
        for m in mutants:
            log(f"{m['id']:34s} {m['module']:8s} {m['file']}")
        return 0

    log(f"=== scratch copy in {args.scratch}")
    src = copy_tree(args.scratch)
    build_dir = configure(src)

    # Which mutants still apply to the code as it is now.
    applicable, rows = [], {}
    for m in mutants:
        text = open(os.path.join(src, m["file"])).read()
        n = text.count(m["original"])
        if n != 1:
            rows[m["id"]] = ("snippet not found" if n == 0 else f"snippet ambiguous ({n} matches)",
                             "", 0.0)
        else:
            applicable.append(m)

    # Baseline: every test of every applicable mutant passes on the unmutated copy.
    log("=== baseline (unmutated)")
    ok, out = build(build_dir, set().union(*[targets_of(m["tests"], m["file"]) for m in applicable]),
                    args.jobs)
    if not ok:
        sys.exit("baseline build failed:\n" + out)
    baseline_bad = {}
    for spec in sorted({t for m in applicable for t in m["tests"]}):
        passed, detail, secs = run_test(src, build_dir, spec, args.timeout)
        log(f"  {'ok  ' if passed else 'FAIL'} {spec} ({secs:.0f} s)")
        if not passed:
            baseline_bad[spec] = detail

    for i, m in enumerate(applicable, 1):
        path = os.path.join(src, m["file"])
        original = open(path).read()
        log(f"=== [{i}/{len(applicable)}] {m['id']}: {m['file']}")
        t0 = time.time()
        try:
            with open(path, "w") as f:
                f.write(original.replace(m["original"], m["replacement"], 1))
            built, out = build(build_dir, targets_of(m["tests"], m["file"]), args.jobs)
            if not built:
                rows[m["id"]] = ("does not compile", out.strip().splitlines()[-1:][0]
                                 if out.strip() else "", time.time() - t0)
                continue
            result, by = "SURVIVED", ""
            for spec in m["tests"]:
                if spec in baseline_bad:
                    continue
                passed, detail, _ = run_test(src, build_dir, spec, args.timeout)
                if not passed:
                    result, by = "killed", f"{spec.split(':')[0]}: {detail}"
                    break
            rows[m["id"]] = (result, by, time.time() - t0)
        finally:
            with open(path, "w") as f:
                f.write(original)
            os.utime(path)  # newer than the mutant's objects: the next build recompiles it
        log(f"    {rows[m['id']][0]} {rows[m['id']][1]}")

    # Rebuild the unmutated copy so a later run starts clean.
    build(build_dir, set().union(*[targets_of(m["tests"], m["file"]) for m in applicable]) or set(),
          args.jobs)

    lines = ["| mutant | module | file | what it breaks | result | caught by |",
             "|---|---|---|---|---|---|"]
    for m in mutants:
        res, by, _ = rows[m["id"]]
        if res == "SURVIVED" and m.get("equivalent"):
            res = "equivalent (argued)"
        lines.append(f"| `{m['id']}` | {m['module']} | `{os.path.basename(m['file'])}` | "
                     f"{m['what']} | {res} | {by.replace('|', '/')} |")
    table = "\n".join(lines)
    log("\n" + table)
    killed = sum(1 for r in rows.values() if r[0] == "killed")
    survived = [k for k, r in rows.items() if r[0] == "SURVIVED"]
    unexplained = [k for k in survived if not next(m for m in mutants if m["id"] == k).get(
        "equivalent")]
    missing = [k for k, r in rows.items() if r[0].startswith("snippet")]
    broken = [k for k, r in rows.items() if r[0] == "does not compile"]
    summary = (f"mutants: {len(mutants)}, killed {killed}, survived {len(survived)} "
               f"({len(survived) - len(unexplained)} argued equivalent), snippet not found "
               f"{len(missing)}, not compiling {len(broken)}")
    if baseline_bad:
        summary += f"; tests failing WITHOUT a mutant (ignored): {', '.join(baseline_bad)}"
    log(summary)
    if args.table:
        with open(args.table, "w") as f:
            f.write(table + "\n\n" + summary + "\n")
    return 1 if unexplained or broken or baseline_bad else 0


if __name__ == "__main__":
    sys.exit(main())

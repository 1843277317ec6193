#!/usr/bin/env python3
"""Benchmarks of the Python module against the engine in C++ (docs/python.md, "Benchmarks").

    PYTHONPATH=build/release/python /usr/bin/python3 bench/python_bench.py [--samples 16] [--rounds 5]

1. quadmc.run against `quadmc run` on studies/factor-ablation.json cut to --samples samples
   (same threads), A/B alternated, --rounds rounds: runs per second of each, the median of
   the per-round ratios.
2. quadmc.fly of the paper's 25 s flight (the full model, with its reference, every step kept)
   against the same fly_sample call timed inside C++, the arrays copied in Python: medians.
3. `import quadmc` in a fresh interpreter: median wall time.
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))


def run_ab(quadmc, binary, samples, rounds, threads):
    with open(os.path.join(ROOT, "studies", "factor-ablation.json")) as f:
        d = json.load(f)
    d.pop("$schema", None)
    d["sampling"]["samples"] = samples
    study = quadmc.Study.from_dict(d)
    tmp = tempfile.mkdtemp()
    path = os.path.join(tmp, "study.json")
    with open(path, "w") as f:
        json.dump(d, f)
    ratios, cli_rates, py_rates = [], [], []
    for r in range(rounds):
        order = ("cli", "py") if r % 2 == 0 else ("py", "cli")
        t = {}
        for which in order:
            out = os.path.join(tmp, f"{which}.h5")
            t0 = time.perf_counter()
            if which == "cli":
                subprocess.run([binary, "run", path, "-o", out, "--threads", str(threads),
                                "--progress", "none", "--force"], check=True,
                               capture_output=True)
            else:
                quadmc.run(study, out, threads=threads, force=True)
            t[which] = time.perf_counter() - t0
        runs = study.run_count
        cli_rates.append(runs / t["cli"])
        py_rates.append(runs / t["py"])
        ratios.append(t["cli"] / t["py"])  # > 1: Python faster
    same = quadmc.compare(os.path.join(tmp, "cli.h5"), os.path.join(tmp, "py.h5"))
    return {"runs": study.run_count, "cli_runs_per_s": statistics.median(cli_rates),
            "py_runs_per_s": statistics.median(py_rates),
            "median_throughput_ratio_py_over_cli": statistics.median(ratios),
            "ratios": ratios, "files_equal": same == []}


def fly_ab(quadmc, rounds):
    import numpy as np
    study = quadmc.Study.load(os.path.join(ROOT, "studies", "paper-table1.json"))
    cfg, full = study.config(0), study.variants["full"]
    # The study quadmc.fly builds, for the C++ timing of the same sample.
    from quadmc._flight import one_flight_study
    same = quadmc.Study.from_dict(one_flight_study(cfg, full, {k: False for k in full},
                                                   study.seed, 0, 3600.0), allow_large=True)
    cpp, py = [], []
    for _ in range(rounds):
        cpp.append(quadmc._core._fly_seconds(same._core, 0, ["flown"], 1, 1))
        t0 = time.perf_counter()
        f = quadmc.fly(cfg, factors=full, seed=study.seed)
        copies = {k: np.array(v, copy=True) for k, v in f.signals.items()}
        py.append(time.perf_counter() - t0)
        assert len(copies["t"]) == 25001
    return {"cpp_s": statistics.median(cpp), "py_s": statistics.median(py),
            "ratio_py_over_cpp": statistics.median(py) / statistics.median(cpp)}


def import_time(rounds):
    ts = []
    for _ in range(rounds):
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-c", "import quadmc"], check=True)
        ts.append(time.perf_counter() - t0)
    base = []
    for _ in range(rounds):
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-c", "pass"], check=True)
        base.append(time.perf_counter() - t0)
    return {"import_s": statistics.median(ts), "interpreter_alone_s": statistics.median(base)}


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--samples", type=int, default=16)
    p.add_argument("--rounds", type=int, default=5)
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--bin", default=os.environ.get(
        "QUADMC_BIN", os.path.join(ROOT, "build", "release", "bin", "quadmc")))
    a = p.parse_args()
    import quadmc
    out = {"import": import_time(a.rounds), "fly": fly_ab(quadmc, a.rounds),
           "run": run_ab(quadmc, a.bin, a.samples, a.rounds, a.threads)}
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()

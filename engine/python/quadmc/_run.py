"""quadmc.run, quadmc.read and quadmc.compare: a study into the results file `quadmc run` writes,
bit for bit; the file back as the tidy DataFrame."""

import os
import warnings
from typing import Any, Callable, List, Optional, Union

from . import _core
from ._study import StudySource, as_study

__all__ = ["RunReport", "run", "read", "compare"]

Progress = Union[None, bool, str, Callable[[int, int, int], Any]]


class RunReport:
    """What quadmc.run did: ``output`` (the file), ``complete`` (True: NAME.h5 is written),
    ``samples_total`` (in this shard), ``samples_skipped`` (already done: resume), ``runs_done``
    (flown now), ``runs_failed`` (status not ok, whole file), ``log`` (the runner's messages,
    e.g. what a resume found)."""

    def __init__(self, output: str, d: dict):
        self.output = output
        self.samples_total = d["samples_total"]
        self.samples_skipped = d["samples_skipped"]
        self.runs_done = d["runs_done"]
        self.runs_failed = d["runs_failed"]
        self.complete = not d["interrupted"]
        self.log = d["log"]

    def frame(self):
        """quadmc.read(self.output)."""
        return read(self.output)

    def __repr__(self) -> str:
        state = "complete" if self.complete else "interrupted"
        return (f"RunReport({self.output}: {state}, {self.samples_total} samples, "
                f"{self.runs_done} runs flown now, {self.runs_failed} failed)")


def _tqdm_progress(desc: str):
    from tqdm.auto import tqdm
    bar = {"bar": None}

    def update(done: int, failed: int, total: int):
        if bar["bar"] is None:
            bar["bar"] = tqdm(total=total, desc=desc, unit="run")
        b = bar["bar"]
        b.set_postfix(failed=failed, refresh=False)
        b.update(done - b.n)
        if done >= total:
            b.close()
    return update, bar


def run(study: StudySource, output: Union[str, os.PathLike], threads: int = 0,
        resume: bool = False, shard: str = "0/1", progress: Progress = None,
        force: bool = False, flush_every: int = 64, allow_large: bool = False) -> RunReport:
    """Run a study into a results file, as ``quadmc run STUDY -o OUTPUT`` does (the same file
    bit for bit, wall times aside).

    ``study``: a quadmc.Study, a dict or a path. ``threads``: 0 for all cores. ``resume``:
    continue OUTPUT.partial (after an interruption or a crash). ``shard``: ``"K/N"``.
    ``progress``: None (silent), True or ``"tqdm"`` (a tqdm bar), or a callable
    ``progress(done, failed, total)`` (runs), called on this thread about every 0.2 s and at
    the end. ``force``: replace an existing OUTPUT or OUTPUT.partial.

    The GIL is released while the samples fly. Ctrl-C (or any exception raised by the progress
    callable) stops the run within about 0.2 s plus the flights in progress: the finished
    samples stay in OUTPUT.partial, ``resume=True`` finishes it, and the exception
    (KeyboardInterrupt) is raised. Resource problems (more memory or disk than this machine
    has) raise ValueError unless ``allow_large``; bad input raises quadmc.ValidationError.
    """
    s = as_study(study, allow_large=allow_large)
    if not isinstance(output, (str, os.PathLike)):
        raise TypeError(f"output must be a path, not {type(output).__name__}")
    for name, value in (("resume", resume), ("force", force), ("allow_large", allow_large)):
        if not isinstance(value, bool):
            raise TypeError(f"{name} must be True or False")
    for name, value in (("threads", threads), ("flush_every", flush_every)):
        if isinstance(value, bool) or not isinstance(value, int):
            raise TypeError(f"{name} must be an int, not {type(value).__name__}")
    if not isinstance(shard, str):
        raise TypeError("shard must be 'K/N' text, e.g. '0/2'")
    output = os.fspath(output)
    estimate = s.estimate(threads=threads, timed=False)
    for w in s.warnings:
        warnings.warn(f"{s.name}: {w}", stacklevel=2)
    for w in estimate.warnings:
        warnings.warn(f"{s.name}: {w}", stacklevel=2)
    if estimate.errors and not allow_large:
        raise ValueError(f"{s.name}: " + "; ".join(estimate.errors).replace(
            "pass --allow-large", "pass allow_large=True"))
    bar = None
    if progress is True or progress == "tqdm":
        callback, bar = _tqdm_progress(s.name)
    elif progress is None or progress is False:
        callback = None
    elif callable(progress):
        callback = progress
    else:
        raise TypeError("progress must be None, True, 'tqdm' or a callable(done, failed, total)")
    try:
        d = _core.run_study(s._core, output, threads, resume, force, shard, flush_every, callback)
    finally:
        if bar is not None and bar["bar"] is not None:
            bar["bar"].close()
    return RunReport(output, d)


def read(path: Union[str, os.PathLike]):
    """The results file at ``path`` as the tidy pandas DataFrame of the report package (one row
    per flown run: ids, variant, status, toggles, parameters as flown, every metric;
    ``df.attrs`` holds units, definitions, pointers and the study). quadmc_report.frame."""
    if not isinstance(path, (str, os.PathLike)):
        raise TypeError(f"read takes a path, not {type(path).__name__}")
    from quadmc_report.frame import read_frame
    return read_frame(os.fspath(path))


def compare(a: Union[str, os.PathLike], b: Union[str, os.PathLike]) -> List[str]:
    """What differs, bit for bit, between two results files: the engine's comparison (every
    dataset and deterministic attribute; wall times and creation times aside) and every kept
    trajectory. An empty list: the same results."""
    import h5py
    diffs = list(_core.differences(os.fspath(a), os.fspath(b)))
    with h5py.File(a, "r") as fa, h5py.File(b, "r") as fb:
        ta, tb = fa.get("trajectories"), fb.get("trajectories")
        if (ta is None) != (tb is None):
            return diffs + ["trajectories"]
        if ta is None:
            return diffs
        names_a, names_b = [], []
        ta.visit(names_a.append)
        tb.visit(names_b.append)
        if sorted(names_a) != sorted(names_b):
            return diffs + ["trajectories (names)"]
        for n in sorted(names_a):
            if isinstance(ta[n], h5py.Dataset):
                x, y = ta[n][()], tb[n][()]
                if x.shape != y.shape or x.tobytes() != y.tobytes():
                    diffs.append(f"trajectories/{n}")
    return diffs

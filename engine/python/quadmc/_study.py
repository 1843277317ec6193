"""quadmc.Study: a study file as the CLI reads it (docs/studies.md), its plan, warnings and
estimate, and quadmc.validate for a study that may be invalid."""

import os
from typing import Any, Dict, List, Mapping, Optional, Union

from . import _core
from ._config import Config
from ._errors import Issue, ValidationError
from ._json import dumps, loads

__all__ = ["Study", "Estimate", "validate"]

StudySource = Union["Study", Mapping[str, Any], str, os.PathLike]


class Estimate(dict):
    """What a study will cost here (``quadmc validate``'s estimate): a dict with ``per_run_s``
    and ``total_s`` (seconds; None when not timed), ``threads``, ``memory_bytes``,
    ``disk_bytes``, ``trajectory_bytes``, ``memory_available``, ``disk_available``,
    ``timed_samples``, ``timed_fraction``, ``probe_cut``, and the resource check's ``errors`` and
    ``warnings`` (lists of text). Keys are also attributes: ``e.total_s``."""

    def __getattr__(self, name):
        try:
            return self[name]
        except KeyError:
            raise AttributeError(name) from None


def _limits(allow_large: bool, max_runs: Optional[int]):
    if not isinstance(allow_large, bool):
        raise TypeError("allow_large must be True or False")
    if max_runs is None:
        max_runs = _core.default_max_runs
    if isinstance(max_runs, bool) or not isinstance(max_runs, int):
        raise TypeError("max_runs must be an int")
    if max_runs < 0:
        raise ValueError("max_runs must be >= 0")
    return max_runs, allow_large


class Study:
    """A validated study: what to fly (base config, parameters, design, variants, outputs).

    Make one with ``Study.load(path)``, ``Study.from_dict(d)`` or ``Study.from_json(text)``; an
    invalid study raises quadmc.ValidationError listing every issue with its JSON pointer (the
    errors of ``quadmc validate``). ``base`` in a dict may be a quadmc.Config.
    """

    __slots__ = ("_core", "source")

    def __init__(self, core, source: Optional[str] = None):
        if not isinstance(core, _core._Study):
            raise TypeError("make a Study with Study.load(path), Study.from_dict(d) or "
                            "Study.from_json(text)")
        self._core = core
        self.source = source

    @classmethod
    def load(cls, path: Union[str, os.PathLike], allow_large: bool = False,
             max_runs: Optional[int] = None) -> "Study":
        """Read and validate a study file (as ``quadmc validate PATH``)."""
        if not isinstance(path, (str, os.PathLike)):
            raise TypeError(f"Study.load takes a path, not {type(path).__name__}")
        return cls(_core.load_study(os.fspath(path), *_limits(allow_large, max_runs)),
                   os.fspath(path))

    @classmethod
    def from_dict(cls, d: Mapping[str, Any], allow_large: bool = False,
                  max_runs: Optional[int] = None) -> "Study":
        """Validate a study given as a dict (the JSON of a study file)."""
        if not isinstance(d, Mapping):
            raise TypeError(f"Study.from_dict takes a dict, not {type(d).__name__}")
        return cls(_core.parse_study(dumps(dict(d)), *_limits(allow_large, max_runs)))

    @classmethod
    def from_json(cls, text: str, allow_large: bool = False,
                  max_runs: Optional[int] = None) -> "Study":
        """Validate a study given as JSON text."""
        if not isinstance(text, str):
            raise TypeError(f"Study.from_json takes JSON text, not {type(text).__name__}")
        return cls(_core.parse_study(text, *_limits(allow_large, max_runs)))

    # --- what it is -------------------------------------------------------------------------
    @property
    def name(self) -> str:
        """The study's name."""
        return self._core.name

    @property
    def description(self) -> str:
        """The study's description."""
        return self._core.description

    @property
    def seed(self) -> int:
        """The study's seed (every random stream derives from it)."""
        return self._core.seed

    @property
    def sample_count(self) -> int:
        """Samples (grid points x design rows)."""
        return self._core.sample_count

    @property
    def run_count(self) -> int:
        """Runs: samples x variants."""
        return self._core.run_count

    @property
    def variants(self) -> Dict[str, dict]:
        """Variant name -> its five factor switches, in variant order."""
        return {n: loads(f) for n, f in self._core.variants}

    @property
    def reference(self) -> str:
        """The variant difference metrics are measured against."""
        return self._core.reference

    @property
    def parameters(self) -> List[dict]:
        """The varied parameters: dicts of ``name``, ``pointer``, ``describe``."""
        return [{"name": n, "pointer": p, "describe": d} for n, p, d in self._core.parameters]

    @property
    def warnings(self) -> List[Issue]:
        """Warnings of the study (parameters that change no flight, saturating configs)."""
        return [Issue(p, m, "warning") for p, m in self._core.warnings]

    def to_dict(self) -> dict:
        """The canonical study (as run: defaults filled, every config field explicit)."""
        return loads(self._core.canonical)

    def to_json(self, indent: Optional[int] = 2) -> str:
        """The canonical study as JSON text (``quadmc validate --canonical``)."""
        import json
        return json.dumps(self.to_dict(), indent=indent)

    def config(self, sample: int = 0) -> Config:
        """The configuration sample ``sample`` flies (the base with its parameter values)."""
        return Config.from_json(self._core.config_json(_index(sample, "sample")))

    # --- checking and planning --------------------------------------------------------------
    def validate(self, estimate: bool = False, threads: int = 0) -> List[Issue]:
        """Warnings of the study, and the resource check (memory, disk; with ``estimate=True``
        also runs that would all time out) as issues with pointer ``"(resources)"``: errors of
        severity ``"error"``. A Study that exists parsed without errors."""
        issues = self.warnings
        e = self.estimate(threads=threads, timed=estimate)
        issues += [Issue("(resources)", m, "error") for m in e.errors]
        issues += [Issue("(resources)", m, "warning") for m in e.warnings]
        return issues

    def plan(self):
        """The sampled parameter table (``quadmc plan``): a pandas DataFrame, one row per
        sample (index ``sample_id``), one column per parameter. Grid and choice parameters of
        non-numbers give the 0-based index of the value."""
        import pandas as pd
        names = [p["name"] for p in self.parameters]
        df = pd.DataFrame(self._core.plan(), columns=names)
        df.index.name = "sample_id"
        return df

    def estimate(self, threads: int = 0, timed: bool = True, budget_s: float = 2.0) -> Estimate:
        """Run time (a few short timed flights, at most ``budget_s`` of wall time), memory and
        disk of the whole study on ``threads`` threads (0: all cores), as ``quadmc validate``."""
        threads = _index(threads, "threads")
        if not isinstance(timed, bool):
            raise TypeError("timed must be True or False")
        if isinstance(budget_s, bool) or not isinstance(budget_s, (int, float)):
            raise TypeError("budget_s must be a number of seconds")
        return Estimate(self._core.estimate(threads, timed, float(budget_s)))

    # --- flying -----------------------------------------------------------------------------
    def fly(self, sample: int = 0, variant: Optional[str] = None, decimation: int = 1):
        """Fly sample ``sample`` as ``quadmc rerun`` does: a quadmc.Flight of ``variant``, or a
        dict variant name -> Flight of every variant when ``variant`` is None."""
        from ._flight import fly_study
        return fly_study(self, sample, variant, decimation)

    def run(self, output, **options):
        """quadmc.run(self, output, **options)."""
        from ._run import run
        return run(self, output, **options)

    def __repr__(self) -> str:
        return (f"Study({self.name!r}: {self.sample_count} samples x {len(self.variants)} "
                f"variants = {self.run_count} runs)")


def _index(value, what: str) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        raise TypeError(f"{what} must be an int, not {type(value).__name__}")
    if value < 0:
        raise ValueError(f"{what} must be >= 0, not {value}")
    return value


def as_study(source: StudySource, allow_large: bool = False) -> Study:
    """A Study from a Study, a dict or a path."""
    if isinstance(source, Study):
        return source
    if isinstance(source, Mapping):
        return Study.from_dict(source, allow_large=allow_large)
    if isinstance(source, (str, os.PathLike)):
        return Study.load(source, allow_large=allow_large)
    raise TypeError(f"a study is a quadmc.Study, a dict or a path, not {type(source).__name__}")


def validate(source: StudySource, estimate: bool = False, allow_large: bool = False,
             max_runs: Optional[int] = None) -> List[Issue]:
    """Every issue of a study (a path, a dict or a Study) without raising: errors (severity
    ``"error"``, each with its JSON pointer) and warnings, as ``quadmc validate`` lists them.
    An empty list: the study is valid and has no warnings."""
    try:
        if isinstance(source, Study):
            s = source
        elif isinstance(source, Mapping):
            s = Study.from_dict(source, allow_large, max_runs)
        elif isinstance(source, (str, os.PathLike)):
            s = Study.load(source, allow_large, max_runs)
        else:
            raise TypeError(f"validate takes a path, a dict or a Study, not "
                            f"{type(source).__name__}")
    except ValidationError as e:
        return list(e.issues)
    return s.validate(estimate=estimate)



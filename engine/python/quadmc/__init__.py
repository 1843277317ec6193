"""quadmc from Python: fly, run and analyse quadrotor Monte Carlo studies (docs/python.md).

    import quadmc
    f = quadmc.fly(quadmc.Config(), factors="all")        # one flight, NumPy trajectories
    s = quadmc.Study.load("studies/smoke.json")           # a study, validated as the CLI does
    quadmc.run(s, "smoke.h5", progress=True)              # the CLI's results file, bit for bit
    df = quadmc.read("smoke.h5")                          # the tidy DataFrame
    quadmc.effects("smoke.h5")                            # the report's effects table

Objects: Config, Study, Flight, RunReport, Issue, ValidationError. Functions: fly, run, read,
compare, validate, effects, analyse. ``quadmc.report`` is the report package (quadmc_report).
pandas, matplotlib and the report load when first used, not on import.
"""

from . import _core
from ._config import Config
from ._errors import Issue, ValidationError
from ._flight import Flight, fly
from ._run import RunReport, compare, read, run
from ._study import Estimate, Study, validate
from ._analysis import analyse, effects

__version__ = _core.engine_version
engine_version = _core.engine_version
git_commit = _core.git_commit
numerics_version = _core.numerics_version
factor_names = tuple(_core.factor_names)

__all__ = ["Config", "Estimate", "Flight", "Issue", "RunReport", "Study", "ValidationError",
           "analyse", "compare", "effects", "factor_names", "fly", "read", "report", "run",
           "validate"]


def __getattr__(name):
    if name == "report":
        import importlib
        return importlib.import_module("quadmc.report")
    raise AttributeError(f"module 'quadmc' has no attribute {name!r}")

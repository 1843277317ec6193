"""quadmc.fly and quadmc.Flight: one flight with its trajectories as NumPy arrays, flown on the
path `quadmc rerun` takes (the scalar flight, every integrator step kept), so its numbers are
the rerun's bit for bit."""

from typing import Any, Dict, List, Mapping, Optional, Union

from . import _core
from ._config import Config, factors_dict
from ._json import loads

__all__ = ["Flight", "fly"]

# Signals in the order the engine records them (runner::TrajectoryRecorder).
SIGNALS = ("t", "position", "velocity_body", "euler", "omega_body", "rotor_speed",
           "rotor_speed_cmd", "motor_current", "motor_voltage", "wind_inertial",
           "desired_velocity", "velocity_inertial")
STATE = ("position", "velocity_body", "euler", "omega_body")


def column_names(name: str, width: int) -> List[str]:
    """Column names of a signal as the engine's CSV writes them (io::column_names)."""
    if width == 1:
        return [name]
    if name == "euler":
        return [f"{name}_{c}" for c in ("roll", "pitch", "yaw")]
    if width == 3:
        return [f"{name}_{c}" for c in "xyz"]
    return [f"{name}_{i}" for i in range(1, width + 1)]


class Flight:
    """One flown run: trajectories, metrics and status.

    Arrays (NumPy, one row per kept step; they are views of the engine's own buffers, no copy):
    ``t`` (s), ``position`` (m, inertial), ``velocity_body`` (m/s), ``euler`` (rad: roll, pitch,
    yaw), ``omega_body`` (rad/s), ``rotor_speed`` and ``rotor_speed_cmd`` (rad/s, 4 columns),
    ``motor_current`` (A), ``motor_voltage`` (V), ``wind`` (``wind_inertial``, m/s),
    ``desired_velocity`` and ``velocity_inertial`` (m/s). ``state`` is the 12 columns
    position, velocity_body, euler, omega_body side by side (a copy). ``metrics`` maps every
    metric name to its value (docs/metrics.md), ``units`` maps metrics and signals to units.
    """

    def __init__(self, d: Mapping[str, Any], sample: int, seed: int):
        self.variant: str = d["variant"]
        self.factors: Dict[str, bool] = loads(d["factors"])
        self.status: str = d["status"]
        self.message: str = d["message"]
        self.wall_time_s: float = d["wall_time_s"]
        self.metrics: Dict[str, float] = dict(d["metrics"])
        self.units: Dict[str, str] = dict(d["units"])
        self.signals = dict(d["signals"])
        self.sample = sample
        self.seed = seed

    def __getattr__(self, name):
        signals = self.__dict__.get("signals", {})
        if name in signals:
            return signals[name]
        if name == "wind":
            return signals["wind_inertial"]
        raise AttributeError(name)

    def __dir__(self):
        return sorted(set(super().__dir__()) | set(self.signals) | {"wind"})

    @property
    def ok(self) -> bool:
        """True when the flight flew its whole scenario (status ``ok``)."""
        return self.status == "ok"

    @property
    def state(self):
        """position, velocity_body, euler, omega_body as one (steps x 12) array (a copy)."""
        import numpy as np
        return np.hstack([self.signals[s] for s in STATE])

    def to_frame(self):
        """The trajectories as a pandas DataFrame, one row per kept step, indexed by ``t``;
        columns as the engine's CSV (``position_x``, ``euler_roll``, ``rotor_speed_1``, ...),
        ``attrs["units"]`` per column, ``attrs["metrics"]`` the metrics."""
        import pandas as pd
        cols, units = {}, {}
        for name, a in self.signals.items():
            if name == "t":
                continue
            width = 1 if a.ndim == 1 else a.shape[1]
            for j, c in enumerate(column_names(name, width)):
                cols[c] = a if width == 1 else a[:, j]
                units[c] = self.units.get(name, "")
        df = pd.DataFrame(cols, index=pd.Index(self.signals["t"], name="t"))
        df.attrs.update({"units": units, "metrics": dict(self.metrics), "variant": self.variant,
                         "status": self.status})
        return df

    def to_xarray(self):
        """The trajectories as an xarray.Dataset on the time coordinate ``t`` (needs xarray:
        Debian python3-xarray)."""
        try:
            import xarray as xr
        except ImportError:
            raise ImportError("Flight.to_xarray needs xarray (Debian: apt-get install "
                              "python3-xarray); Flight.to_frame() needs only pandas") from None
        t = self.signals["t"]
        data = {}
        for name, a in self.signals.items():
            if name == "t":
                continue
            if a.ndim == 1:
                data[name] = (("t",), a, {"units": self.units.get(name, "")})
            else:
                comp = f"{name}_component"
                data[name] = (("t", comp), a, {"units": self.units.get(name, "")})
        ds = xr.Dataset(data, coords={"t": ("t", t, {"units": "s"})})
        for name, a in self.signals.items():
            if name != "t" and a.ndim == 2:
                labels = [c[len(name) + 1:] for c in column_names(name, a.shape[1])]
                ds = ds.assign_coords({f"{name}_component": labels})
        ds.attrs.update({"variant": self.variant, "status": self.status,
                         **{f"metric:{k}": v for k, v in self.metrics.items()}})
        return ds

    def __repr__(self) -> str:
        n = len(self.signals.get("t", ()))
        return (f"Flight({self.variant!r}, sample {self.sample}: {self.status}, {n} steps, "
                f"t_end = {self.signals['t'][-1] if n else 0:g} s)")


def _check_int(value, what: str, lower: int = 0) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        raise TypeError(f"{what} must be an int, not {type(value).__name__}")
    if value < lower:
        raise ValueError(f"{what} must be >= {lower}, not {value}")
    return value


def fly_study(study, sample: int, variant: Optional[str], decimation: int):
    """Study.fly: sample ``sample`` of a study, one variant or all."""
    _check_int(sample, "sample")
    _check_int(decimation, "decimation", 1)
    names = list(study.variants)
    if variant is not None:
        if not isinstance(variant, str):
            raise TypeError(f"variant must be a variant name, not {type(variant).__name__}")
        if variant not in names:
            raise ValueError(f"variant {variant!r} is not in the study; its variants: "
                             f"{', '.join(names)}")
    flights = _core.fly_sample(study._core, sample, None if variant is None else [variant],
                               decimation)
    out = {d["variant"]: Flight(d, sample, study.seed) for d in flights}
    return out[variant] if variant is not None else {n: out[n] for n in names if n in out}


def one_flight_study(config: Config, factors: dict, reference: dict, seed: int, sample: int,
                     run_time_limit_s: float) -> dict:
    """The study quadmc.fly flies: the config as its base, ``sample + 1`` replications (sample
    k's turbulence stream is the k-th of the seed), the reference and the flown variant."""
    variants = {"reference": reference}
    if factors != reference:
        variants["flown"] = factors
    return {"name": "fly", "seed": seed, "base": config.to_dict(), "parameters": [],
            "sampling": {"design": "random", "samples": sample + 1},
            "factors": {"variants": variants, "reference": "reference"},
            "outputs": {"trajectory_samples": [], "run_time_limit_s": run_time_limit_s}}


def fly(config: Union[Config, Mapping[str, Any], "Study", None] = None, factors: Any = None,
        seed: int = 0, sample: int = 0, *, variant: Optional[str] = None, reference: Any = None,
        decimation: int = 1, run_time_limit_s: float = 3600.0) -> Flight:
    """Fly one configuration and return its quadmc.Flight.

    ``config``: a quadmc.Config, a dict of overrides (over the paper's defaults), None (the
    defaults), or a quadmc.Study (then ``sample`` and ``variant`` choose the run, and
    ``factors``/``seed``/``reference`` come from the study). ``factors``: the switches flown,
    a dict ``{"gyro": True, ...}``, a list of names, ``"gyro+drag"`` or ``"all"`` (default:
    none, the simplified model). ``seed`` and ``sample`` choose the turbulence stream (sample
    ``k`` of a study of that seed). The difference metrics compare with ``reference`` (factor
    switches, default none: the simplified model), flown beside it as a study flies it.

    The numbers are `quadmc rerun`'s bit for bit: fly(cfg, f, seed, k) is sample k of a study
    whose base is cfg, with variants {reference, f} and that seed.
    """
    from ._study import Study
    if isinstance(config, Study):
        if factors is not None or reference is not None or seed != 0:
            raise ValueError("fly(study, ...): the study sets factors, seed and reference; "
                             "choose the run with sample= and variant=")
        names = list(config.variants)
        if variant is None:
            if len(names) != 1:
                raise ValueError(f"fly(study): name the variant (variant=...), one of "
                                 f"{', '.join(names)}")
            variant = names[0]
        return fly_study(config, sample, variant, decimation)
    if variant is not None:
        raise ValueError("variant= chooses a variant of a study: fly(study, sample=, variant=)")
    if config is None:
        config = Config()
    elif isinstance(config, Mapping):
        config = Config(config)
    elif not isinstance(config, Config):
        raise TypeError(f"fly takes a quadmc.Config, a dict, a quadmc.Study or None, not "
                        f"{type(config).__name__}")
    seed = _check_int(seed, "seed")
    if seed >= 2 ** 64:
        raise ValueError("seed must fit in 64 bits")
    _check_int(sample, "sample")
    if isinstance(run_time_limit_s, bool) or not isinstance(run_time_limit_s, (int, float)):
        raise TypeError("run_time_limit_s must be a number of seconds")
    f, ref = factors_dict(factors), factors_dict(reference)
    study = Study.from_dict(one_flight_study(config, f, ref, seed, sample,
                                             float(run_time_limit_s)), allow_large=True)
    flight = fly_study(study, sample, "flown" if f != ref else "reference", decimation)
    flight.variant = "+".join(n for n in _core.factor_names if f[n]) or "simplified"
    return flight

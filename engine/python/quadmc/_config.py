"""quadmc.Config: one flight's configuration, read and checked by the engine's own JSON reader
(the checks `quadmc validate` applies to a study's base)."""

import copy
import os
from typing import Any, Mapping, Optional, Union

from . import _core
from ._json import dumps, loads

__all__ = ["Config", "factors_dict"]


def _pointer_tokens(pointer: str):
    if not isinstance(pointer, str) or (pointer and not pointer.startswith("/")):
        raise ValueError(f"{pointer!r} is not a JSON pointer (expected '/section/key', e.g. "
                         "'/vehicle/mass')")
    return [t.replace("~1", "/").replace("~0", "~") for t in pointer.split("/")[1:]]


class Config:
    """A flight configuration: every field of the engine's FlightConfig (docs/config.md).

    ``Config()`` is the paper's configuration. ``Config(d)`` or ``Config.from_dict(d)`` reads a
    dict of overrides over the defaults (the ``base`` of a study file); ``Config.from_json``
    reads JSON text or a file. The engine checks it as the CLI does: a problem raises
    quadmc.ValidationError with ``.pointer``, ``.value`` and ``.expected``. A Config is
    immutable: ``with_values({"/vehicle/mass": 1.2})`` returns a changed copy.
    """

    __slots__ = ("_d",)

    def __init__(self, overrides: Optional[Mapping[str, Any]] = None):
        if overrides is None:
            text = _core.default_config()
        elif isinstance(overrides, Config):
            text = dumps(overrides._d)
        elif isinstance(overrides, Mapping):
            text = _core.check_config(dumps(dict(overrides)))
        else:
            raise TypeError(f"Config() takes a dict of overrides, not {type(overrides).__name__}")
        object.__setattr__(self, "_d", loads(text))

    @classmethod
    def defaults(cls) -> "Config":
        """The paper's configuration (every field at its default)."""
        return cls()

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> "Config":
        """Read ``d`` (any subset of the fields) over the defaults and check it."""
        if not isinstance(d, Mapping):
            raise TypeError(f"Config.from_dict takes a dict, not {type(d).__name__}")
        return cls(d)

    @classmethod
    def from_json(cls, source: Union[str, os.PathLike]) -> "Config":
        """Read JSON text, or a file holding it, over the defaults and check it."""
        if isinstance(source, os.PathLike) or (isinstance(source, str)
                                               and not source.lstrip().startswith("{")):
            with open(source, encoding="utf-8") as f:
                source = f.read()
        if not isinstance(source, str):
            raise TypeError(f"Config.from_json takes JSON text or a path, not "
                            f"{type(source).__name__}")
        c = cls.__new__(cls)
        object.__setattr__(c, "_d", loads(_core.check_config(source)))
        return c

    def to_dict(self) -> dict:
        """Every field as a plain dict (a copy): reads back to the identical Config."""
        return copy.deepcopy(self._d)

    def to_json(self, indent: Optional[int] = 2) -> str:
        """Every field as JSON text."""
        import json
        return json.dumps(self._d, indent=indent)

    def __getitem__(self, pointer: str) -> Any:
        """The value at a JSON pointer (``cfg["/vehicle/mass"]``) or of a section (``cfg["wind"]``)."""
        node = self._d
        tokens = _pointer_tokens(pointer) if pointer.startswith("/") else [pointer]
        for t in tokens:
            node = node[int(t)] if isinstance(node, list) else node[t]
        return copy.deepcopy(node)

    def with_values(self, values: Mapping[str, Any]) -> "Config":
        """A checked copy with each JSON pointer of ``values`` set (``{"/vehicle/mass": 1.2}``)."""
        if not isinstance(values, Mapping):
            raise TypeError("with_values takes a dict of JSON pointers to values")
        d = self.to_dict()
        for pointer, value in values.items():
            tokens = _pointer_tokens(pointer)
            if not tokens:
                raise ValueError("the empty pointer names the whole config: use Config(d)")
            node = d
            for t in tokens[:-1]:
                node = node[int(t)] if isinstance(node, list) else node.setdefault(t, {})
            if isinstance(node, list):
                node[int(tokens[-1])] = value
            else:
                node[tokens[-1]] = value
        return Config(d)

    def __setattr__(self, name, value):
        raise AttributeError("a Config is immutable: use with_values({...}) for a changed copy")

    def __eq__(self, other) -> bool:
        return isinstance(other, Config) and self._d == other._d

    def __repr__(self) -> str:
        v = self._d.get("vehicle", {})
        return (f"Config(mass={v.get('mass')} kg, duration={self._d['scenario']['duration']} s, "
                f"dt={self._d['integrator']['dt']} s)")


def factors_dict(factors: Any) -> dict:
    """All five factor switches as a dict, from a dict, a list of names, ``"all"`` or None."""
    names = list(_core.factor_names)
    if factors is None:
        d = {}
    elif isinstance(factors, str):
        if factors == "all":
            d = {n: True for n in names}
        elif factors in ("", "none", "simplified"):
            d = {}
        else:
            d = {n: True for n in factors.split("+")}
    elif isinstance(factors, Mapping):
        d = dict(factors)
    elif isinstance(factors, (list, tuple, set, frozenset)):
        d = {}
        for n in factors:
            if not isinstance(n, str):
                raise TypeError(f"factor names are strings, not {type(n).__name__}")
            d[n] = True
    else:
        raise TypeError("factors: give a dict {'gyro': True, ...}, a list of names, "
                        f"'gyro+drag', 'all' or None, not {type(factors).__name__}")
    return loads(_core.check_factors(dumps(d)))

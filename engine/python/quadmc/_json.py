"""JSON text for the engine: dicts, lists, Config objects and NumPy scalars and arrays; anything
else is a TypeError naming its type (never a crash in the engine)."""

import json
from typing import Any

__all__ = ["dumps", "loads"]


def _default(obj: Any):
    to_dict = getattr(obj, "to_dict", None)
    if callable(to_dict) and type(obj).__module__.startswith("quadmc"):
        return to_dict()
    module = type(obj).__module__
    if module == "numpy":
        if hasattr(obj, "tolist"):
            return obj.tolist()
    raise TypeError(f"a value of type {type(obj).__name__} cannot be written as JSON "
                    "(expected dict, list, str, number, bool or None)")


def dumps(obj: Any) -> str:
    """JSON text of ``obj``; NaN and infinities are refused (JSON has none): ValueError."""
    try:
        return json.dumps(obj, default=_default, allow_nan=False)
    except ValueError as e:
        raise ValueError(f"{e}: JSON has no NaN or infinity; give finite numbers") from None


def loads(text: str) -> Any:
    """The Python value of JSON text."""
    return json.loads(text)

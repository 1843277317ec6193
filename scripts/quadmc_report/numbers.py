"""Numbers that read right: an estimate and its interval printed with the same decimals, enough
of them that the interval's width shows (two significant digits of the width), so rounding can
never put the estimate outside its own printed interval, and a row reads with one precision.

Rounding to a common number of decimals is monotone: lo <= x <= hi implies
round(lo) <= round(x) <= round(hi). Printing each number with its own significant digits is not
(0.0020745 -> "0.00207" beside "[0.002074, 0.002075]"), which is the failure this module avoids.
"""

from __future__ import annotations

import math
from typing import Optional, Sequence

import numpy as np

# Significant digits of the interval width that are shown; and of a value with no interval.
WIDTH_DIGITS = 2
VALUE_DIGITS = 4
# Beyond these magnitudes plain decimals get long: a common power of ten is factored out.
SCI_ABOVE = 1e6
SCI_BELOW = 1e-3


def _finite(x) -> bool:
    return x is not None and isinstance(x, (int, float, np.integer, np.floating)) and \
        math.isfinite(float(x))


def decimals_for(values: Sequence[float], width: Optional[float] = None,
                 digits: int = VALUE_DIGITS) -> int:
    """Decimals (may be negative: round to tens, hundreds) that show `WIDTH_DIGITS` significant
    digits of `width`, or, without a usable width, `digits` significant digits of the largest
    value."""
    ref, keep = (width, WIDTH_DIGITS) if _finite(width) and width > 0 else (
        max((abs(float(v)) for v in values if _finite(v)), default=0.0), digits)
    if not ref:
        return 0
    return keep - 1 - int(math.floor(math.log10(ref)))


def _exponent(values) -> int:
    big = max((abs(float(v)) for v in values if _finite(v)), default=0.0)
    if big == 0 or SCI_BELOW <= big < SCI_ABOVE:
        return 0
    return int(math.floor(math.log10(big)))


def fixed(x: float, decimals: int, signed: bool = False) -> str:
    if not _finite(x):
        return "-" if x is None or math.isnan(float(x)) else ("inf" if x > 0 else "-inf")
    if decimals < 0:  # round to 10^-decimals, print as an integer
        q = 10.0 ** (-decimals)
        text = f"{round(float(x) / q) * q:.0f}"
    else:
        text = f"{float(x):.{decimals}f}"
    if text.lstrip("-").strip("0.") == "":  # -0.000 -> 0.000
        text = text.lstrip("-")
    return ("+" + text if signed and not text.startswith("-") else text)


def with_interval(x: float, lo: float, hi: float, signed: bool = False,
                  na: str = "n/a") -> str:
    """'+0.002074 [0.002074, 0.002075]' -> printed with one common precision; with a power of
    ten factored out for very large or small numbers: '(+2.0745 [2.0740, 2.0750]) x 1e-3'."""
    if not (_finite(lo) and _finite(hi)):
        return f"{single(x, signed)} [{na}]"
    e = _exponent([x, lo, hi])
    s = 10.0 ** -e
    d = decimals_for([x * s, lo * s, hi * s], (hi - lo) * s)
    body = f"{fixed(x * s, d, signed)} [{fixed(lo * s, d)}, {fixed(hi * s, d)}]"
    return body if e == 0 else f"({body}) x 1e{e}"


def single(x: float, signed: bool = False, digits: int = VALUE_DIGITS) -> str:
    """One number with `digits` significant digits, a power of ten factored out when large or
    small: '+1.834e-9'."""
    if not _finite(x):
        return "-"
    e = _exponent([x])
    s = 10.0 ** -e
    text = fixed(x * s, decimals_for([x * s], None, digits), signed)
    return text if e == 0 else f"{text}e{e}"


def interval_only(lo: float, hi: float, na: str = "n/a") -> str:
    if not (_finite(lo) and _finite(hi)):
        return na
    e = _exponent([lo, hi])
    s = 10.0 ** -e
    d = decimals_for([lo * s, hi * s], (hi - lo) * s)
    body = f"[{fixed(lo * s, d)}, {fixed(hi * s, d)}]"
    return body if e == 0 else f"{body} x 1e{e}"


def row(values: Sequence[float], digits: int = VALUE_DIGITS) -> list:
    """A table row of comparable numbers (one metric's mean per variant) printed with the same
    decimals: `digits` significant digits of the largest, and a common power of ten."""
    e = _exponent(values)
    s = 10.0 ** -e
    d = decimals_for([v * s for v in values if _finite(v)], None, digits)
    out = [fixed(v * s, d) if _finite(v) else "-" for v in values]
    return out if e == 0 else [o if o == "-" else f"{o}e{e}" for o in out]

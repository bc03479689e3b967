"""Input validation helpers: every bad value raises :class:`ParameterError` naming field, value and range."""

from __future__ import annotations

import math
from numbers import Integral, Real


class ParameterError(ValueError):
    """A parameter outside its valid range. ``str(err)`` is one line: field, value, valid range."""

    def __init__(self, field: str, value, valid: str):
        self.field, self.value, self.valid = field, value, valid
        super().__init__(f"{field} = {value!r} is invalid: {valid}")


def check_real(field: str, value, lo: float | None = None, hi: float | None = None, *,
               lo_open: bool = False, hi_open: bool = False, unit: str = "") -> float:
    """Return ``float(value)`` or raise :class:`ParameterError` if it is not a finite number in range."""
    u = f" {unit}" if unit else ""
    lo_s = "-inf" if lo is None else f"{lo:g}"
    hi_s = "inf" if hi is None else f"{hi:g}"
    rng = f"must be in {'(' if lo_open or lo is None else '['}{lo_s}, {hi_s}{')' if hi_open or hi is None else ']'}{u}"
    if isinstance(value, bool) or not isinstance(value, Real):
        raise ParameterError(field, value, f"must be a number; {rng}")
    v = float(value)
    if not math.isfinite(v):
        raise ParameterError(field, value, f"must be finite; {rng}")
    if lo is not None and (v < lo or (lo_open and v == lo)):
        raise ParameterError(field, value, rng)
    if hi is not None and (v > hi or (hi_open and v == hi)):
        raise ParameterError(field, value, rng)
    return v


def check_int(field: str, value, lo: int | None = None, hi: int | None = None) -> int:
    """Return ``int(value)`` or raise if it is not an integer in ``[lo, hi]``."""
    rng = f"must be an integer in [{'-inf' if lo is None else lo}, {'inf' if hi is None else hi}]"
    if isinstance(value, bool):
        raise ParameterError(field, value, rng)
    if isinstance(value, Real) and not isinstance(value, Integral):
        if not float(value).is_integer():
            raise ParameterError(field, value, rng)
        value = int(value)
    if not isinstance(value, Integral):
        raise ParameterError(field, value, rng)
    v = int(value)
    if (lo is not None and v < lo) or (hi is not None and v > hi):
        raise ParameterError(field, value, rng)
    return v


def check_bool(field: str, value) -> bool:
    """Return ``value`` if it is ``True`` or ``False`` (a real bool, not 0/1), else raise."""
    if not isinstance(value, bool):
        raise ParameterError(field, value, "must be True or False")
    return value


def check_choice(field: str, value, choices) -> object:
    """Return ``value`` if it is one of ``choices``, else raise."""
    if value not in choices:
        raise ParameterError(field, value, f"must be one of {sorted(map(str, choices))}")
    return value

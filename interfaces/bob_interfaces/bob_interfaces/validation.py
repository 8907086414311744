"""Parameter validation shared by every package: one error type that names what is wrong."""

import math
from collections.abc import Iterable


class ParameterError(ValueError):
    """A parameter has a value outside what is allowed."""

    def __init__(self, name: str, value: object, allowed: str) -> None:
        super().__init__(f"{name}={value!r}: {allowed}")
        self.name = name
        self.value = value
        self.allowed = allowed


def check_int(name: str, value: object, low: int | None = None, high: int | None = None) -> int:
    """Return `value` as an int in [low, high], or raise ParameterError."""
    allowed = _range_text("an integer", low, high)
    if isinstance(value, bool) or not isinstance(value, int | float) or not float(value).is_integer():
        raise ParameterError(name, value, allowed)
    number = int(value)
    if (low is not None and number < low) or (high is not None and number > high):
        raise ParameterError(name, value, allowed)
    return number


def check_float(
    name: str,
    value: object,
    low: float | None = None,
    high: float | None = None,
    low_open: bool = False,
) -> float:
    """Return `value` as a finite float in [low, high] ((low, high] when low_open), or raise."""
    allowed = _range_text("a finite number", low, high, low_open)
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise ParameterError(name, value, allowed)
    number = float(value)
    too_low = low is not None and (number <= low if low_open else number < low)
    if too_low or (high is not None and number > high):
        raise ParameterError(name, value, allowed)
    return number


def check_choice(name: str, value: object, choices: Iterable[str]) -> str:
    """Return `value` if it is one of `choices`, or raise ParameterError."""
    options = tuple(choices)
    if value not in options:
        raise ParameterError(name, value, "one of " + ", ".join(options))
    return str(value)


def _range_text(kind: str, low: float | None, high: float | None, low_open: bool = False) -> str:
    if low is not None and high is not None:
        return f"{kind} in {'(' if low_open else '['}{low}, {high}]"
    if low is not None:
        return f"{kind} {'>' if low_open else '>='} {low}"
    if high is not None:
        return f"{kind} <= {high}"
    return kind

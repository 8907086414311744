"""Parameter validation shared by every package: one error type that names what is wrong."""

import math
import reprlib
from collections.abc import Iterable

INT64_MAX = 2**63 - 1  # integers reach numpy/numba arrays and ROS messages as int64
SHOWN_LENGTH = 160  # at most this many characters of a value in an error message


class _Shown(reprlib.Repr):
    """A value as an error message shows it: a bounded repr, whatever the value's size or nesting."""

    def __init__(self) -> None:
        super().__init__()
        self.maxlevel, self.maxstring, self.maxother, self.maxlong = 3, SHOWN_LENGTH, SHOWN_LENGTH, 60
        self.maxlist = self.maxtuple = self.maxdict = self.maxset = self.maxfrozenset = 6

    def repr_int(self, x: int, level: int) -> str:
        if x.bit_length() > 192:  # repr of a huge int is slow or refused (sys.int_info digit limit)
            return f"{'-' if x < 0 else ''}<an integer of {x.bit_length()} bits>"
        return super().repr_int(x, level)


_SHOWN = _Shown()


def shown(value: object) -> str:
    """`value` as error messages show it (a repr cut to a readable size)."""
    text = _SHOWN.repr(value)
    return text if len(text) <= SHOWN_LENGTH else text[: SHOWN_LENGTH - 3] + "..."


def one_line(text: str) -> str:
    """`text` with line breaks and other unprintable characters escaped, so it prints as one line."""
    return "".join(ch if ch.isprintable() else ch.encode("unicode_escape").decode("ascii") for ch in text)


class ParameterError(ValueError):
    """A parameter has a value outside what is allowed; the message is one line: `name=value: allowed`."""

    def __init__(self, name: str, value: object, allowed: str) -> None:
        super().__init__(one_line(f"{name}={shown(value)}: {allowed}"))
        self.name = name
        self.value = value
        self.allowed = allowed


def check_int(name: str, value: object, low: int | None = None, high: int | None = None) -> int:
    """Return `value` (an int, or a float with an integral value) as an int in [low, high], or raise.

    Integers beyond 64 bits are refused whatever the bounds.
    """
    allowed = range_text("an integer", low, high)
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ParameterError(name, value, allowed)
    if isinstance(value, float) and not value.is_integer():  # also nan and inf
        raise ParameterError(name, value, allowed)
    number = int(value)
    if (low is not None and number < low) or (high is not None and number > high):
        raise ParameterError(name, value, allowed)
    if not -INT64_MAX - 1 <= number <= INT64_MAX:
        raise ParameterError(name, value, f"{allowed} that fits in 64 bits")
    return number


def check_float(
    name: str,
    value: object,
    low: float | None = None,
    high: float | None = None,
    low_open: bool = False,
) -> float:
    """Return `value` as a finite float in [low, high] ((low, high] when low_open), or raise."""
    allowed = range_text("a finite number", low, high, low_open)
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ParameterError(name, value, allowed)
    try:
        number = float(value)
    except OverflowError:  # an int beyond the float range
        raise ParameterError(name, value, allowed) from None
    if not math.isfinite(number):
        raise ParameterError(name, value, allowed)
    too_low = low is not None and (number <= low if low_open else number < low)
    if too_low or (high is not None and number > high):
        raise ParameterError(name, value, allowed)
    return number


def check_choice(name: str, value: object, choices: Iterable[str]) -> str:
    """Return `value` if it is one of `choices`, or raise ParameterError."""
    options = tuple(choices)
    if not isinstance(value, str) or value not in options:
        raise ParameterError(name, value, "one of " + ", ".join(options))
    return value


def range_text(kind: str, low: float | None, high: float | None, low_open: bool = False) -> str:
    if low is not None and high is not None:
        return f"{kind} in {'(' if low_open else '['}{low}, {high}]"
    if low is not None:
        return f"{kind} {'>' if low_open else '>='} {low}"
    if high is not None:
        return f"{kind} <= {high}"
    return kind

"""Parameter grids: `--grid key=values` specifications and their cartesian product of points."""

import itertools
import math

from bob_interfaces.validation import ParameterError
from bob_sim.scenario.loading import parse_value, resolve_key
from bob_sim.scenario.shortcuts import SHORTCUTS

MAX_POINTS = 100_000  # a grid larger than this is a typo (k=1:10000000), not a sweep this machine can run


def parse_axis(spec: str, option: str = "--grid") -> tuple[str, list[object]]:
    """'k=1:49' (inclusive range, optional :step), 'fast=0,15,30' or 'speed_rule=cap,normalise' (given as `option`)."""
    key, sep, values = spec.partition("=")
    if not sep or not key.strip() or not values.strip():
        raise ParameterError(option, spec, "KEY=VALUES, e.g. k=1:49, fast=0,15,30 or t_mem=0:50:5")
    key = canonical_key(key.strip(), values)
    if ":" in values and "," not in values:
        parts = values.split(":")
        try:
            numbers = [int(p) for p in parts]
        except ValueError:
            raise ParameterError(option, spec, "an integer range START:STOP[:STEP]") from None
        start, stop, step = [*numbers, 1][:3]
        if len(parts) > 3 or step < 1 or stop < start:
            raise ParameterError(option, spec, "a range START:STOP[:STEP] with START <= STOP and STEP >= 1")
        if (stop - start) // step >= MAX_POINTS:
            raise ParameterError(option, spec, f"a range of at most {MAX_POINTS} values")
        return key, list(range(start, stop + 1, step))
    listed = [parse_value(v.strip()) for v in values.split(",") if v.strip()]
    if not listed:
        raise ParameterError(option, spec, "at least one value, e.g. fast=0,15,30")
    return key, listed


def canonical_key(key: str, values: object = None) -> str:
    """A grid key as `section.name`; the command-line shortcut names (fast, memory, ...) are accepted."""
    key = SHORTCUTS.get(key.replace("-", "_"), key)
    section, name = resolve_key(key, values)
    return f"{section}.{name}"


def points(axes: list[tuple[str, list[object]]]) -> list[dict[str, object]]:
    """Every combination of the axes' values, the first axis varying slowest."""
    keys = [key for key, _ in axes]
    if len(set(keys)) != len(keys):
        raise ParameterError("--grid", ",".join(keys), "each key at most once")
    if math.prod(len(values) for _, values in axes) > MAX_POINTS:
        raise ParameterError("--grid", " x ".join(f"{len(v)} {k}" for k, v in axes), f"at most {MAX_POINTS} points")
    return [dict(zip(keys, combo, strict=True)) for combo in itertools.product(*(values for _, values in axes))]

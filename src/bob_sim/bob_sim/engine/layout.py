"""The compiled twin's records, derived from the model's own declarations.

The kernels read a scenario from one record, `params_record(scenario)`: a column for every parameter of
every section of a Scenario, named `<section>_<parameter>` (`agent_omega`, `targets_speed`, `radio_range`),
but for the agents' per-buoy parameters (k and v_max reach the kernels as arrays), and one for each of the
few DERIVED quantities. A column's type follows its parameter's: a float is f8, an int i8, a bool ?; a
choice is i8, the choice's position in the choices tuple (`code` gives it to the kernels, as a constant),
and the column's title lists the codes, so that a changed tuple changes the kernels' signature and numba
compiles them again instead of loading code with the old codes from its cache; an optional parameter's
None is UNSET.

The agents' and targets' records (`AGENTS`, `TARGETS`) have a column per field of
bob_agent.strategy.AgentState and bob_target.policy.TargetState, in their order; a field holding an
optional record such as a Sighting (`sighting`) becomes `has_sighting` and a column per field of it
(`sighting_x`, `sighting_y`, `sighting_time`).
"""

import dataclasses
import types
import typing
from collections.abc import Callable

import numpy as np

from bob_agent.params import PEER_FIELDS
from bob_agent.strategy import AgentState
from bob_interfaces.params import Param, params_of
from bob_sim.scenario import Scenario
from bob_sim.scenario.model import SECTIONS
from bob_sim.world.kinematics import agent_bound
from bob_target.policy import TargetState

SCALARS = {float: "f8", int: "i8", bool: "?"}
UNSET = -1  # an optional parameter's None: below every value one allows (checked below)
PER_BUOY = {"agent": ("k", "v_max", *PEER_FIELDS)}  # set per buoy from fleet.* (Scenario.agent_params)

# The quantities the step needs ready-made: column -> (type, its value in a scenario).
DERIVED: dict[str, tuple[str, Callable[[Scenario], float]]] = {
    "bound": ("f8", lambda s: agent_bound(s.world.arena, s.world.wall_margin)),  # the agents' wall clamp
    "k_max": ("i8", lambda s: s.agents - 1),  # the largest k (the adaptive k's ceiling)
}

SECTION_TYPES: dict[str, type] = {section: typing.get_type_hints(Scenario)[section] for section in SECTIONS}


def section_params() -> dict[str, dict[str, Param]]:
    """Each section's parameters that the kernels' record holds, by section and name."""
    return {
        section: {n: p for n, p in params_of(cls).items() if n not in PER_BUOY.get(section, ())}
        for section, cls in SECTION_TYPES.items()
    }


def column_type(name: str, spec: Param) -> str:
    """The record's type for parameter `name` (section.parameter)."""
    if spec.optional and (spec.low is None or spec.low <= UNSET):
        raise TypeError(f"{name} is optional, so it must allow no value as low as UNSET = {UNSET}")
    if spec.choices:
        return "i8"
    if spec.type not in SCALARS:
        raise TypeError(f"{name} is a {spec.type.__name__}: the kernels' record holds floats, ints, bools, choices")
    return SCALARS[spec.type]


def code(parameter: str, choice: str) -> int:
    """The kernels' code of a choice of a parameter (`code("targets.policy", "waypoint")`): its position."""
    section, name = parameter.split(".")
    choices = params_of(SECTION_TYPES[section])[name].choices
    if choice not in choices:
        raise ValueError(f"{parameter} has no choice {choice!r} (its choices: {', '.join(choices)})")
    return choices.index(choice)


def _params_dtype() -> np.dtype:
    columns = []
    for section, specs in section_params().items():
        for name, spec in specs.items():
            column = (f"{section}_{name}", column_type(f"{section}.{name}", spec))
            if spec.choices:
                codes = " ".join(f"{i}={choice}" for i, choice in enumerate(spec.choices))
                column = ((f"{section}.{name}: {codes}", column[0]), column[1])
            columns.append(column)
    columns += [(name, kind) for name, (kind, _) in DERIVED.items()]
    return np.dtype(columns)


PARAMS_DTYPE = _params_dtype()


def params_record(scenario: Scenario) -> np.ndarray:
    """The scenario as the kernels' one-element parameter array."""
    record = np.zeros(1, PARAMS_DTYPE)
    for section, specs in section_params().items():
        values = getattr(scenario, section)
        for name, spec in specs.items():
            value = getattr(values, name)
            if spec.choices:
                value = spec.choices.index(value)
            record[f"{section}_{name}"] = UNSET if value is None else value
    for name, (_, value_in) in DERIVED.items():
        record[name] = value_in(scenario)
    return record


class StateRecord:
    """The structured-array record of a state class (a dataclass or NamedTuple of floats, ints, bools and
    optional records of them), with the conversions of one state to and from a row."""

    def __init__(self, state: type) -> None:
        self.state = state
        # field -> (its type, None) or, for an optional record, (the record's type, its fields and their types)
        self.parts: dict[str, tuple[type, dict[str, type] | None]] = {}
        columns = []
        for name, hint in _fields(state).items():
            record = _optional_record(hint)
            if record is None:
                self.parts[name] = (hint, None)
                columns.append((name, _scalar(f"{state.__name__}.{name}", hint)))
                continue
            subfields = _fields(record)
            self.parts[name] = (record, subfields)
            columns.append((f"has_{name}", "?"))
            columns += [(f"{name}_{sub}", _scalar(f"{state.__name__}.{name}.{sub}", kind))
                        for sub, kind in subfields.items()]  # fmt: skip
        self.dtype = np.dtype(columns)

    def pack(self, state: object) -> tuple:
        """`state` as a row (a tuple in the columns' order; an absent record's columns are zeros)."""
        row = []
        for name, (_, subfields) in self.parts.items():
            value = getattr(state, name)
            if subfields is None:
                row.append(value)
            else:
                row.append(value is not None)
                row += [sub() if value is None else getattr(value, f) for f, sub in subfields.items()]
        return tuple(row)

    def unpack(self, row: np.void) -> object:
        """The state that a row holds."""
        values = {}
        for name, (kind, subfields) in self.parts.items():
            if subfields is None:
                values[name] = kind(row[name])
            elif row[f"has_{name}"]:
                values[name] = kind(**{f: sub(row[f"{name}_{f}"]) for f, sub in subfields.items()})
            else:
                values[name] = None
        return self.state(**values)


def _fields(state: type) -> dict[str, type]:
    """The fields of a dataclass or NamedTuple, in order, with their types."""
    hints = typing.get_type_hints(state)
    names = [f.name for f in dataclasses.fields(state)] if dataclasses.is_dataclass(state) else state._fields
    return {name: hints[name] for name in names}


def _optional_record(hint: object) -> type | None:
    """R for a type `R | None` where R is a dataclass or NamedTuple; None for anything else."""
    if typing.get_origin(hint) not in (typing.Union, types.UnionType):
        return None
    held = [a for a in typing.get_args(hint) if a is not type(None)]
    if len(held) == 1 and len(held) < len(typing.get_args(hint)):
        record = held[0]
        if dataclasses.is_dataclass(record) or hasattr(record, "_fields"):
            return record
    return None


def _scalar(name: str, hint: object) -> str:
    if hint not in SCALARS:
        raise TypeError(f"{name} is {hint}: a state record holds floats, ints, bools and optional records of them")
    return SCALARS[hint]


AGENTS = StateRecord(AgentState)
TARGETS = StateRecord(TargetState)

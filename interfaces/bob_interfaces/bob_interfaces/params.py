"""One source for each parameter's facts: default, description, unit and allowed values.

A parameter is declared once, as a dataclass field made by `param(...)`. The dataclass's validation
(`check_fields`), the ROS parameter descriptors (`bob_interfaces.ros.parameters`), command-line checks and
the params files the orchestrator writes are all derived from that declaration.
"""

import dataclasses
from dataclasses import dataclass

from bob_interfaces.validation import ParameterError, check_choice, check_float, check_int, range_text


@dataclass(frozen=True)
class Param:
    """What one parameter is and which values it allows; `check` is the one check of a value."""

    default: object
    description: str
    unit: str = ""
    low: float | None = None
    high: float | None = None
    low_open: bool = False
    choices: tuple[str, ...] = ()
    optional: bool = False  # None is allowed (e.g. "same as another parameter")
    kind: type | None = None  # int, float, bool or str; default: the type of `default`

    @property
    def type(self) -> type:
        return self.kind or type(self.default)

    def check(self, name: str, value: object, low: float | None = None, high: float | None = None) -> object:
        """`value` normalised (int, float, bool, str), or ParameterError naming `name` and what is allowed;
        `low` and `high` replace the bounds (ones that depend on another parameter)."""
        if low is not None or high is not None:
            bounds = {"low": self.low if low is None else low, "high": self.high if high is None else high}
            return dataclasses.replace(self, **bounds).check(name, value)
        if value is None and self.optional:
            return None
        if self.choices:
            return check_choice(name, value, self.choices)
        if self.type is bool:
            if not isinstance(value, bool):
                raise ParameterError(name, value, "true or false")
            return value
        if self.type is int:
            return check_int(name, value, _whole(self.low), _whole(self.high))
        if self.type is float:
            return check_float(name, value, self.low, self.high, self.low_open)
        if not isinstance(value, str):
            raise ParameterError(name, value, "a string")
        return value

    @property
    def allowed(self) -> str:
        """The allowed values in words, as error messages give them."""
        if self.choices:
            return "one of " + ", ".join(self.choices)
        if self.type is int:
            return range_text("an integer", self.low, self.high)
        if self.type is float:
            return range_text("a finite number", self.low, self.high, self.low_open)
        return "true or false" if self.type is bool else "a string"

    @property
    def help(self) -> str:
        """Description, unit and allowed values in one line (argparse help, ROS descriptors)."""
        unit = f", {self.unit}" if self.unit else ""
        return f"{self.description}{unit} ({self.allowed})"


def param(default: object, description: str, **facts: object) -> object:
    """A dataclass field whose facts are a Param (see `params_of`)."""
    spec = Param(default, description, **facts)
    return dataclasses.field(default=default, metadata={"param": spec})


def field_of(spec: Param) -> object:
    """A dataclass field whose facts are `spec`, a Param declared once for several owners
    (bob_interfaces.node_params)."""
    return dataclasses.field(default=spec.default, metadata={"param": spec})


def params_of(cls: type) -> dict[str, Param]:
    """The Param of every field of a dataclass declared with `param(...)`."""
    return {f.name: f.metadata["param"] for f in dataclasses.fields(cls) if "param" in f.metadata}


def check_fields(
    instance: object, prefix: str = "", low: dict[str, float] | None = None, high: dict[str, float] | None = None
) -> None:
    """Check and normalise every `param` field of a frozen dataclass instance (error names get `prefix`);
    `low` and `high` give bounds that depend on other fields."""
    low, high = low or {}, high or {}
    for name, spec in params_of(type(instance)).items():
        value = spec.check(prefix + name, getattr(instance, name), low.get(name), high.get(name))
        object.__setattr__(instance, name, value)


def _whole(bound: float | None) -> int | None:
    return None if bound is None else int(bound)


def markdown_table(specs: dict[str, Param]) -> str:
    """The parameters as a Markdown table (name, default, unit, allowed values, meaning), for the docs."""
    rows = ["| parameter | default | unit | allowed | meaning |", "|---|---|---|---|---|"]
    for name, spec in specs.items():
        default = "null" if spec.default is None else str(spec.default).lower() if spec.type is bool else spec.default
        rows.append(f"| `{name}` | {default} | {spec.unit} | {spec.allowed} | {spec.description} |")
    return "\n".join(rows) + "\n"

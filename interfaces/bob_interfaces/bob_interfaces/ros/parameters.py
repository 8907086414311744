"""Node parameters declared from their one source of facts (bob_interfaces.params.Param).

Each parameter gets a ROS descriptor with its description, unit and range (rclpy enforces the range,
inclusive), is read-only (nothing a node reads at start-up changes it later, so `ros2 param set` is
refused rather than silently ignored), and its value is then checked by the same Param (which also
knows open bounds and cross-field rules), so a bad value exits naming the parameter.
"""

import sys

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
from rclpy.node import Node

from bob_interfaces.params import Param
from bob_interfaces.validation import INT64_MAX


def descriptor(spec: Param, read_only: bool = True) -> ParameterDescriptor:
    """The ROS descriptor of a parameter: description with unit and allowed values, range, read-only."""
    described = ParameterDescriptor(description=spec.help, read_only=read_only)
    if spec.choices:
        described.additional_constraints = spec.allowed
    elif spec.type is int:
        low = -INT64_MAX - 1 if spec.low is None else int(spec.low)
        high = INT64_MAX if spec.high is None else int(spec.high)
        described.integer_range = [IntegerRange(from_value=low, to_value=high, step=1)]
    elif spec.type is float:
        low = -sys.float_info.max if spec.low is None else float(spec.low)
        high = sys.float_info.max if spec.high is None else float(spec.high)
        described.floating_point_range = [FloatingPointRange(from_value=low, to_value=high, step=0.0)]
    return described


def declare(node: Node, specs: dict[str, Param], read_only: bool = True) -> dict[str, object]:
    """Declare every parameter (an out-of-range override raises InvalidParameterValueException); their
    values (see `values`). A lifecycle node declares them writable: it reads them on configure."""
    for name, spec in specs.items():
        node.declare_parameter(name, spec.default, descriptor(spec, read_only))
    return values(node, specs)


def values(node: Node, specs: dict[str, Param]) -> dict[str, object]:
    """The node's current values of the parameters, each checked by its Param (ParameterError names the
    first bad one)."""
    return {name: spec.check(name, node.get_parameter(name).value) for name, spec in specs.items()}

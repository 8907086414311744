"""Declaring node parameters with descriptions and ranges that rclpy enforces."""

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
from rclpy.node import Node

BIG = 1e9

Spec = tuple[object, ParameterDescriptor]


def integer(default: int, text: str, low: int, high: int) -> Spec:
    return default, ParameterDescriptor(description=text, integer_range=[IntegerRange(from_value=low, to_value=high)])


def floating(default: float, text: str, low: float, high: float = BIG) -> Spec:
    span = FloatingPointRange(from_value=low, to_value=high, step=0.0)
    return default, ParameterDescriptor(description=text, floating_point_range=[span])


def text(default: str, description: str) -> Spec:
    return default, ParameterDescriptor(description=description)


def declare(node: Node, specs: dict[str, Spec]) -> dict[str, object]:
    """Declare every parameter (out-of-range overrides raise InvalidParameterValueException); the values."""
    for name, (default, descriptor) in specs.items():
        node.declare_parameter(name, default, descriptor)
    return {name: node.get_parameter(name).value for name in specs}

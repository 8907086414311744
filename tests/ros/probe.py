"""A stand-in for `ros2 topic list -t` and `ros2 topic echo`: run in the fleet's domain, print JSON.

    python tests/ros/probe.py TOPIC [TOPIC ...]   (ROS_DOMAIN_ID and FASTDDS_BUILTIN_TRANSPORTS set)

Waits until every topic of the 3-buoy/1-target contract is visible, then reports each topic's types
and its publishers' QoS, and the first message received on each TOPIC named (subscribing with the
publishers' reliability and durability, as `ros2 topic echo` does).
"""

import importlib
import json
import sys
import time

import rclpy
from rclpy.qos import QoSProfile

from bob_interfaces.ros import qos

DEADLINE_S = 30.0


def message_type(name: str) -> type:
    """'geometry_msgs/msg/PoseArray' -> the message class."""
    package, _, kind = name.split("/")
    return getattr(importlib.import_module(f"{package}.msg"), kind)


def as_plain(value: object) -> object:
    """A message as nested dicts and lists (what `ros2 topic echo` prints)."""
    if hasattr(value, "get_fields_and_field_types"):
        return {field: as_plain(getattr(value, field)) for field in value.get_fields_and_field_types()}
    if isinstance(value, list | tuple) or type(value).__name__ in ("array", "ndarray"):
        return [as_plain(v) for v in value]
    if isinstance(value, bytes):
        return list(value)
    return value


def main() -> None:
    rclpy.init()
    node = rclpy.create_node("probe")
    expected = qos.contract(3, 1)
    deadline = time.monotonic() + DEADLINE_S
    seen: dict[str, list[str]] = {}
    while time.monotonic() < deadline:
        seen = dict(node.get_topic_names_and_types())
        # a topic's subscribers (e.g. the agents' /clock, with use_sim_time) can be seen before its publisher
        if all(name in seen and node.count_publishers(name) for name in expected):
            break
        rclpy.spin_once(node, timeout_sec=0.2)
    while time.monotonic() < deadline and any(
        "_NODE_NAME_UNKNOWN_" in info.node_name for name in expected for info in node.get_publishers_info_by_topic(name)
    ):
        rclpy.spin_once(node, timeout_sec=0.2)  # node names arrive after the endpoints
    report = {"topics": seen, "qos": {}, "messages": {}}
    for name in expected:
        infos = node.get_publishers_info_by_topic(name) if name in seen else []
        report["qos"][name] = [
            {
                "reliability": info.qos_profile.reliability.name,
                "durability": info.qos_profile.durability.name,
                "history": info.qos_profile.history.name,
                "depth": info.qos_profile.depth,
                "node": info.node_namespace.rstrip("/") + "/" + info.node_name,
            }
            for info in infos
        ]
    received: dict[str, object] = {}
    for name in sys.argv[1:]:
        infos = node.get_publishers_info_by_topic(name)
        profile = QoSProfile(depth=10)
        if infos:
            profile.reliability = infos[0].qos_profile.reliability
            profile.durability = infos[0].qos_profile.durability
        kind = message_type(seen[name][0])
        node.create_subscription(kind, name, lambda msg, n=name: received.setdefault(n, msg), profile)
    while time.monotonic() < deadline + DEADLINE_S and len(received) < len(sys.argv[1:]):
        rclpy.spin_once(node, timeout_sec=0.2)
    report["messages"] = {name: as_plain(msg) for name, msg in received.items()}
    print(json.dumps(report))
    node.destroy_node()
    rclpy.try_shutdown()


if __name__ == "__main__":
    main()

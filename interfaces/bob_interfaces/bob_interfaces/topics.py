"""The topic contract: names, namespaces and the mode codes (their QoS: bob_interfaces.ros.qos).

Per-buoy topics are relative names (nodes run in namespace /bob_<i>); targets in /target_<m>.
A fleet run under a namespace NS (`bob-fleet --namespace NS`) has every name under /NS: the nodes at
the root of the fleet (world, metrics, recorder, viewers) run in /NS and the buoys in /NS/bob_<i>; the
fleet-wide names, absolute here, are remapped by `fleet_remaps`.
Their QoS is bob_interfaces.ros.qos; docs/topics.md gives types, publishers, subscribers and rates.
"""

import re

from bob_interfaces.beacon import BEACON_FIELDS, DEAD, SEARCH, TRACK  # noqa: F401 - part of the contract
from bob_interfaces.validation import ParameterError

# per buoy (relative to /bob_<i>)
POSE = "pose"
DETECTIONS = "detections"
BEACON = "beacon"
INBOX = "inbox"
CMD_VEL = "cmd_vel"
MODE = "mode"
REJECTED = "rejected"  # std_msgs/String: JSON {reason: count} of the inputs the agent (or target) rejected
# per target (relative to /target_<m>)
TARGET_POSE = "pose"
TARGET_CONTACTS = "contacts"
TARGET_OTHERS = "others"
TARGET_CMD_VEL = "cmd_vel"
# fleet-wide
CLOCK = "/clock"
SWARM_AGENTS = "/swarm/agents"
SWARM_TARGETS = "/swarm/targets"
SWARM_MODES = "/swarm/modes"
METRICS_XI = "/metrics/xi"
METRICS_THETA = "/metrics/theta"
DIAGNOSTICS = "/diagnostics"  # diagnostic_msgs/DiagnosticArray, from every agent and the world (1 Hz)
SWARM_MARKERS = "/swarm/markers"  # visualization_msgs/MarkerArray, from the markers node (bob-fleet --markers)
FLEET_WIDE = (CLOCK, SWARM_AGENTS, SWARM_TARGETS, SWARM_MODES, METRICS_XI, METRICS_THETA, DIAGNOSTICS, SWARM_MARKERS)
FRAME = "map"

# A fleet namespace: ROS name tokens joined by '/' (a leading '/' optional), at most NAMESPACE_LENGTH long.
NAME_TOKEN = r"[A-Za-z_][A-Za-z0-9_]*"
NAMESPACE_FORM = re.compile(rf"/?{NAME_TOKEN}(/{NAME_TOKEN})*")
NAMESPACE_LENGTH = 100


def fleet_namespace(value: str, option: str = "--namespace") -> str:
    """`value` as a fleet namespace, fully qualified ("/a/b"); "" for none. ParameterError naming `option`
    and the allowed form for anything else."""
    if value == "":
        return ""
    if len(value) > NAMESPACE_LENGTH or not NAMESPACE_FORM.fullmatch(value):
        raise ParameterError(
            option, value,
            f"a ROS namespace of at most {NAMESPACE_LENGTH} characters: name tokens of letters, digits and "
            "underscores, not starting with a digit, joined by '/' (a leading '/' optional), e.g. fleet_a or "
            "/sea/fleet_a",
        )  # fmt: skip
    return "/" + value.lstrip("/")


def fleet_remaps(fleet: str) -> list[tuple[str, str]]:
    """The remap rules (from, to) that push each fleet-wide name under the fleet namespace `fleet` (none
    for ""). Every node of a namespaced fleet gets them: its namespace moves only its relative names, and
    rclpy's TimeSource subscribes the absolute /clock."""
    return [(name, fleet + name) for name in FLEET_WIDE] if fleet else []


def remap_arguments(fleet: str) -> list[str]:
    """`fleet_remaps(fleet)` as `--ros-args` arguments (-r FROM:=TO ...)."""
    return [arg for source, target in fleet_remaps(fleet) for arg in ("-r", f"{source}:={target}")]


def buoy_name(index: int) -> str:
    """Buoy `index`'s name, and its topics' prefix relative to the fleet's root (bob_<i>)."""
    return f"bob_{index}"


def target_name(index: int) -> str:
    return f"target_{index}"


def buoy_namespace(index: int, fleet: str = "") -> str:
    """The node namespace of buoy `index` in the fleet namespace `fleet` (/bob_<i>, or /NS/bob_<i>)."""
    return f"{fleet}/{buoy_name(index)}"


def target_namespace(index: int, fleet: str = "") -> str:
    return f"{fleet}/{target_name(index)}"

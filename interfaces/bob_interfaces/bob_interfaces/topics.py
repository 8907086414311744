"""The topic contract: names, QoS profiles and the layout of array-encoded messages.

Per-buoy topics are relative names (nodes run in namespace /bob_<i>); targets in /target_<m>.
A fleet run under a namespace NS (`bob-fleet --namespace NS`) has every name under /NS: the nodes at
the root of the fleet (world, metrics, recorder, viewers) run in /NS and the buoys in /NS/bob_<i>; the
fleet-wide names, absolute here, are remapped by `fleet_remaps`.
See interfaces/bob_interfaces/TOPICS.md for types, publishers, subscribers and rates.
"""

import re

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.qos_overriding_options import QoSOverridingOptions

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


# Every per-step topic: reliable, volatile, keep_last 10 (a lockstep step never has more in flight).
STEP_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST, depth=10, reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.VOLATILE,
)  # fmt: skip
# The snapshots and running metrics: a lockstep world does not wait for their readers (metrics node,
# recorder), so a reader busy for a moment must not lose a step: writer and reader keep 1000 samples.
SNAPSHOT_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST, depth=1000, reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.VOLATILE,
)  # fmt: skip
# The mode is published on change and latched, so a late `ros2 topic echo` sees the current one.
LATCHED_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST, depth=1, reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.TRANSIENT_LOCAL,
)  # fmt: skip


# The agent's inputs as a buoy's drivers publish them: pose and detections BEST_EFFORT (a subscription
# that accepts BEST_EFFORT and RELIABLE publishers alike), the inbox RELIABLE. Each is overridable from a
# params file (`qos_overrides./bob_<i>/pose.subscription.reliability`, `.depth`, `.history`); a fleet
# sets pose and detections to RELIABLE, as the world publishes them, so lockstep never loses one.
AGENT_INPUT_RELIABILITY = {
    POSE: ReliabilityPolicy.BEST_EFFORT,
    DETECTIONS: ReliabilityPolicy.BEST_EFFORT,
    INBOX: ReliabilityPolicy.RELIABLE,
}
QOS_OVERRIDES = QoSOverridingOptions.with_default_policies()  # history, depth, reliability


def agent_input_qos(topic: str) -> QoSProfile:
    """A fresh default profile of an agent input (rclpy writes the overrides into the profile it is given)."""
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST, depth=10, reliability=AGENT_INPUT_RELIABILITY[topic],
        durability=DurabilityPolicy.VOLATILE,
    )  # fmt: skip


def reliability_override(topic: str) -> dict[str, dict[str, dict[str, str]]]:
    """The params-file entry that makes an agent's subscription to `topic` (fully qualified) RELIABLE."""
    return {topic: {"subscription": {"reliability": "reliable"}}}


# /diagnostics, as diagnostic_updater publishes it: reliable, volatile.
DIAGNOSTICS_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST, depth=10, reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.VOLATILE,
)  # fmt: skip


def contract(agents: int, targets: int) -> dict[str, tuple[str, QoSProfile]]:
    """Every topic of a fleet with its type and QoS: what `ros2 topic list -t` shows (less rosout)."""
    fleet = {
        CLOCK: ("rosgraph_msgs/msg/Clock", STEP_QOS),
        SWARM_AGENTS: ("geometry_msgs/msg/PoseArray", SNAPSHOT_QOS),
        SWARM_TARGETS: ("geometry_msgs/msg/PoseArray", SNAPSHOT_QOS),
        SWARM_MODES: ("std_msgs/msg/UInt32MultiArray", SNAPSHOT_QOS),
        METRICS_XI: ("std_msgs/msg/Float64", SNAPSHOT_QOS),
        METRICS_THETA: ("std_msgs/msg/Float64", SNAPSHOT_QOS),
        DIAGNOSTICS: ("diagnostic_msgs/msg/DiagnosticArray", DIAGNOSTICS_QOS),
    }
    for i in range(agents):
        ns = buoy_namespace(i)
        fleet[f"{ns}/{POSE}"] = ("geometry_msgs/msg/PoseStamped", STEP_QOS)
        fleet[f"{ns}/{DETECTIONS}"] = ("geometry_msgs/msg/PoseArray", STEP_QOS)
        fleet[f"{ns}/{BEACON}"] = ("std_msgs/msg/Float64MultiArray", STEP_QOS)
        fleet[f"{ns}/{INBOX}"] = ("std_msgs/msg/Float64MultiArray", STEP_QOS)
        fleet[f"{ns}/{CMD_VEL}"] = ("geometry_msgs/msg/TwistStamped", STEP_QOS)
        fleet[f"{ns}/{MODE}"] = ("std_msgs/msg/UInt8", LATCHED_QOS)
        fleet[f"{ns}/{REJECTED}"] = ("std_msgs/msg/String", LATCHED_QOS)
    for m in range(targets):
        ns = target_namespace(m)
        fleet[f"{ns}/{TARGET_POSE}"] = ("geometry_msgs/msg/PoseStamped", STEP_QOS)
        fleet[f"{ns}/{TARGET_CONTACTS}"] = ("geometry_msgs/msg/PoseArray", STEP_QOS)
        fleet[f"{ns}/{TARGET_OTHERS}"] = ("geometry_msgs/msg/PoseArray", STEP_QOS)
        fleet[f"{ns}/{TARGET_CMD_VEL}"] = ("geometry_msgs/msg/TwistStamped", STEP_QOS)
        fleet[f"{ns}/{REJECTED}"] = ("std_msgs/msg/String", LATCHED_QOS)
    return fleet

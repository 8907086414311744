"""The QoS of every topic of the contract (bob_interfaces.topics names them), and the whole contract as
`ros2 topic list -t` shows it."""

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.qos_overriding_options import QoSOverridingOptions

from bob_interfaces.topics import (
    BEACON,
    CLOCK,
    CMD_VEL,
    DETECTIONS,
    DIAGNOSTICS,
    INBOX,
    METRICS_THETA,
    METRICS_XI,
    MODE,
    POSE,
    REJECTED,
    SWARM_AGENTS,
    SWARM_MODES,
    SWARM_TARGETS,
    TARGET_CMD_VEL,
    TARGET_CONTACTS,
    TARGET_OTHERS,
    TARGET_POSE,
    buoy_namespace,
    target_namespace,
)  # fmt: skip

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

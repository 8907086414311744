"""The topic contract: names, QoS profiles and the layout of array-encoded messages.

Per-buoy topics are relative names (nodes run in namespace /bob_<i>); targets in /target_<m>.
See interfaces/bob_interfaces/TOPICS.md for types, publishers, subscribers and rates.
"""

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

# per buoy (relative to /bob_<i>)
POSE = "pose"
DETECTIONS = "detections"
BEACON = "beacon"
INBOX = "inbox"
CMD_VEL = "cmd_vel"
MODE = "mode"
REJECTED = "rejected"  # std_msgs/String: JSON {reason: count} of the inputs the agent rejected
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
FRAME = "map"


def buoy_namespace(index: int) -> str:
    return f"/bob_{index}"


def target_namespace(index: int) -> str:
    return f"/target_{index}"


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

# Beacon rows (std_msgs/Float64MultiArray, one row per beacon; an inbox holds many rows).
BEACON_FIELDS = ("sender", "step", "x", "y", "has_sighting", "sighting_x", "sighting_y", "sighting_step", "mode")
SEARCH, TRACK, DEAD = 0, 1, 255


def contract(agents: int, targets: int) -> dict[str, tuple[str, QoSProfile]]:
    """Every topic of a fleet with its type and QoS: what `ros2 topic list -t` shows (less rosout)."""
    fleet = {
        CLOCK: ("rosgraph_msgs/msg/Clock", STEP_QOS),
        SWARM_AGENTS: ("geometry_msgs/msg/PoseArray", SNAPSHOT_QOS),
        SWARM_TARGETS: ("geometry_msgs/msg/PoseArray", SNAPSHOT_QOS),
        SWARM_MODES: ("std_msgs/msg/UInt32MultiArray", SNAPSHOT_QOS),
        METRICS_XI: ("std_msgs/msg/Float64", SNAPSHOT_QOS),
        METRICS_THETA: ("std_msgs/msg/Float64", SNAPSHOT_QOS),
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
    return fleet

"""The world node's topics: what it publishes each step (the /clock, the fleet snapshots, each target's and
each buoy's inputs, each buoy's inbox, the modes) and the answers it subscribes to (each buoy's beacon and
command, each target's command). Names are relative, so they sit under the world's namespace."""

from collections.abc import Callable

from geometry_msgs.msg import PoseArray, PoseStamped, TwistStamped
from rclpy.node import Node
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Float64MultiArray, UInt32MultiArray

from bob_interfaces import topics
from bob_interfaces.beacon import BeaconRow
from bob_interfaces.ros import messages, qos, spinning
from bob_sim.ros.world_node.barrier import Group
from bob_sim.ros.world_node.settings import WorldSettings
from bob_sim.world.step import World

AGENT_INPUTS = ((PoseStamped, topics.POSE), (PoseArray, topics.DETECTIONS), (Float64MultiArray, topics.INBOX))
TARGET_INPUTS = (
    (PoseStamped, topics.TARGET_POSE),
    (PoseArray, topics.TARGET_CONTACTS),
    (PoseArray, topics.TARGET_OTHERS),
)


class WorldEndpoints:
    def __init__(
        self,
        node: Node,
        agents: int,
        targets: int,
        on_beacon: Callable[[int, Float64MultiArray], None],
        on_command: Callable[[Group, int, TwistStamped], None],
    ) -> None:
        profile, pub, sub = qos.STEP_QOS, node.create_publisher, node.create_subscription
        self.node = node
        self.clock = pub(Clock, topics.CLOCK, profile)
        self.swarm_agents = pub(PoseArray, topics.SWARM_AGENTS, qos.SNAPSHOT_QOS)
        self.swarm_targets = pub(PoseArray, topics.SWARM_TARGETS, qos.SNAPSHOT_QOS)
        self.modes = pub(UInt32MultiArray, topics.SWARM_MODES, qos.SNAPSHOT_QOS)
        self.agent_pubs = []
        for i in range(agents):
            ns = topics.buoy_name(i)
            self.agent_pubs.append(tuple(pub(t, f"{ns}/{n}", profile) for t, n in AGENT_INPUTS))
            sub(Float64MultiArray, f"{ns}/{topics.BEACON}", lambda m, i=i: on_beacon(i, m), profile)
            sub(TwistStamped, f"{ns}/{topics.CMD_VEL}", lambda m, i=i: on_command(Group.AGENTS, i, m), profile)
        self.target_pubs = []
        for m in range(targets):
            ns = topics.target_name(m)
            self.target_pubs.append(tuple(pub(t, f"{ns}/{n}", profile) for t, n in TARGET_INPUTS))
            on_target = lambda msg, m=m: on_command(Group.TARGETS, m, msg)  # noqa: E731
            sub(TwistStamped, f"{ns}/{topics.TARGET_CMD_VEL}", on_target, profile)

    def publish_step(self, stamp: object, world: World, live_targets: list[bool]) -> None:
        """A step's start: the /clock, the fleet snapshots and each live target's inputs."""
        self.clock.publish(Clock(clock=stamp))
        self.swarm_agents.publish(messages.pose_array(world.agents, stamp, world.agent_headings))
        self.swarm_targets.publish(messages.pose_array(world.targets, stamp, world.target_headings))
        for m, seen in enumerate(world.target_inputs()):
            if live_targets[m]:
                pose, contacts, others = self.target_pubs[m]
                pose.publish(messages.pose_stamped(*seen.pose, stamp, world.target_headings[m]))
                contacts.publish(messages.pose_array(seen.contacts, stamp))
                others.publish(messages.pose_array(seen.others, stamp))

    def publish_agent_inputs(self, stamp: object, world: World, step: int) -> None:
        """Each live buoy's pose and detections of `step`."""
        for i, seen in world.agent_inputs(step).items():
            pose, detections, _ = self.agent_pubs[i]
            pose.publish(messages.pose_stamped(*seen.pose, stamp, world.agent_headings[i]))
            detections.publish(messages.pose_array(seen.detections, stamp))

    def publish_link_layer(self, step: int, modes: list[int], inboxes: dict[int, list[BeaconRow]]) -> None:
        """The fleet's modes and each live buoy's inbox (the beacons the link delivers to it)."""
        self.modes.publish(messages.modes_message(step, modes))
        for i, rows in inboxes.items():
            self.agent_pubs[i][2].publish(messages.beacon_rows_message(rows))

    def unmatched(self, settings: WorldSettings) -> list[str]:
        """The topics this node publishes that no subscriber has matched yet; the fleet snapshots until the
        `snapshot_reader` node (metrics) has matched them, and /clock until the `clock_reader` node has
        (a recorder also reads the snapshots, so a count of one would not tell that metrics hears step 1)."""
        pubs = [p for group in (*self.agent_pubs, *self.target_pubs) for p in group] + [self.modes]
        unmatched = [p.topic_name for p in pubs if p.get_subscription_count() == 0]
        readers = [(pub, settings.snapshot_reader) for pub in (self.swarm_agents, self.swarm_targets, self.modes)]
        readers.append((self.clock, settings.clock_reader))
        for pub, reader in readers:
            if reader and not spinning.matched_by(self.node, pub, reader) and pub.topic_name not in unmatched:
                unmatched.append(pub.topic_name)
        return unmatched

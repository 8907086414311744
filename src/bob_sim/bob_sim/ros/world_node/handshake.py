"""The world's side of the start-up round trip: probes out to every node not yet ready, hellos back.

The world sends a probe (step-0 messages) on each input topic of every agent and target not yet ready,
and of every dead agent (a restarted process proves itself the same way before it rejoins), at most
every PROBE_PERIOD_S. A node answers with a hello (step 0) on each of its output topics once the probe
arrived on all its inputs; when every part has come, the barrier hears the member as ready.
"""

from collections.abc import Sequence

from rclpy.publisher import Publisher

from bob_interfaces.ros import messages
from bob_interfaces.steps import StepClock
from bob_sim.ros.world_node.barrier import Barrier, Group

PROBE_PERIOD_S = 0.2
HELLO_PARTS = {Group.AGENTS: frozenset(("beacon", "cmd_vel")), Group.TARGETS: frozenset(("cmd_vel",))}


class Handshake:
    def __init__(
        self, barrier: Barrier, clock: StepClock, agent_pubs: Sequence[tuple[Publisher, ...]],
        target_pubs: Sequence[tuple[Publisher, ...]],
    ) -> None:  # fmt: skip
        self.barrier, self.clock = barrier, clock
        self.agent_pubs, self.target_pubs = agent_pubs, target_pubs
        self.parts: dict[tuple[Group, int], set[str]] = {}  # the hello parts heard since the last complete one
        self.last_probe = 0.0

    def hello(self, group: Group, index: int, part: str, now: float) -> None:
        """A step-0 answer on `part`: the member hears once it came on every output topic."""
        parts = self.parts.setdefault((group, index), set())
        parts.add(part)
        if parts >= HELLO_PARTS[group]:
            parts.clear()
            self.barrier.hello(group, index, now)

    def probe(self, now: float) -> None:
        """The probe to each agent and target not yet ready and to each dead agent, if it is time."""
        if now - self.last_probe < PROBE_PERIOD_S:
            return
        self.last_probe = now
        stamp = messages.step_stamp(self.clock, 0)
        for i, member in enumerate(self.barrier.agents):
            if not member.ready or not (member.alive or member.rejoining):
                pose, detections, inbox = self.agent_pubs[i]
                pose.publish(messages.pose_stamped(0.0, 0.0, stamp))
                detections.publish(messages.pose_array([], stamp))
                inbox.publish(messages.probe_inbox())
        for m, member in enumerate(self.barrier.targets):
            if not member.ready:
                pose, contacts, others = self.target_pubs[m]
                pose.publish(messages.pose_stamped(0.0, 0.0, stamp))
                contacts.publish(messages.pose_array([], stamp))
                others.publish(messages.pose_array([], stamp))

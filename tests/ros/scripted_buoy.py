"""A scripted buoy for one agent node: publishes its pose, detections, inbox (and /clock), records what
the agent publishes, and prints it as JSON. Runs in the domain and transport of its environment.

    python tests/ros/scripted_buoy.py event --base 1000 --steps 12        (the agent steps on each pose)
    python tests/ros/scripted_buoy.py timer --base 1000                   (the agent steps on sim time)
    python tests/ros/scripted_buoy.py lifecycle                           (drives bob-agent-lifecycle)
    python tests/ros/scripted_buoy.py qos                                 (the agent's input endpoints)

`--reliability best_effort` publishes pose and detections as a BEST_EFFORT sensor driver does;
`--pose-type odometry` the pose as nav_msgs/Odometry (as robot_localization does).

Each inbox holds rows of buoys 1 and 2 (of a 3-buoy fleet) at most 2 steps old, some with a sighting,
and one row of buoy 9, which is not in the fleet. `inputs` in the report lists every message sent, so a
test can replay them into bob_agent.core.AgentCore and compare the commands bit for bit.
"""

import argparse
import json
import math
import sys
import time

import rclpy
from builtin_interfaces.msg import Time
from geometry_msgs.msg import PoseArray, PoseStamped, TwistStamped
from lifecycle_msgs.msg import Transition
from lifecycle_msgs.srv import ChangeState, GetState
from nav_msgs.msg import Odometry
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Float64MultiArray, String, UInt8

from bob_interfaces import topics
from bob_interfaces.beacon import BeaconRow, beacon_values
from bob_interfaces.ros import messages, qos
from bob_interfaces.steps import NS_PER_S, StepClock

WAIT_S = 30.0
NS = "/bob_0"


def own_position(step: int) -> tuple[float, float]:
    return 0.3 * math.cos(step / 3.0), 0.3 * math.sin(step / 5.0)


def inbox_rows(step: int) -> list[BeaconRow]:
    """Buoys 1 and 2 near the agent (delayed by step % 3), buoy 2 reporting a sighting; buoy 9 unknown."""
    rows = []
    for sender in (1, 2):
        sent = max(step - (step + sender) % 3, 0)
        sighting = (2.0, -1.5, max(sent - 1, 0)) if sender == 2 and step % 4 == 0 else None
        rows.append(BeaconRow(sender, sent, 0.6 * sender - 0.9, 0.4 - 0.3 * sender, sighting, False))
    rows.append(BeaconRow(9, step, 0.1, 0.1, None, False))
    return rows


def odometry(pose: PoseStamped) -> Odometry:
    msg = Odometry(header=pose.header, child_frame_id="base_link")
    msg.pose.pose = pose.pose
    return msg


class Buoy:
    def __init__(self, ns: str = NS, reliability: str = "reliable", pose_type: str = "pose_stamped") -> None:
        self.node = rclpy.create_node("scripted_buoy")
        profile = qos.STEP_QOS
        sensor_qos = QoSProfile(
            history=HistoryPolicy.KEEP_LAST, depth=10, reliability=ReliabilityPolicy[reliability.upper()],
            durability=DurabilityPolicy.VOLATILE,
        )  # fmt: skip
        self.odometry = pose_type == "odometry"
        pose_kind = Odometry if self.odometry else PoseStamped
        self.clock_pub = self.node.create_publisher(Clock, topics.CLOCK, profile)
        self.pose_pub = self.node.create_publisher(pose_kind, f"{ns}/{topics.POSE}", sensor_qos)
        self.detections_pub = self.node.create_publisher(PoseArray, f"{ns}/{topics.DETECTIONS}", sensor_qos)
        self.inbox_pub = self.node.create_publisher(Float64MultiArray, f"{ns}/{topics.INBOX}", profile)
        self.beacons: list[list[float]] = []
        self.commands: list[dict] = []
        self.modes: list[int] = []
        self.rejected: dict = {}
        self.clock_ns = -1  # the latest /clock published
        self.inputs: list[dict] = []
        sub = self.node.create_subscription
        sub(Float64MultiArray, f"{ns}/{topics.BEACON}", lambda m: self.beacons.append(list(m.data)), profile)
        sub(TwistStamped, f"{ns}/{topics.CMD_VEL}", self.on_cmd, profile)
        sub(UInt8, f"{ns}/{topics.MODE}", lambda m: self.modes.append(m.data), qos.LATCHED_QOS)
        sub(String, f"{ns}/{topics.REJECTED}", self.on_rejected, qos.LATCHED_QOS)
        self.step_clock = StepClock(1.0)

    def on_cmd(self, msg: TwistStamped) -> None:
        ns = msg.header.stamp.sec * NS_PER_S + msg.header.stamp.nanosec
        self.commands.append({"ns": ns, "vx": msg.twist.linear.x, "vy": msg.twist.linear.y, "clock": self.clock_ns})

    def on_rejected(self, msg: String) -> None:
        self.rejected = json.loads(msg.data)

    def spin_until(self, done, timeout: float = WAIT_S) -> bool:
        deadline = time.monotonic() + timeout
        while not done():
            if time.monotonic() > deadline:
                return False
            rclpy.spin_once(self.node, timeout_sec=0.05)
        return True

    def spin_for(self, seconds: float) -> None:
        deadline = time.monotonic() + seconds
        while time.monotonic() < deadline:
            rclpy.spin_once(self.node, timeout_sec=0.02)

    def wait_for_agent(self) -> None:
        pubs = (self.pose_pub, self.detections_pub, self.inbox_pub)
        if not self.spin_until(lambda: all(p.get_subscription_count() for p in pubs)):
            raise SystemExit("the agent never subscribed to pose, detections and inbox")

    def prove_inputs(self) -> None:
        """The world's start-up round trip: probes on the three inputs until the agent's hello (a step-0
        beacon) shows that it hears each (a first best-effort message sent on matching alone may be lost)."""
        stamp = messages.step_stamp(self.step_clock, 0)

        def answered() -> bool:
            pose = messages.pose_stamped(0.0, 0.0, stamp)
            self.pose_pub.publish(odometry(pose) if self.odometry else pose)
            self.detections_pub.publish(messages.pose_array([], stamp))
            self.inbox_pub.publish(messages.probe_inbox())
            self.spin_for(0.1)
            return any(b[1] == 0 for b in self.beacons)

        if not self.spin_until(answered):
            raise SystemExit("the agent never answered the start-up probe")

    def publish_clock(self, ns: int) -> None:
        self.clock_ns = ns
        self.clock_pub.publish(Clock(clock=Time(sec=ns // NS_PER_S, nanosec=ns % NS_PER_S)))

    def send_inputs(self, step: int, seen: list[tuple[float, float]]) -> None:
        stamp = messages.step_stamp(self.step_clock, step)
        x, y = own_position(step)
        pose = messages.pose_stamped(x, y, stamp)
        self.pose_pub.publish(odometry(pose) if self.odometry else pose)
        self.detections_pub.publish(messages.pose_array(seen, stamp))
        self.inputs += [
            {"kind": "pose", "step": step, "x": x, "y": y},
            {"kind": "detections", "step": step, "points": seen},
        ]

    def send_inbox(self, step: int) -> None:
        rows = inbox_rows(step)
        self.inbox_pub.publish(messages.beacon_rows_message([beacon_values(r) for r in rows]))
        self.inputs.append({"kind": "inbox", "rows": [beacon_values(r) for r in rows]})

    def event_step(self, step: int) -> None:
        """One event-mode step: inputs, the agent's beacon, the inbox, the agent's command."""
        self.send_inputs(step, [(0.9, 0.2)] if step % 5 == 0 else [])
        if not self.spin_until(lambda: any(b[1] == step for b in self.beacons)):  # not a step-0 hello
            raise SystemExit(f"no beacon for step {step}")
        self.send_inbox(step)
        if not self.spin_until(lambda: any(c["ns"] == step * NS_PER_S for c in self.commands)):
            raise SystemExit(f"no cmd_vel for step {step}")

    def report(self, **extra: object) -> None:
        self.spin_for(0.8)  # the rejection counts are published at most every 0.5 s
        print(json.dumps({"beacons": self.beacons, "commands": self.commands, "modes": self.modes,
                          "rejected": self.rejected, "inputs": self.inputs, **extra}))  # fmt: skip


def run_event(buoy: Buoy, base: int, steps: int, clock: bool) -> None:
    buoy.wait_for_agent()
    buoy.prove_inputs()
    for step in range(base, base + steps):
        if clock:
            buoy.publish_clock(step * NS_PER_S)
        buoy.event_step(step)
    buoy.report()


def run_timer(buoy: Buoy, base: int) -> None:
    """Sim time at 1 s per /clock message: 6 slow ticks, a pause of 3 s (wall), then 20 quick ticks."""
    buoy.wait_for_agent()
    phases = {}
    schedule = [(0.3, range(base, base + 6)), (0.05, range(base + 6, base + 26))]
    for name, (spacing, steps) in zip(("slow", "fast"), schedule, strict=True):
        for step in steps:
            buoy.publish_clock(step * NS_PER_S)
            buoy.send_inputs(step, [])
            buoy.spin_for(spacing)
        phases[name] = len(buoy.commands)
        if name == "slow":
            buoy.spin_for(3.0)
            phases["pause"] = len(buoy.commands)
    buoy.spin_for(1.0)
    buoy.report(phases=phases)


def run_lifecycle(buoy: Buoy) -> None:
    node = buoy.node
    change = node.create_client(ChangeState, f"{NS}/agent/change_state")
    get_state = node.create_client(GetState, f"{NS}/agent/get_state")
    bad_change = node.create_client(ChangeState, "/bob_5/agent/change_state")
    bad_state = node.create_client(GetState, "/bob_5/agent/get_state")
    log: list[dict] = []

    def call(client, request):
        if not buoy.spin_until(client.service_is_ready):
            raise SystemExit(f"no service {client.srv_name}")
        future = client.call_async(request)
        if not buoy.spin_until(future.done):
            raise SystemExit(f"{client.srv_name} did not answer")
        return future.result()

    def transition(label: str, client=change) -> bool:
        ok = call(client, ChangeState.Request(transition=Transition(label=label))).success
        log.append({"transition": label, "ok": ok, "commands": len(buoy.commands), "beacons": len(buoy.beacons)})
        return ok

    def state(client=get_state) -> str:
        return call(client, GetState.Request()).current_state.label

    states = {"start": state()}
    transition("configure")
    states["configured"] = state()
    buoy.wait_for_agent()
    transition("activate")
    for step in range(1, 6):
        buoy.event_step(step)
    transition("deactivate")
    states["deactivated"] = state()
    for step in range(6, 9):  # inputs while inactive: a node that acted on them would command now
        buoy.send_inputs(step, [])
        buoy.send_inbox(step)
    buoy.spin_for(1.0)
    log.append({"inactive_window_end": True, "commands": len(buoy.commands), "beacons": len(buoy.beacons)})
    transition("activate")
    buoy.event_step(9)
    transition("deactivate")
    transition("cleanup")
    states["cleaned_up"] = state()
    transition("shutdown")
    bad = {"configure_ok": transition("configure", bad_change), "state": state(bad_state)}
    buoy.report(log=log, states=states, bad=bad)


def run_qos(buoy: Buoy) -> None:
    """The reliability of the agent's subscriptions to its inputs, and whether this node's publishers
    matched them, once the agent has subscribed to all three (and 2 s more for matching)."""
    names = {topic: f"{NS}/{topic}" for topic in (topics.POSE, topics.DETECTIONS, topics.INBOX)}

    def agent_endpoints() -> dict[str, list]:
        infos = {t: buoy.node.get_subscriptions_info_by_topic(name) for t, name in names.items()}
        return {t: [i for i in found if i.node_name == "agent"] for t, found in infos.items()}

    if not buoy.spin_until(lambda: all(agent_endpoints().values())):
        raise SystemExit("the agent never subscribed to pose, detections and inbox")
    buoy.spin_for(2.0)
    pubs = {topics.POSE: buoy.pose_pub, topics.DETECTIONS: buoy.detections_pub, topics.INBOX: buoy.inbox_pub}
    endpoints = {t: found[0].qos_profile.reliability.name for t, found in agent_endpoints().items()}
    print(json.dumps({"reliability": endpoints, "matched": {t: p.get_subscription_count() for t, p in pubs.items()}}))


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("mode", choices=("event", "timer", "lifecycle", "qos"))
    parser.add_argument("--base", type=int, default=1)
    parser.add_argument("--steps", type=int, default=10)
    parser.add_argument("--no-clock", action="store_true")
    parser.add_argument("--reliability", choices=("reliable", "best_effort"), default="reliable")
    parser.add_argument("--pose-type", choices=("pose_stamped", "odometry"), default="pose_stamped")
    args = parser.parse_args()
    rclpy.init()
    buoy = Buoy(reliability=args.reliability, pose_type=args.pose_type)
    try:
        if args.mode == "event":
            run_event(buoy, args.base, args.steps, clock=not args.no_clock)
        elif args.mode == "timer":
            run_timer(buoy, args.base)
        elif args.mode == "qos":
            run_qos(buoy)
        else:
            run_lifecycle(buoy)
    finally:
        buoy.node.destroy_node()
        rclpy.try_shutdown()


if __name__ == "__main__":
    sys.exit(main())

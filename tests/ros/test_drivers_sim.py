"""The chain rehearsed in a running fleet (`bob-fleet --drivers sim`): every buoy runs its agent, GPS, sensor
and drive bridges and gate (bob_sim.ros.buoy_host), the world's drivers giving it NavSatFix, Imu and
body-frame contacts and taking its body-frame drive command. The fleet equals the plain chain
(bob_sim.engine.chain) bit for bit, and so the reference engine up to the conversion error; its failsafes
hold in running fleets."""

import json
import threading
import time
from pathlib import Path

import numpy as np
import rclpy
from conftest import run_fleet, run_fleet_as, start_fleet, wait_for_json
from geometry_msgs.msg import PoseArray
from rosgraph_msgs.msg import Clock
from std_srvs.srv import SetBool

from bob_buoy.geodesy import Datum
from bob_buoy.geofence import Geofence
from bob_sim.engine.chain import ChainWorld
from bob_sim.engine.reference import ReferenceWorld
from bob_sim.ros.fleet import commands
from bob_sim.ros.fleet.run import FleetRun
from bob_sim.scenario import load_scenario


def test_a_fleet_of_whole_buoys_equals_the_plain_chain_bit_for_bit(tmp_path: Path) -> None:
    agents, steps = 20, 150
    run_dir = tmp_path / "run"
    result = run_fleet(run_dir, "--drivers", "sim", "--agents", str(agents), "--k", "3", "--arena", "10", "--steps",
                       str(steps), "--seed", "3", "--record-trajectory")  # fmt: skip
    assert result["dead_nodes"] == [] and result["steps"] == steps and result["drivers"] == "sim"
    recorded = np.load(run_dir / "trajectory.npz")["positions"]
    scenario = load_scenario("evasive", {"agents": agents, "k": 3, "arena": 10.0, "steps": steps, "seed": 3})
    chain, reference = ChainWorld(scenario, Datum(0.0, 0.0)), ReferenceWorld(scenario)
    worst = 0.0
    for t in range(steps):
        chain.step()
        reference.step()
        assert np.array_equal(recorded[t, :agents], np.array(chain.world.agents)), f"step {t + 1}"
        worst = max(worst, float(np.abs(recorded[t, :agents] - np.array(reference.world.agents)).max()))
    assert worst < 1e-6


class Operator:
    """An operator's console on a fleet's domain: the step the fleet is at (/clock) and SetBool service calls."""

    def __init__(self, domain_id: int) -> None:
        self.context = rclpy.Context()
        rclpy.init(context=self.context, domain_id=domain_id)
        self.node = rclpy.create_node("operator", context=self.context)
        self.step = 0
        self.positions: list[list[tuple[float, float]]] = []  # /swarm/agents, as received
        self.node.create_subscription(Clock, "/clock", self.on_clock, 10)
        self.node.create_subscription(PoseArray, "/swarm/agents", self.on_agents, 100)
        self.executor = rclpy.executors.SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)

    def on_clock(self, msg: Clock) -> None:
        self.step = msg.clock.sec

    def on_agents(self, msg: PoseArray) -> None:
        self.positions.append([(p.position.x, p.position.y) for p in msg.poses])

    def moving(self, among: tuple[int, ...]) -> int:
        """The buoy of `among` that moved most over the last ten snapshots."""
        recent = np.array(self.positions[-10:])
        return max(among, key=lambda i: float(np.abs(recent[:, i] - recent[0, i]).max()))

    def wait_for_step(self, step: int, timeout: float = 120.0) -> int:
        deadline = time.monotonic() + timeout
        while self.step < step and time.monotonic() < deadline:
            self.executor.spin_once(timeout_sec=0.05)
        return self.step

    def call(self, service: str, data: bool) -> int:
        """Call `service` (std_srvs/SetBool); the step the fleet was at when it answered."""
        client = self.node.create_client(SetBool, service)
        assert client.wait_for_service(timeout_sec=20.0), service
        future = client.call_async(SetBool.Request(data=data))
        self.executor.spin_until_future_complete(future, timeout_sec=20.0)
        assert future.result() is not None and future.result().success, service
        return self.step

    def close(self) -> None:
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)


def still(positions: np.ndarray, first: int, last: int) -> bool:
    """Whether a buoy did not move from step `first` to step `last` (rows are steps 1, 2, ...)."""
    return bool(np.abs(positions[first - 1 : last] - positions[first - 1]).max() == 0.0)


def test_faults_in_a_running_fleet_gps_lost_hold_all_and_release_emergency_stop(tmp_path: Path, monkeypatch) -> None:
    """A realtime fleet of 4 whole buoys: buoy 0's GPS stops (its gate holds it, the fleet goes on); an
    operator holds every buoy through its gate's service (the fleet stops) and releases them (it moves
    again); an emergency stop of a moving buoy stops it alone."""
    run_dir, steps = tmp_path / "run", 260
    argv = ["--drivers", "sim", "--agents", "4", "--k", "2", "--arena", "8", "--steps", str(steps), "--seed", "2",
            "--mode", "realtime", "--rate", "10", "--record-trajectory"]  # fmt: skip
    actions: dict[str, int] = {}
    monkeypatch.setenv("FASTDDS_BUILTIN_TRANSPORTS", "SHM")  # as the fleet's processes

    def operate() -> None:
        try:
            operator = Operator(wait_for_json(run_dir / "fleet.json")["domain_id"])
            try:
                actions.update(_operate(operator))
            finally:
                operator.close()
        except Exception as error:
            actions["error"] = repr(error)

    def _operate(operator: Operator) -> dict[str, int]:
        actions: dict[str, int] = {}
        if True:
            operator.wait_for_step(40)
            actions["gps_off"] = operator.call("/bob_0/sim_drivers/gps", False)
            operator.wait_for_step(100)
            actions["hold"] = max([operator.call(f"/bob_{i}/gate/hold", True) for i in range(4)])
            operator.wait_for_step(140)
            actions["release"] = min([operator.call(f"/bob_{i}/gate/hold", False) for i in range(4)])
            operator.wait_for_step(180)
            actions["stopped"] = operator.moving((1, 2, 3))
            actions["estop"] = operator.call(f"/bob_{actions['stopped']}/gate/estop", True)
        return actions

    thread = threading.Thread(target=operate)
    thread.start()
    fleet = start_fleet(run_dir, *argv)
    _, err = fleet.communicate(timeout=600)
    thread.join(timeout=120)
    assert fleet.returncode == 0 and set(actions) == {"gps_off", "hold", "release", "stopped", "estop"}, (
        actions, err[-2000:])  # fmt: skip
    positions = np.load(run_dir / "trajectory.npz")["positions"][:, :4]  # (steps, buoys, 2)
    result = json.loads((run_dir / "run.json").read_text())
    assert result["dead_nodes"] == [] and result["steps"] == steps
    gps_off, hold, release, estop = (actions[k] for k in ("gps_off", "hold", "release", "estop"))
    margin = 10  # steps (1 s here) for a command to reach the world
    stale = gps_off + 30 + margin  # the gate's pose_timeout_s is 3 s of sim time (3 steps): room to spare
    assert not still(positions[:, 0], gps_off - 20, gps_off)  # buoy 0 moved, then its GPS stopped ...
    assert still(positions[:, 0], min(stale, hold), steps)  # ... and it holds to the end
    for i in (1, 2, 3):
        assert not still(positions[:, i], gps_off, hold)  # the fleet goes on without buoy 0
        assert still(positions[:, i], hold + margin, release)  # held by the operator
    assert any(not still(positions[:, i], release + margin, estop) for i in (1, 2, 3))  # released: they move again
    stopped = actions["stopped"]  # a buoy that was moving
    assert not still(positions[:, stopped], estop - 10, estop)
    assert still(positions[:, stopped], estop + margin, steps)  # the emergency stop
    others = [i for i in (1, 2, 3) if i != stopped]
    assert any(not still(positions[:, i], estop + margin, steps) for i in others)  # the others go on


SQUARE = ((-2.0, -2.0), (2.0, -2.0), (2.0, 2.0), (-2.0, 2.0))  # m about the datum (0, 0); the arena is 8 m wide


def fenced(command):
    """bob-fleet's command lines with every buoy host's gates fenced to SQUARE."""
    fence = ",".join(repr(v) for corner in SQUARE for v in Datum(0.0, 0.0).to_geodetic(*corner))

    def with_fence(*args, **kwargs) -> list[str]:
        line = command(*args, **kwargs)
        return [*line[:3], f"--geofence={fence}", *line[3:]] if line[2] == commands.BUOY_HOST else line

    return with_fence


def test_a_buoy_outside_its_geofence_returns_inside_ignoring_its_agent(tmp_path: Path, monkeypatch) -> None:
    """Buoys start anywhere in an 8 m arena with a 4 m geofence: each one outside is brought back inside by its
    gate at the gate's return speed, and none strays far outside again while its agent pushes it out."""
    run_dir, steps = tmp_path / "run", 120
    argv = ["--drivers", "sim", "--agents", "4", "--k", "2", "--arena", "8", "--steps", str(steps), "--seed", "2",
            "--record-trajectory", "--out", str(run_dir), "--json"]  # fmt: skip
    monkeypatch.setattr(commands, "command", fenced(commands.command))
    status, _ = run_fleet_as(FleetRun, argv)
    assert status == 0
    positions = np.load(run_dir / "trajectory.npz")["positions"][:, :4]
    fence = Geofence(SQUARE)
    depth = np.array([[fence.depth(tuple(p)) for p in row] for row in positions])  # (steps, buoys)
    assert (depth[0] < 0).any(), depth[0]  # some buoy starts outside: the test bites
    for i in range(4):
        inside = np.flatnonzero(depth[:, i] >= 0)
        assert inside.size, f"buoy {i} never came inside"
        assert inside[0] <= 60  # at 0.1 m a step from at most 2 * sqrt(2) m outside
        assert depth[inside[0] :, i].min() > -0.25, depth[inside[0] :, i].min()  # stays (about) inside

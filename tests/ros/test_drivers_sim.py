"""The chain rehearsed in a running fleet: every buoy runs its agent, GPS, sensor and drive bridges and gate
(bob_sim.ros.buoy_host), the world's drivers giving it NavSatFix, Imu and body-frame contacts and taking its
body-frame drive command. The fleet equals the plain chain (bob_sim.engine.chain) bit for bit, and so the
reference engine up to the conversion error.

Until bob-fleet has a `--drivers sim` option, a FleetRun here starts buoy hosts where it starts agents."""

import json
import threading
import time
from pathlib import Path

import numpy as np
import rclpy
from conftest import run_fleet_as, wait_for_json
from rosgraph_msgs.msg import Clock
from std_srvs.srv import SetBool

from bob_buoy.geodesy import Datum
from bob_sim.engine.chain import ChainWorld
from bob_sim.engine.reference import ReferenceWorld
from bob_sim.ros.fleet import orchestrator
from bob_sim.scenario import load_scenario

AGENT_PROGRAMS = ("bob_agent.ros.node", "bob_sim.ros.fleet.agent_host")


class WithSimDrivers(orchestrator.FleetRun):
    """bob-fleet with a buoy host (bob_sim.ros.buoy_host.host) for each agent process; `gate_rate` > 0 lets
    each gate send its overrides on its own (realtime)."""

    gate_rate = 0.0
    geofence: tuple[float, ...] = ()  # [lat0, lon0, ...] of every gate

    def on_host(self, name: str, command: list[str]) -> list[str]:
        if len(command) > 2 and command[1] == "-m" and command[2] in AGENT_PROGRAMS:
            ros = command.index("--ros-args")
            ids = [i for group in self.groups for i in group if orchestrator.group_name(group) == name]
            host = ["--ids", ",".join(map(str, ids))] + ["--namespace", self.fleet] * bool(self.fleet)
            args, rest = [], command[ros:]
            while rest:  # the ROS arguments less a single agent's `-r __ns:=...`
                if rest[0] == "-r" and rest[1].startswith("__ns:="):
                    rest = rest[2:]
                else:
                    args, rest = [*args, rest[0]], rest[1:]
            host += ["--gate-rate", str(self.gate_rate)]
            host += [f"--geofence={','.join(map(repr, self.geofence))}"] * bool(self.geofence)
            command = [command[0], "-m", "bob_sim.ros.buoy_host.host", *host, *args]
        return super().on_host(name, command)


def test_a_fleet_of_whole_buoys_equals_the_plain_chain_bit_for_bit(tmp_path: Path) -> None:
    agents, steps = 20, 150
    run_dir = tmp_path / "run"
    argv = ["--agents", str(agents), "--k", "3", "--arena", "10", "--steps", str(steps), "--seed", "3",
            "--record-trajectory", "--out", str(run_dir), "--json"]  # fmt: skip
    status, _ = run_fleet_as(WithSimDrivers, argv)
    assert status == 0, (run_dir / "logs").is_dir() and sorted(p.name for p in (run_dir / "logs").iterdir())
    result = json.loads((run_dir / "run.json").read_text())
    assert result["dead_nodes"] == [] and result["steps"] == steps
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
        self.node.create_subscription(Clock, "/clock", self.on_clock, 10)
        self.executor = rclpy.executors.SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)

    def on_clock(self, msg: Clock) -> None:
        self.step = msg.clock.sec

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
    again); an emergency stop of buoy 1 stops it alone."""
    run_dir, steps = tmp_path / "run", 260
    argv = ["--agents", "4", "--k", "2", "--arena", "8", "--steps", str(steps), "--seed", "2", "--mode", "realtime",
            "--rate", "10", "--record-trajectory", "--out", str(run_dir), "--json"]  # fmt: skip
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
            actions["estop"] = operator.call("/bob_1/gate/estop", True)
        return actions

    fleet = WithSimDrivers
    fleet.gate_rate = 2.0
    thread = threading.Thread(target=operate)
    thread.start()
    status, _ = run_fleet_as(fleet, argv)
    thread.join(timeout=120)
    assert status == 0 and set(actions) == {"gps_off", "hold", "release", "estop"}, actions
    positions = np.load(run_dir / "trajectory.npz")["positions"][:, :4]  # (steps, buoys, 2)
    result = json.loads((run_dir / "run.json").read_text())
    assert result["dead_nodes"] == [] and result["steps"] == steps
    gps_off, hold, release, estop = (actions[k] for k in ("gps_off", "hold", "release", "estop"))
    margin = 10  # steps (1 s here) for a command to reach the world
    stale = gps_off + 30 + margin  # the gate's pose_timeout_s: 3 steps... of sim time, 3 s
    assert not still(positions[:, 0], gps_off - 20, gps_off)  # buoy 0 moved, then its GPS stopped ...
    assert still(positions[:, 0], min(stale, hold), steps)  # ... and it holds to the end
    for i in (1, 2, 3):
        assert not still(positions[:, i], gps_off, hold)  # the fleet goes on without buoy 0
        assert still(positions[:, i], hold + margin, release)  # held by the operator
    assert any(not still(positions[:, i], release + margin, estop) for i in (2, 3))  # released: it moves again
    assert not still(positions[:, 1], release + margin, estop)
    assert still(positions[:, 1], estop + margin, steps)  # the emergency stop of buoy 1
    assert any(not still(positions[:, i], estop + margin, steps) for i in (2, 3))  # the others go on


class Fenced(WithSimDrivers):
    """Every gate fenced to the square of side 4 m about the datum (the arena is 8 m wide)."""

    SQUARE = ((-2.0, -2.0), (2.0, -2.0), (2.0, 2.0), (-2.0, 2.0))
    geofence = tuple(v for corner in SQUARE for v in Datum(0.0, 0.0).to_geodetic(*corner))


def test_a_buoy_outside_its_geofence_returns_inside_ignoring_its_agent(tmp_path: Path) -> None:
    """Buoys start anywhere in an 8 m arena with a 4 m geofence: each one outside is brought back inside by its
    gate at the gate's return speed, and none strays far outside again while its agent pushes it out."""
    from bob_buoy.geofence import Geofence

    run_dir, steps = tmp_path / "run", 120
    argv = ["--agents", "4", "--k", "2", "--arena", "8", "--steps", str(steps), "--seed", "2", "--record-trajectory",
            "--out", str(run_dir), "--json"]  # fmt: skip
    status, _ = run_fleet_as(Fenced, argv)
    assert status == 0
    positions = np.load(run_dir / "trajectory.npz")["positions"][:, :4]
    fence = Geofence(Fenced.SQUARE)
    depth = np.array([[fence.depth(tuple(p)) for p in row] for row in positions])  # (steps, buoys)
    assert (depth[0] < 0).any(), depth[0]  # some buoy starts outside: the test bites
    for i in range(4):
        inside = np.flatnonzero(depth[:, i] >= 0)
        assert inside.size, f"buoy {i} never came inside"
        assert inside[0] <= 60  # at 0.1 m a step from at most 2 * sqrt(2) m outside
        assert depth[inside[0] :, i].min() > -0.25, depth[inside[0] :, i].min()  # stays (about) inside

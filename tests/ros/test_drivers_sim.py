"""The chain rehearsed in a running fleet: every buoy runs its agent, GPS, sensor and drive bridges and gate
(bob_sim.ros.buoy_host), the world's drivers giving it NavSatFix, Imu and body-frame contacts and taking its
body-frame drive command. The fleet equals the plain chain (bob_sim.engine.chain) bit for bit, and so the
reference engine up to the conversion error.

Until bob-fleet has a `--drivers sim` option, a FleetRun here starts buoy hosts where it starts agents."""

import json
from pathlib import Path

import numpy as np
from conftest import run_fleet_as

from bob_buoy.geodesy import Datum
from bob_sim.engine.chain import ChainWorld
from bob_sim.engine.reference import ReferenceWorld
from bob_sim.ros.fleet import orchestrator
from bob_sim.scenario import load_scenario

AGENT_PROGRAMS = ("bob_agent.ros.node", "bob_sim.ros.fleet.agent_host")


class WithSimDrivers(orchestrator.FleetRun):
    """bob-fleet with a buoy host (bob_sim.ros.buoy_host.host) for each agent process."""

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

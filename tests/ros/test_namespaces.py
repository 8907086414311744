"""Fleets under a namespace (`bob-fleet --namespace NS`): two of them share one ROS domain at the same time
without hearing each other, and what a ROS user sees of one with the real CLI is all under /NS."""

import json
import signal
from pathlib import Path

from conftest import batch_result, start_fleet, wait_for_json
from ros2cli import Daemon, cli_env, poll

from bob_interfaces import topics
from bob_interfaces.ros import qos
from bob_sim.ros.fleet.domain import DomainLease
from bob_sim.viewing.replay import read_recording

COMMON = ["--agents", "4", "--k", "2", "--arena", "8", "--steps", "300"]
OVERRIDES = {"agents": 4, "k": 2, "arena": 8.0, "steps": 300}


def free_domain() -> int:
    """A domain id above the automatic range that no bob-fleet run holds now."""
    for domain in range(150, 233):
        try:
            lease = DomainLease(domain)
        except ValueError:
            continue
        lease.release()
        return domain
    raise AssertionError("no free domain id in 150..232")


def test_two_namespaced_fleets_share_a_domain_and_each_equals_the_batch_simulator(tmp_path: Path) -> None:
    """Same domain, same time, different seeds: had either world heard the other's buoys (or a buoy the
    other world), its Xi and Theta would not be its own seed's. fleet_a hosts two agents per process
    and records a bag, which replays as any other."""
    domain = free_domain()
    runs = {
        "fleet_a": (1, ["--agents-per-process", "2", "--record"]),
        "sea/fleet_b": (2, []),
    }
    fleets = {}
    for ns, (seed, extra) in runs.items():
        options = [*COMMON, "--seed", str(seed), "--domain-id", str(domain), "--namespace", ns, *extra]
        fleets[ns] = start_fleet(tmp_path / ns.replace("/", "_"), *options)
    results = {}
    for ns, fleet in fleets.items():
        out, err = fleet.communicate(timeout=300)
        assert fleet.returncode == 0, out[-3000:] + err[-2000:]
        results[ns] = json.loads(out)
    for ns, (seed, _) in runs.items():
        result = results[ns]
        assert result["domain_id"] == domain and result["namespace"] == "/" + ns
        assert result["ok"] and result["steps"] == 300 and result["dead_nodes"] == []
        reference = batch_result({**OVERRIDES, "seed": seed})
        assert result["xi"] == reference.xi_per_replica()[0] and result["theta"] == reference.theta_per_replica()[0]
    assert results["fleet_a"]["xi"] != results["sea/fleet_b"]["xi"]  # different runs: the comparison bites
    ids = [json.loads((tmp_path / name / "fleet.json").read_text()) for name in ("fleet_a", "sea_fleet_b")]
    assert ids[0]["namespace"] == "/fleet_a" and ids[1]["namespace"] == "/sea/fleet_b"
    bag = json.loads((tmp_path / "fleet_a" / "bag" / "bob.json").read_text())
    assert bag["namespace"] == "/fleet_a" and topics.SWARM_AGENTS in bag["topics"]  # contract names in the bag
    recording = read_recording(tmp_path / "fleet_a")
    final = (results["fleet_a"]["xi"], results["fleet_a"]["theta"])
    assert len(recording.frames) == 300 and recording.series[300] == final


def test_every_topic_and_node_of_a_namespaced_fleet_is_under_its_namespace(tmp_path: Path) -> None:
    """`ros2 topic list` and `ros2 node list` through the daemon: the fleet's contract, markers and
    diagnostics included, all under /fleet_a; nothing of it at the root but /rosout and /parameter_events.
    The markers draw every buoy's repulsion ring, so the agents' /fleet_a/diagnostics reach them."""
    run_dir, ns, agents = tmp_path / "run", "/fleet_a", 3
    fleet = start_fleet(run_dir, "--agents", str(agents), "--k", "2", "--arena", "8", "--steps", "100000",
                        "--mode", "realtime", "--rate", "10", "--markers-repulsion", "--agents-per-process", "2",
                        "--namespace", "fleet_a")  # fmt: skip
    try:
        info = wait_for_json(run_dir / "fleet.json")
        user = cli_env(info["domain_id"], tmp_path)
        want = {ns + name for name in qos.contract(agents, 1)} | {ns + topics.SWARM_MARKERS}
        nodes = {f"{ns}/world", f"{ns}/metrics", f"{ns}/markers", f"{ns}/target_0/target"}
        nodes |= {f"{ns}/bob_{i}/agent" for i in range(agents)}
        with Daemon(user):
            listed = poll(["topic", "list"], user, lambda out: want <= set(out.split())).split()
            node_list = poll(["node", "list"], user, lambda out: nodes <= set(out.split())).split()
            clock = poll(["topic", "echo", "--once", f"{ns}/clock"], user, lambda out: "sec:" in out)
            rings = f'sum(x.ns == "repulsion" for x in m.markers) == {agents}'
            markers = ["topic", "echo", "--once", "--filter", rings, f"{ns}{topics.SWARM_MARKERS}"]
            drawn = poll(markers, user, lambda out: out.count("ns: repulsion") == agents)
    finally:
        fleet.send_signal(signal.SIGINT)
        fleet.communicate(timeout=120)
    assert want <= set(listed), sorted(want - set(listed))
    assert set(listed) - want == {"/rosout", "/parameter_events"}, sorted(set(listed) - want)
    assert set(node_list) == nodes, node_list
    assert "clock:" in clock and "sec:" in clock, clock
    assert drawn.count("ns: repulsion") == agents, drawn[-2000:]

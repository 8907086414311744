"""What a ROS user sees of a running fleet with the real Jazzy CLI, through the daemon as users run it:
`ros2 node list`, `topic echo` (also of /swarm/markers, /diagnostics and /rosout), `topic hz`, `param get`
on an agent and `lifecycle set` on a lifecycle agent."""

import json
import os
import re
import signal
import subprocess
import sys
import time

import pytest
from conftest import domain_env, start_fleet, wait_for_json
from ros2cli import Daemon, cli_env, command, poll, ros2

from bob_agent.params import AgentParams
from bob_interfaces.params import params_of

AGENTS, RATE = 5, 10
SPARE = "/spare/bob_7"  # a lifecycle agent beside the fleet (the last namespace part is the buoy's id)


@pytest.fixture(scope="module")
def fleet(tmp_path_factory):
    """A realtime fleet (5 buoys, 10 steps/s), a markers node and an unconfigured lifecycle agent on its
    domain, and the CLI's daemon; everything stopped by process group / PID afterwards."""
    tmp = tmp_path_factory.mktemp("cli")
    run_dir = tmp / "run"
    fleet = start_fleet(run_dir, "--agents", str(AGENTS), "--k", "2", "--arena", "8", "--steps", "100000",
                        "--mode", "realtime", "--rate", str(RATE))  # fmt: skip
    extra = []
    try:
        info = wait_for_json(run_dir / "fleet.json")
        env = domain_env(info["domain_id"])
        scenario = ["-p", f"scenario_file:={run_dir / 'scenario.yaml'}"]
        for module, ros_args in (
            ("bob_sim.ros.viewers.markers", [*scenario, "-p", "repulsion:=1"]),
            ("bob_agent.ros.lifecycle", ["-r", f"__ns:={SPARE}", "-p", "buoy_id:=7", "-p", "k:=3"]),
        ):
            quiet = {"stdout": subprocess.DEVNULL, "stderr": subprocess.DEVNULL, "start_new_session": True}
            extra.append(subprocess.Popen([sys.executable, "-m", module, "--ros-args", *ros_args], env=env, **quiet))
        user = cli_env(info["domain_id"], tmp)
        with Daemon(user) as daemon:  # stopped by its PID on the way out
            yield {"env": user, "daemon": daemon, "run_dir": run_dir}
    finally:
        for process in extra:
            process.send_signal(signal.SIGTERM)
            process.wait(timeout=20)
        fleet.send_signal(signal.SIGINT)
        fleet.communicate(timeout=120)


def test_node_list_shows_every_node(fleet) -> None:
    want = {"/world", "/metrics", "/target_0/target", f"{SPARE}/agent", "/markers"}
    want |= {f"/bob_{i}/agent" for i in range(AGENTS)}
    out = poll(["node", "list"], fleet["env"], lambda out: want <= set(out.split()))
    assert want <= set(out.split()), out


def test_topic_echo_decodes_the_fleet(fleet) -> None:
    beacon = ros2(["topic", "echo", "--once", "/bob_2/beacon"], fleet["env"])
    values = [float(v) for v in re.findall(r"^- (-?[\d.e+-]+)$", beacon, re.M)]
    assert len(values) == 9 and values[0] == 2.0 and values[1] >= 1, beacon  # sender 2, a real step
    xi = ros2(["topic", "echo", "--once", "/metrics/xi"], fleet["env"])
    assert 0.0 <= float(re.search(r"data: ([\d.e+-]+)", xi).group(1)) <= 1.0, xi


def test_topic_echo_of_the_markers(fleet) -> None:
    out = ros2(["topic", "echo", "--once", "/swarm/markers"], fleet["env"])
    namespaces = re.findall(r"^\s+ns: (\w+)$", out, re.M)
    counts = {ns: namespaces.count(ns) for ns in set(namespaces)}
    assert counts.pop("repulsion", 0) <= AGENTS  # the rings of the agents heard on /diagnostics so far
    assert counts == {"arena": 1, "buoys": AGENTS, "sensing": AGENTS, "labels": AGENTS,
                      "targets": 1, "trails": 1, "target_labels": 1}, counts  # fmt: skip
    assert "frame_id: map" in out and "text: bob_4" in out


def test_the_markers_draw_every_buoys_repulsion_radius_once_its_agent_reported_it(fleet) -> None:
    condition = f'sum(x.ns == "repulsion" for x in m.markers) == {AGENTS}'
    out = echo_first("/swarm/markers", condition, fleet["env"])
    assert out.count("ns: repulsion") == AGENTS, out
    agent = echo_first("/diagnostics", 'm.status[0].name == "/bob_1/agent"', fleet["env"])
    radius = float(re.search(r"- key: repulsion_radius_m\n    value: '?([\d.e+-]+)'?", agent).group(1))
    params = AgentParams()  # the radius grows by dr_search up to r_max, shrinks by dr_track down to r_min
    assert params.r_min - params.dr_track <= radius <= params.r_max + params.dr_search, agent


def test_topic_hz_measures_the_clock(fleet) -> None:
    hz = subprocess.Popen(
        command(["topic", "hz", "--window", "20", "/clock"]), env=fleet["env"],
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, start_new_session=True,
    )  # fmt: skip
    rates = []
    try:
        deadline = time.monotonic() + 30
        while len(rates) < 4 and time.monotonic() < deadline:
            line = hz.stdout.readline()
            if match := re.match(r"average rate: ([\d.]+)", line):
                rates.append(float(match.group(1)))
    finally:
        hz.send_signal(signal.SIGINT)
        hz.wait(timeout=10)
    # the first window can include a backlog delivered at once on subscribing: judge the three after it
    assert len(rates) == 4 and all(0.8 * RATE < r < 1.2 * RATE for r in rates[1:]), rates


def test_param_get_on_an_agent(fleet) -> None:
    assert ros2(["param", "get", "/bob_1/agent", "k"], fleet["env"]).strip() == "Integer value is: 2"
    described = ros2(["param", "describe", "/bob_1/agent", "t_mem"], fleet["env"])
    assert params_of(AgentParams)["t_mem"].help in described  # the parameter's declared facts
    assert "Read only: true" in described and "Min value: 0" in described


def test_param_set_on_a_running_agent_is_refused_with_a_reason(fleet) -> None:
    """Nothing an agent reads at start-up changes later, so a set must not "succeed" and change nothing."""
    done = subprocess.run(command(["param", "set", "/bob_1/agent", "k", "5"]), env=fleet["env"], capture_output=True,
                          text=True, timeout=60)  # fmt: skip
    assert "Setting parameter failed: Trying to set a read-only parameter: k" in done.stderr, done.stdout + done.stderr
    assert ros2(["param", "get", "/bob_1/agent", "k"], fleet["env"]).strip() == "Integer value is: 2"


def test_lifecycle_set_on_a_lifecycle_agent(fleet) -> None:
    node, env = f"{SPARE}/agent", fleet["env"]
    assert poll(["lifecycle", "get", node], env, lambda out: "unconfigured" in out).strip() == "unconfigured [1]"
    steps = (("configure", "inactive [2]"), ("activate", "active [3]"), ("deactivate", "inactive [2]"))
    for transition, state in steps:
        assert "Transitioning successful" in ros2(["lifecycle", "set", node, transition], env)
        assert ros2(["lifecycle", "get", node], env).strip() == state
    assert node in ros2(["lifecycle", "nodes"], env).split()


def echo_first(topic: str, condition: str, env: dict[str, str]) -> str:
    """`ros2 topic echo --once` of the first message on `topic` for which the Python `condition` on m holds
    (its strings in double quotes: the command line quotes each argument in single ones)."""
    return ros2(["topic", "echo", "--once", "--timeout", "30", "--filter", condition, topic], env, timeout=90)


def test_topic_echo_of_the_diagnostics(fleet) -> None:
    """The world reports every fleet node (all alive here) and itself, with realtime lateness; each agent
    its rejected inputs, newest beacon age, last step and mode."""
    env = fleet["env"]
    world = echo_first("/diagnostics", 'm.status[0].name == "/world"', env)
    names = re.findall(r"^  name: (.+)$", world, re.M)
    assert names == ["/world", *(f"'/world: bob_{i}'" for i in range(AGENTS)), "'/world: target_0'"], world
    assert world.count("message: alive") == AGENTS + 1 and "key: lateness_max_s" in world
    agent = echo_first("/diagnostics", 'm.status[0].name == "/bob_1/agent"', env)
    assert "hardware_id: bob_1" in agent
    values = dict(re.findall(r"- key: (\S+)\n    value: '?([^'\n]*)'?", agent))
    assert values["mode"] in ("search", "track") and int(values["last_step"]) >= 1, agent
    assert 0 <= int(values["newest_beacon_age_steps"]) <= 1, agent
    by_reason = [int(v) for k, v in values.items() if k.startswith("rejected.")]  # realtime: some beacon_stale
    assert int(values["rejected_total"]) == sum(by_reason), agent


def test_a_dead_node_is_logged_on_rosout(fleet) -> None:
    """Last in this module: it kills buoy 4's process. The world's warning reaches /rosout (latched for
    10 s by rclpy's rosout QoS, so an echo started after it still gets it)."""
    info = json.loads((fleet["run_dir"] / "fleet.json").read_text())
    os.kill(info["processes"]["bob_4"]["pid"], signal.SIGKILL)
    logged = echo_first("/rosout", 'm.name == "world" and "bob_4 declared dead" in m.msg', fleet["env"])
    assert "level: 30" in logged and re.search(r"msg: '?bob_4 declared dead at step \d+", logged)

"""The /diagnostics statuses without DDS: the agent's (rejections by reason, newest beacon age, last step,
mode; WARN only while inputs are being rejected) and the world's (per node OK / STALE / ERROR, lateness)."""

from bob_agent.core import AgentCore, Rules
from bob_agent.params import AgentParams
from bob_agent.ros.diagnostics import AgentDiagnostics
from bob_interfaces import topics
from bob_interfaces.beacon import BeaconRow, beacon_values
from bob_interfaces.ros import diagnostics
from bob_interfaces.steps import StepClock
from bob_sim.ros.world_node.barrier import Barrier, Group, Phase
from bob_sim.ros.world_node.diagnostics import WorldDiagnostics
from bob_sim.ros.world_node.record import WorldRecord
from bob_sim.ros.world_node.settings import WorldSettings

CLOCK = StepClock(1.0)


def values(status) -> dict[str, str]:
    return {kv.key: kv.value for kv in status.values}


def test_the_agent_reports_its_state_and_warns_while_it_rejects_inputs() -> None:
    core = AgentCore(AgentParams(k=2), Rules(buoy_id=0, fleet_size=3, arena=10.0), seed=1)
    health = AgentDiagnostics("/bob_0/agent", "bob_0", core)
    [before] = health.report(active=True, clock_ns=0)
    assert before.level == diagnostics.OK and before.message == "waiting for the first step"
    assert values(before)["last_step"] == "none" and values(before)["newest_beacon_age_steps"] == "none"
    assert values(before)["repulsion_radius_m"] == "none"
    for t in (1, 2, 3):
        core.on_pose(CLOCK.ns(t), topics.FRAME, 0.0, 0.0)
        core.on_detections(CLOCK.ns(t), topics.FRAME, [])
    rows = [BeaconRow(1, 1, 1.0, 1.0, None, False), BeaconRow(7, 3, 0.0, 0.0, None, False)]  # 7: not in the fleet
    core.on_inbox([v for r in rows for v in beacon_values(r)])
    [warned] = health.report(active=True, clock_ns=0)
    assert warned.level == diagnostics.WARN and "beacon_unknown_sender 1" in warned.message
    got = values(warned)
    assert got["last_step"] == "3" and got["newest_beacon_age_steps"] == "2" and got["mode"] == "search"
    assert got["rejected.beacon_unknown_sender"] == "1" and got["rejected_total"] == "1"
    assert float(got["repulsion_radius_m"]) == core.state.radius > AgentParams().r_min  # grown while searching
    [calm] = health.report(active=False, clock_ns=0)  # nothing new rejected since
    assert calm.level == diagnostics.OK and calm.message == "inactive: holding station"
    assert values(calm)["rejected_total"] == "1" and values(calm)["active"] == "false"


def test_the_world_reports_each_node_ok_stale_or_dead_and_its_lateness() -> None:
    settings = WorldSettings(mode="realtime", rate=10.0, timeout=2.0)
    barrier = Barrier(["bob_0", "bob_1", "bob_2"], ["target_0"], settings.timeout, now=0.0)
    record = WorldRecord(None, False, 1.0, 0.0)
    for group, index in ((Group.AGENTS, 0), (Group.AGENTS, 1), (Group.AGENTS, 2), (Group.TARGETS, 0)):
        barrier.hello(group, index, now=0.0)
    barrier.phase = Phase.RUNNING
    barrier.heard(Group.AGENTS, 0, 9.5)
    barrier.heard(Group.AGENTS, 2, 8.5)
    barrier.heard(Group.TARGETS, 0, 9.9)
    assert barrier.silent(now=9.9) == [(Group.AGENTS, 1)]  # silent since 0 s, past the 2 s timeout
    record.died("bob_1", 42)
    record.lateness += [0.01, 0.25]
    health = WorldDiagnostics(settings, barrier, record)
    world, *nodes = health.report(step=50, now=10.0)
    assert [s.name for s in nodes] == ["/world: bob_0", "/world: bob_1", "/world: bob_2", "/world: target_0"]
    assert [s.level for s in nodes] == [diagnostics.OK, diagnostics.ERROR, diagnostics.STALE, diagnostics.OK]
    assert nodes[1].message == "dead since step 42" and nodes[2].message == "silent for 1.5 s"  # > timeout / 2
    assert world.level == diagnostics.WARN and values(world)["lateness_max_s"] == "0.25"
    assert values(world)["dead_nodes"] == "1" and values(world)["step"] == "50"
    record.lateness.append(0.02)
    world_again = health.report(step=60, now=10.5)[0]  # only the ticks since the last report count
    assert world_again.level == diagnostics.OK and values(world_again)["lateness_max_s"] == "0.02"
    assert values(world_again)["lateness_max_run_s"] == "0.25"


def test_the_agent_reports_its_repulsion_radius_in_metres() -> None:
    core = AgentCore(AgentParams(k=2), Rules(buoy_id=0, fleet_size=3, arena=10.0, metres_per_unit=250.0), seed=1)
    health = AgentDiagnostics("/bob_0/agent", "bob_0", core)
    core.on_pose(CLOCK.ns(1), topics.FRAME, 0.0, 0.0)
    core.on_detections(CLOCK.ns(1), topics.FRAME, [])
    [status] = health.report(active=True, clock_ns=0)
    assert float(values(status)["repulsion_radius_m"]) == 250.0 * core.state.radius

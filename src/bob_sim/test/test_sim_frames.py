"""Frames from the /swarm snapshots (bob_sim.viewing.frames), and their RViz markers (bob_sim.ros.viewers.markers)."""

import math

import pytest
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue

from bob_interfaces.ros import messages
from bob_interfaces.steps import StepClock
from bob_sim.ros.viewers.markers import DEAD_COLOUR, MODE_COLOURS, MarkerBuilder, repulsion_radii
from bob_sim.viewing.frames import FrameAssembler

STEP_1, STEP_2 = (messages.step_stamp(StepClock(1.0), step) for step in (1, 2))


def feed(assembler: FrameAssembler, step: int, agents, targets, modes):
    assert assembler.add("agents", step, agents) is None
    assert assembler.add("targets", step, targets) is None
    return assembler.add("modes", step, modes)


def test_a_frame_completes_with_its_three_parts_and_headings_follow_the_moves() -> None:
    frames = FrameAssembler(trail=3)
    first = feed(frames, 1, [(0.0, 0.0), (1.0, 1.0)], [(5.0, 5.0)], [0, 1])
    assert first.step == 1 and first.agent_headings == [0.0, 0.0] and first.trails == [[(5.0, 5.0)]]
    second = feed(frames, 2, [(1.0, 0.0), (1.0, 1.0)], [(5.0, 6.0)], [1, 255])
    assert second.agent_headings == [0.0, 0.0]  # east; the second stood still and keeps its heading
    third = feed(frames, 3, [(1.0, 1.0), (0.0, 0.0)], [(4.0, 6.0)], [1, 255])
    assert third.agent_headings == pytest.approx([math.pi / 2, -3 * math.pi / 4])
    assert third.target_headings == pytest.approx([math.pi])
    fourth = feed(frames, 4, [(1.0, 1.0), (0.0, 0.0)], [(4.0, 7.0)], [0, 255])
    assert fourth.agent_headings[0] == pytest.approx(math.pi / 2)  # still, so held
    assert fourth.trails == [[(5.0, 6.0), (4.0, 6.0), (4.0, 7.0)]]  # the last 3 positions


def test_parts_may_arrive_in_any_order_and_late_or_lost_ones_never_stall() -> None:
    frames = FrameAssembler()
    assert frames.add("modes", 2, [0]) is None
    assert frames.add("agents", 3, [(1.0, 0.0)]) is None
    assert frames.add("targets", 3, [(0.0, 0.0)]) is None
    assert frames.add("modes", 3, [1]).step == 3  # step 2 never completed: skipped
    assert frames.add("agents", 2, [(0.0, 0.0)]) is None  # too late
    assert frames.parts == {}
    with pytest.raises(ValueError, match="unknown part"):
        frames.add("beacons", 4, [])


def test_markers_show_every_buoy_by_mode_its_disc_label_the_targets_and_the_border() -> None:
    frames = FrameAssembler()
    feed(frames, 1, [(0.0, 0.0), (1.0, 0.0), (2.0, 0.0)], [(3.0, 3.0)], [0, 1, 255])
    frame = feed(frames, 2, [(0.0, 1.0), (1.0, 0.0), (2.0, 0.0)], [(3.0, 4.0)], [0, 1, 255])
    markers = MarkerBuilder(arena=10.0, rho=1.5).build(frame, STEP_2).markers
    by_ns: dict[str, list] = {}
    for marker in markers:
        by_ns.setdefault(marker.ns, []).append(marker)
        assert marker.header.frame_id == "map" and marker.header.stamp.sec == 2
    assert {ns: len(m) for ns, m in by_ns.items()} == {
        "arena": 1, "buoys": 3, "sensing": 3, "labels": 3, "targets": 1, "trails": 1, "target_labels": 1,
    }  # fmt: skip
    colours = [(m.color.r, m.color.g, m.color.b) for m in by_ns["buoys"]]
    assert colours == [MODE_COLOURS[0], MODE_COLOURS[1], DEAD_COLOUR]
    assert [m.scale.x for m in by_ns["sensing"]] == [3.0] * 3  # the disc's diameter is 2 rho
    assert [m.text for m in by_ns["labels"]] == ["bob_0", "bob_1", "bob_2"]
    north = by_ns["buoys"][0].pose.orientation  # moved +y: heading pi/2
    assert (north.z, north.w) == pytest.approx((math.sin(math.pi / 4), math.cos(math.pi / 4)))
    assert [(p.x, p.y) for p in by_ns["trails"][0].points] == [(3.0, 3.0), (3.0, 4.0)]
    assert [(p.x, p.y) for p in by_ns["arena"][0].points] == [(-5, -5), (5, -5), (5, 5), (-5, 5), (-5, -5)]


def test_repulsion_rings_are_drawn_for_the_buoys_whose_radius_is_known() -> None:
    frames = FrameAssembler()
    frame = feed(frames, 1, [(0.0, 0.0), (1.0, 0.0), (2.0, 3.0)], [(3.0, 3.0)], [0, 1, 0])
    markers = MarkerBuilder(arena=10.0, rho=1.5).build(frame, STEP_1, {0: 2.5, 2: 4.0}).markers
    rings = [m for m in markers if m.ns == "repulsion"]
    assert [m.id for m in rings] == [0, 2]
    assert (rings[1].pose.position.x, rings[1].pose.position.y) == (2.0, 3.0)
    assert all(math.hypot(p.x, p.y) == pytest.approx(4.0) for p in rings[1].points)
    assert (rings[1].points[0].x, rings[1].points[0].y) == pytest.approx((rings[1].points[-1].x, rings[1].points[-1].y))
    assert not [
        m for m in MarkerBuilder(10.0, 1.5).build(frame, STEP_1).markers if m.ns == "repulsion"
    ]


def test_repulsion_radii_come_from_the_agents_statuses_and_bad_values_are_skipped() -> None:
    def agent(hardware_id: str, value: str) -> DiagnosticStatus:
        values = [KeyValue(key="mode", value="search"), KeyValue(key="repulsion_radius_m", value=value)]
        return DiagnosticStatus(name=f"/{hardware_id}/agent", hardware_id=hardware_id, values=values)

    world = DiagnosticStatus(name="/world", hardware_id="world", values=[KeyValue(key="lateness_max_s", value="0.1")])
    statuses = [world, agent("bob_3", "2.5"), agent("bob_4", "none"), agent("bob_5", "nan"), agent("bob_6", "-1"),
                agent("bob_x", "1.0"), agent("bob_7", "12.0")]  # fmt: skip
    assert repulsion_radii(DiagnosticArray(status=statuses)) == {3: 2.5, 7: 12.0}

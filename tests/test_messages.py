"""Message conversions of the topic contract: round trips, exact step stamps, and rejection reasons."""

import math

import pytest
from std_msgs.msg import Float64MultiArray

from bob_interfaces import topics
from bob_interfaces.beacon import BeaconRow, MessageError, beacon_values
from bob_interfaces.ros import messages, qos
from bob_interfaces.steps import NS_PER_S, StepClock


def test_step_stamps_are_exact_and_reject_off_step_times() -> None:
    clock = StepClock(0.1)
    for step in (0, 1, 7, 123_456_789):
        assert clock.step_of(messages.ns_of(messages.step_stamp(clock, step))) == step
    stamp = messages.step_stamp(clock, 3)
    stamp.nanosec += 1
    with pytest.raises(MessageError, match="stamp_not_on_a_step"):
        clock.step_of(messages.ns_of(stamp))


def test_pose_and_twist_round_trip_bit_for_bit() -> None:
    clock = StepClock(1.0)
    x, y = 0.1 + 0.2, -1 / 3
    assert messages.read_pose(messages.pose_stamped(x, y, messages.step_stamp(clock, 5)), clock) == (5, x, y)
    assert messages.read_twist(messages.twist_stamped(x, y, messages.step_stamp(clock, 6)), clock) == (6, x, y)
    step, points = messages.read_pose_array(messages.pose_array([(x, y), (y, x)], messages.step_stamp(clock, 2)), clock)
    assert step == 2 and points == [(x, y), (y, x)]


def yaw_of(q) -> float:
    """The docs/topics.md formula a drive author uses."""
    return math.atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y**2 + q.z**2))


def test_poses_carry_their_heading_as_a_yaw_quaternion() -> None:
    stamp = messages.step_stamp(StepClock(1.0), 1)
    for yaw in (0.0, 0.7, -2.5, math.pi / 2):
        q = messages.pose_stamped(1.0, 2.0, stamp, yaw).pose.orientation
        assert (q.x, q.y) == (0.0, 0.0) and q.z**2 + q.w**2 == pytest.approx(1.0)
        assert yaw_of(q) == pytest.approx(yaw)
    poses = messages.pose_array([(0.0, 0.0), (1.0, 1.0)], stamp, [0.3, -1.2]).poses
    assert [yaw_of(p.orientation) for p in poses] == pytest.approx([0.3, -1.2])
    assert [p.orientation.w for p in messages.pose_array([(0.0, 0.0)], stamp).poses] == [1.0]
    with pytest.raises(ValueError):
        messages.pose_array([(0.0, 0.0)], stamp, [0.1, 0.2])


def test_beacon_rows_round_trip() -> None:
    rows = [
        BeaconRow(3, 10, 1.5, -2.25, (0.5, 0.75, 9), True),
        BeaconRow(4, 10, -0.1, 0.2, None, False),
    ]
    msg = messages.beacon_rows_message([beacon_values(r) for r in rows])
    assert msg.layout.dim[0].size == 2 and msg.layout.dim[1].label == ",".join(topics.BEACON_FIELDS)
    assert messages.read_beacon_rows(msg) == rows


@pytest.mark.parametrize(
    ("data", "reason"),
    [
        ([1.0, 2.0, 3.0], "bad_shape"),
        ([0, 1, math.nan, 0, 0, 0, 0, 0, 0], "non_finite"),
        ([0, 1, 0, math.inf, 0, 0, 0, 0, 0], "non_finite"),
        ([-1, 1, 0, 0, 0, 0, 0, 0, 0], "bad_id_or_step"),
        ([0.5, 1, 0, 0, 0, 0, 0, 0, 0], "bad_id_or_step"),
        ([0, 1, 0, 0, 1, 0, 0, -3, 0], "bad_sighting_step"),
    ],
)
def test_malformed_beacons_are_rejected_with_a_reason(data, reason) -> None:
    with pytest.raises(MessageError) as caught:
        messages.read_beacon_rows(Float64MultiArray(data=[float(v) for v in data]))
    assert caught.value.reason == reason


def test_non_finite_poses_and_commands_are_rejected() -> None:
    clock = StepClock(1.0)
    with pytest.raises(MessageError, match="non_finite"):
        messages.read_pose(messages.pose_stamped(math.nan, 0.0, messages.step_stamp(clock, 1)), clock)
    with pytest.raises(MessageError, match="non_finite"):
        messages.read_twist(messages.twist_stamped(0.0, -math.inf, messages.step_stamp(clock, 1)), clock)


def test_modes_message_carries_its_step() -> None:
    assert messages.read_modes(messages.modes_message(12, [0, 1, 255])) == (12, [0, 1, 255])


def test_the_contract_names_every_per_buoy_topic() -> None:
    contract = qos.contract(2, 1)
    assert "/bob_1/beacon" in contract and "/target_0/cmd_vel" in contract and "/clock" in contract
    assert len(contract) == 7 + 7 * 2 + 5 * 1  # fleet-wide (with /diagnostics), per buoy, per target


def test_the_agent_node_reads_an_odometry_pose_as_a_pose_stamped_one() -> None:
    from nav_msgs.msg import Odometry

    from bob_agent.ros.node import pose_values

    stamp = messages.step_stamp(StepClock(1.0), 3)
    odometry = Odometry(child_frame_id="base_link")
    odometry.header.stamp, odometry.header.frame_id = stamp, "odom"
    odometry.pose.pose.position.x, odometry.pose.pose.position.y = 0.3, -0.2
    pose = messages.pose_stamped(0.3, -0.2, stamp)
    assert pose_values(odometry) == (3 * NS_PER_S, "odom", 0.3, -0.2)
    assert pose_values(pose) == (3 * NS_PER_S, topics.FRAME, 0.3, -0.2)

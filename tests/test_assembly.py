"""Assembling each step's inputs from their parts, and counting what is rejected."""

from bob_interfaces.assembly import Rejections, StepAssembly


def test_a_step_is_released_once_all_its_parts_arrived_and_older_ones_are_dropped() -> None:
    counts = Rejections()
    inputs = StepAssembly(("pose", "detections"), counts)
    assert inputs.add(3, "pose", "p3") == []
    assert inputs.add(2, "pose", "p2") == []
    assert inputs.add(3, "detections", "d3") == [(3, {"pose": "p3", "detections": "d3"})]
    assert inputs.pending == {} and inputs.released == 3  # step 2 was never completed: dropped
    assert inputs.add(2, "detections", "d2") == [] and inputs.add(3, "pose", "again") == []
    assert counts == {"detections_stale": 1, "pose_stale": 1}


def test_in_order_assembly_releases_consecutive_steps_only() -> None:
    inputs = StepAssembly(("a", "b"), Rejections(), in_order=True)
    assert inputs.add(2, "a", 1) == [] and inputs.add(2, "b", 2) == []  # step 1 is not complete yet
    assert inputs.add(1, "b", 3) == [] and inputs.add(3, "a", 4) == []
    assert inputs.add(1, "a", 5) == [(1, {"b": 3, "a": 5}), (2, {"a": 1, "b": 2})]
    assert inputs.released == 2 and list(inputs.pending) == [3]


def test_a_flood_of_future_steps_is_bounded_and_counted_as_a_backlog() -> None:
    counts = Rejections()
    inputs = StepAssembly(("pose", "detections"), counts, max_pending=4)
    for step in range(10, 20):
        inputs.add(step, "detections", [])
    assert len(inputs.pending) == 4 and counts == {"detections_backlog": 6}
    assert inputs.add(12, "pose", "p") == [(12, {"detections": [], "pose": "p"})]  # a pending step still completes
    assert list(inputs.pending) == [13]


def test_rejections_count_per_reason_and_compare_as_a_plain_mapping() -> None:
    counts = Rejections()
    for reason in ("non_finite", "stale", "non_finite"):
        counts.reject(reason)
    assert counts == {"non_finite": 2, "stale": 1}

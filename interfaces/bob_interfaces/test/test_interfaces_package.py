"""bob_interfaces as installed (`colcon test`): the random streams and the step clock."""

import pytest

from bob_interfaces.beacon import MessageError
from bob_interfaces.randomness import StreamKind, run_key, stream_id, uniform
from bob_interfaces.ros import messages
from bob_interfaces.steps import StepClock


def test_draws_are_a_pure_function_of_their_counters() -> None:
    key = run_key(7)
    draws = [uniform(key, stream_id(StreamKind.AGENT, 3), step, 0) for step in range(200)]
    assert draws == [uniform(run_key(7), stream_id(StreamKind.AGENT, 3), step, 0) for step in range(200)]
    assert all(0.0 <= u < 1.0 for u in draws) and len(set(draws)) == 200
    assert draws != [uniform(run_key(8), stream_id(StreamKind.AGENT, 3), step, 0) for step in range(200)]
    assert 0.4 < sum(draws) / len(draws) < 0.6


def test_the_step_clock_maps_steps_to_stamps_and_back() -> None:
    clock = StepClock(0.1)
    for step in (0, 1, 7, 123456):
        assert clock.step_of(messages.ns_of(messages.step_stamp(clock, step))) == step
    stamp = messages.step_stamp(clock, 3)
    stamp.nanosec += 1
    with pytest.raises(MessageError, match="stamp_not_on_a_step"):
        clock.step_of(messages.ns_of(stamp))
    assert clock.step_within(messages.ns_of(stamp)) == 3

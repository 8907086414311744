"""bob_agent as installed (`colcon test`): perceiving a target switches to tracking, memory expires."""

from bob_agent.params import AgentParams
from bob_agent.strategy import initial_state, perceive


def test_the_nearest_detection_is_adopted_and_forgotten_after_t_mem() -> None:
    params = AgentParams(t_mem=5)
    state = perceive(initial_state(0.0, 0.0, params), [(3.0, 0.0), (1.0, 1.0)], 10, params)
    assert state.tracking and (state.sighting.x, state.sighting.y, state.sighting.time) == (1.0, 1.0, 10)
    assert perceive(state, [], 15, params).tracking  # still within t_mem
    forgotten = perceive(state, [], 16, params)
    assert not forgotten.tracking and forgotten.sighting is None and forgotten.attraction is None

"""Parameter validation: bad values raise a ParameterError that names the parameter and what is allowed."""

import math

import pytest

from bob_agent.params import AgentParams
from bob_interfaces.validation import ParameterError, check_choice, check_float, check_int
from bob_target.params import TargetParams


def rejected(cls: type, **values) -> ParameterError:
    with pytest.raises(ParameterError) as caught:
        cls(**values)
    return caught.value


@pytest.mark.parametrize(
    ("values", "name", "allowed"),
    [
        ({"k": 0}, "k", "an integer >= 1"),
        ({"k": -3}, "k", "an integer >= 1"),
        ({"k": 2.5}, "k", "an integer >= 1"),
        ({"k": True}, "k", "an integer >= 1"),
        ({"k": "14"}, "k", "an integer >= 1"),
        ({"t_mem": -1}, "t_mem", "an integer >= 0"),
        ({"v_max": -0.1}, "v_max", "a finite number > 0"),
        ({"v_max": 0.0}, "v_max", "a finite number > 0"),
        ({"v_max": math.nan}, "v_max", "a finite number > 0"),
        ({"v_max": math.inf}, "v_max", "a finite number > 0"),
        ({"c": -0.5}, "c", "a finite number >= 0"),
        ({"omega": math.nan}, "omega", "a finite number"),
        ({"r_min": 0.0}, "r_min", "a finite number > 0"),
        ({"r_min": 5.0, "r_max": 4.0}, "r_max", "a finite number >= 5"),
        ({"dr_search": -0.1}, "dr_search", "a finite number >= 0"),
        ({"dr_track": math.nan}, "dr_track", "a finite number >= 0"),
        ({"eps": 0.0}, "eps", "a finite number in (0"),
        ({"exponent": 0.0}, "exponent", "a finite number in (0"),
        ({"speed_rule": "clip"}, "speed_rule", "one of cap, normalise"),
        ({"speed_rule": None}, "speed_rule", "one of cap, normalise"),
    ],
)
def test_agent_params_reject_bad_values(values: dict, name: str, allowed: str) -> None:
    error = rejected(AgentParams, **values)
    assert error.name == name
    assert allowed in error.allowed
    message = str(error)
    assert message.startswith(f"{name}=")
    assert allowed in message


@pytest.mark.parametrize(
    ("values", "name", "allowed"),
    [
        ({"policy": "random"}, "policy", "one of evasive, waypoint, flee"),
        ({"policy": "Evasive"}, "policy", "one of evasive, waypoint, flee"),
        ({"speed": -0.3}, "speed", "a finite number > 0"),
        ({"speed": math.nan}, "speed", "a finite number > 0"),
        ({"speed": 0.0}, "speed", "a finite number > 0"),
        ({"t_limit": 0}, "t_limit", "an integer >= 1"),
        ({"t_evade": 1.5}, "t_evade", "an integer >= 1"),
        ({"d_tt": -1.0}, "d_tt", "a finite number >= 0"),
        ({"repulsion_radius": 0.0}, "repulsion_radius", "a finite number > 0"),
        ({"counter": "consecutive"}, "counter", "one of leaky, strict"),
        ({"free_motion": "random"}, "free_motion", "one of straight, waypoint"),
        ({"waypoint_reach": math.nan}, "waypoint_reach", "a finite number >= 0"),
        ({"waypoint_timeout": 0}, "waypoint_timeout", "an integer >= 1"),
    ],
)
def test_target_params_reject_bad_values(values: dict, name: str, allowed: str) -> None:
    error = rejected(TargetParams, **values)
    assert error.name == name
    assert allowed in str(error)
    assert str(error).startswith(f"{name}=")


def test_message_shows_the_rejected_value() -> None:
    assert str(rejected(AgentParams, k=0)) == "k=0: an integer >= 1"
    assert str(rejected(TargetParams, counter="x")) == "counter='x': one of leaky, strict"
    assert "nan" in str(rejected(AgentParams, v_max=math.nan))


def test_parameter_error_is_a_value_error() -> None:
    with pytest.raises(ValueError, match="t_mem"):
        AgentParams(t_mem=-1)


def test_boundary_values_are_accepted() -> None:
    params = AgentParams(k=1, t_mem=0, c=0.0, dr_search=0.0, dr_track=0.0, r_min=3.0, r_max=3.0)
    assert (params.k, params.t_mem, params.r_max) == (1, 0, 3.0)
    assert TargetParams(t_limit=1, t_evade=1, d_tt=0.0, waypoint_reach=0.0).t_evade == 1
    for rule in ("cap", "normalise"):
        assert AgentParams(speed_rule=rule).speed_rule == rule
    for policy in ("evasive", "waypoint", "flee"):
        assert TargetParams(policy=policy).policy == policy


def test_whole_numbers_given_as_floats_become_ints() -> None:
    params = AgentParams(k=14.0, t_mem=20.0)
    assert params.k == 14 and isinstance(params.k, int)
    assert params.t_mem == 20 and isinstance(params.t_mem, int)


def test_integer_speeds_become_floats() -> None:
    params = TargetParams(speed=1)
    assert params.speed == 1.0 and isinstance(params.speed, float)


def test_check_helpers() -> None:
    assert check_int("n", 3, 1, 5) == 3
    with pytest.raises(ParameterError, match=r"n=6: an integer in \[1, 5\]"):
        check_int("n", 6, 1, 5)
    assert check_float("x", 0.5, 0.0, 1.0) == 0.5
    with pytest.raises(ParameterError, match=r"x=0\.0: a finite number in \(0\.0, 1\.0\]"):
        check_float("x", 0.0, 0.0, 1.0, low_open=True)
    with pytest.raises(ParameterError, match=r"x=2\.0: a finite number <= 1\.0"):
        check_float("x", 2.0, high=1.0)
    assert check_choice("mode", "b", ["a", "b"]) == "b"
    with pytest.raises(ParameterError, match="mode='c': one of a, b"):
        check_choice("mode", "c", ["a", "b"])

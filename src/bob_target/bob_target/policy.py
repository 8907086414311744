"""The target policies `evasive`, `waypoint` and `flee` (docs/model.md section 4), one target at a time.

A target knows its own state, the agents in contact with it (within the sensing radius, from their
positions at the start of the step, in agent index order), the other targets' positions at the start
of the step, the arena's half-width, and its own random stream (`draw(i)` is draw i of this step).
"""

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace

from bob_interfaces.geometry import cap_speed, repulsion, repulsion_strength
from bob_target.params import TargetParams

DEGREE = math.pi / 180.0
PER_RADIAN = 180.0 / math.pi

Draw = Callable[[int], float]


@dataclass(frozen=True)
class TargetState:
    """Position, heading (degrees), velocity, waypoint and its timer, encounter counter, escape."""

    x: float
    y: float
    heading: float
    vx: float
    vy: float
    wx: float
    wy: float
    timer: int
    encounters: int
    escape_left: int


def uniform_point(u: float, v: float, arena: float) -> tuple[float, float]:
    """Map two U[0, 1) numbers to a point uniform in the arena [-arena/2, arena/2)^2."""
    return arena * (u - 0.5), arena * (v - 0.5)


def initial_state(x: float, y: float, arena: float, draw: Draw) -> TargetState:
    """At (x, y), at rest, waypoint uniform in the arena, heading uniform in (-180, 180]."""
    wx, wy = uniform_point(draw(0), draw(1), arena)
    return TargetState(x, y, 180.0 - 360.0 * draw(2), 0.0, 0.0, wx, wy, 0, 0, 0)


def steer_to_waypoint(state: TargetState, params: TargetParams, arena: float, draw: Draw) -> TargetState:
    """Head for the waypoint at full speed; draw a new one when it is reached or timed out."""
    wx, wy, timer = state.wx, state.wy, state.timer
    dx = wx - state.x
    dy = wy - state.y
    if math.sqrt(dx * dx + dy * dy) <= params.waypoint_reach or timer >= params.waypoint_timeout:
        wx, wy = uniform_point(draw(0), draw(1), arena)
        timer = 0
    else:
        timer += 1
    heading = math.atan2(wy - state.y, wx - state.x) * PER_RADIAN
    return replace(state, wx=wx, wy=wy, timer=timer, **_heading_velocity(heading, params.speed))


def flee(state: TargetState, sources: Sequence[tuple[float, float]], params: TargetParams) -> TargetState:
    """Repel from the sources (agents in contact, or nearby targets); heading follows, speed capped."""
    strength = repulsion_strength(params.repulsion_radius, len(sources))
    vx, vy = repulsion(state.x, state.y, sources, strength, params.exponent, params.eps)
    heading = math.atan2(vy, vx) * PER_RADIAN
    vx, vy = cap_speed(vx, vy, params.speed)
    return replace(state, heading=heading, vx=vx, vy=vy, encounters=state.encounters + 1)


def decide(
    state: TargetState,
    contacts: Sequence[tuple[float, float]],
    others: Sequence[tuple[float, float]],
    params: TargetParams,
    arena: float,
    draw: Draw,
) -> TargetState:
    """The policy's choice of velocity for this step (rules 1-4), before the move."""
    if params.policy == "waypoint":
        return steer_to_waypoint(state, params, arena, draw)
    if params.policy == "evasive" and state.encounters >= params.t_limit:
        left = (state.escape_left or params.t_evade) - 1
        state = replace(steer_to_waypoint(state, params, arena, draw), escape_left=left)
        return replace(state, encounters=0) if left == 0 else state
    if params.policy == "evasive":
        near = [
            (ox, oy)
            for ox, oy in others
            if (ox - state.x) * (ox - state.x) + (oy - state.y) * (oy - state.y) <= params.d_tt * params.d_tt
        ]
        if near:
            return flee(state, near, params)
    if contacts:
        return flee(state, contacts, params)
    encounters = max(state.encounters - 1, 0) if params.counter == "leaky" else 0
    if params.free_motion == "waypoint":
        return replace(steer_to_waypoint(state, params, arena, draw), encounters=encounters)
    return replace(state, encounters=encounters, **_heading_velocity(state.heading, params.speed))


def reflect(x: float, y: float, vx: float, vy: float, heading: float, half: float) -> tuple[float, float, float]:
    """(x, y) + (vx, vy) and the heading: a coordinate beyond the wall +-half is clamped, the heading reflected."""
    x = x + vx
    y = y + vy
    if x > half or x < -half:
        x = half if x > half else -half
        heading = 180.0 - heading if heading > 0.0 else -180.0 - heading
    if y > half or y < -half:
        y = half if y > half else -half
        heading = -heading
    return x, y, heading


def move(state: TargetState, arena: float) -> TargetState:
    """x += v; a coordinate beyond the wall is clamped to it and the heading reflected."""
    x, y, heading = reflect(state.x, state.y, state.vx, state.vy, state.heading, arena / 2.0)
    return replace(state, x=x, y=y, heading=heading)


def step(
    state: TargetState,
    contacts: Sequence[tuple[float, float]],
    others: Sequence[tuple[float, float]],
    params: TargetParams,
    arena: float,
    draw: Draw,
) -> TargetState:
    """One step of the target: decide (rules 1-4), then move with wall reflection."""
    return move(decide(state, contacts, others, params, arena, draw), arena)


def heading_velocity(heading: float, speed: float) -> tuple[float, float]:
    """The velocity of length `speed` along `heading` (degrees)."""
    radians = heading * DEGREE
    return speed * math.cos(radians), speed * math.sin(radians)


def _heading_velocity(heading: float, speed: float) -> dict[str, float]:
    vx, vy = heading_velocity(heading, speed)
    return {"heading": heading, "vx": vx, "vy": vy}

"""One agent's search-and-track strategy (MODEL.md sections 2-3), from what that agent knows.

An agent knows its own state, its own detections (target positions within its sensing radius) and
the beacons it received (each sender's position and own sighting). A step is, per agent:
`perceive` (phase B.2-3), `nearest_neighbours` then `decide` (phases C and the velocity of D). The
position update and the wall clamp belong to the world (or to the buoy's hull on the water).
"""

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace

from bob_agent.params import AgentParams
from bob_interfaces.geometry import cap_speed, repulsion, repulsion_strength


@dataclass(frozen=True)
class Sighting:
    """A target position and the step at which it was observed."""

    x: float
    y: float
    time: int


@dataclass(frozen=True)
class Beacon:
    """What a buoy broadcasts: its position and its own sighting (never a relayed one)."""

    sender: int
    x: float
    y: float
    sighting: Sighting | None


@dataclass(frozen=True)
class AgentState:
    """Position, last applied velocity, mode, repulsion radius, own sighting, attraction point."""

    x: float
    y: float
    vx: float
    vy: float
    tracking: bool
    radius: float
    sighting: Sighting | None
    attraction: Sighting | None


def initial_state(x: float, y: float, params: AgentParams) -> AgentState:
    """At rest, searching, radius R_min, no sighting and no attraction."""
    return AgentState(x, y, 0.0, 0.0, False, params.r_min, None, None)


def squared_distance(state: AgentState, x: float, y: float) -> float:
    """Squared distance from the agent to (x, y), the key of every nearest-first ordering."""
    dx = x - state.x
    dy = y - state.y
    return dx * dx + dy * dy


def perceive(state: AgentState, detections: Sequence[tuple[float, float]], t: int, params: AgentParams) -> AgentState:
    """Phase B.2-3: adopt the nearest detected target (ties by lower index), then expire memory."""
    if detections:
        nearest = min(range(len(detections)), key=lambda m: (squared_distance(state, *detections[m]), m))
        seen = Sighting(detections[nearest][0], detections[nearest][1], t)
        state = replace(state, sighting=seen, attraction=seen, tracking=True)
    if state.sighting is not None and t - state.sighting.time > params.t_mem:
        state = replace(state, sighting=None)
    if state.attraction is not None and t - state.attraction.time > params.t_mem:
        state = replace(state, attraction=None, tracking=False)
    return state


def nearest_neighbours(state: AgentState, beacons: Sequence[Beacon], k: int) -> list[Beacon]:
    """The k beacons whose senders are nearest, by squared distance, ties by lower sender id."""
    return sorted(beacons, key=lambda b: (squared_distance(state, b.x, b.y), b.sender))[:k]


def share(state: AgentState, neighbours: Sequence[Beacon]) -> AgentState:
    """Phase C.2: one-hop sharing of neighbours' own sightings; sets attraction and mode."""
    newest = None
    for beacon in neighbours:
        if beacon.sighting is not None and (newest is None or beacon.sighting.time > newest.time):
            newest = beacon.sighting
    if newest is not None and (state.sighting is None or newest.time > state.sighting.time):
        return replace(state, attraction=newest, sighting=None, tracking=True)
    if state.sighting is not None:
        return replace(state, attraction=state.sighting, tracking=True)
    return replace(state, attraction=None, tracking=False)


def adapt_radius(state: AgentState, params: AgentParams) -> float:
    """Phase C.4: grow the repulsion radius while searching, shrink it while tracking (no clamp)."""
    if not state.tracking and state.radius < params.r_max:
        return state.radius + params.dr_search
    if state.tracking and state.radius > params.r_min:
        return state.radius - params.dr_track
    return state.radius


def limit_speed(vx: float, vy: float, params: AgentParams) -> tuple[float, float]:
    """Phase D: cap the speed at v_max, or (speed_rule normalise) always set it to v_max."""
    if params.speed_rule == "normalise":
        speed = math.sqrt(vx * vx + vy * vy)
        if speed > 0.0:
            return params.v_max * vx / speed, params.v_max * vy / speed
    return cap_speed(vx, vy, params.v_max)


def decide(
    state: AgentState,
    neighbours: Sequence[Beacon],
    params: AgentParams,
    draw: Callable[[], float],
) -> AgentState:
    """Phases C.2-4 and D's velocity: the new state, whose (vx, vy) is the commanded velocity.

    `neighbours` are the agent's K_i in distance order; `draw` returns this step's U[0, 1) number
    and is called only when the agent has an attraction point.
    """
    state = share(state, neighbours)
    ax = params.omega * state.vx
    ay = params.omega * state.vy
    if state.attraction is not None:
        r = draw()
        ax = params.omega * state.vx + params.c * r * (state.attraction.x - state.x)
        ay = params.omega * state.vy + params.c * r * (state.attraction.y - state.y)
    radius = adapt_radius(state, params)
    strength = repulsion_strength(radius, params.k)
    sources = [(b.x, b.y) for b in neighbours]
    rx, ry = repulsion(state.x, state.y, sources, strength, params.exponent, params.eps)
    vx, vy = limit_speed(ax + rx, ay + ry, params)
    return replace(state, vx=vx, vy=vy, radius=radius)


def beacon_of(sender: int, state: AgentState) -> Beacon:
    """The beacon an agent broadcasts after perceiving: position and own sighting."""
    return Beacon(sender, state.x, state.y, state.sighting)

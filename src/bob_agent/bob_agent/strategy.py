"""One agent's search-and-track strategy (docs/model.md sections 2-3), from what that agent knows.

An agent knows its own state, its own detections (target positions within its sensing radius) and
the beacons it received (each sender's position and own sighting). A step is, per agent:
`perceive` (phase B.2-3), `nearest_neighbours` then `decide` (phases C and the velocity of D). The
position update and the wall clamp belong to the world (or to the buoy's hull on the water).
"""

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace

from bob_agent.params import AgentParams
from bob_interfaces.beacon import BeaconRow, Sighting
from bob_interfaces.geometry import cap_speed, repulsion, repulsion_strength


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
    kappa: float = 0.0  # the adaptive rule's continuous k (agent.adapt; k_i = kappa rounded)
    engagement: float = 0.0  # its running share of tracking agents among those it hears
    in_sight: float = 0.0  # its running count of the targets in sight of itself or those it hears


def initial_state(x: float, y: float, params: AgentParams) -> AgentState:
    """At rest, searching, radius R_min, no sighting and no attraction; an adaptive k starts at k, the
    running share at its target and one target in sight."""
    return AgentState(x, y, 0.0, 0.0, False, params.r_min, None, None, float(params.k), params.adapt_target, 1.0)


def current_k(state: AgentState, params: AgentParams) -> int:
    """k_i: the parameter k, or under agent.adapt the agent's own kappa rounded half up."""
    return params.k if params.adapt == "none" else math.floor(state.kappa + 0.5)


def targets_in_sight(own: Sighting | None, t: int, heard: Sequence[BeaconRow], separation: float) -> int:
    """How many targets are in sight now: the sightings made at their beacon's step (its own at t first,
    then by sender), each counted unless it lies within `separation` of one counted before it."""
    fresh = [] if own is None or own.time != t else [own]
    fresh += [b.sighting for b in sorted(heard, key=lambda b: b.sender) if b.sighting and b.sighting.time == b.step]
    counted: list[Sighting] = []
    for s in fresh:
        if all((s.x - c.x) * (s.x - c.x) + (s.y - c.y) * (s.y - c.y) > separation * separation for c in counted):
            counted.append(s)
    return len(counted)


def adapt_k(
    state: AgentState,
    own: Sighting | None,
    t: int,
    heard: Sequence[BeaconRow],
    recorded: bool,
    params: AgentParams,
    k_max: int,
) -> AgentState:
    """docs/model.md 9.3, rules `engagement` and `anchored` (docs/ADAPTIVE.md): steer kappa so that the running
    share of tracking agents among itself and the buoys it hears (modes as recorded at the step's start)
    stays at a target that rises with the running count of targets in sight; more engaged than wanted
    shrinks k (less exploitation), less engaged grows it. `anchored` keeps kappa within a band around a
    reference k that falls with the targets in sight. `own` is its sighting as perceived at t.
    1 <= kappa <= k_max."""
    engaged = int(recorded) + sum(1 for b in heard if b.tracking)
    share = engaged / (1 + len(heard))
    running = state.engagement + params.adapt_rate * (share - state.engagement)
    seen = targets_in_sight(own, t, heard, params.adapt_separation)
    in_sight = state.in_sight + params.adapt_rate * (seen - state.in_sight)
    target = params.adapt_target + params.adapt_per_target * max(in_sight - 1.0, 0.0)
    kappa = state.kappa * (1.0 + params.adapt_gain * (target - running))
    if params.adapt == "anchored":
        k_ref = params.adapt_k_ref / (1.0 + params.adapt_k_fall * max(in_sight - 1.0, 0.0))
        kappa = min(max(kappa, k_ref / params.adapt_band), k_ref * params.adapt_band)
    return replace(state, kappa=min(max(kappa, 1.0), float(k_max)), engagement=running, in_sight=in_sight)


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


def nearest_neighbours(state: AgentState, beacons: Sequence[BeaconRow], k: int) -> list[BeaconRow]:
    """The k beacons whose senders are nearest, by squared distance, ties by lower sender id."""
    return sorted(beacons, key=lambda b: (squared_distance(state, b.x, b.y), b.sender))[:k]


def symmetric_neighbours(
    state: AgentState, me: int, beacons: Sequence[BeaconRow], k: int, params: AgentParams
) -> list[BeaconRow]:
    """The symmetric network's K_i: the k nearest senders and every sender that has buoy `me` among its own
    k nearest (its k by params.k_of; judged from the senders' beacons and this buoy's position, ties by lower
    id), ordered by (squared distance, sender)."""
    nearest = {b.sender for b in nearest_neighbours(state, beacons, k)}

    def has_me(b: BeaconRow) -> bool:
        mine = ((state.x - b.x) * (state.x - b.x) + (state.y - b.y) * (state.y - b.y), me)
        closer = sum(1 for o in beacons if o.sender != b.sender
                     and ((o.x - b.x) * (o.x - b.x) + (o.y - b.y) * (o.y - b.y), o.sender) < mine)  # fmt: skip
        return closer < params.k_of(b.sender)

    members = [b for b in beacons if b.sender in nearest or has_me(b)]
    return sorted(members, key=lambda b: (squared_distance(state, b.x, b.y), b.sender))


def share(state: AgentState, neighbours: Sequence[BeaconRow]) -> AgentState:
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
    neighbours: Sequence[BeaconRow],
    params: AgentParams,
    draw: Callable[[], float],
    k: int | None = None,
    repellers: Sequence[BeaconRow] | None = None,
) -> AgentState:
    """Phases C.2-4 and D's velocity: the new state, whose (vx, vy) is the commanded velocity.

    `neighbours` are the agent's K_i in distance order; `draw` returns this step's U[0, 1) number
    and is called only when the agent has an attraction point; `k` is k_i (default: params.k);
    `repellers` are the neighbours it repels from, in distance order (default: `neighbours`). a_i uses
    the repulsion count params.repulsion_k(k_i) even when fewer neighbours are heard.
    """
    state = share(state, neighbours)
    ax = params.omega * state.vx
    ay = params.omega * state.vy
    if state.attraction is not None:
        r = draw()
        ax = params.omega * state.vx + params.c * r * (state.attraction.x - state.x)
        ay = params.omega * state.vy + params.c * r * (state.attraction.y - state.y)
    radius = adapt_radius(state, params)
    strength = repulsion_strength(radius, params.repulsion_k(params.k if k is None else k))
    sources = [(b.x, b.y) for b in (neighbours if repellers is None else repellers)]
    rx, ry = repulsion(state.x, state.y, sources, strength, params.exponent, params.eps)
    vx, vy = limit_speed(ax + rx, ay + ry, params)
    return replace(state, vx=vx, vy=vy, radius=radius)

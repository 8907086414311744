"""One agent's strategy (docs/model.md sections 2-3): perception, memory, sharing, radius, velocity.

Every expected value is worked out by hand from docs/model.md, not copied from a run of the code.
"""

import math
from dataclasses import replace

import pytest

from bob_agent.buoy import Buoy
from bob_agent.params import AgentParams
from bob_agent.strategy import (
    AgentState,
    Sighting,
    adapt_k,
    adapt_radius,
    decide,
    initial_state,
    limit_speed,
    nearest_neighbours,
    perceive,
    share,
)
from bob_interfaces.beacon import BeaconRow

PI3 = math.pi**3


def agent(x: float = 0.0, y: float = 0.0, **changes) -> AgentState:
    """A searching agent at rest at (x, y) with radius R_min = 2, changed as asked."""
    return replace(AgentState(x, y, 0.0, 0.0, False, 2.0, None, None), **changes)


class Draws:
    """A draw function that returns a fixed number and records how often it was called."""

    def __init__(self, value: float = 0.5) -> None:
        self.value = value
        self.calls = 0

    def __call__(self) -> float:
        self.calls += 1
        return self.value


def no_draw() -> float:
    raise AssertionError("r must not be drawn without an attraction point")


# Quiet parameters: no radius change, no cap, so a velocity term can be read off directly.
QUIET = AgentParams(k=1, v_max=1e6, r_min=2.0, r_max=2.0, dr_search=0.0, dr_track=0.0)


# --- Section 2: initial state ---------------------------------------------------------------------


def test_initial_state_is_at_rest_searching_at_r_min_with_no_information() -> None:
    state = initial_state(3.0, -4.0, AgentParams(r_min=2.5, r_max=6.0))
    assert (state.x, state.y, state.vx, state.vy) == (3.0, -4.0, 0.0, 0.0)
    assert state.tracking is False
    assert state.radius == 2.5
    assert state.sighting is None and state.attraction is None


# --- Phase B.2: detection ---------------------------------------------------------------------------


def test_detection_sets_sighting_attraction_and_track() -> None:
    state = perceive(agent(1.0, 1.0), [(1.5, 1.0)], 7, AgentParams())
    assert state.sighting == Sighting(1.5, 1.0, 7)
    assert state.attraction == Sighting(1.5, 1.0, 7)
    assert state.tracking is True


def test_detection_replaces_an_older_sighting() -> None:
    old = Sighting(9.0, 9.0, 2)
    state = perceive(agent(sighting=old, attraction=old, tracking=True), [(0.2, 0.0)], 5, AgentParams())
    assert state.sighting == Sighting(0.2, 0.0, 5)
    assert state.attraction == Sighting(0.2, 0.0, 5)


def test_nearest_detected_target_is_adopted() -> None:
    state = perceive(agent(), [(0.9, 0.0), (0.0, -0.4), (0.6, 0.6)], 3, AgentParams())
    assert state.sighting == Sighting(0.0, -0.4, 3)


def test_nearest_target_tie_goes_to_lower_index() -> None:
    # Targets 1 and 2 are both at distance 0.3 (squared 0.09 exactly the same float); target 0 is farther.
    state = perceive(agent(), [(0.5, 0.0), (0.3, 0.0), (0.0, 0.3)], 3, AgentParams())
    assert state.sighting == Sighting(0.3, 0.0, 3)
    state = perceive(agent(), [(0.0, -0.4), (0.4, 0.0), (-0.4, 0.0)], 3, AgentParams())
    assert state.sighting == Sighting(0.0, -0.4, 3)


def test_no_detection_leaves_fresh_information_alone() -> None:
    seen = Sighting(1.0, 2.0, 4)
    before = agent(sighting=seen, attraction=seen, tracking=True)
    assert perceive(before, [], 6, AgentParams()) == before


# --- Phase B.3: expiry ---------------------------------------------------------------------------


def test_memory_is_usable_exactly_until_t_mem() -> None:
    params = AgentParams(t_mem=20)
    state = perceive(agent(), [(0.5, 0.5)], 5, params)
    at_limit = perceive(state, [], 25, params)  # t - tau = 20 <= t_mem: still usable
    assert at_limit.sighting == Sighting(0.5, 0.5, 5)
    assert at_limit.attraction == Sighting(0.5, 0.5, 5)
    assert at_limit.tracking is True
    expired = perceive(at_limit, [], 26, params)  # t - tau = 21 > t_mem: cleared
    assert expired.sighting is None
    assert expired.attraction is None
    assert expired.tracking is False


def test_memory_expiry_holds_for_every_t_mem() -> None:
    for t_mem in (1, 3, 50):
        params = AgentParams(t_mem=t_mem)
        state = perceive(agent(), [(0.1, 0.0)], 10, params)
        assert perceive(state, [], 10 + t_mem, params).sighting is not None
        assert perceive(state, [], 10 + t_mem + 1, params).sighting is None


def test_t_mem_zero_information_lasts_only_its_own_step() -> None:
    params = AgentParams(t_mem=0)
    state = perceive(agent(), [(0.5, 0.0)], 5, params)
    assert state.sighting == Sighting(0.5, 0.0, 5)
    assert state.tracking is True
    later = perceive(state, [], 6, params)
    assert later.sighting is None
    assert later.attraction is None
    assert later.tracking is False


def test_t_mem_zero_seeing_again_renews_the_information() -> None:
    params = AgentParams(t_mem=0)
    state = perceive(agent(), [(0.5, 0.0)], 5, params)
    state = perceive(state, [(0.4, 0.0)], 6, params)
    assert state.sighting == Sighting(0.4, 0.0, 6)
    assert state.tracking is True


def test_own_sighting_expiry_alone_does_not_set_search() -> None:
    # Own sighting from t=3 is stale at t=24 (21 > 20); the attraction from t=10 is not (14 <= 20).
    state = agent(sighting=Sighting(1.0, 1.0, 3), attraction=Sighting(2.0, 2.0, 10), tracking=True)
    state = perceive(state, [], 24, AgentParams(t_mem=20))
    assert state.sighting is None
    assert state.attraction == Sighting(2.0, 2.0, 10)
    assert state.tracking is True


def test_attraction_expiry_sets_search() -> None:
    # An attraction relayed from a neighbour (no own sighting) expires by the same rule.
    state = agent(attraction=Sighting(2.0, 2.0, 10), tracking=True)
    params = AgentParams(t_mem=20)
    kept = perceive(state, [], 30, params)
    assert kept.attraction == Sighting(2.0, 2.0, 10) and kept.tracking is True
    cleared = perceive(state, [], 31, params)
    assert cleared.attraction is None
    assert cleared.tracking is False


def test_attraction_expiry_with_a_younger_own_sighting_keeps_the_sighting() -> None:
    state = agent(sighting=Sighting(1.0, 1.0, 15), attraction=Sighting(2.0, 2.0, 3), tracking=True)
    state = perceive(state, [], 24, AgentParams(t_mem=20))
    assert state.sighting == Sighting(1.0, 1.0, 15)
    assert state.attraction is None
    assert state.tracking is False


# --- Phase C.1: neighbourhood -----------------------------------------------------------------------


def beacon(sender: int, x: float, y: float, sighting: Sighting | None = None) -> BeaconRow:
    return BeaconRow(sender, 0, x, y, sighting, False)


def test_neighbours_are_the_k_nearest_in_distance_order() -> None:
    beacons = [beacon(1, 3.0, 0.0), beacon(2, 0.0, -1.0), beacon(3, 2.0, 2.0), beacon(4, 0.5, 0.0)]
    assert [b.sender for b in nearest_neighbours(agent(), beacons, 3)] == [4, 2, 3]


def test_neighbour_ties_go_to_lower_sender_id() -> None:
    # Senders 7, 3, 5 and 1 are all at distance 1; sender 9 is nearer.
    beacons = [
        beacon(7, 1.0, 0.0),
        beacon(3, 0.0, 1.0),
        beacon(9, 0.5, 0.0),
        beacon(5, -1.0, 0.0),
        beacon(1, 0.0, -1.0),
    ]
    assert [b.sender for b in nearest_neighbours(agent(), beacons, 3)] == [9, 1, 3]
    assert [b.sender for b in nearest_neighbours(agent(), beacons, 5)] == [9, 1, 3, 5, 7]


def test_neighbours_have_no_range_limit() -> None:
    beacons = [beacon(1, 400.0, 0.0), beacon(2, -300.0, 300.0)]
    assert [b.sender for b in nearest_neighbours(agent(), beacons, 1)] == [1]


def test_k_larger_than_available_beacons_takes_them_all() -> None:
    beacons = [beacon(3, 2.0, 0.0), beacon(1, 1.0, 0.0)]
    assert [b.sender for b in nearest_neighbours(agent(), beacons, 5)] == [1, 3]
    assert nearest_neighbours(agent(), [], 4) == []


# --- Phase C.2: one-hop sharing -----------------------------------------------------------------------


def test_neighbour_sighting_is_adopted_by_an_agent_without_one() -> None:
    seen = Sighting(4.0, 4.0, 9)
    state = share(agent(), [beacon(1, 1.0, 0.0, seen)])
    assert state.attraction == seen
    assert state.sighting is None
    assert state.tracking is True


def test_relayed_point_is_never_passed_on() -> None:
    # A sees the target; B (A's neighbour) is attracted to it; C (B's only neighbour) gets nothing.
    params = AgentParams(k=1)
    a = perceive(agent(0.0, 0.0), [(0.5, 0.0)], 4, params)
    b = share(agent(2.0, 0.0), [beacon(0, a.x, a.y, a.sighting)])
    assert b.attraction == Sighting(0.5, 0.0, 4)
    assert b.tracking is True
    assert b.sighting is None
    assert beacon(1, b.x, b.y, b.sighting).sighting is None
    c = share(agent(5.0, 0.0), [beacon(1, b.x, b.y, b.sighting)])
    assert c.attraction is None
    assert c.tracking is False


def test_beacon_carries_position_own_sighting_and_the_recorded_mode() -> None:
    buoy = Buoy(6, AgentParams(), key=1, max_age=0)
    first = buoy.perceive(3, 2.0, 3.0, [(2.5, 3.0)])
    assert first == BeaconRow(6, 3, 2.0, 3.0, Sighting(2.5, 3.0, 3), False)  # searching when step 3 began
    second = buoy.perceive(4, 2.1, 3.0, [])
    assert second == BeaconRow(6, 4, 2.1, 3.0, Sighting(2.5, 3.0, 3), True)  # own sighting only, tracking


def test_own_sighting_is_dropped_for_a_newer_neighbour_sighting() -> None:
    own = Sighting(1.0, 1.0, 5)
    newer = Sighting(-3.0, 2.0, 7)
    state = share(agent(sighting=own, attraction=own, tracking=True), [beacon(2, 1.0, 0.0, newer)])
    assert state.attraction == newer
    assert state.sighting is None
    assert state.tracking is True


@pytest.mark.parametrize("time", [5, 3])
def test_own_sighting_is_kept_against_same_age_or_older(time: int) -> None:
    own = Sighting(1.0, 1.0, 5)
    other = Sighting(-3.0, 2.0, time)
    state = share(agent(sighting=own, tracking=False), [beacon(2, 1.0, 0.0, other)])
    assert state.attraction == own
    assert state.sighting == own
    assert state.tracking is True


def test_first_neighbour_in_distance_order_with_the_newest_time_wins() -> None:
    p = Sighting(10.0, 0.0, 6)
    q = Sighting(0.0, 10.0, 6)
    old = Sighting(5.0, 5.0, 4)
    beacons = [beacon(5, 3.0, 0.0, q), beacon(8, 2.0, 0.0, p), beacon(1, 1.0, 0.0, old)]
    neighbours = nearest_neighbours(agent(), beacons, 3)  # senders 1, 8, 5
    state = share(agent(), neighbours)
    assert state.attraction == p


def test_newest_wins_over_nearer_older_sightings() -> None:
    newest = Sighting(7.0, 7.0, 12)
    neighbours = [beacon(1, 1.0, 0.0, Sighting(0.0, 0.0, 11)), beacon(2, 2.0, 0.0, None), beacon(3, 3.0, 0.0, newest)]
    assert share(agent(), neighbours).attraction == newest


def test_no_sighting_anywhere_means_search_even_with_an_old_attraction() -> None:
    state = agent(attraction=Sighting(1.0, 1.0, 9), tracking=True)
    state = share(state, [beacon(1, 1.0, 0.0, None)])
    assert state.attraction is None
    assert state.tracking is False


def test_own_sighting_alone_sets_attraction_and_track() -> None:
    own = Sighting(1.0, 1.0, 5)
    state = share(agent(sighting=own), [beacon(1, 1.0, 0.0, None)])
    assert state.attraction == own
    assert state.sighting == own
    assert state.tracking is True


def test_sharing_considers_only_the_given_neighbourhood() -> None:
    # k = 1: the far beacon with a sighting is not a neighbour, so nothing is shared.
    beacons = [beacon(1, 1.0, 0.0, None), beacon(2, 9.0, 0.0, Sighting(9.0, 1.0, 3))]
    state = decide(agent(), nearest_neighbours(agent(), beacons, 1), QUIET, no_draw)
    assert state.attraction is None
    assert state.tracking is False


# --- Phase C.3: attraction velocity -----------------------------------------------------------------------


def test_attraction_velocity_with_default_omega_and_c() -> None:
    # v_att = 1 * (0.02, -0.01) + 0.5 * 0.25 * ((3, 4) - (1, 1)) = (0.27, 0.365)
    own = Sighting(3.0, 4.0, 1)
    state = agent(1.0, 1.0, vx=0.02, vy=-0.01, sighting=own)
    params = replace(QUIET, omega=1.0, c=0.5)
    draws = Draws(0.25)
    out = decide(state, [], params, draws)
    assert (out.vx, out.vy) == pytest.approx((0.27, 0.365), abs=1e-12)
    assert draws.calls == 1


def test_attraction_velocity_with_reference_omega_and_c() -> None:
    # v_att = 2 * (0.1, 0) + 2 * 0.5 * ((1, -2) - (0, 0)) = (1.2, -2.0)
    state = agent(vx=0.1, vy=0.0, sighting=Sighting(1.0, -2.0, 1))
    params = replace(QUIET, omega=2.0, c=2.0)
    out = decide(state, [], params, Draws(0.5))
    assert (out.vx, out.vy) == pytest.approx((1.2, -2.0), abs=1e-12)


def test_attraction_point_from_a_neighbour_drives_the_velocity() -> None:
    # Neighbour far away (repulsion ~ (pi*4/1)^3 / 1000^6, negligible); p_att = (0, 2); r = 0.5, c = 1:
    # v_att = 0 + 1 * 0.5 * (0, 2) = (0, 1)
    neighbours = [beacon(1, 1000.0, 0.0, Sighting(0.0, 2.0, 3))]
    out = decide(agent(), neighbours, replace(QUIET, c=1.0), Draws(0.5))
    assert (out.vx, out.vy) == pytest.approx((0.0, 1.0), abs=1e-9)


def test_without_attraction_velocity_is_inertia_only_and_r_is_not_drawn() -> None:
    draws = Draws(0.9)
    out = decide(agent(vx=0.04, vy=-0.02), [], replace(QUIET, omega=0.5), draws)
    assert (out.vx, out.vy) == pytest.approx((0.02, -0.01), abs=1e-15)
    assert draws.calls == 0


def test_r_is_drawn_once_per_step_when_an_attraction_exists() -> None:
    draws = Draws(0.0)
    out = decide(agent(vx=0.03, vy=0.0, sighting=Sighting(5.0, 5.0, 1)), [], QUIET, draws)
    assert draws.calls == 1
    assert (out.vx, out.vy) == pytest.approx((0.03, 0.0), abs=1e-15)  # r = 0: inertia only


# --- Phase C.4: adaptive repulsion radius -------------------------------------------------------------


def test_radius_grows_by_dr_search_while_searching_below_r_max() -> None:
    params = AgentParams(r_min=2.0, r_max=12.0, dr_search=0.1, dr_track=0.75)
    assert adapt_radius(agent(radius=2.0), params) == pytest.approx(2.1)
    assert adapt_radius(agent(radius=11.95), params) == pytest.approx(12.05)  # overshoot, no clamp
    assert adapt_radius(agent(radius=12.0), params) == 12.0
    assert adapt_radius(agent(radius=12.05), params) == 12.05


def test_radius_shrinks_by_dr_track_while_tracking_above_r_min() -> None:
    params = AgentParams(r_min=2.0, r_max=12.0, dr_search=0.1, dr_track=0.75)
    assert adapt_radius(agent(radius=12.0, tracking=True), params) == pytest.approx(11.25)
    assert adapt_radius(agent(radius=2.1, tracking=True), params) == pytest.approx(1.35)  # r_min - 0.65
    assert adapt_radius(agent(radius=2.0, tracking=True), params) == 2.0
    assert adapt_radius(agent(radius=1.35, tracking=True), params) == 1.35


def test_radius_follows_the_mode_decided_this_step() -> None:
    # Tracking last step, but nothing to share now: the agent searches, so R grows (not shrinks).
    params = replace(QUIET, r_min=2.0, r_max=12.0, dr_search=0.1, dr_track=0.75)
    out = decide(agent(radius=5.0, tracking=True), [], params, no_draw)
    assert out.tracking is False
    assert out.radius == pytest.approx(5.1)
    # Searching last step, a neighbour's sighting arrives: the agent tracks, so R shrinks.
    neighbours = [beacon(1, 1000.0, 0.0, Sighting(1.0, 0.0, 2))]
    out = decide(agent(radius=5.0), neighbours, params, Draws(0.5))
    assert out.tracking is True
    assert out.radius == pytest.approx(4.25)


def test_radius_trajectory_search_then_track() -> None:
    params = AgentParams(r_min=2.0, r_max=2.35, dr_search=0.1, dr_track=0.75)
    state = agent(radius=2.0)
    radii = []
    for _ in range(5):
        state = replace(state, radius=adapt_radius(state, params))
        radii.append(state.radius)
    assert radii == pytest.approx([2.1, 2.2, 2.3, 2.4, 2.4])
    state = replace(state, tracking=True)
    for expected in (1.65, 1.65):
        state = replace(state, radius=adapt_radius(state, params))
        assert state.radius == pytest.approx(expected)


# --- Phase C.4: repulsion velocity -----------------------------------------------------------------------


def test_repulsion_from_one_neighbour() -> None:
    # k = 1, R = 2: a^2 = 4 pi; neighbour at (2, 0), r = 2: (a/r)^6 = pi^3; v = pi^3 * (0 - 2) / 2 = (-pi^3, 0)
    out = decide(agent(), [beacon(1, 2.0, 0.0)], QUIET, no_draw)
    assert (out.vx, out.vy) == pytest.approx((-PI3, 0.0), rel=1e-12, abs=1e-12)


def test_repulsion_from_a_diagonal_neighbour() -> None:
    # k = 1, R = 2, neighbour at (3, 4) from (0, 0): r = 5, (a/r)^6 = (4 pi / 25)^3,
    # v = (4 pi / 25)^3 * (-3, -4) / 5
    s = (4 * math.pi / 25) ** 3 / 5
    out = decide(agent(), [beacon(1, 3.0, 4.0)], QUIET, no_draw)
    assert (out.vx, out.vy) == pytest.approx((-3 * s, -4 * s), rel=1e-12)


def test_repulsion_from_two_neighbours() -> None:
    # k = 2, R = 2: a^2 = 2 pi. Neighbour (1, 0), r = 1: (2 pi)^3 * (-1, 0).
    # Neighbour (0, -2), r = 2: (2 pi / 4)^3 * (0, 2) / 2 = (0, pi^3 / 8).
    params = replace(QUIET, k=2)
    out = decide(agent(), [beacon(1, 1.0, 0.0), beacon(2, 0.0, -2.0)], params, no_draw)
    assert (out.vx, out.vy) == pytest.approx((-8 * PI3, PI3 / 8), rel=1e-12)


def test_repulsion_uses_the_adapted_radius() -> None:
    # Tracking with own sighting at its own position (no attraction pull): R = 2.75 - 0.75 = 2.
    # k = 1, neighbour (0, 2): v = (0, -pi^3).
    params = replace(QUIET, r_min=2.0, r_max=12.0, dr_track=0.75)
    state = agent(radius=2.75, sighting=Sighting(0.0, 0.0, 1), tracking=True)
    out = decide(state, [beacon(1, 0.0, 2.0)], params, Draws(0.7))
    assert out.radius == pytest.approx(2.0)
    assert (out.vx, out.vy) == pytest.approx((0.0, -PI3), rel=1e-9, abs=1e-9)


def test_repulsion_divides_by_the_parameter_k_even_with_fewer_neighbours() -> None:
    # a_i = sqrt(pi R^2 / k_i) with k_i = 4 (the parameter), one neighbour at (2, 0):
    # (a/r)^6 = (pi * 4 / 4 / 4)^3 = (pi / 4)^3, v = ((pi/4)^3 * (-1), 0)
    params = replace(QUIET, k=4)
    out = decide(agent(), [beacon(1, 2.0, 0.0)], params, no_draw)
    assert (out.vx, out.vy) == pytest.approx((-((math.pi / 4) ** 3), 0.0), rel=1e-12)


def test_coincident_neighbour_gives_no_nan() -> None:
    params = replace(QUIET, v_max=0.1)
    out = decide(agent(1.0, 1.0), [beacon(1, 1.0, 1.0)], params, no_draw)
    assert math.isfinite(out.vx) and math.isfinite(out.vy)
    assert (out.vx, out.vy) == (0.0, 0.0)
    # With another neighbour at (3, 1) (r = 2 from (1, 1)), the coincident one adds nothing.
    params2 = replace(params, k=2, v_max=1e6)
    out = decide(agent(1.0, 1.0), [beacon(1, 1.0, 1.0), beacon(2, 3.0, 1.0)], params2, no_draw)
    # k = 2: (a/r)^6 = (4 pi / 2 / 4)^3 = (pi / 2)^3, direction (-1, 0)
    assert (out.vx, out.vy) == pytest.approx((-((math.pi / 2) ** 3), 0.0), rel=1e-12)


def test_eps_floors_the_distance() -> None:
    # Neighbour 1e-12 away along x, eps = 1e-9: r = 1e-9, so
    # v = (a / 1e-9)^6 * (-1e-12) / 1e-9 = -(4 pi)^3 * 1e54 * 1e-3 = -(4 pi)^3 * 1e51.
    out = decide(agent(), [beacon(1, 1e-12, 0.0)], replace(QUIET, eps=1e-9, v_max=1e60), no_draw)
    assert out.vx == pytest.approx(-((4 * math.pi) ** 3) * 1e51, rel=1e-9)
    assert out.vy == 0.0


def test_near_coincident_neighbour_pushes_at_full_speed() -> None:
    out = decide(agent(), [beacon(1, 1e-12, 0.0)], replace(QUIET, v_max=0.1), no_draw)
    assert (out.vx, out.vy) == pytest.approx((-0.1, 0.0), abs=1e-12)


# --- Phase D: speed rule -------------------------------------------------------------------------------


def test_speed_cap_scales_down_only_when_too_fast() -> None:
    params = AgentParams(v_max=0.1)
    assert limit_speed(0.3, 0.4, params) == pytest.approx((0.06, 0.08))
    assert limit_speed(0.03, 0.04, params) == pytest.approx((0.03, 0.04))
    assert limit_speed(0.0, 0.0, params) == (0.0, 0.0)


def test_speed_normalise_always_sets_v_max() -> None:
    params = AgentParams(v_max=0.1, speed_rule="normalise")
    assert limit_speed(0.3, 0.4, params) == pytest.approx((0.06, 0.08))
    assert limit_speed(0.03, 0.04, params) == pytest.approx((0.06, 0.08))
    assert limit_speed(0.0, -1e-6, params) == pytest.approx((0.0, -0.1))


def test_speed_normalise_leaves_zero_velocity_zero() -> None:
    params = AgentParams(v_max=0.26, speed_rule="normalise")
    vx, vy = limit_speed(0.0, 0.0, params)
    assert (vx, vy) == (0.0, 0.0)
    out = decide(agent(), [], replace(QUIET, speed_rule="normalise", v_max=0.26), no_draw)
    assert (out.vx, out.vy) == (0.0, 0.0)


def test_decide_applies_the_speed_rule_to_the_sum() -> None:
    # Inertia (0.03, 0.04) alone: kept under cap (|v| = 0.05 < 0.1), raised to 0.1 under normalise.
    state = agent(vx=0.03, vy=0.04)
    capped = decide(state, [], replace(QUIET, v_max=0.1), no_draw)
    assert (capped.vx, capped.vy) == pytest.approx((0.03, 0.04))
    normalised = decide(state, [], replace(QUIET, v_max=0.1, speed_rule="normalise"), no_draw)
    assert (normalised.vx, normalised.vy) == pytest.approx((0.06, 0.08))
    # Inertia plus repulsion (-pi^3, 0) from a neighbour at (2, 0): capped to length 0.1.
    out = decide(state, [beacon(1, 2.0, 0.0)], replace(QUIET, v_max=0.1), no_draw)
    sx, sy = 0.03 - PI3, 0.04
    norm = math.hypot(sx, sy)
    assert (out.vx, out.vy) == pytest.approx((0.1 * sx / norm, 0.1 * sy / norm), rel=1e-12)


def test_decide_does_not_move_the_agent() -> None:
    out = decide(agent(1.0, 2.0, vx=0.05), [beacon(1, 3.0, 2.0)], AgentParams(k=1), no_draw)
    assert (out.x, out.y) == (1.0, 2.0)


# --- docs/model.md 9.3: the adaptive k (docs/ADAPTIVE.md) -------------------------------------------------------


def searcher(sender: int, step: int = 5, sighting: Sighting | None = None, tracking: bool = False) -> BeaconRow:
    return BeaconRow(sender, step, float(sender), 0.0, sighting, tracking)


def test_engagement_grows_k_while_fewer_buoys_track_than_wanted() -> None:
    """Nobody of 1 + 3 tracks: share 0; running 0.33 - 0.05 * 0.33 = 0.3135, in sight 1 - 0.05 = 0.95,
    wanted 0.33, so kappa 10 * (1 + 0.02 * 0.0165) = 10.0033."""
    params = AgentParams(adapt="engagement")
    state = agent(kappa=10.0, engagement=0.33, in_sight=1.0)  # within anchored's default band [8, 18]
    after = adapt_k(state, None, 5, [searcher(1), searcher(2), searcher(3)], False, params, 49)
    assert after.engagement == pytest.approx(0.3135) and after.in_sight == pytest.approx(0.95)
    assert after.kappa == pytest.approx(10.0033)
    assert adapt_k(state, None, 5, [searcher(1), searcher(2), searcher(3)], False, replace(params, adapt="anchored"),
                   49) == after  # within the band around k_ref = 12 the rules agree  # fmt: skip


def test_anchored_keeps_k_within_its_band_around_the_reference_k() -> None:
    """One target in sight: k_ref 12, band x/÷ 2: a kappa of 30 is held at 24, one of 3 at 6."""
    anchored, engagement = AgentParams(adapt="anchored", adapt_band=2.0), AgentParams(adapt="engagement")
    high, low = agent(kappa=30.0, engagement=0.33, in_sight=1.0), agent(kappa=3.0, engagement=0.33, in_sight=1.0)
    assert adapt_k(high, None, 5, [searcher(1)], False, anchored, 49).kappa == 24.0
    assert adapt_k(high, None, 5, [searcher(1)], False, engagement, 49).kappa > 30.0
    assert adapt_k(low, None, 5, [searcher(1)], True, anchored, 49).kappa == 6.0
    assert adapt_k(low, None, 5, [searcher(1)], True, engagement, 49).kappa < 3.0


def test_the_reference_k_falls_with_the_targets_in_sight_and_k_max_still_bounds_k() -> None:
    """Three distinct fresh sightings, running count 3: k_ref = 12 / (1 + 0.4 * 2) = 6.67, so kappa 20 is held
    at 2 * 6.67 = 13.33; and a k_max of 5 below the band wins."""
    heard = [searcher(s, sighting=Sighting(10.0 * s, 0.0, 5), tracking=True) for s in (1, 2, 3)]
    state = agent(kappa=20.0, engagement=0.5, in_sight=3.0)
    params = AgentParams(adapt="anchored", adapt_k_fall=0.4, adapt_band=2.0)
    after = adapt_k(state, None, 5, heard, True, params, 49)
    assert after.in_sight == 3.0 and after.kappa == pytest.approx(2 * 12.0 / 1.8)
    assert adapt_k(state, None, 5, heard, True, params, 5).kappa == 5.0
    # without the fall the band is 6..24 and kappa moves freely: share 1, running 0.525, wanted 0.53
    assert adapt_k(state, None, 5, heard, True, replace(params, adapt_k_fall=0.0), 49).kappa == pytest.approx(20.002)

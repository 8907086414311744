"""The target policies `evasive`, `waypoint` and `flee` (docs/model.md section 4).

Expected values are worked out by hand from docs/model.md. The arena is L = 30 (walls at +-15).
"""

import math
from dataclasses import replace

import pytest
from hypothesis import given
from hypothesis import strategies as st

from bob_target.params import TargetParams
from bob_target.policy import TargetState, decide, flee, initial_state, move, steer_to_waypoint, step

ARENA = 30.0
DEG = math.pi / 180.0


def target(x: float = 0.0, y: float = 0.0, heading: float = 0.0, **changes) -> TargetState:
    """A target at (x, y) with the given heading, velocity along it at 0.3, waypoint far at (10, 10)."""
    base = TargetState(x, y, heading, 0.3 * math.cos(heading * DEG), 0.3 * math.sin(heading * DEG), 10.0, 10.0, 0, 0, 0)
    return replace(base, **changes)


def no_draw(i: int) -> float:
    raise AssertionError("no random draw expected here")


def fixed_draws(*values: float):
    return lambda i: values[i]


def toward(state: TargetState, wx: float, wy: float, speed: float) -> tuple[float, float]:
    dx, dy = wx - state.x, wy - state.y
    norm = math.hypot(dx, dy)
    return speed * dx / norm, speed * dy / norm


# --- Rule 1: the escape -------------------------------------------------------------------------------


def test_escape_cycle_lasts_exactly_t_evade_steps() -> None:
    params = TargetParams(t_limit=10, t_evade=30)
    state = target(encounters=9)
    # A contact pushes the counter to t_limit.
    state = step(state, [(0.5, 0.0)], [], params, ARENA, no_draw)
    assert state.encounters == 10
    assert (state.vx, state.vy) == pytest.approx((-0.3, 0.0))
    # Now exactly 30 steps of waypoint steering, contacts notwithstanding.
    for n in range(1, 31):
        expected = toward(state, 10.0, 10.0, 0.3)
        contact = (state.x + 0.5, state.y)  # would push the target along -x if it were not escaping
        state = step(state, [contact], [], params, ARENA, no_draw)
        assert (state.vx, state.vy) == pytest.approx(expected, abs=1e-12), f"escape step {n}"
        assert state.heading == pytest.approx(math.atan2(expected[1], expected[0]) / DEG)
        assert state.timer == n
        assert state.encounters == (10 if n < 30 else 0), f"escape step {n}"
    # The escape is over: a contact is fled from again and counts from zero.
    after = step(state, [(state.x + 0.5, state.y)], [], params, ARENA, no_draw)
    assert (after.vx, after.vy) == pytest.approx((-0.3, 0.0))
    assert after.encounters == 1


def test_after_the_escape_free_motion_resumes_with_counter_at_zero() -> None:
    params = TargetParams(t_limit=2, t_evade=3)
    state = target(encounters=2)
    for _ in range(3):
        state = step(state, [], [], params, ARENA, no_draw)
    assert state.encounters == 0
    heading = state.heading
    free = step(state, [], [], params, ARENA, no_draw)
    assert free.encounters == 0
    assert (free.vx, free.vy) == pytest.approx((0.3 * math.cos(heading * DEG), 0.3 * math.sin(heading * DEG)))
    assert free.timer == state.timer  # straight motion, no waypoint steering


@pytest.mark.parametrize("t_evade", [1, 4])
def test_escape_length_follows_t_evade(t_evade: int) -> None:
    params = TargetParams(t_limit=10, t_evade=t_evade)
    state = target(encounters=10)
    for n in range(1, t_evade + 1):
        state = step(state, [], [], params, ARENA, no_draw)
        assert state.encounters == (0 if n == t_evade else 10)


def test_escape_starts_only_at_t_limit() -> None:
    params = TargetParams(t_limit=10)
    state = target(encounters=9)
    out = decide(state, [], [], params, ARENA, no_draw)  # 9 < 10: straight on, leaky decrement
    assert (out.vx, out.vy) == pytest.approx((0.3, 0.0))
    assert out.encounters == 8


# --- Rule 4: the encounter counter ------------------------------------------------------------------------


def test_leaky_counter_decrements_on_a_free_step() -> None:
    params = TargetParams(counter="leaky")
    assert decide(target(encounters=5), [], [], params, ARENA, no_draw).encounters == 4
    assert decide(target(encounters=1), [], [], params, ARENA, no_draw).encounters == 0
    assert decide(target(encounters=0), [], [], params, ARENA, no_draw).encounters == 0


def test_strict_counter_resets_on_a_free_step() -> None:
    params = TargetParams(counter="strict")
    assert decide(target(encounters=5), [], [], params, ARENA, no_draw).encounters == 0
    assert decide(target(encounters=0), [], [], params, ARENA, no_draw).encounters == 0


def run_pattern(params: TargetParams, steps: int) -> list[TargetState]:
    """Contact, contact, free, repeated; the contact is always 0.5 to the target's +x side."""
    state = target(heading=90.0)
    states = []
    for n in range(1, steps + 1):
        contacts = [(state.x + 0.5, state.y)] if n % 3 else []
        state = decide(state, contacts, [], params, ARENA, no_draw)
        states.append(state)
        state = move(state, ARENA)
    return states


def test_leaky_counter_accumulates_interrupted_encounters_into_an_escape() -> None:
    # Leaky: +1, +1, -1 per three steps, so e = 8 after step 24, 9 after 25, 10 after 26; step 27 escapes.
    states = run_pattern(TargetParams(counter="leaky", t_limit=10), 27)
    assert [s.encounters for s in states[:6]] == [1, 2, 1, 2, 3, 2]
    assert states[23].encounters == 8
    assert states[25].encounters == 10
    escaping = states[26]
    previous = move(states[25], ARENA)
    assert (escaping.vx, escaping.vy) == pytest.approx(toward(previous, 10.0, 10.0, 0.3))


def test_strict_counter_never_accumulates_interrupted_encounters() -> None:
    states = run_pattern(TargetParams(counter="strict", t_limit=10), 60)
    assert max(s.encounters for s in states) == 2
    assert all(s.timer == 0 for s in states)  # never steered to a waypoint


# --- Rule 3: contact repulsion ---------------------------------------------------------------------------


def test_contact_repulsion_points_away_and_is_capped_at_v_o() -> None:
    # One contact at (0.5, 0): a_R^2 = pi, (a_R / 0.5)^6 = (4 pi)^3 >> 0.3, so |v| = v_o along -x.
    out = decide(target(heading=37.0), [(0.5, 0.0)], [], TargetParams(speed=0.3), ARENA, no_draw)
    assert (out.vx, out.vy) == pytest.approx((-0.3, 0.0), abs=1e-12)
    assert out.heading == pytest.approx(180.0)
    assert out.encounters == 1


def test_contact_repulsion_below_v_o_is_not_scaled_up() -> None:
    # rho_R = 0.4, one contact at (0, 1): a_R^2 = 0.16 pi, v = (0.16 pi)^3 * (0, -1) with |v| ~ 0.127 < 0.3.
    params = TargetParams(repulsion_radius=0.4)
    out = decide(target(), [(0.0, 1.0)], [], params, ARENA, no_draw)
    assert (out.vx, out.vy) == pytest.approx((0.0, -((0.16 * math.pi) ** 3)), abs=1e-12)
    assert out.heading == pytest.approx(-90.0)


def test_contact_repulsion_from_two_agents() -> None:
    # Contacts (1, 0) and (0, 1): a_R^2 = pi / 2, each term (pi/2)^3 ~ 3.88; sum along (-1, -1), capped at 0.3.
    out = decide(target(encounters=4), [(1.0, 0.0), (0.0, 1.0)], [], TargetParams(), ARENA, no_draw)
    half = 0.3 / math.sqrt(2.0)
    assert (out.vx, out.vy) == pytest.approx((-half, -half), abs=1e-12)
    assert out.heading == pytest.approx(-135.0)
    assert out.encounters == 5


def test_contact_repulsion_two_agents_uncapped_value() -> None:
    # rho_R = 0.4, contacts (2, 0) and (0, -1): a_R^2 = 0.08 pi.
    # (2, 0): (0.08 pi / 4)^3 * (-1, 0); (0, -1): (0.08 pi)^3 * (0, 1).
    params = TargetParams(repulsion_radius=0.4)
    out = flee(target(), [(2.0, 0.0), (0.0, -1.0)], params)
    assert (out.vx, out.vy) == pytest.approx((-((0.02 * math.pi) ** 3), (0.08 * math.pi) ** 3), rel=1e-12)


# --- Rule 2: target-target repulsion -----------------------------------------------------------------------


def test_target_target_repulsion_within_d_tt() -> None:
    out = decide(target(encounters=2), [], [(0.6, 0.0)], TargetParams(d_tt=1.0), ARENA, no_draw)
    assert (out.vx, out.vy) == pytest.approx((-0.3, 0.0), abs=1e-12)
    assert out.heading == pytest.approx(180.0)
    assert out.encounters == 3


def test_target_target_repulsion_comes_before_contacts() -> None:
    # The contact at (0, 0.5) would push along -y; the other target at (0.6, 0) pushes along -x and wins.
    out = decide(target(), [(0.0, 0.5)], [(0.6, 0.0)], TargetParams(), ARENA, no_draw)
    assert (out.vx, out.vy) == pytest.approx((-0.3, 0.0), abs=1e-12)
    assert out.encounters == 1


def test_target_target_repulsion_counts_only_targets_within_d_tt() -> None:
    # rho_R = 0.4, others at distance exactly 1 at (1, 0) and (0, 1) (n = 2), and one at distance 3.
    # a_R^2 = 0.16 pi / 2 = 0.08 pi: v = (0.08 pi)^3 * (-1, -1); the far one takes no part.
    params = TargetParams(repulsion_radius=0.4, d_tt=1.0)
    out = decide(target(), [], [(1.0, 0.0), (0.0, 1.0), (3.0, 0.0)], params, ARENA, no_draw)
    s = (0.08 * math.pi) ** 3
    assert (out.vx, out.vy) == pytest.approx((-s, -s), rel=1e-12)


def test_target_beyond_d_tt_is_ignored() -> None:
    out = decide(target(encounters=3), [], [(1.01, 0.0)], TargetParams(d_tt=1.0), ARENA, no_draw)
    assert (out.vx, out.vy) == pytest.approx((0.3, 0.0))
    assert out.encounters == 2


def test_flee_policy_ignores_other_targets() -> None:
    out = decide(target(encounters=3), [], [(0.5, 0.0)], TargetParams(policy="flee"), ARENA, no_draw)
    assert (out.vx, out.vy) == pytest.approx((0.3, 0.0))
    assert out.encounters == 2


# --- Rule 4: free motion -------------------------------------------------------------------------------


def test_free_motion_goes_straight_along_heading_at_v_o() -> None:
    state = target(heading=120.0, vx=0.0, vy=0.0)
    out = decide(state, [], [], TargetParams(speed=0.25), ARENA, no_draw)
    assert (out.vx, out.vy) == pytest.approx((0.25 * -0.5, 0.25 * math.sqrt(3) / 2))
    assert out.heading == 120.0
    assert (out.wx, out.wy, out.timer) == (10.0, 10.0, 0)


def test_free_motion_waypoint_option_steers_to_the_waypoint() -> None:
    state = target(heading=0.0, wx=0.0, wy=5.0, timer=3, encounters=3)
    out = decide(state, [], [], TargetParams(free_motion="waypoint"), ARENA, no_draw)
    assert (out.vx, out.vy) == pytest.approx((0.0, 0.3), abs=1e-12)
    assert out.heading == pytest.approx(90.0)
    assert out.timer == 4
    assert out.encounters == 2
    strict = decide(state, [], [], TargetParams(free_motion="waypoint", counter="strict"), ARENA, no_draw)
    assert strict.encounters == 0


# --- Waypoint steering ------------------------------------------------------------------------------


def test_waypoint_is_redrawn_when_within_reach() -> None:
    # |w - x| = 1.5 <= 1.5: new waypoint from U = (0.75, 0.25): (30 * 0.25, 30 * -0.25) = (7.5, -7.5).
    state = target(wx=1.5, wy=0.0, timer=17)
    out = steer_to_waypoint(state, TargetParams(waypoint_reach=1.5), ARENA, fixed_draws(0.75, 0.25))
    assert (out.wx, out.wy) == pytest.approx((7.5, -7.5))
    assert out.timer == 0
    assert out.heading == pytest.approx(-45.0)
    assert (out.vx, out.vy) == pytest.approx((0.3 / math.sqrt(2), -0.3 / math.sqrt(2)))


def test_waypoint_out_of_reach_is_kept_and_timer_counts() -> None:
    state = target(wx=1.51, wy=0.0, timer=17)
    out = steer_to_waypoint(state, TargetParams(waypoint_reach=1.5), ARENA, no_draw)
    assert (out.wx, out.wy) == (1.51, 0.0)
    assert out.timer == 18
    assert out.heading == pytest.approx(0.0)
    assert (out.vx, out.vy) == pytest.approx((0.3, 0.0))


def test_waypoint_is_redrawn_on_timeout() -> None:
    params = TargetParams(waypoint_timeout=200)
    before = target(timer=199)
    kept = steer_to_waypoint(before, params, ARENA, no_draw)
    assert (kept.wx, kept.wy, kept.timer) == (10.0, 10.0, 200)
    redrawn = steer_to_waypoint(kept, params, ARENA, fixed_draws(0.5, 0.9))
    assert (redrawn.wx, redrawn.wy) == pytest.approx((0.0, 12.0))
    assert redrawn.timer == 0
    assert redrawn.heading == pytest.approx(90.0)


def test_waypoint_steering_has_no_turn_limit() -> None:
    # Heading 0, waypoint straight behind: the new heading is 180 at once.
    out = steer_to_waypoint(target(heading=0.0, wx=-5.0, wy=0.0), TargetParams(), ARENA, no_draw)
    assert abs(out.heading) == pytest.approx(180.0)
    assert (out.vx, out.vy) == pytest.approx((-0.3, 0.0), abs=1e-12)


def test_waypoint_policy_ignores_contacts_and_other_targets() -> None:
    params = TargetParams(policy="waypoint", speed=0.15)
    state = target(wx=0.0, wy=5.0, encounters=0)
    out = decide(state, [(0.5, 0.0), (0.0, 0.4)], [(0.3, 0.0)], params, ARENA, no_draw)
    assert (out.vx, out.vy) == pytest.approx((0.0, 0.15), abs=1e-12)
    assert out.heading == pytest.approx(90.0)
    assert out.encounters == 0
    assert out.timer == 1


def test_waypoint_policy_keeps_steering_whatever_the_counter() -> None:
    params = TargetParams(policy="waypoint", speed=0.15, t_limit=10)
    state = target(wx=0.0, wy=-5.0, encounters=25)
    out = decide(state, [(0.5, 0.0)], [], params, ARENA, no_draw)
    assert (out.vx, out.vy) == pytest.approx((0.0, -0.15), abs=1e-12)


# --- `flee` ---------------------------------------------------------------------------------------


def test_flee_policy_never_escapes() -> None:
    params = TargetParams(policy="flee", t_limit=10, t_evade=30)
    state = target(encounters=50)
    for n in range(1, 41):
        contact = (state.x + 0.5, state.y)
        state = step(state, [contact], [], params, ARENA, no_draw)
        assert (state.vx, state.vy) == pytest.approx((-0.3, 0.0), abs=1e-12), f"step {n}"
        assert state.encounters == 50 + n
        assert state.timer == 0
    free = decide(replace(state, heading=45.0), [], [], params, ARENA, no_draw)
    assert (free.vx, free.vy) == pytest.approx((0.3 / math.sqrt(2), 0.3 / math.sqrt(2)))
    assert free.encounters == 89


# --- Move and walls ------------------------------------------------------------------------------------


def test_move_adds_the_velocity() -> None:
    out = move(target(1.0, 2.0, vx=0.1, vy=-0.2, heading=-63.0), ARENA)
    assert (out.x, out.y) == pytest.approx((1.1, 1.8))
    assert out.heading == -63.0


@pytest.mark.parametrize(
    ("x", "heading", "wall_x", "reflected"),
    [
        (14.9, 30.0, 15.0, 150.0),
        (14.9, -30.0, 15.0, -150.0),
        (-14.9, 150.0, -15.0, 30.0),
        (-14.9, -150.0, -15.0, -30.0),
    ],
)
def test_x_wall_clamps_and_reflects_heading(x: float, heading: float, wall_x: float, reflected: float) -> None:
    state = target(x, 0.0, heading)
    out = move(state, ARENA)
    assert out.x == wall_x
    assert out.y == pytest.approx(0.3 * math.sin(heading * DEG))
    assert out.heading == pytest.approx(reflected)


@pytest.mark.parametrize(
    ("y", "heading", "wall_y", "reflected"),
    [(14.9, 60.0, 15.0, -60.0), (-14.9, -60.0, -15.0, 60.0), (14.9, 90.0, 15.0, -90.0)],
)
def test_y_wall_clamps_and_reflects_heading(y: float, heading: float, wall_y: float, reflected: float) -> None:
    out = move(target(0.0, y, heading), ARENA)
    assert out.y == wall_y
    assert out.heading == pytest.approx(reflected)


def test_corner_reflects_both_ways() -> None:
    # x wall: 45 -> 135; then y wall: 135 -> -135.
    out = move(target(14.9, 14.9, 45.0), ARENA)
    assert (out.x, out.y) == (15.0, 15.0)
    assert out.heading == pytest.approx(-135.0)


def test_after_a_wall_the_target_goes_along_the_reflected_heading() -> None:
    params = TargetParams()
    state = step(target(14.9, 0.0, 30.0), [], [], params, ARENA, no_draw)
    assert state.x == 15.0 and state.heading == pytest.approx(150.0)
    state = step(state, [], [], params, ARENA, no_draw)
    assert state.x == pytest.approx(15.0 + 0.3 * math.cos(150.0 * DEG))
    assert state.y == pytest.approx(0.15 + 0.15)


def test_walls_follow_the_arena_size() -> None:
    out = move(target(3.9, 0.0, 0.0, vx=0.3, vy=0.0), 8.0)
    assert out.x == 4.0
    assert out.heading == pytest.approx(-180.0)  # theta = 0 is not > 0: -180 - 0


# --- Initial state -----------------------------------------------------------------------------------


def test_initial_state() -> None:
    state = initial_state(1.0, -2.0, ARENA, fixed_draws(0.75, 0.25, 0.0))
    assert (state.x, state.y, state.vx, state.vy) == (1.0, -2.0, 0.0, 0.0)
    assert (state.wx, state.wy) == pytest.approx((7.5, -7.5))
    assert state.heading == 180.0  # u = 0 gives the closed end of (-180, 180]
    assert (state.timer, state.encounters) == (0, 0)


def test_initial_heading_never_reaches_minus_180() -> None:
    top = 1.0 - 2.0**-53  # the largest U[0, 1) number
    state = initial_state(0.0, 0.0, ARENA, lambda i: top)
    assert state.heading > -180.0


@given(st.floats(min_value=0.0, max_value=1.0, exclude_max=True), st.floats(0.0, 1.0, exclude_max=True))
def test_initial_heading_and_waypoint_are_in_range(u: float, v: float) -> None:
    state = initial_state(0.0, 0.0, ARENA, fixed_draws(u, v, u))
    assert -180.0 < state.heading <= 180.0
    assert -15.0 <= state.wx <= 15.0 and -15.0 <= state.wy <= 15.0

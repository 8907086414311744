"""Compiled step kernels of the batch simulator (numba), mirroring the pure model line by line.

Each function here restates a function of bob_agent.strategy, bob_target.policy or bob_sim.world in
the same floating-point operation order, so that the batch engine reproduces the reference engine
bit for bit (tests/test_batch_equivalence.py holds them equal). State lives in structured arrays with
the replica as the first axis; replicas run in parallel threads.
"""

import math

import numpy as np
from numba import njit, prange

from bob_sim.engine.jit_random import AGENT, TARGET, stream_id, uniform

AGENT_DTYPE = np.dtype(
    [
        ("x", "f8"), ("y", "f8"), ("vx", "f8"), ("vy", "f8"), ("radius", "f8"), ("tracking", "?"),
        ("has_sighting", "?"), ("sx", "f8"), ("sy", "f8"), ("st", "i8"),
        ("has_attraction", "?"), ("px", "f8"), ("py", "f8"), ("pt", "i8"),
    ]
)  # fmt: skip
TARGET_DTYPE = np.dtype(
    [
        ("x", "f8"), ("y", "f8"), ("heading", "f8"), ("vx", "f8"), ("vy", "f8"), ("wx", "f8"), ("wy", "f8"),
        ("timer", "i8"), ("encounters", "i8"), ("escape_left", "i8"),
    ]
)  # fmt: skip
PARAMS_DTYPE = np.dtype(
    [
        # world
        ("arena", "f8"), ("bound", "f8"), ("rho", "f8"), ("sequential", "?"),
        # agents' common strategy (k and v_max are per agent)
        ("t_mem", "i8"), ("omega", "f8"), ("c", "f8"), ("r_min", "f8"), ("r_max", "f8"),
        ("dr_search", "f8"), ("dr_track", "f8"), ("exponent", "f8"), ("eps", "f8"), ("normalise", "?"),
        # targets
        ("policy", "i8"), ("speed", "f8"), ("t_limit", "i8"), ("t_evade", "i8"), ("d_tt", "f8"),
        ("t_radius", "f8"), ("t_exponent", "f8"), ("t_eps", "f8"), ("strict", "?"), ("free_waypoint", "?"),
        ("reach", "f8"), ("timeout", "i8"),
    ]
)  # fmt: skip
EVASIVE, WAYPOINT, FLEE = 0, 1, 2
DEGREE = math.pi / 180.0
PER_RADIAN = 180.0 / math.pi


@njit(cache=True)
def power(base, exponent):
    n = int(exponent)
    if n != exponent:
        return base**exponent
    result = 1.0
    while n:
        if n & 1:
            result *= base
        base *= base
        n >>= 1
    return result


@njit(cache=True)
def repulsion(x, y, src_x, src_y, count, strength, exponent, eps):
    vx = vy = 0.0
    for q in range(count):
        dx = x - src_x[q]
        dy = y - src_y[q]
        r = max(math.sqrt(dx * dx + dy * dy), eps)
        scale = power(strength / r, exponent) / r
        vx += scale * dx
        vy += scale * dy
    return vx, vy


@njit(cache=True)
def repulsion_strength(radius, count):
    return math.sqrt(math.pi * radius * radius / count)


@njit(cache=True)
def cap_speed(vx, vy, v_max):
    speed = math.sqrt(vx * vx + vy * vy)
    if speed > v_max:
        return v_max * vx / speed, v_max * vy / speed
    return vx, vy


# ---- targets (bob_target.policy) ----


@njit(cache=True)
def set_heading(o, heading, speed):
    o.heading = heading
    radians = heading * DEGREE
    o.vx = speed * math.cos(radians)
    o.vy = speed * math.sin(radians)


@njit(cache=True)
def steer_to_waypoint(o, p, key, m, t):
    dx = o.wx - o.x
    dy = o.wy - o.y
    if math.sqrt(dx * dx + dy * dy) <= p.reach or o.timer >= p.timeout:
        stream = stream_id(TARGET, m)
        o.wx = p.arena * (uniform(key, stream, t, 0) - 0.5)
        o.wy = p.arena * (uniform(key, stream, t, 1) - 0.5)
        o.timer = 0
    else:
        o.timer += 1
    set_heading(o, math.atan2(o.wy - o.y, o.wx - o.x) * PER_RADIAN, p.speed)


@njit(cache=True)
def flee(o, src_x, src_y, count, p):
    strength = repulsion_strength(p.t_radius, count)
    vx, vy = repulsion(o.x, o.y, src_x, src_y, count, strength, p.t_exponent, p.t_eps)
    o.heading = math.atan2(vy, vx) * PER_RADIAN
    o.vx, o.vy = cap_speed(vx, vy, p.speed)
    o.encounters += 1


@njit(cache=True)
def target_decide(o, cx, cy, n_contacts, ox, oy, n_others, p, key, m, t):
    if p.policy == WAYPOINT:
        steer_to_waypoint(o, p, key, m, t)
        return
    if p.policy == EVASIVE and o.encounters >= p.t_limit:
        left = (o.escape_left if o.escape_left != 0 else p.t_evade) - 1
        steer_to_waypoint(o, p, key, m, t)
        o.escape_left = left
        if left == 0:
            o.encounters = 0
        return
    if p.policy == EVASIVE:
        n_near = 0
        for q in range(n_others):
            if (ox[q] - o.x) * (ox[q] - o.x) + (oy[q] - o.y) * (oy[q] - o.y) <= p.d_tt * p.d_tt:
                ox[n_near] = ox[q]
                oy[n_near] = oy[q]
                n_near += 1
        if n_near > 0:
            flee(o, ox, oy, n_near, p)
            return
    if n_contacts > 0:
        flee(o, cx, cy, n_contacts, p)
        return
    encounters = max(o.encounters - 1, 0) if not p.strict else 0
    if p.free_waypoint:
        steer_to_waypoint(o, p, key, m, t)
    else:
        set_heading(o, o.heading, p.speed)
    o.encounters = encounters


@njit(cache=True)
def target_move(o, arena):
    half = arena / 2.0
    x = o.x + o.vx
    y = o.y + o.vy
    heading = o.heading
    if x > half or x < -half:
        x = half if x > half else -half
        heading = 180.0 - heading if heading > 0.0 else -180.0 - heading
    if y > half or y < -half:
        y = half if y > half else -half
        heading = -heading
    o.x = x
    o.y = y
    o.heading = heading


# ---- one step of one replica (bob_sim.engine.reference.ReferenceWorld.step) ----


@njit(cache=True)
def step_targets(agents, targets, p, key, t, scratch_x, scratch_y, tx0, ty0, ox, oy):
    """Phase A: coverage from the agents' start positions, then each target's policy. Returns #covered."""
    n_agents = agents.shape[0]
    n_targets = targets.shape[0]
    rho2 = p.rho * p.rho
    for m in range(n_targets):
        tx0[m] = targets[m].x
        ty0[m] = targets[m].y
    covered = 0
    for m in range(n_targets):
        n_contacts = 0
        for i in range(n_agents):
            dx = tx0[m] - agents[i].x
            dy = ty0[m] - agents[i].y
            if dx * dx + dy * dy <= rho2:
                scratch_x[n_contacts] = agents[i].x
                scratch_y[n_contacts] = agents[i].y
                n_contacts += 1
        if n_contacts > 0:
            covered += 1
        n_others = 0
        for q in range(n_targets):
            if q != m:
                ox[n_others] = tx0[q]
                oy[n_others] = ty0[q]
                n_others += 1
        o = targets[m]
        target_decide(o, scratch_x, scratch_y, n_contacts, ox, oy, n_others, p, key, m, t)
        target_move(o, p.arena)
    return covered


@njit(cache=True)
def perceive_all(agents, targets, p, t):
    """Phase B: count recorded modes, adopt the nearest detected target, expire memory."""
    rho2 = p.rho * p.rho
    tracking = 0
    for i in range(agents.shape[0]):
        a = agents[i]
        if a.tracking:
            tracking += 1
        best = -1
        best_d2 = 0.0
        for m in range(targets.shape[0]):
            dx = a.x - targets[m].x
            dy = a.y - targets[m].y
            if dx * dx + dy * dy <= rho2:
                ex = targets[m].x - a.x
                ey = targets[m].y - a.y
                d2 = ex * ex + ey * ey
                if best < 0 or d2 < best_d2:
                    best = m
                    best_d2 = d2
        if best >= 0:
            a.has_sighting = True
            a.sx = targets[best].x
            a.sy = targets[best].y
            a.st = t
            a.has_attraction = True
            a.px = a.sx
            a.py = a.sy
            a.pt = t
            a.tracking = True
        if a.has_sighting and t - a.st > p.t_mem:
            a.has_sighting = False
        if a.has_attraction and t - a.pt > p.t_mem:
            a.has_attraction = False
            a.tracking = False
    return tracking


@njit(cache=True)
def nearest_neighbours(i, snap_x, snap_y, k, order, order_d2):
    """Sort `order` (the other agents, in last step's order) by (squared distance, index); k nearest first.

    Agents move little per step, so last step's order is nearly sorted and the insertion sort does
    few shifts. The result depends only on the positions, never on the order it started from.
    """
    for q in range(order.shape[0]):
        j = order[q]
        dx = snap_x[j] - snap_x[i]
        dy = snap_y[j] - snap_y[i]
        order_d2[q] = dx * dx + dy * dy
    for q in range(1, order.shape[0]):
        d2 = order_d2[q]
        j = order[q]
        slot = q
        while slot > 0 and (order_d2[slot - 1] > d2 or (order_d2[slot - 1] == d2 and order[slot - 1] > j)):
            order_d2[slot] = order_d2[slot - 1]
            order[slot] = order[slot - 1]
            slot -= 1
        order_d2[slot] = d2
        order[slot] = j
    return k


@njit(cache=True)
def decide_and_move(i, a, k, v_max, snap, order, order_d2, nb_x, nb_y, p, key, t):
    """Phases C and D for agent i, reading neighbours from the snapshot arrays."""
    snap_x, snap_y, snap_hs, snap_sx, snap_sy, snap_st = snap
    n = nearest_neighbours(i, snap_x, snap_y, k, order, order_d2)
    # C.2: one-hop sharing of neighbours' own sightings.
    found = False
    newest_t = 0
    newest_x = newest_y = 0.0
    for q in range(n):
        j = order[q]
        nb_x[q] = snap_x[j]
        nb_y[q] = snap_y[j]
        if snap_hs[j] and (not found or snap_st[j] > newest_t):
            found = True
            newest_t = snap_st[j]
            newest_x = snap_sx[j]
            newest_y = snap_sy[j]
    if found and (not a.has_sighting or newest_t > a.st):
        a.has_attraction = True
        a.px, a.py, a.pt = newest_x, newest_y, newest_t
        a.has_sighting = False
        a.tracking = True
    elif a.has_sighting:
        a.has_attraction = True
        a.px, a.py, a.pt = a.sx, a.sy, a.st
        a.tracking = True
    else:
        a.has_attraction = False
        a.tracking = False
    # C.3: attraction velocity.
    ax = p.omega * a.vx
    ay = p.omega * a.vy
    if a.has_attraction:
        r = uniform(key, stream_id(AGENT, i), t, 0)
        ax = p.omega * a.vx + p.c * r * (a.px - a.x)
        ay = p.omega * a.vy + p.c * r * (a.py - a.y)
    # C.4: adaptive repulsion.
    radius = a.radius
    if not a.tracking and radius < p.r_max:
        radius = radius + p.dr_search
    elif a.tracking and radius > p.r_min:
        radius = radius - p.dr_track
    strength = repulsion_strength(radius, k)
    rx, ry = repulsion(a.x, a.y, nb_x, nb_y, n, strength, p.exponent, p.eps)
    # D: speed rule, move, wall clamp (the stored velocity is not clamped).
    vx = ax + rx
    vy = ay + ry
    if p.normalise:
        speed = math.sqrt(vx * vx + vy * vy)
        if speed > 0.0:
            vx, vy = v_max * vx / speed, v_max * vy / speed
    else:
        vx, vy = cap_speed(vx, vy, v_max)
    a.vx = vx
    a.vy = vy
    a.radius = radius
    a.x = min(max(a.x + vx, -p.bound), p.bound)
    a.y = min(max(a.y + vy, -p.bound), p.bound)


@njit(cache=True)
def step_replica(agents, targets, order, agent_k, agent_vmax, p, key, t, work):
    """One whole step of one replica; returns (#targets covered, #agents tracking as recorded).

    `order[i]` holds the other agents sorted by distance from agent i (kept from step to step).
    """
    snap_x, snap_y, snap_hs, snap_sx, snap_sy, snap_st, order_d2, nb_x, nb_y, tx0, ty0, ox, oy = work
    covered = step_targets(agents, targets, p, key, t, nb_x, nb_y, tx0, ty0, ox, oy)
    tracking = perceive_all(agents, targets, p, t)
    n_agents = agents.shape[0]
    for j in range(n_agents):
        snap_x[j] = agents[j].x
        snap_y[j] = agents[j].y
        snap_hs[j] = agents[j].has_sighting
        snap_sx[j] = agents[j].sx
        snap_sy[j] = agents[j].sy
        snap_st[j] = agents[j].st
    snap = (snap_x, snap_y, snap_hs, snap_sx, snap_sy, snap_st)
    for i in range(n_agents):
        a = agents[i]
        decide_and_move(i, a, agent_k[i], agent_vmax[i], snap, order[i], order_d2, nb_x, nb_y, p, key, t)
        if p.sequential:
            snap_x[i] = a.x
            snap_y[i] = a.y
            snap_hs[i] = a.has_sighting
    return covered, tracking


@njit(cache=True)
def make_work(n_agents, n_targets):
    n = max(n_agents, 1)
    return (
        np.empty(n), np.empty(n), np.empty(n, np.bool_), np.empty(n), np.empty(n), np.empty(n, np.int64),
        np.empty(n), np.empty(n), np.empty(n),
        np.empty(n_targets), np.empty(n_targets), np.empty(n_targets), np.empty(n_targets),
    )  # fmt: skip


@njit(cache=True, parallel=True)
def advance(agents, targets, order, agent_k, agent_vmax, params, keys, t0, steps, window, win_covered, win_tracking):
    """Run steps t0+1 .. t0+steps of every replica, adding counts into the window series.

    `params` is a one-element PARAMS_DTYPE array (a bare record cannot enter a parallel loop).
    """
    for r in prange(agents.shape[0]):
        p = params[0]
        work = make_work(agents.shape[1], targets.shape[1])
        for s in range(steps):
            t = t0 + 1 + s
            covered, tracking = step_replica(agents[r], targets[r], order[r], agent_k, agent_vmax, p, keys[r], t, work)
            w = (t - 1) // window
            win_covered[r, w] += covered
            win_tracking[r, w] += tracking

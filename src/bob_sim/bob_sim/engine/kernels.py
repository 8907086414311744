"""Compiled step kernels of the batch simulator (numba), mirroring the pure model line by line.

The scalar helpers of the pure model (bob_interfaces.geometry, bob_target.policy) are compiled as
they are; the rest restates bob_agent.strategy, bob_target.policy and bob_sim.world in the same
floating-point operation order, so that the batch engine reproduces the reference engine bit for bit
(tests/test_batch_equivalence.py holds them equal). State lives in structured arrays with the
replica as the first axis; replicas run in parallel threads. benchmarks/profile_step.py times the
phases of a step.
"""

import math

import numpy as np
from numba import prange

from bob_interfaces import geometry
from bob_sim.engine.compiled import compiled
from bob_sim.engine.jit_random import AGENT, TARGET, stream_id, uniform
from bob_target import policy
from bob_target.policy import PER_RADIAN

AGENT_DTYPE = np.dtype(
    [
        ("x", "f8"), ("y", "f8"), ("vx", "f8"), ("vy", "f8"), ("radius", "f8"), ("tracking", "?"),
        ("has_sighting", "?"), ("sx", "f8"), ("sy", "f8"), ("st", "i8"),
        ("has_attraction", "?"), ("px", "f8"), ("py", "f8"), ("pt", "i8"), ("kappa", "f8"), ("engagement", "f8"),
        ("in_sight", "f8"),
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
        # the sea (docs/model.md section 9; radio_range < 0: unlimited) and the adaptive k (bob_sim.engine.sea)
        ("radio_range", "f8"), ("loss", "f8"), ("max_age", "i8"), ("pose_sigma", "f8"), ("p_detect", "f8"),
        ("detect_sigma", "f8"), ("adapt", "?"), ("adapt_target", "f8"), ("adapt_rate", "f8"), ("adapt_gain", "f8"),
        ("adapt_per_target", "f8"), ("adapt_separation", "f8"), ("anchored", "?"), ("adapt_k_ref", "f8"),
        ("adapt_k_fall", "f8"), ("adapt_band", "f8"), ("k_max", "i8"),
        # docs/SPLIT-K.md: the repulsion neighbour count (0: k_i) and the symmetric network
        ("k_repulsion", "i8"), ("symmetric", "?"),
    ]
)  # fmt: skip
EVASIVE, WAYPOINT, FLEE = 0, 1, 2
NO_SIGHTING = -1  # the snapshot's sighting time of an agent without one (real times are >= 1)
UNROLLED_EXPONENT = 6.0  # the model's d: repulsion passes it as a constant, so power() compiles to 3 products

# The pure model's scalar helpers, compiled as written (power is inlined where it is called).
power = compiled(inline="always")(geometry.power)
repulsion_strength = compiled()(geometry.repulsion_strength)
cap_speed = compiled()(geometry.cap_speed)
heading_velocity = compiled()(policy.heading_velocity)
reflect = compiled()(policy.reflect)
uniform_point = compiled()(policy.uniform_point)


@compiled(inline="always")
def _repulsion(x, y, src_x, src_y, index, count, strength, exponent, eps, known_d2):
    vx = vy = 0.0
    if known_d2 is None:
        for q in range(count):
            j = index[q]
            dx = x - src_x[j]
            dy = y - src_y[j]
            r = max(math.sqrt(dx * dx + dy * dy), eps)
            scale = power(strength / r, exponent) / r
            vx += scale * dx
            vy += scale * dy
        return vx, vy
    for q in range(count):  # apart from the sums, so that it vectorises: sqrt and division 4 at a time
        r = max(math.sqrt(known_d2[q]), eps)
        known_d2[q] = power(strength / r, exponent) / r
    for q in range(count):  # in source order: the sums are the reference's, bit for bit
        j = index[q]
        vx += known_d2[q] * (x - src_x[j])
        vy += known_d2[q] * (y - src_y[j])
    return vx, vy


@compiled(inline="always")
def repulsion(x, y, src_x, src_y, index, count, strength, exponent, eps, known_d2=None):
    """geometry.repulsion from the sources (src_x[j], src_y[j]) for j in index[:count], in that order.

    `known_d2[q]`, when given, is source q's squared distance as already computed (the same bits). It is
    used up: overwritten with source q's scale, computed for all sources first in a loop of its own
    (1.36x the whole step, scripts/bench.py; README, "The batch simulator").
    """
    if exponent == UNROLLED_EXPONENT:
        return _repulsion(x, y, src_x, src_y, index, count, strength, UNROLLED_EXPONENT, eps, known_d2)
    return _repulsion(x, y, src_x, src_y, index, count, strength, exponent, eps, known_d2)


# ---- targets (bob_target.policy) ----


@compiled()
def set_heading(o, heading, speed):
    o.heading = heading
    o.vx, o.vy = heading_velocity(heading, speed)


@compiled()
def steer_to_waypoint(o, p, key, m, t):
    dx = o.wx - o.x
    dy = o.wy - o.y
    if math.sqrt(dx * dx + dy * dy) <= p.reach or o.timer >= p.timeout:
        stream = stream_id(TARGET, m)
        o.wx, o.wy = uniform_point(uniform(key, stream, t, 0), uniform(key, stream, t, 1), p.arena)
        o.timer = 0
    else:
        o.timer += 1
    set_heading(o, math.atan2(o.wy - o.y, o.wx - o.x) * PER_RADIAN, p.speed)


@compiled()
def flee(o, src_x, src_y, index, count, p):
    strength = repulsion_strength(p.t_radius, count)
    vx, vy = repulsion(o.x, o.y, src_x, src_y, index, count, strength, p.t_exponent, p.t_eps)
    o.heading = math.atan2(vy, vx) * PER_RADIAN
    o.vx, o.vy = cap_speed(vx, vy, p.speed)
    o.encounters += 1


@compiled()
def target_decide(o, m, agent_x, agent_y, contact, n_contacts, tx0, ty0, near, p, key, t):
    """Rules 1-4 for target m; contacts are agent_x/y[contact[:n_contacts]], tx0/ty0 all start positions."""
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
        for q in range(tx0.shape[0]):
            if q != m and (tx0[q] - o.x) * (tx0[q] - o.x) + (ty0[q] - o.y) * (ty0[q] - o.y) <= p.d_tt * p.d_tt:
                near[n_near] = q
                n_near += 1
        if n_near > 0:
            flee(o, tx0, ty0, near, n_near, p)
            return
    if n_contacts > 0:
        flee(o, agent_x, agent_y, contact, n_contacts, p)
        return
    encounters = max(o.encounters - 1, 0) if not p.strict else 0
    if p.free_waypoint:
        steer_to_waypoint(o, p, key, m, t)
    else:
        set_heading(o, o.heading, p.speed)
    o.encounters = encounters


# ---- one step of one replica (bob_sim.engine.reference.ReferenceWorld.step) ----


@compiled()
def step_targets(targets, snap_x, snap_y, p, key, t, contact, tx0, ty0, near):
    """Phase A: coverage from the agents' start positions (snap), then each target's policy. Returns #covered."""
    rho2 = p.rho * p.rho
    for m in range(targets.shape[0]):
        tx0[m] = targets[m].x
        ty0[m] = targets[m].y
    covered = 0
    for m in range(targets.shape[0]):
        n_contacts = 0
        for i in range(snap_x.shape[0]):
            dx = tx0[m] - snap_x[i]
            dy = ty0[m] - snap_y[i]
            if dx * dx + dy * dy <= rho2:
                contact[n_contacts] = i
                n_contacts += 1
        if n_contacts > 0:
            covered += 1
        o = targets[m]
        target_decide(o, m, snap_x, snap_y, contact, n_contacts, tx0, ty0, near, p, key, t)
        o.x, o.y, o.heading = reflect(o.x, o.y, o.vx, o.vy, o.heading, p.arena / 2.0)
    return covered


@compiled()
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
        expire_memory(a, p, t)
    return tracking


@compiled(inline="always")
def expire_memory(a, p, t):
    """B.3: a sighting or attraction older than t_mem is cleared; without an attraction the agent searches."""
    if a.has_sighting and t - a.st > p.t_mem:
        a.has_sighting = False
    if a.has_attraction and t - a.pt > p.t_mem:
        a.has_attraction = False
        a.tracking = False


@compiled(inline="always")
def insert(nbr, nbr_d2, slot, j, d2):
    """Put (d2, j) into the list nbr[:slot + 1], sorted by (d2, index), that holds nbr[:slot] sorted."""
    while slot > 0 and (nbr_d2[slot - 1] > d2 or (nbr_d2[slot - 1] == d2 and nbr[slot - 1] > j)):
        nbr_d2[slot] = nbr_d2[slot - 1]
        nbr[slot] = nbr[slot - 1]
        slot -= 1
    nbr_d2[slot] = d2
    nbr[slot] = j


@compiled(inline="always")
def resort(nbr, nbr_d2, k, d2_from_i):
    """nbr[:k] sorted by their distances d2_from_i, by (squared distance, index), with those into nbr_d2[:k].

    The list is nearly sorted (last step's order): the largest entry so far is kept in registers, so an
    entry in order costs one comparison and no reload, and only one out of order is inserted.
    """
    top_d2, top = -math.inf, -1
    for q in range(k):
        j = nbr[q]
        d2 = d2_from_i[j]
        if top_d2 > d2 or (top_d2 == d2 and top > j):
            insert(nbr, nbr_d2, q, j, d2)  # the largest stays the one before
        else:
            nbr_d2[q] = d2
            top_d2, top = d2, j


@compiled(inline="always")
def squared_distance(snap_x, snap_y, i, j):
    dx = snap_x[j] - snap_x[i]
    dy = snap_y[j] - snap_y[i]
    return dx * dx + dy * dy


@compiled(inline="always")
def distances_from(i, snap_x, snap_y, dist2):
    """Agent i's row and column of the squared-distance table (the same bits both ways)."""
    for j in range(snap_x.shape[0]):
        d2 = squared_distance(snap_x, snap_y, i, j)
        dist2[i, j] = d2
        dist2[j, i] = d2


@compiled(inline="always")
def nearest_neighbours(i, d2_from_i, k, nbr, nbr_d2, listed):
    """The k other agents nearest to agent i, by (squared distance, index), into nbr[:k]; returns their count.

    d2_from_i[j] is the squared distance from agent i to agent j. nbr[:k] comes in holding any k
    distinct other agents: last step's neighbours, nearly the answer. Sorted by their new distances,
    they are the answer unless some other agent is now nearer than the k-th of them; one branch-free
    count of the agents no farther than the k-th tells, and only then are the nearer ones inserted
    (`listed`, all False between calls, marks the list's members). The result depends only on the
    distances. A filter
    on the candidates (a radio range) would be one more condition in the count and the insertion,
    and fewer than k heard would end the list early.
    """
    resort(nbr, nbr_d2, k, d2_from_i)
    worst = nbr_d2[k - 1]
    within = 0  # agents other than i no farther than the k-th: k, unless one came nearer or ties it
    for j in range(d2_from_i.shape[0]):
        within += d2_from_i[j] <= worst
    within -= d2_from_i[i] <= worst
    if within > k:  # insert each one not listed yet that is nearer by (d2, index): a tie may not be
        for q in range(k):
            listed[nbr[q]] = True
        for j in range(d2_from_i.shape[0]):
            d2 = d2_from_i[j]
            if (j != i) & (not listed[j]) & ((d2 < nbr_d2[k - 1]) | ((d2 == nbr_d2[k - 1]) & (j < nbr[k - 1]))):
                insert(nbr, nbr_d2, k - 1, j, d2)
        listed[:] = False
    return k


@compiled(inline="always")
def repulsion_k(k, p):
    """How many of an agent's nearest neighbours repel (bob_agent.params.AgentParams.repulsion_k)."""
    return k if p.k_repulsion == 0 else p.k_repulsion


@compiled(inline="always")
def listed_k(k, p):
    """How many nearest neighbours an agent's list holds: enough to share with and to repel from."""
    return max(k, repulsion_k(k, p))


@compiled(inline="always")
def symmetric_neighbours(i, d2_from_i, row, nbr, agent_k, k, heard, heard_d2, listed):
    """bob_agent.strategy.symmetric_neighbours: the k nearest of agent i (row[:k]) and every agent j that has
    i among its own agent_k[j] nearest (nbr[j]), into heard[:n] by (squared distance, index); returns n."""
    for q in range(k):
        listed[row[q]] = True
    n = 0
    for j in range(d2_from_i.shape[0]):
        member = listed[j]
        if not member and j != i:
            for q in range(agent_k[j]):
                if nbr[j, q] == i:
                    member = True
                    break
        if member:
            insert(heard, heard_d2, n, j, d2_from_i[j])
            n += 1
    for q in range(k):
        listed[row[q]] = False
    return n


@compiled(inline="always")
def share(a, nbr, n, snap_st, snap_sx, snap_sy):
    """C.2: one-hop sharing of the n neighbours' own sightings (the first holder of the newest wins).

    Sets the attraction and the mode.
    """
    newest_t = NO_SIGHTING
    holder = 0
    for q in range(n):
        j = nbr[q]
        if snap_st[j] > newest_t:
            newest_t = snap_st[j]
            holder = j
    if newest_t != NO_SIGHTING and (not a.has_sighting or newest_t > a.st):
        a.has_attraction = True
        a.px, a.py, a.pt = snap_sx[holder], snap_sy[holder], newest_t
        a.has_sighting = False
        a.tracking = True
    elif a.has_sighting:
        a.has_attraction = True
        a.px, a.py, a.pt = a.sx, a.sy, a.st
        a.tracking = True
    else:
        a.has_attraction = False
        a.tracking = False


@compiled(inline="always")
def attraction_velocity(i, a, p, key, t):
    """C.3: omega * v, plus c * r * (p_att - x) with this step's draw r when there is an attraction."""
    ax = p.omega * a.vx
    ay = p.omega * a.vy
    if a.has_attraction:
        r = uniform(key, stream_id(AGENT, i), t, 0)
        ax = p.omega * a.vx + p.c * r * (a.px - a.x)
        ay = p.omega * a.vy + p.c * r * (a.py - a.y)
    return ax, ay


@compiled(inline="always")
def repulsion_velocity(a, k, nbr, nbr_d2, n, snap_x, snap_y, p):
    """C.4: the adapted radius and the repulsion from the n neighbours (their squared distances nbr_d2[:n]
    are used up)."""
    radius = a.radius
    if not a.tracking and radius < p.r_max:
        radius = radius + p.dr_search
    elif a.tracking and radius > p.r_min:
        radius = radius - p.dr_track
    strength = repulsion_strength(radius, k)
    rx, ry = repulsion(a.x, a.y, snap_x, snap_y, nbr, n, strength, p.exponent, p.eps, nbr_d2)
    return radius, rx, ry


@compiled(inline="always")
def move(a, vx, vy, radius, v_max, p):
    """D: speed rule, move, wall clamp (the stored velocity is not clamped)."""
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


@compiled(inline="always")
def snapshot_sighting(j, a, snap_st, snap_sx, snap_sy):
    snap_st[j] = a.st if a.has_sighting else NO_SIGHTING
    snap_sx[j] = a.sx
    snap_sy[j] = a.sy


@compiled(inline="always")
def act(i, a, kr, row, heard, n, v_max, snap, p, key, t):
    """C and D for agent i: share with heard[:n], attraction, repulsion from its kr nearest (row, whose
    squared distances are in the snapshot's nbr_d2), move."""
    snap_x, snap_y, snap_st, snap_sx, snap_sy, nbr_d2 = snap
    share(a, heard, n, snap_st, snap_sx, snap_sy)
    ax, ay = attraction_velocity(i, a, p, key, t)
    radius, rx, ry = repulsion_velocity(a, kr, row, nbr_d2, kr, snap_x, snap_y, p)
    move(a, ax + rx, ay + ry, radius, v_max, p)


@compiled(_nrt=False)  # a call of its own, which keeps the plain model's loop small (as step_replica)
def act_all_with_options(agents, nbr, agent_k, agent_vmax, p, key, t, work):
    """Every agent's C and D under the options that change the neighbours or the order: a repulsion count of
    its own (agent.k_repulsion), the symmetric network, sequential updates."""
    snap_x, snap_y, snap_st, snap_sx, snap_sy, dist2, nbr_d2, listed = work[:8]
    heard, heard_d2 = work[12], work[13]
    snap = (snap_x, snap_y, snap_st, snap_sx, snap_sy, nbr_d2)
    if p.symmetric:  # every agent's neighbours first: who has agent i among its k nearest
        for i in range(agents.shape[0]):
            nearest_neighbours(i, dist2[i], listed_k(agent_k[i], p), nbr[i], nbr_d2, listed)
    for i in range(agents.shape[0]):
        a = agents[i]
        k = agent_k[i]
        kr = repulsion_k(k, p)
        row = nbr[i]
        if p.symmetric:
            for q in range(kr):
                nbr_d2[q] = dist2[i, row[q]]
            n = symmetric_neighbours(i, dist2[i], row, nbr, agent_k, k, heard, heard_d2, listed)
            act(i, a, kr, row, heard, n, agent_vmax[i], snap, p, key, t)
        else:
            nearest_neighbours(i, dist2[i], listed_k(k, p), row, nbr_d2, listed)
            act(i, a, kr, row, row, k, agent_vmax[i], snap, p, key, t)
        if p.sequential:
            snap_x[i] = a.x
            snap_y[i] = a.y
            snapshot_sighting(i, a, snap_st, snap_sx, snap_sy)
            distances_from(i, snap_x, snap_y, dist2)


# A step allocates nothing, so it runs without numba's reference counting (_nrt=False): with it, every
# array handed to an inlined phase function was counted up and down once per agent, atomically, which
# cost about a third of the step (benchmarks/profile_step.py). It is inlined into run_replica's loop:
# called instead, the code loaded from numba's cache ran about 5% slower than the same code compiled
# in the process; inlined, both run alike (README, "The batch simulator").
@compiled(_nrt=False, inline="always")
def step_replica(agents, targets, nbr, agent_k, agent_vmax, p, key, t, work):
    """One whole step of one replica; returns (#targets covered, #agents tracking as recorded).

    `nbr[i]` holds agent i's neighbours, nearest first (kept from step to step: the next search's start).
    The paper's model (none of the options of act_all_with_options) runs a loop of its own, free of their
    branches: with resort(), 1.07x the step before (README, "The batch simulator").
    """
    snap_x, snap_y, snap_st, snap_sx, snap_sy, dist2, nbr_d2, listed = work[:8]
    for j in range(agents.shape[0]):
        snap_x[j] = agents[j].x
        snap_y[j] = agents[j].y
    for i in range(agents.shape[0]):  # the table of squared distances (sequential order updates it per agent)
        for j in range(agents.shape[0]):
            dist2[i, j] = squared_distance(snap_x, snap_y, i, j)
    covered = step_targets(targets, snap_x, snap_y, p, key, t, work[8], work[9], work[10], work[11])
    tracking = perceive_all(agents, targets, p, t)
    for j in range(agents.shape[0]):
        snapshot_sighting(j, agents[j], snap_st, snap_sx, snap_sy)
    if p.symmetric or p.sequential or p.k_repulsion != 0:
        act_all_with_options(agents, nbr, agent_k, agent_vmax, p, key, t, work)
        return covered, tracking
    snap = (snap_x, snap_y, snap_st, snap_sx, snap_sy, nbr_d2)
    for i in range(agents.shape[0]):
        a = agents[i]
        k = agent_k[i]
        row = nbr[i]
        nearest_neighbours(i, dist2[i], k, row, nbr_d2, listed)
        act(i, a, k, row, row, k, agent_vmax[i], snap, p, key, t)
    return covered, tracking


@compiled()
def make_work(n_agents, n_targets, k_max):
    """Per-replica scratch of a step.

    The agents' snapshot and squared-distance table, neighbour distances and marks, contacts, targets' starts,
    the symmetric network's neighbours and their distances.
    """
    return (
        np.empty(n_agents), np.empty(n_agents), np.empty(n_agents, np.int64), np.empty(n_agents),
        np.empty(n_agents), np.empty((n_agents, n_agents)), np.empty(k_max), np.zeros(n_agents, np.bool_),
        np.empty(n_agents, np.int64), np.empty(n_targets), np.empty(n_targets), np.empty(n_targets, np.int64),
        np.empty(n_agents, np.int64), np.empty(n_agents),
    )  # fmt: skip


@compiled(parallel=True)
def advance(agents, targets, nbr, agent_k, agent_vmax, params, keys, t0, steps, window, win_covered, win_tracking):
    """Run steps t0+1 .. t0+steps of every replica, adding counts into the window series.

    `params` is a one-element PARAMS_DTYPE array (a bare record cannot enter a parallel loop).
    """
    for r in prange(agents.shape[0]):
        work = make_work(agents.shape[1], targets.shape[1], nbr.shape[2])
        run_replica(agents[r], targets[r], nbr[r], agent_k, agent_vmax, params[0], keys[r], t0, steps, window,
                    win_covered[r], win_tracking[r], work)  # fmt: skip


@compiled(_nrt=False)
def run_replica(agents, targets, nbr, agent_k, agent_vmax, p, key, t0, steps, window, win_covered, win_tracking, work):
    """Steps t0+1 .. t0+steps of one replica, adding its counts into its window series."""
    for s in range(steps):
        t = t0 + 1 + s
        covered, tracking = step_replica(agents, targets, nbr, agent_k, agent_vmax, p, key, t, work)
        w = (t - 1) // window
        win_covered[w] += covered
        win_tracking[w] += tracking

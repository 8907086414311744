"""The batch engine's step when the sea is not ideal (docs/model.md section 9) or the agents adapt their k.

The compiled twin of bob_sim.world.sensing (noisy poses, missed and noisy detections), bob_sim.world.link
(range, loss, delay) and bob_agent.buoy (beacons held for max_age, the adaptive k), in the same
floating-point operation order, reusing the ideal step's phase helpers (bob_sim.engine.kernels).

A step's beacons are one float table of FIELDS x sender. With a delay or held beacons (max_age > 0) they
go through tables of FIELDS x recipient x sender: `held`, each recipient's newest beacon of each sender,
and `flight`, one such table per arrival step (a ring of delay + 1). An agent's record holds its
perceived position from phase B to its decision, and its true position otherwise.
"""

import math

import numpy as np
from numba import prange

from bob_interfaces import randomness
from bob_sim.engine.compiled import compiled
from bob_sim.engine.jit_random import AGENT_NOISE, LINK, stream_at, stream_id, uniform_at
from bob_sim.engine.kernels import (
    NO_SIGHTING,
    attraction_velocity,
    expire_memory,
    insert,
    listed_k,
    move,
    nearest_neighbours,
    repulsion_k,
    repulsion_velocity,
    share,
    snapshot_sighting,
    squared_distance,
    step_targets,
)
from bob_sim.engine.kernels import make_work as ideal_work

normal_pair = compiled()(randomness.normal_pair)

# The fields of a beacon in a table: its step (NONE: no beacon), the sender's perceived position, its
# own sighting (time NO_SIGHTING: none) and the mode it recorded at the step's start.
STEP, X, Y, ST, SX, SY, MODE = range(7)
FIELDS = 7
NONE = -1.0
BOUND_MARGIN = 2.0  # the next step's guess of an agent's k-th squared distance: twice this step's


@compiled(inline="always")
def noisy(x, y, sigma, start, draw):
    """(x, y) plus N(0, sigma^2) noise per axis from draws `draw` and `draw + 1` of the stream and step that
    `start` (jit_random.stream_at) stands for; the same point at sigma 0."""
    if sigma == 0.0:
        return x, y
    nx, ny = normal_pair(uniform_at(start, draw), uniform_at(start, draw + 1))
    return x + sigma * nx, y + sigma * ny


@compiled(_nrt=False)
def perceive(agents, targets, true_x, true_y, recorded, p, key, t):
    """Phase B through the sensors: each agent perceives its pose and the targets it detects (within rho
    of its true position), adopts the nearest by perceived distance and expires memory; #tracking recorded."""
    rho2 = p.rho * p.rho
    tracking = 0
    for i in range(agents.shape[0]):
        a = agents[i]
        recorded[i] = a.tracking
        tracking += a.tracking
        start = stream_at(key, stream_id(AGENT_NOISE, i), t)  # once: it serves all of the agent's draws
        a.x, a.y = noisy(true_x[i], true_y[i], p.pose_sigma, start, 0)
        best = -1
        best_d2 = best_x = best_y = 0.0
        for m in range(targets.shape[0]):
            dx = true_x[i] - targets[m].x
            dy = true_y[i] - targets[m].y
            if dx * dx + dy * dy > rho2:
                continue
            if p.p_detect < 1.0 and uniform_at(start, 2 + 3 * m) >= p.p_detect:
                continue
            sx, sy = noisy(targets[m].x, targets[m].y, p.detect_sigma, start, 3 + 3 * m)
            ex = sx - a.x
            ey = sy - a.y
            d2 = ex * ex + ey * ey
            if best < 0 or d2 < best_d2:
                best, best_d2, best_x, best_y = m, d2, sx, sy
        if best >= 0:
            a.has_sighting = a.has_attraction = a.tracking = True
            a.sx, a.sy, a.st = best_x, best_y, t
            a.px, a.py, a.pt = best_x, best_y, t
        expire_memory(a, p, t)
    return tracking


@compiled(_nrt=False)
def beacons_now(agents, recorded, t, now):
    """Phase C's beacons of step t, one column per sender in `now`: its perceived position, its own
    sighting and the mode it recorded at the step's start."""
    for j in range(agents.shape[0]):
        a = agents[j]
        now[STEP, j] = t
        now[X, j], now[Y, j] = a.x, a.y
        now[ST, j] = a.st if a.has_sighting else NO_SIGHTING
        now[SX, j], now[SY, j] = a.sx, a.sy
        now[MODE, j] = recorded[j]


@compiled(inline="always")
def hear(i, true_x, true_y, p, key, t, steps):
    """Which beacons of step t reach recipient i (in range by true positions, and not lost by its LINK
    draws): steps[j] = t for each sender j heard, NONE for the others and for i itself. Returns the start of
    i's LINK stream at t, whose odd draws are the delays."""
    start = stream_at(key, stream_id(LINK, i), t)
    for j in range(steps.shape[0]):
        heard = j != i
        if heard and p.radio_range >= 0.0:
            dx = true_x[j] - true_x[i]
            dy = true_y[j] - true_y[i]
            heard = dx * dx + dy * dy <= p.radio_range * p.radio_range
        if heard and p.loss > 0.0:
            heard = not uniform_at(start, 2 * j) < p.loss
        steps[j] = t if heard else NONE
    return start


@compiled(_nrt=False)
def deliver(now, true_x, true_y, held, flight, p, key, t, steps):
    """Phase C's radio with held or delayed beacons: each beacon heard goes into the recipient's held table,
    or with a delay (its LINK draw) into the table of its arrival step; then what arrives at step t is held
    (the newest of a sender wins)."""
    n = now.shape[1]
    slots = flight.shape[0]
    for i in range(n):
        start = hear(i, true_x, true_y, p, key, t, steps)
        for j in range(n):
            if steps[j] == NONE:
                continue
            # without a delay it arrives now, the newest of its sender
            table = held if slots == 1 else flight[(t + int(uniform_at(start, 2 * j + 1) * slots)) % slots]
            for f in range(FIELDS):
                table[f, i, j] = now[f, j]
    if slots == 1:
        return
    arriving = flight[t % slots]
    for i in range(n):
        for j in range(n):
            if arriving[STEP, i, j] > held[STEP, i, j]:
                for f in range(FIELDS):
                    held[f, i, j] = arriving[f, i, j]
            arriving[STEP, i, j] = NONE


@compiled(inline="always")
def counts_as_new(sx, sy, seen_x, seen_y, count, separation):
    """strategy.targets_in_sight: a sighting is a further target unless within `separation` of one counted."""
    for q in range(count):
        dx = sx - seen_x[q]
        dy = sy - seen_y[q]
        if not dx * dx + dy * dy > separation * separation:
            return False
    return True


@compiled(inline="always")
def usable(a, steps, beacons, p, t, seen_st, seen_x, seen_y, cand, d2_of):
    """The beacons an agent holds at most max_age old (older ones are forgotten: their steps set to NONE):
    steps[j] is the step of sender j's beacon, beacons[:, j] the beacon. Their senders go into cand[:m] in
    sender order, their squared perceived distances into d2_of (inf for the others); a held sighting older
    than t_mem reads as none in seen_st. Returns (m, how many of them recorded tracking, how many targets
    they and the agent have in sight now)."""
    x, y = a.x, a.y
    m = engaged = in_sight = 0
    if a.has_sighting and a.st == t:
        seen_x[0], seen_y[0] = a.sx, a.sy
        in_sight = 1
    for j in range(steps.shape[0]):
        step = steps[j]
        if step == NONE:
            d2_of[j] = math.inf
            continue
        if t - step > p.max_age:
            steps[j] = NONE
            d2_of[j] = math.inf
            continue
        engaged += beacons[MODE, j] != 0.0
        st = beacons[ST, j]
        seen_st[j] = st if st != NO_SIGHTING and t - st <= p.t_mem else NO_SIGHTING
        if seen_st[j] == step and counts_as_new(
            beacons[SX, j], beacons[SY, j], seen_x, seen_y, in_sight, p.adapt_separation
        ):
            seen_x[in_sight], seen_y[in_sight] = beacons[SX, j], beacons[SY, j]
            in_sight += 1
        dx = beacons[X, j] - x
        dy = beacons[Y, j] - y
        cand[m] = j
        d2_of[j] = dx * dx + dy * dy
        m += 1
    return m, engaged, in_sight


@compiled(inline="always")
def nearer(d2, j, than_d2, than):
    """Whether (d2, j) comes before (than_d2, than): nearer, or as near with a lower index."""
    return d2 < than_d2 or (d2 == than_d2 and j < than)


@compiled(inline="always")
def consider(j, d2, n, k, nbr, nbr_d2):
    """Put sender j into the sorted list nbr[:n] of at most k if it belongs there; returns the new n."""
    if n < k:
        insert(nbr, nbr_d2, n, j, d2)
        return n + 1
    if nearer(d2, j, nbr_d2[k - 1], nbr[k - 1]):
        insert(nbr, nbr_d2, k - 1, j, d2)
    return n


@compiled(inline="always")
def nearest(cand, m, d2_of, k, before, count, nbr, nbr_d2, bound, listed):
    """K_i: the min(k, m) candidates cand[:m] (senders, whose squared distances are d2_of[j]) nearest by
    (squared distance, sender), into nbr[:n]; returns n.

    `bound` guesses the k-th squared distance: when at least k candidates lie within it, only those are
    sorted in; otherwise all are. before[:count], the agent's list of the step before, goes in first
    (those of it still candidates): nearly in order already, each costs about one comparison. Any guess
    and any list before give the same answer.
    """
    within = 0
    for q in range(m):
        within += d2_of[cand[q]] <= bound
    if within < k:
        bound = math.inf
    n = 0
    for q in range(count):
        j = before[q]
        d2 = d2_of[j]
        if d2 < math.inf and d2 <= bound:
            n = consider(j, d2, n, k, nbr, nbr_d2)
            listed[j] = True
    for q in range(m):
        j = cand[q]
        d2 = d2_of[j]
        if not listed[j] and d2 <= bound:
            n = consider(j, d2, n, k, nbr, nbr_d2)
    for q in range(count):
        listed[before[q]] = False
    return n


@compiled(inline="always")
def adapt_k(a, heard, engaged, in_sight, recorded, p):
    """bob_agent.strategy.adapt_k: steer kappa to hold the running share of tracking agents at a target
    that rises with the running count of targets in sight (anchored: within a band around a reference k)."""
    share_now = (int(recorded) + engaged) / (1 + heard)
    running = a.engagement + p.adapt_rate * (share_now - a.engagement)
    sighted = a.in_sight + p.adapt_rate * (in_sight - a.in_sight)
    target = p.adapt_target + p.adapt_per_target * max(sighted - 1.0, 0.0)
    kappa = a.kappa * (1.0 + p.adapt_gain * (target - running))
    if p.anchored:
        k_ref = p.adapt_k_ref / (1.0 + p.adapt_k_fall * max(sighted - 1.0, 0.0))
        kappa = min(max(kappa, k_ref / p.adapt_band), k_ref * p.adapt_band)
    a.kappa = min(max(kappa, 1.0), float(p.k_max))
    a.engagement = running
    a.in_sight = sighted


@compiled(inline="always")
def decide(i, a, steps, beacons, agent_k, agent_vmax, true_x, true_y, recorded_i, p, key, t, work):
    """Agent i's phase C from the beacons it holds (see `usable`), and its move (phase D)."""
    seen_st, seen_x, seen_y, nbr, nbr_d2, cand, d2_of, bound = work[3:11]
    lists, counts, listed = work[17:]
    k = math.floor(a.kappa + 0.5) if p.adapt else agent_k[i]
    kr = repulsion_k(k, p)
    wanted = listed_k(k, p)
    heard, engaged, in_sight = usable(a, steps, beacons, p, t, seen_st, seen_x, seen_y, cand, d2_of)
    n = nearest(cand, heard, d2_of, wanted, lists[i], counts[i], nbr, nbr_d2, bound[i], listed)
    bound[i] = BOUND_MARGIN * nbr_d2[n - 1] if 0 < n == wanted else math.inf
    for q in range(n):
        lists[i, q] = nbr[q]
    counts[i] = n
    share(a, nbr, min(n, k), seen_st, beacons[SX], beacons[SY])
    ax, ay = attraction_velocity(i, a, p, key, t)
    radius, rx, ry = repulsion_velocity(a, kr, nbr, nbr_d2, min(n, kr), beacons[X], beacons[Y], p)
    if p.adapt:
        adapt_k(a, heard, engaged, in_sight, recorded_i, p)
    a.x, a.y = true_x[i], true_y[i]  # the world moves the true position
    move(a, ax + rx, ay + ry, radius, agent_vmax[i], p)


@compiled(_nrt=False)
def step_replica(agents, targets, agent_k, agent_vmax, p, key, t, held, flight, work):
    """One step of one replica at sea; returns (#targets covered, #agents tracking as recorded).

    Without delay or held beacons (max_age 0) an agent uses only the beacons of step t that reach it, so
    they are read straight from this step's beacons (`beacons_now`) instead of through the held tables."""
    true_x, true_y, recorded = work[:3]
    now, steps, contact, tx0, ty0, near = work[11:17]
    for j in range(agents.shape[0]):
        true_x[j] = agents[j].x
        true_y[j] = agents[j].y
    covered = step_targets(targets, true_x, true_y, p, key, t, contact, tx0, ty0, near)
    tracking = perceive(agents, targets, true_x, true_y, recorded, p, key, t)
    beacons_now(agents, recorded, t, now)
    if p.max_age == 0 and flight.shape[0] == 1:
        for i in range(agents.shape[0]):
            hear(i, true_x, true_y, p, key, t, steps)
            decide(i, agents[i], steps, now, agent_k, agent_vmax, true_x, true_y, recorded[i], p, key, t, work)
    else:
        deliver(now, true_x, true_y, held, flight, p, key, t, steps)
        for i in range(agents.shape[0]):
            decide(
                i,
                agents[i],
                held[STEP, i],
                held[:, i],
                agent_k,
                agent_vmax,
                true_x,
                true_y,
                recorded[i],
                p,
                key,
                t,
                work,
            )
    return covered, tracking


@compiled(_nrt=False)
def step_sensed(agents, targets, nbr, agent_k, agent_vmax, p, key, t, work, true_x, true_y, recorded):
    """One step of one replica whose sea is ideal but for its sensors (pose noise, missed or noisy detections),
    with neither an adaptive k nor agent.k_repulsion; returns (#targets covered, #agents tracking as recorded).

    Every buoy then hears every other's beacon of the step and nothing else, so its K_i is the ideal step's
    (bob_sim.engine.kernels.step_replica, `nbr` kept from step to step) on the perceived positions: the
    same numbers as step_replica above, without the beacon tables."""
    snap_x, snap_y, snap_st, snap_sx, snap_sy, dist2, nbr_d2, listed = work[:8]
    for j in range(agents.shape[0]):
        true_x[j] = agents[j].x
        true_y[j] = agents[j].y
    covered = step_targets(targets, true_x, true_y, p, key, t, work[8], work[9], work[10], work[11])
    tracking = perceive(agents, targets, true_x, true_y, recorded, p, key, t)
    for j in range(agents.shape[0]):
        snap_x[j] = agents[j].x
        snap_y[j] = agents[j].y
        snapshot_sighting(j, agents[j], snap_st, snap_sx, snap_sy)
    for i in range(agents.shape[0]):
        for j in range(agents.shape[0]):
            dist2[i, j] = squared_distance(snap_x, snap_y, i, j)
    for i in range(agents.shape[0]):
        a = agents[i]
        k = agent_k[i]
        row = nbr[i]
        nearest_neighbours(i, dist2[i], k, row, nbr_d2, listed)
        share(a, row, k, snap_st, snap_sx, snap_sy)
        ax, ay = attraction_velocity(i, a, p, key, t)
        radius, rx, ry = repulsion_velocity(a, k, row, nbr_d2, k, snap_x, snap_y, p)
        a.x, a.y = true_x[i], true_y[i]  # the world moves the true position
        move(a, ax + rx, ay + ry, radius, agent_vmax[i], p)
    return covered, tracking


@compiled(parallel=True)
def advance_sensed(agents, targets, nbr, agent_k, agent_vmax, params, keys, t0, steps, window, covered, tracked):
    """Run steps t0+1 .. t0+steps of every replica by `step_sensed`, adding counts into the window series."""
    for r in prange(agents.shape[0]):
        p = params[0]
        n = agents.shape[1]
        work = ideal_work(n, targets.shape[1], nbr.shape[2])
        true_x, true_y, recorded = np.empty(n), np.empty(n), np.zeros(n, np.bool_)
        for s in range(steps):
            t = t0 + 1 + s
            c, k = step_sensed(agents[r], targets[r], nbr[r], agent_k, agent_vmax, p, keys[r], t, work, true_x,
                               true_y, recorded)  # fmt: skip
            w = (t - 1) // window
            covered[r, w] += c
            tracked[r, w] += k


@compiled()
def make_work(n_agents, n_targets):
    """Per-replica scratch: true positions, recorded modes, usable sightings, the targets in sight, K_i,
    the usable beacons' senders and distances, each agent's guess of its k-th distance, this step's
    beacons and which of them one recipient hears, contacts, targets' starts, each agent's K_i of the
    step before, and marks of its members."""
    n = n_agents
    return (
        np.empty(n), np.empty(n), np.zeros(n, np.bool_), np.empty(n), np.empty(n + 1), np.empty(n + 1),
        np.empty(n, np.int64), np.empty(n), np.empty(n, np.int64), np.empty(n), np.full(n, math.inf),
        np.empty((FIELDS, n)), np.empty(n),
        np.empty(n, np.int64), np.empty(n_targets), np.empty(n_targets), np.empty(n_targets, np.int64),
        np.empty((n, n), np.int64), np.zeros(n, np.int64), np.zeros(n, np.bool_),
    )  # fmt: skip


@compiled(parallel=True)
def advance(agents, targets, agent_k, agent_vmax, params, keys, held, flight, t0, steps, window, covered, tracked):
    """Run steps t0+1 .. t0+steps of every replica at sea, adding counts into the window series."""
    for r in prange(agents.shape[0]):
        p = params[0]
        work = make_work(agents.shape[1], targets.shape[1])
        for s in range(steps):
            t = t0 + 1 + s
            c, k = step_replica(agents[r], targets[r], agent_k, agent_vmax, p, keys[r], t, held[r], flight[r], work)
            w = (t - 1) // window
            covered[r, w] += c
            tracked[r, w] += k

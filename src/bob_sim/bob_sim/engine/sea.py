"""The batch engine's step when the sea is not ideal (MODEL.md section 9) or the agents adapt their k.

The compiled twin of bob_sim.world.sensing (noisy poses, missed and noisy detections), bob_sim.world.link
(range, loss, delay) and bob_agent.buoy (beacons held for max_age, the adaptive k), in the same
floating-point operation order, reusing the ideal step's phase helpers (bob_sim.engine.kernels).

Beacons live in float tables of FIELDS x recipient x sender: `held`, each recipient's newest beacon of
each sender, and `flight`, one such table per arrival step (a ring of delay + 1). An agent's record
holds its perceived position from phase B to its decision, and its true position otherwise.
"""

import math

import numpy as np
from numba import prange

from bob_interfaces import randomness
from bob_sim.engine.compiled import compiled
from bob_sim.engine.jit_random import AGENT_NOISE, LINK, stream_id, uniform
from bob_sim.engine.kernels import (
    NO_SIGHTING,
    attraction_velocity,
    expire_memory,
    insert,
    listed_k,
    move,
    repulsion_k,
    repulsion_velocity,
    share,
    step_targets,
)

normal_pair = compiled()(randomness.normal_pair)

# The fields of a beacon in a table: its step (NONE: no beacon), the sender's perceived position, its
# own sighting (time NO_SIGHTING: none) and the mode it recorded at the step's start.
STEP, X, Y, ST, SX, SY, MODE = range(7)
FIELDS = 7
NONE = -1.0
BOUND_MARGIN = 2.0  # the next step's guess of an agent's k-th squared distance: twice this step's


@compiled(inline="always")
def noisy(x, y, sigma, key, stream, t, draw):
    """(x, y) plus N(0, sigma^2) noise per axis from draws `draw` and `draw + 1`; the same point at sigma 0."""
    if sigma == 0.0:
        return x, y
    nx, ny = normal_pair(uniform(key, stream, t, draw), uniform(key, stream, t, draw + 1))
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
        stream = stream_id(AGENT_NOISE, i)
        a.x, a.y = noisy(true_x[i], true_y[i], p.pose_sigma, key, stream, t, 0)
        best = -1
        best_d2 = best_x = best_y = 0.0
        for m in range(targets.shape[0]):
            dx = true_x[i] - targets[m].x
            dy = true_y[i] - targets[m].y
            if dx * dx + dy * dy > rho2:
                continue
            if p.p_detect < 1.0 and uniform(key, stream, t, 2 + 3 * m) >= p.p_detect:
                continue
            sx, sy = noisy(targets[m].x, targets[m].y, p.detect_sigma, key, stream, t, 3 + 3 * m)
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
def deliver(agents, true_x, true_y, recorded, held, flight, p, key, t):
    """Phase C's radio: send each beacon of step t to every recipient in range (true positions), lose it
    or delay it by the recipient's LINK draws, then hold what arrives at step t (newest of a sender wins)."""
    n = agents.shape[0]
    slots = flight.shape[0]
    lossless = p.loss == 0.0 and slots == 1
    for i in range(n):
        stream = stream_id(LINK, i)
        for j in range(n):
            if j == i:
                continue
            if p.radio_range >= 0.0:
                dx = true_x[j] - true_x[i]
                dy = true_y[j] - true_y[i]
                if dx * dx + dy * dy > p.radio_range * p.radio_range:
                    continue
            if lossless:  # it arrives now, the newest of its sender
                table = held
            elif uniform(key, stream, t, 2 * j) < p.loss:
                continue
            elif slots == 1:  # no delay: its draw would be 0 whatever it is
                table = flight[0]
            else:
                table = flight[(t + int(uniform(key, stream, t, 2 * j + 1) * slots)) % slots]
            a = agents[j]
            table[STEP, i, j] = t
            table[X, i, j], table[Y, i, j] = a.x, a.y
            table[ST, i, j] = a.st if a.has_sighting else NO_SIGHTING
            table[SX, i, j], table[SY, i, j] = a.sx, a.sy
            table[MODE, i, j] = recorded[j]
    if lossless:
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
def usable(a, held, i, p, t, seen_st, seen_x, seen_y, cand, cand_d2):
    """The beacons agent i holds at most max_age old (older ones are forgotten), their senders and squared
    perceived distances into cand[:m] in sender order; a held sighting older than t_mem reads as none
    in seen_st. Returns (m, how many of them recorded tracking, how many targets they and the agent
    have in sight now)."""
    x, y = a.x, a.y
    m = engaged = in_sight = 0
    if a.has_sighting and a.st == t:
        seen_x[0], seen_y[0] = a.sx, a.sy
        in_sight = 1
    for j in range(held.shape[2]):
        step = held[STEP, i, j]
        if step == NONE:
            continue
        if t - step > p.max_age:
            held[STEP, i, j] = NONE
            continue
        engaged += held[MODE, i, j] != 0.0
        st = held[ST, i, j]
        seen_st[j] = st if st != NO_SIGHTING and t - st <= p.t_mem else NO_SIGHTING
        if seen_st[j] == step and counts_as_new(
            held[SX, i, j], held[SY, i, j], seen_x, seen_y, in_sight, p.adapt_separation
        ):
            seen_x[in_sight], seen_y[in_sight] = held[SX, i, j], held[SY, i, j]
            in_sight += 1
        dx = held[X, i, j] - x
        dy = held[Y, i, j] - y
        cand[m] = j
        cand_d2[m] = dx * dx + dy * dy
        m += 1
    return m, engaged, in_sight


@compiled(inline="always")
def nearest(cand, cand_d2, m, k, nbr, nbr_d2, bound):
    """K_i: the min(k, m) candidates nearest by (squared distance, sender) into nbr[:n]; returns n.

    The candidates come in sender order. `bound` guesses the k-th squared distance: when at least k
    candidates lie within it, only those are sorted in; otherwise all are. Any guess gives the same answer.
    """
    within = 0
    for q in range(m):
        within += cand_d2[q] <= bound
    if within < k:
        bound = math.inf
    n = 0
    for q in range(m):
        d2 = cand_d2[q]
        if d2 > bound:
            continue
        if n < k:
            insert(nbr, nbr_d2, n, cand[q], d2)
            n += 1
        elif d2 < nbr_d2[k - 1]:  # senders come in order: a tie never displaces
            insert(nbr, nbr_d2, k - 1, cand[q], d2)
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


@compiled(_nrt=False)
def step_replica(agents, targets, agent_k, agent_vmax, p, key, t, held, flight, work):
    """One step of one replica at sea; returns (#targets covered, #agents tracking as recorded)."""
    true_x, true_y, recorded, seen_st, seen_x, seen_y, nbr, nbr_d2, cand, cand_d2, bound, contact, tx0, ty0, near = work
    for j in range(agents.shape[0]):
        true_x[j] = agents[j].x
        true_y[j] = agents[j].y
    covered = step_targets(targets, true_x, true_y, p, key, t, contact, tx0, ty0, near)
    tracking = perceive(agents, targets, true_x, true_y, recorded, p, key, t)
    deliver(agents, true_x, true_y, recorded, held, flight, p, key, t)
    for i in range(agents.shape[0]):
        a = agents[i]
        k = math.floor(a.kappa + 0.5) if p.adapt else agent_k[i]
        kr = repulsion_k(k, p)
        wanted = listed_k(k, p)
        heard, engaged, in_sight = usable(a, held, i, p, t, seen_st, seen_x, seen_y, cand, cand_d2)
        n = nearest(cand, cand_d2, heard, wanted, nbr, nbr_d2, bound[i])
        bound[i] = BOUND_MARGIN * nbr_d2[n - 1] if 0 < n == wanted else math.inf
        share(a, nbr, min(n, k), seen_st, held[SX, i], held[SY, i])
        ax, ay = attraction_velocity(i, a, p, key, t)
        radius, rx, ry = repulsion_velocity(a, kr, nbr, nbr_d2, min(n, kr), held[X, i], held[Y, i], p)
        if p.adapt:
            adapt_k(a, heard, engaged, in_sight, recorded[i], p)
        a.x, a.y = true_x[i], true_y[i]  # the world moves the true position
        move(a, ax + rx, ay + ry, radius, agent_vmax[i], p)
    return covered, tracking


@compiled()
def make_work(n_agents, n_targets):
    """Per-replica scratch: true positions, recorded modes, usable sightings, the targets in sight, K_i,
    the usable beacons' senders and distances, each agent's guess of its k-th distance, contacts,
    targets' starts."""
    return (
        np.empty(n_agents), np.empty(n_agents), np.zeros(n_agents, np.bool_), np.empty(n_agents),
        np.empty(n_agents + 1), np.empty(n_agents + 1), np.empty(n_agents, np.int64), np.empty(n_agents),
        np.empty(n_agents, np.int64), np.empty(n_agents), np.full(n_agents, math.inf),
        np.empty(n_agents, np.int64),
        np.empty(n_targets), np.empty(n_targets), np.empty(n_targets, np.int64),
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

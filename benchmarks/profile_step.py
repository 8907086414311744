"""Where a batch-engine step spends its time: the kernels' phases timed with the CPU's cycle counter.

Runs a scenario (default: the `evasive` preset; one replica, one thread) through a copy of
`kernels.step_replica` that reads the time-stamp counter between phases, and prints each phase's
share and cost per agent-step (the counter's own cost taken out), beside the uninstrumented step's.

    .venv/bin/python benchmarks/profile_step.py [--round-steps 200] [--rounds 100] [--warm 2000] [scenario options]
"""

import argparse
import time

import numba
import numpy as np
from llvmlite import ir
from numba import njit, types
from numba.core import cgutils
from numba.extending import intrinsic

from bob_sim.engine import kernels
from bob_sim.engine.batch import BatchSimulation
from bob_sim.scenario.shortcuts import add_scenario_options, scenario_from
from bob_sim.version import code_version

PHASES = [
    "targets + coverage", "perceive", "snapshot + distances", "neighbours", "share", "attraction + RNG", "repulsion",
    "move",
]  # fmt: skip


@intrinsic
def cycles(typingctx):
    """The time-stamp counter (llvm.readcyclecounter)."""

    def codegen(context, builder, signature, args):
        fnty = ir.FunctionType(ir.IntType(64), [])
        fn = cgutils.get_or_insert_function(builder.module, fnty, "llvm.readcyclecounter")
        return builder.call(fn, [])

    return types.int64(), codegen


@njit
def overhead(reps):
    """The counter's cost as it shows inside a timed interval: the least difference of two adjacent reads."""
    least = 1 << 62
    for _ in range(reps):
        c0 = cycles()
        least = min(least, cycles() - c0)
    return least


@njit(_nrt=False, error_model="numpy")  # as kernels.step_replica (bob_sim.engine.compiled)
def profiled_steps(agents, targets, nbr, agent_k, agent_vmax, p, key, t0, steps, work, spent):
    """`kernels.step_replica` for steps t0+1 .. t0+steps, adding each phase's cycles into `spent`."""
    snap_x, snap_y, snap_st, snap_sx, snap_sy, dist2, nbr_d2, listed, contact, tx0, ty0, near = work[:12]
    for s in range(steps):
        t = t0 + 1 + s
        c0 = cycles()
        for j in range(agents.shape[0]):
            snap_x[j] = agents[j].x
            snap_y[j] = agents[j].y
        for i in range(agents.shape[0]):
            for j in range(agents.shape[0]):
                dist2[i, j] = kernels.squared_distance(snap_x, snap_y, i, j)
        c1 = cycles()
        kernels.step_targets(targets, snap_x, snap_y, p, key, t, contact, tx0, ty0, near)
        c2 = cycles()
        kernels.perceive_all(agents, targets, p, t)
        c3 = cycles()
        for j in range(agents.shape[0]):
            kernels.snapshot_sighting(j, agents[j], snap_st, snap_sx, snap_sy)
        c4 = cycles()
        spent[0] += c2 - c1
        spent[1] += c3 - c2
        spent[2] += c1 - c0 + c4 - c3
        for i in range(agents.shape[0]):
            a = agents[i]
            k = agent_k[i]
            row = nbr[i]
            d0 = cycles()
            n = kernels.nearest_neighbours(i, dist2[i], k, row, nbr_d2, listed)
            d1 = cycles()
            kernels.share(a, row, n, snap_st, snap_sx, snap_sy)
            d2 = cycles()
            ax, ay = kernels.attraction_velocity(i, a, p, key, t)
            d3 = cycles()
            radius, rx, ry = kernels.repulsion_velocity(a, k, row, nbr_d2, n, snap_x, snap_y, p)
            d4 = cycles()
            kernels.move(a, ax + rx, ay + ry, radius, agent_vmax[i], p)
            d5 = cycles()
            spent[3] += d1 - d0
            spent[4] += d2 - d1
            spent[5] += d3 - d2
            spent[6] += d4 - d3
            spent[7] += d5 - d4


@njit
def now():
    return cycles()


def counter_hz() -> float:
    """Counter ticks per second, against the process clock over 0.2 s of busy waiting."""
    c0, t0 = now(), time.perf_counter()
    while time.perf_counter() - t0 < 0.2:
        pass
    return (now() - c0) / (time.perf_counter() - t0)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_scenario_options(parser)
    parser.add_argument("--round-steps", type=int, default=200, help="steps per round (default 200)")
    parser.add_argument("--rounds", type=int, default=100, help="alternating rounds (default 100)")
    parser.add_argument("--warm", type=int, default=2_000, help="steps run first, untimed (default 2,000)")
    args = parser.parse_args()
    numba.set_num_threads(1)
    scenario = scenario_from(args)
    n, steps = scenario.agents, args.round_steps
    plain, profiled = BatchSimulation(scenario, replicas=1), BatchSimulation(scenario, replicas=1)
    plain.advance(args.warm)
    profiled.advance(args.warm)
    state = (profiled.agents[0], profiled.targets[0], profiled.neighbours[0], profiled.agent_k, profiled.agent_vmax)
    state += (profiled.params[0], profiled.keys[0])
    work = kernels.make_work(n, scenario.target_count, profiled.neighbours.shape[2])
    profiled_steps(*state, args.warm, 1, work, np.zeros(len(PHASES), np.int64))  # compile
    tick, hz = overhead(100_000), counter_hz()
    # Alternate short instrumented and plain rounds; keep each phase's least time over the rounds and
    # the plain step's least CPU time (the machine is shared: the least is the one least disturbed).
    t, spent, plain_s = args.warm + 1, np.full(len(PHASES), np.iinfo(np.int64).max), np.inf
    for _ in range(args.rounds):
        counts = np.zeros(len(PHASES), np.int64)
        profiled_steps(*state, t, steps, work, counts)
        t += steps
        spent = np.minimum(spent, counts)
        started = time.thread_time()
        plain.advance(steps)
        plain_s = min(plain_s, time.thread_time() - started)
    intervals = np.array([1, 1, 2, n, n, n, n, n]) * steps
    ns = (spent - tick * intervals) / hz * 1e9 / (n * steps)  # the counter's own cost left out
    name, j = scenario.name, scenario.target_count
    print(f"Batch-engine step profile, {name} (N={n}, J={j}), least of {args.rounds} rounds of {steps:,} steps")
    print(f"code {code_version()}; counter overhead {tick} ticks per read, {hz / 1e9:.2f} GHz")
    print(f"  {'phase':<20} {'share':>6} {'ns per agent-step':>18}")
    for name, value in zip(PHASES, ns, strict=True):
        print(f"  {name:<20} {value / ns.sum():>6.1%} {value:>18.1f}")
    whole = plain_s * 1e9 / (n * steps)
    print(f"  {'sum of phases':<20} {'':>6} {ns.sum():>18.1f}")
    print(f"  {'uninstrumented step':<20} {'':>6} {whole:>18.1f}  (the difference: the loop between the phases)")


if __name__ == "__main__":
    main()

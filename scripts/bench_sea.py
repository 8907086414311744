"""Benchmark of the batch engine's step at sea through the sensors alone (pose noise, missed detections).

There every buoy hears every other, so `engine.sea.step_sensed` runs the ideal step's neighbour search on the
perceived positions; the general step at sea (`engine.sea.step_replica`, beacon tables) gives the same
numbers. Times both on the same scenarios in the same process (one replica, one numba thread, CPU time,
the best of alternating rounds from the same initial state), checks that their counts agree, and prints
the cost per step and the ratio. The scenarios are sea-k's 50 BoB-0 at k = 14, t_mem = 20.

    .venv/bin/python scripts/bench_sea.py [--steps 5000] [--rounds 5]
"""

import argparse
import time

import numba

from bob_sim.engine.batch import BatchSimulation
from bob_sim.scenario import Scenario, load_scenario
from bob_sim.version import code_version

SEAS = {
    "pose noise 0.5": {"sensing.pose_sigma": 0.5},
    "pose noise 1.0": {"sensing.pose_sigma": 1.0},
    "half the detections missed": {"sensing.p_detect": 0.5},
}


def timed(scenario: Scenario, steps: int, tables: bool) -> tuple[float, int, int]:
    """(CPU seconds, covered, tracking) of `steps` steps of replica 0 from its initial state."""
    sim = BatchSimulation(scenario, replicas=1, beacon_tables=tables)
    started = time.process_time()
    sim.advance(steps)
    return time.process_time() - started, int(sim.win_covered.sum()), int(sim.win_tracking.sum())


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=5_000, help="steps per round (default 5,000)")
    parser.add_argument("--rounds", type=int, default=5, help="alternating rounds per step (default 5)")
    args = parser.parse_args()
    numba.set_num_threads(1)
    print(f"code {code_version()}; {args.steps:,} steps, best of {args.rounds} rounds, CPU µs per step")
    print("| sea | beacon tables | sensors alone | speed-up |")
    print("|---|---|---|---|")
    for name, sea in SEAS.items():
        scenario = load_scenario("evasive", {"agent.t_mem": 20, "fleet.k": 14, **sea})
        for tables in (True, False):
            timed(scenario, 10, tables)  # compile
        best = {True: float("inf"), False: float("inf")}
        counts = set()
        for _ in range(args.rounds):
            for tables in (True, False):
                seconds, covered, tracking = timed(scenario, args.steps, tables)
                best[tables] = min(best[tables], seconds)
                counts.add((covered, tracking))
        if len(counts) != 1:
            raise SystemExit(f"bench_sea.py: the two steps disagree at {name}: {sorted(counts)}")
        old, new = (best[t] / args.steps * 1e6 for t in (True, False))
        print(f"| {name} | {old:.1f} | {new:.1f} | {old / new:.2f}x |")


if __name__ == "__main__":
    main()

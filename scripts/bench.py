"""Benchmark of the batch simulator on the `evasive` preset (N = 50, J = 1, k = 14, L = 30).

Prints agent-steps per second of the plain per-agent reference engine and of the compiled batch
engine on one core (and their ratio, measured in this same run), the scaling over cores when several
replicas run, and the wall time of one full 400,000-step run of the preset.

    .venv/bin/python scripts/bench.py [--quick] [--json]
"""

import argparse
import json
import os
import resource
import time

import numba

from bob_sim.engine.batch import BatchSimulation
from bob_sim.engine.reference import ReferenceWorld
from bob_sim.scenario import load_scenario
from bob_sim.version import code_version


def reference_rate(steps: int) -> float:
    scenario = load_scenario("evasive")
    world = ReferenceWorld(scenario)
    started = time.perf_counter()
    for _ in range(steps):
        world.step()
    return scenario.agents * steps / (time.perf_counter() - started)


def batch_rate(replicas: int, threads: int, steps: int) -> float:
    numba.set_num_threads(threads)
    scenario = load_scenario("evasive")
    sim = BatchSimulation(scenario, replicas=replicas)
    sim.advance(10)  # compile or load the cached kernels outside the timing
    started = time.perf_counter()
    sim.advance(steps)
    return scenario.agents * replicas * steps / (time.perf_counter() - started)


def full_run_seconds(steps: int) -> tuple[float, float, int]:
    numba.set_num_threads(1)
    scenario = load_scenario("evasive")
    sim = BatchSimulation(scenario, replicas=1)
    sim.advance(10)
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    started = time.perf_counter()
    sim.advance(steps - 10)
    elapsed = time.perf_counter() - started
    grown_kib = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - before
    return elapsed, sim.xi_per_replica()[0], grown_kib


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="shorter measurements")
    parser.add_argument("--json", action="store_true", help="print the figures as one JSON object")
    args = parser.parse_args()
    steps = 20_000 if args.quick else 100_000
    cores = os.cpu_count() or 1

    figures: dict[str, object] = {"version": code_version(), "cores": cores, "preset": "evasive"}
    reference = reference_rate(100 if args.quick else 400)
    batch = batch_rate(1, 1, steps)
    figures["reference_agent_steps_per_s"] = reference
    figures["batch_1core_agent_steps_per_s"] = batch
    figures["speedup_over_reference"] = batch / reference
    one_thread = batch_rate(cores, 1, steps)
    all_threads = batch_rate(cores, cores, steps)
    figures[f"batch_{cores}replicas_1thread_agent_steps_per_s"] = one_thread
    figures[f"batch_{cores}replicas_{cores}threads_agent_steps_per_s"] = all_threads
    figures["scaling_efficiency"] = all_threads / one_thread / cores
    full = 40_000 if args.quick else 400_000
    seconds, xi, grown = full_run_seconds(full)
    figures.update({f"run_{full}_steps_s": seconds, f"run_{full}_steps_xi": xi, "rss_growth_kib": grown})

    if args.json:
        print(json.dumps(figures))
        return
    print(f"BoB batch benchmark, evasive preset (N=50, J=1, k=14, L=30), code {figures['version']}")
    print(f"  plain per-agent reference : {figures['reference_agent_steps_per_s']:>12,.0f} agent-steps/s")
    print(f"  batch, 1 replica, 1 core  : {figures['batch_1core_agent_steps_per_s']:>12,.0f} agent-steps/s"
          f"  ({figures['speedup_over_reference']:,.0f}x the reference)")  # fmt: skip
    print(f"  batch, {cores} replicas, 1 thread : {one_thread:>12,.0f} agent-steps/s")
    print(f"  batch, {cores} replicas, {cores} threads: {all_threads:>12,.0f} agent-steps/s"
          f"  (scaling efficiency {figures['scaling_efficiency']:.0%} over {cores} cores)")  # fmt: skip
    print(f"  one run of {full:,} steps     : {seconds:.1f} s (Xi = {xi:.4f}; max RSS grew {grown} KiB)")


if __name__ == "__main__":
    main()

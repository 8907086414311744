"""Benchmark of the batch simulator on the `evasive` preset (N = 50, J = 1, k = 14, L = 30).

Prints, from one command so that the ratios hold on a shared machine: agent-steps per second on one
core of the plain per-agent reference engine, of the compiled batch engine and of a plain C statement
of the same model (benchmarks/bob_step.c, compiled here with `cc -O2` into a temporary directory),
and optionally of the batch engine of an earlier git revision (`--old REV`); the scaling over cores
when several replicas run; and the wall time of one full 400,000-step run of the preset.

One-core figures are CPU time (process_time; the C program reads its own CPU clock), the best of
alternating rounds that each run the same steps from the preset's initial state (the same work in
every round, so the best is the least disturbed), which also lets the Xi of each engine over the
same steps be compared. The C run does not use the model's exact power(), so it drifts away
from the batch engine's trajectory; its Xi must still be close.

    .venv/bin/python scripts/bench.py [--quick] [--json] [--old REV]
"""

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numba
import numpy as np
from old_engine import old_engine  # scripts/old_engine.py: sys.path[0] is scripts/ when a script runs

from bob_sim.engine.batch import BatchSimulation
from bob_sim.engine.reference import ReferenceWorld
from bob_sim.scenario import Scenario, load_scenario
from bob_sim.version import code_version

ROOT = Path(__file__).resolve().parent.parent
C_SOURCE = ROOT / "benchmarks" / "bob_step.c"
XI_TOLERANCE = 0.05  # |Xi(C) - Xi(batch)| over the same steps: the C trajectory drifts, its statistics may not


def reference_rate(scenario: Scenario, steps: int) -> float:
    world = ReferenceWorld(scenario)
    started = time.process_time()
    for _ in range(steps):
        world.step()
    return scenario.agents * steps / (time.process_time() - started)


def batch_run(scenario: Scenario, steps: int) -> tuple[float, int, int]:
    """One replica from the initial state on one thread: (CPU seconds, covered, tracking)."""
    numba.set_num_threads(1)
    sim = BatchSimulation(scenario, replicas=1)
    started = time.process_time()
    sim.advance(steps)
    return time.process_time() - started, int(sim.win_covered.sum()), int(sim.win_tracking.sum())


def c_parameters(scenario: Scenario) -> list[str]:
    """The scenario as bob_step's name=value arguments; the C program states the default options only."""
    world, fleet, agent, target = scenario.world, scenario.fleet, scenario.agent, scenario.targets
    defaults = {
        "fleet.fast": (fleet.fast, 0),
        "agent.speed_rule": (agent.speed_rule, "cap"),
        "targets.policy": (target.policy, "evasive"),
        "targets.counter": (target.counter, "leaky"),
        "targets.free_motion": (target.free_motion, "straight"),
        "engine.update_order": (scenario.engine.update_order, "synchronous"),
    }
    for name, (value, default) in defaults.items():
        if value != default:
            sys.exit(f"bench.py: the C baseline states only {name}={default}, not {value!r}")
    values = {
        "agents": fleet.agents, "targets": scenario.target_count, "k": fleet.k, "seed": scenario.run.seed,
        "v_max": fleet.v_slow, "arena": world.arena, "bound": world.arena / 2.0 - world.wall_margin,
        "rho": world.sensing_radius, "t_mem": agent.t_mem, "omega": agent.omega, "c": agent.c,
        "r_min": agent.r_min, "r_max": agent.r_max, "dr_search": agent.dr_search, "dr_track": agent.dr_track,
        "exponent": agent.exponent, "eps": agent.eps, "t_speed": target.speed, "t_limit": target.t_limit,
        "t_evade": target.t_evade, "d_tt": target.d_tt, "t_radius": target.repulsion_radius,
        "t_exponent": target.exponent, "t_eps": target.eps, "reach": target.waypoint_reach,
        "timeout": target.waypoint_timeout,
    }  # fmt: skip
    return [f"{name}={value!r}" for name, value in values.items()]


def compile_c(where: Path) -> Path:
    binary = where / "bob_step"
    subprocess.run(["cc", "-O2", "-o", str(binary), str(C_SOURCE), "-lm"], check=True)
    return binary


def c_run(binary: Path, scenario: Scenario, steps: int) -> tuple[float, int, int]:
    """The C baseline from the initial state: (CPU seconds, covered, tracking)."""
    done = subprocess.run(
        [str(binary), *c_parameters(scenario), f"steps={steps}"], capture_output=True, text=True, check=True
    )
    out = json.loads(done.stdout)
    return out["seconds"], out["covered"], out["tracking"]


def batch_rate(scenario: Scenario, replicas: int, threads: int, steps: int) -> float:
    """Agent-steps per wall second of `replicas` replicas on `threads` threads."""
    numba.set_num_threads(threads)
    sim = BatchSimulation(scenario, replicas=replicas)
    sim.advance(10)
    started = time.perf_counter()
    sim.advance(steps)
    return scenario.agents * replicas * steps / (time.perf_counter() - started)


def full_run_seconds(scenario: Scenario, steps: int) -> tuple[float, float, int]:
    numba.set_num_threads(1)
    sim = BatchSimulation(scenario, replicas=1)
    sim.advance(10)
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    started = time.perf_counter()
    sim.advance(steps - 10)
    elapsed = time.perf_counter() - started
    grown_kib = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - before
    return elapsed, sim.xi_per_replica()[0], grown_kib


def load() -> str:
    return " ".join(f"{x:.2f}" for x in os.getloadavg())


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="shorter measurements")
    parser.add_argument("--json", action="store_true", help="print the figures as one JSON object")
    parser.add_argument("--old", metavar="REV", help="also time the batch kernels of this git revision")
    parser.add_argument("--rounds", type=int, default=10, help="alternating one-core rounds (default 10)")
    args = parser.parse_args()
    steps = 5_000 if args.quick else 20_000  # per one-core round
    cores = os.cpu_count() or 1
    scenario = load_scenario("evasive")
    n, j = scenario.agents, scenario.target_count
    figures: dict[str, object] = {"version": code_version(), "cores": cores, "preset": "evasive"}
    figures["load_average_start"] = load()

    with tempfile.TemporaryDirectory() as tmp:
        binary = compile_c(Path(tmp))
        engines = {"batch": batch_run, "c": lambda s, t: c_run(binary, s, t)}
        if args.old:
            engines["old"] = old_engine(args.old, Path(tmp))
        for run in engines.values():
            run(scenario, 10)  # compile, or load the cached kernels, outside the timings
        best: dict[str, float] = {}
        counts: dict[str, tuple[int, int]] = {}
        for _ in range(args.rounds):
            for name, run in engines.items():
                seconds, covered, tracking = run(scenario, steps)
                best[name] = min(best.get(name, np.inf), seconds)
                counts[name] = (covered, tracking)
    reference = reference_rate(scenario, 100 if args.quick else 400)
    rate = {name: n * steps / seconds for name, seconds in best.items()}
    xi = {name: covered / (steps * j) for name, (covered, _) in counts.items()}
    figures.update({
        "one_core_steps": steps,
        "reference_agent_steps_per_s": reference,
        "batch_1core_agent_steps_per_s": rate["batch"],
        "c_1core_agent_steps_per_s": rate["c"],
        "batch_over_c": rate["batch"] / rate["c"],
        "speedup_over_reference": rate["batch"] / reference,
        "xi_batch": xi["batch"],
        "xi_c": xi["c"],
        "c_bit_equal": counts["c"] == counts["batch"],
    })  # fmt: skip
    if "old" in rate:
        figures.update({"old_rev": args.old, "old_1core_agent_steps_per_s": rate["old"], "xi_old": xi["old"]})
        figures["batch_over_old"] = rate["batch"] / rate["old"]
        figures["old_bit_equal"] = counts["old"] == counts["batch"]
    one_thread = batch_rate(scenario, cores, 1, 5 * steps)
    all_threads = batch_rate(scenario, cores, cores, 5 * steps)
    figures[f"batch_{cores}replicas_1thread_agent_steps_per_s"] = one_thread
    figures[f"batch_{cores}replicas_{cores}threads_agent_steps_per_s"] = all_threads
    figures["scaling_efficiency"] = all_threads / one_thread / cores
    full = 40_000 if args.quick else 400_000
    seconds, full_xi, grown = full_run_seconds(scenario, full)
    figures.update({f"run_{full}_steps_s": seconds, f"run_{full}_steps_xi": full_xi, "rss_growth_kib": grown})
    figures["load_average_end"] = load()
    if abs(xi["c"] - xi["batch"]) > XI_TOLERANCE:
        sys.exit(f"bench.py: the C baseline's Xi {xi['c']:.4f} is not close to the batch engine's {xi['batch']:.4f}")

    if args.json:
        print(json.dumps(figures))
        return
    print(f"BoB batch benchmark, evasive preset (N=50, J=1, k=14, L=30), code {figures['version']}")
    print(f"load average {figures['load_average_start']} at the start, {figures['load_average_end']} at the end")
    print(f"one core (CPU time, best of {args.rounds} rounds of {steps:,} steps from the initial state):")
    print(f"  plain per-agent reference : {reference:>12,.0f} agent-steps/s")
    batch = f"{rate['batch'] / reference:,.0f}x the reference"
    print(f"  batch engine              : {rate['batch']:>12,.0f} agent-steps/s  ({batch}), Xi {xi['batch']:.4f}")
    for name, label in (("c", "plain C (cc -O2)"), ("old", f"batch engine at {args.old}")):
        if name in rate:
            ratio, same = figures[f"batch_over_{name}"], figures[f"{name}_bit_equal"]
            print(f"  {label:<25} : {rate[name]:>12,.0f} agent-steps/s  (today's batch engine is {ratio:.2f}x), "
                  f"Xi {xi[name]:.4f}, bit-equal: {same}")  # fmt: skip
    print(f"  batch, {cores} replicas, 1 thread : {one_thread:>12,.0f} agent-steps/s (wall)")
    print(f"  batch, {cores} replicas, {cores} threads: {all_threads:>12,.0f} agent-steps/s"
          f"  (scaling efficiency {figures['scaling_efficiency']:.0%} over {cores} cores)")  # fmt: skip
    print(f"  one run of {full:,} steps     : {seconds:.1f} s wall (Xi = {full_xi:.4f}; max RSS grew {grown} KiB)")


if __name__ == "__main__":
    main()

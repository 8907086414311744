"""`bob-sim run`: run replicas of a scenario and report Xi and Theta."""

import argparse
import json
import sys
import time
from pathlib import Path

from bob_metrics.metrics import TrackingMetrics
from bob_sim.engine.batch import BatchSimulation
from bob_sim.engine.reference import ReferenceWorld
from bob_sim.scenario import Scenario
from bob_sim.scenario.shortcuts import add_scenario_options, scenario_from
from bob_sim.version import code_version

PROGRESS_CHUNK = 10_000  # steps between progress updates on long runs


def add_parser(commands: argparse._SubParsersAction) -> None:
    parser = commands.add_parser("run", help="run a scenario and print Xi and Theta")
    add_scenario_options(parser)
    parser.add_argument(
        "--engine", choices=("batch", "reference"), default="batch",
        help="batch: compiled, all replicas at once (default); reference: the plain per-agent model",
    )  # fmt: skip
    parser.add_argument("--out", type=Path, metavar="DIR", help="write result.json (with the series) here")
    parser.add_argument("--json", action="store_true", help="print one JSON object instead of a summary")
    parser.set_defaults(handler=handle)


def handle(args: argparse.Namespace) -> int:
    scenario = scenario_from(args)
    started = time.perf_counter()
    result = simulate(scenario, args.engine, show_progress=not args.json)
    result["elapsed_s"] = time.perf_counter() - started
    result["agent_steps_per_second"] = (
        scenario.agents * scenario.run.steps * scenario.run.replicas / max(result["elapsed_s"], 1e-9)
    )
    series = result.pop("series")
    if args.out:
        args.out.mkdir(parents=True, exist_ok=True)
        (args.out / "result.json").write_text(json.dumps({**result, "series": series}, indent=2) + "\n")
    if args.json:
        print(json.dumps(result))
    else:
        print(summary(scenario, result))
    return 0


def simulate(scenario: Scenario, engine: str = "batch", show_progress: bool = False) -> dict:
    """Run every replica; the result record without timing (xi, theta, per replica, series, config)."""
    run = scenario.run
    if engine == "batch":
        sim = BatchSimulation(scenario)
        with _progress(run.steps, show_progress and run.steps > PROGRESS_CHUNK) as bar:
            sim.run(run.steps, PROGRESS_CHUNK, bar.update if bar else None)
        xis, thetas, series = sim.xi_per_replica(), sim.theta_per_replica(), sim.series()
    else:
        xis, thetas, per_replica = [], [], []
        for replica in range(run.replicas):
            world = ReferenceWorld(scenario, replica)
            metrics = TrackingMetrics(scenario.target_count, run.window)
            for _ in range(run.steps):
                record = world.step()
                metrics.record(record.covered, record.tracking)
            xis.append(metrics.xi)
            thetas.append(metrics.theta)
            per_replica.append(metrics.series())
        series = {
            "step": per_replica[0]["step"],
            "xi": [s["xi"] for s in per_replica],
            "theta": [s["theta"] for s in per_replica],
        }
    return {
        "xi": sum(xis) / len(xis),
        "theta": sum(thetas) / len(thetas),
        "xi_per_replica": xis,
        "theta_per_replica": thetas,
        "steps": run.steps,
        "replicas": run.replicas,
        "seed": run.seed,
        "engine": engine,
        "config": scenario.to_dict(),
        "version": code_version(),
        "series": series,
    }


def summary(scenario: Scenario, result: dict) -> str:
    fleet = scenario.fleet
    per = lambda values: ", ".join(f"{v:.4f}" for v in values)  # noqa: E731
    return "\n".join(
        [
            f"scenario {scenario.name}: {fleet.agents} buoys ({fleet.fast} fast), {scenario.target_count} "
            f"target(s), k={fleet.k}, t_mem={scenario.agent.t_mem}, L={scenario.world.arena:g}",
            f"{result['steps']} steps x {result['replicas']} replica(s), seed {result['seed']}, "
            f"{result['elapsed_s']:.2f} s ({result['agent_steps_per_second'] / 1e6:.2f} M agent-steps/s)",
            f"Xi    = {result['xi']:.4f}   (per replica: {per(result['xi_per_replica'])})",
            f"Theta = {result['theta']:.4f}   (per replica: {per(result['theta_per_replica'])})",
        ]
    )


class _progress:
    """A tqdm bar on stderr when wanted, else nothing."""

    def __init__(self, total: int, enabled: bool) -> None:
        self.total, self.enabled, self.bar = total, enabled, None

    def __enter__(self):
        if self.enabled:
            from tqdm import tqdm

            self.bar = tqdm(total=self.total, unit="step", file=sys.stderr, dynamic_ncols=True)
        return self.bar

    def __exit__(self, *exc) -> None:
        if self.bar:
            self.bar.close()

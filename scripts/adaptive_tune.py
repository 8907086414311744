"""Choose the anchored rule's defaults (agent.adapt = anchored, docs/ADAPTIVE.md) on the tuning conditions only.

The tuning conditions are those of `bob-sim reproduce --figure adaptive` marked 'tuning': 0, 15, 30, 45 BoB-1
of 50, J = 1, 2, 3, L = 30, an ideal sea. For every combination of the reference k, its fall per further
target in sight and the band, this prints Xi of the rule relative to the best fixed k of each condition
(min, mean, conditions at >= 0.95), all runs on the same seed and replicas; today's `engagement` rule and
the fixed k = 10 and 14 are printed for comparison.

    .venv/bin/python scripts/adaptive_tune.py --steps 25000 --replicas 2 --seed 11
"""

import argparse
import itertools

import numpy as np

from bob_sim.engine.batch import BatchSimulation
from bob_sim.experiments.figures import adaptive
from bob_sim.scenario.loading import load_scenario

TUNING = list(adaptive.TUNING)


def xi(condition, rule: dict, args: argparse.Namespace) -> float:
    """Mean Xi over the replicas of one condition under one rule (a fixed k or an adaptive rule's options)."""
    overrides = {"fleet.fast": condition.fast, "targets.count": condition.targets, "world.arena": condition.arena,
                 "agent.t_mem": 20, "run.replicas": args.replicas, "run.seed": args.seed, **rule}  # fmt: skip
    sim = BatchSimulation(load_scenario("evasive", overrides))
    sim.advance(args.steps)
    return float(np.mean(sim.xi_per_replica()))


def summary(label: str, ratios: list[float]) -> str:
    good = sum(r >= 0.95 for r in ratios)
    worst = TUNING[int(np.argmin(ratios))]
    return (f"{label:44s} min {min(ratios):.2f}  mean {np.mean(ratios):.3f}  >= 0.95: {good}/{len(ratios)}  "
            f"(worst: {worst.fast} BoB-1, J = {worst.targets})")  # fmt: skip


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--steps", type=int, default=25_000)
    parser.add_argument("--replicas", type=int, default=2)
    parser.add_argument("--seed", type=int, default=11)
    parser.add_argument("--k-ref", type=float, nargs="+", default=[8.0, 10.0, 12.0, 14.0])
    parser.add_argument("--fall", type=float, nargs="+", default=[0.2, 0.4, 0.6])
    parser.add_argument("--band", type=float, nargs="+", default=[1.5, 2.0, 3.0])
    args = parser.parse_args()
    print(f"{len(TUNING)} tuning conditions, {args.steps:,} steps, {args.replicas} replicas, seed {args.seed}")
    fixed = {k: [xi(c, {"fleet.k": k}, args) for c in TUNING] for k in adaptive.FIXED_K}
    best = [max(fixed[k][i] for k in adaptive.FIXED_K) for i in range(len(TUNING))]

    def ratios(values: list[float]) -> list[float]:
        return [v / b if b else 0.0 for v, b in zip(values, best, strict=True)]

    for k in (10, 14):
        print(summary(f"fixed k = {k}", ratios(fixed[k])), flush=True)
    print(summary("engagement", ratios([xi(c, {"agent.adapt": "engagement"}, args) for c in TUNING])), flush=True)
    for k_ref, fall, band in itertools.product(args.k_ref, args.fall, args.band):
        rule = {"agent.adapt": "anchored", "agent.adapt_k_ref": k_ref, "agent.adapt_k_fall": fall,
                "agent.adapt_band": band}  # fmt: skip
        label = f"anchored k_ref {k_ref:g}, fall {fall:g}, band {band:g}"
        print(summary(label, ratios([xi(c, rule, args) for c in TUNING])), flush=True)


if __name__ == "__main__":
    main()

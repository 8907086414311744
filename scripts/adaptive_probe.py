"""Where the adaptive rules (agent.adapt = engagement and anchored, docs/ADAPTIVE.md) put k, by sea condition.

Runs the batch engine on a few conditions, each with each rule and with a fixed k, and prints Xi, Theta
and the spread of the buoys' kappa (10th, 50th and 90th percentiles over buoys and sampled steps, after
the first fifth of the run), split by mode. The runs record no k_i; this looks at it directly.

    .venv/bin/python scripts/adaptive_probe.py --steps 25000 --replicas 2
"""

import argparse

import numpy as np

from bob_sim.engine.batch import BatchSimulation
from bob_sim.scenario.loading import load_scenario

CONDITIONS = {
    "ideal sea": {},
    "radio range 6": {"radio.range": 6.0},
    "radio range 3": {"radio.range": 3.0},
    "loss 0.3": {"radio.loss": 0.3},
}
SAMPLE_EVERY = 500


def spread(values: np.ndarray) -> str:
    return "/".join(f"{v:.1f}" for v in np.percentile(values, [10, 50, 90])) if values.size else "-"


def probe(overrides: dict, steps: int) -> str:
    """One condition's line: Xi, Theta and kappa's spread (all buoys, tracking, searching)."""
    sim = BatchSimulation(load_scenario("evasive", overrides))
    kappa, tracking = [], []
    while sim.t < steps:
        sim.advance(min(SAMPLE_EVERY, steps - sim.t))
        if sim.t > steps // 5:
            kappa.append(sim.agents["kappa"].ravel().copy())
            tracking.append(sim.agents["tracking"].ravel().copy())
    k, on = np.concatenate(kappa), np.concatenate(tracking)
    xi, theta = np.mean(sim.xi_per_replica()), np.mean(sim.theta_per_replica())
    return f"Xi {xi:.3f}  Theta {theta:.3f}  kappa {spread(k)} (tracking {spread(k[on])}, searching {spread(k[~on])})"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--steps", type=int, default=25_000)
    parser.add_argument("--replicas", type=int, default=2)
    parser.add_argument("--seed", type=int, default=7)
    parser.add_argument("--fast", type=int, default=15, help="BoB-1 of 50 (default 15)")
    parser.add_argument("--targets", type=int, default=1)
    parser.add_argument("--fixed-k", type=int, default=10, help="the fixed k each condition is compared with")
    args = parser.parse_args()
    common = {"fleet.fast": args.fast, "targets.count": args.targets, "agent.t_mem": 20,
              "run.replicas": args.replicas, "run.seed": args.seed}  # fmt: skip
    print(f"{args.fast} BoB-1 + {50 - args.fast} BoB-0, J = {args.targets}, {args.steps:,} steps, "
          f"{args.replicas} replicas, seed {args.seed}")  # fmt: skip
    for name, change in CONDITIONS.items():
        rules = {"engagement": {"agent.adapt": "engagement"}, "anchored": {"agent.adapt": "anchored"},
                 f"k = {args.fixed_k}": {"fleet.k": args.fixed_k}}  # fmt: skip
        for label, rule in rules.items():
            print(f"{name:14s} {label:10s} {probe({**common, **change, **rule}, args.steps)}", flush=True)


if __name__ == "__main__":
    main()

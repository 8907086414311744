"""Two probes of the adaptive rules (agent.adapt, docs/ADAPTIVE.md), run directly on the batch engine.

`probe`: where a rule puts kappa (the buoys' adapted k), by sea condition: Xi, Theta and kappa's 10th, 50th and
90th percentiles over buoys and sampled steps after the first fifth of the run, split by mode (the sweep's rows
record no kappa). `tune`: Xi of a rule relative to the best fixed k of each tuning condition of the adaptive
figure (0, 15, 30, 45 BoB-1 of 50, J = 1, 2, 3, L = 30, an ideal sea), all runs on the same seed and replicas:
how the anchored rule's defaults were chosen (the highest minimum over the conditions, then the highest mean).
"""

import itertools
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from bob_sim.engine.batch import BatchSimulation
from bob_sim.experiments.figures import adaptive
from bob_sim.scenario.loading import load_scenario

CONDITIONS = {
    "ideal sea": {},
    "radio range 6": {"radio.range": 6.0},
    "radio range 3": {"radio.range": 3.0},
    "loss 0.3": {"radio.loss": 0.3},
}
SAMPLE_EVERY = 500  # steps between the samples of kappa


@dataclass(frozen=True)
class Probe:
    xi: float
    theta: float
    kappa: tuple[float, float, float]  # 10th, 50th and 90th percentiles over buoys and samples
    tracking: tuple[float, float, float] | None  # the same over tracking buoys (None if none tracked)
    searching: tuple[float, float, float] | None


def probe(overrides: Mapping[str, object], steps: int) -> Probe:
    """One condition under one rule: Xi, Theta and where kappa sits (all buoys, tracking, searching)."""
    sim = BatchSimulation(load_scenario("evasive", dict(overrides)))
    kappa, tracking = [], []
    while sim.t < steps:
        sim.advance(min(SAMPLE_EVERY, steps - sim.t))
        if sim.t > steps // 5:
            kappa.append(sim.agents["kappa"].ravel().copy())
            tracking.append(sim.agents["tracking"].ravel().copy())
    k, on = np.concatenate(kappa), np.concatenate(tracking).astype(bool)
    return Probe(float(np.mean(sim.xi_per_replica())), float(np.mean(sim.theta_per_replica())), _spread(k),
                 _spread(k[on]) if on.any() else None, _spread(k[~on]) if (~on).any() else None)  # fmt: skip


def _spread(values: np.ndarray) -> tuple[float, float, float]:
    low, middle, high = np.percentile(values, [10, 50, 90])
    return float(low), float(middle), float(high)


def mean_xi(condition: adaptive.Condition, rule: Mapping[str, object], steps: int, replicas: int, seed: int) -> float:
    """Mean Xi over the replicas of one tuning condition under one rule (a fixed k, or an adaptive rule)."""
    overrides = {"fleet.fast": condition.fast, "targets.count": condition.targets, "world.arena": condition.arena,
                 "agent.t_mem": 20, "run.replicas": replicas, "run.seed": seed, **rule}  # fmt: skip
    sim = BatchSimulation(load_scenario("evasive", overrides))
    sim.advance(steps)
    return float(np.mean(sim.xi_per_replica()))


@dataclass(frozen=True)
class Tuned:
    label: str
    ratios: tuple[float, ...]  # Xi relative to the condition's best fixed k, per condition

    @property
    def worst(self) -> float:
        return min(self.ratios)

    @property
    def mean(self) -> float:
        return float(np.mean(self.ratios))

    def reaching(self, share: float = 0.95) -> int:
        return sum(r >= share for r in self.ratios)


def anchored_rules(k_refs: Iterable[float], falls: Iterable[float], bands: Iterable[float]) -> dict[str, dict]:
    """The anchored rule at every combination of its reference k, fall per further target, and band."""
    return {
        f"anchored k_ref {k:g}, fall {f:g}, band {b:g}": {"agent.adapt": "anchored", "agent.adapt_k_ref": k,
                                                         "agent.adapt_k_fall": f, "agent.adapt_band": b}
        for k, f, b in itertools.product(k_refs, falls, bands)
    }  # fmt: skip


def tune(rules: Mapping[str, Mapping[str, object]], steps: int, replicas: int, seed: int,
         conditions: Sequence[adaptive.Condition] = tuple(adaptive.TUNING),
         fixed_k: Sequence[int] = tuple(adaptive.FIXED_K)) -> list[Tuned]:  # fmt: skip
    """Each rule's Xi relative to the best fixed k (of `fixed_k`) of each condition; fixed k = 10 and 14 and the
    `engagement` rule first, for comparison."""
    fixed = {k: [mean_xi(c, {"fleet.k": k}, steps, replicas, seed) for c in conditions] for k in fixed_k}
    best = [max(fixed[k][i] for k in fixed_k) for i in range(len(conditions))]

    def ratios(values: list[float]) -> tuple[float, ...]:
        return tuple(v / b if b else 0.0 for v, b in zip(values, best, strict=True))

    found = [Tuned(f"fixed k = {k}", ratios(fixed[k])) for k in (10, 14) if k in fixed]
    everything = {"engagement": {"agent.adapt": "engagement"}, **rules}
    for label, rule in everything.items():
        found.append(Tuned(label, ratios([mean_xi(c, rule, steps, replicas, seed) for c in conditions])))
    return found

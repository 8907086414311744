"""The confirmatory analysis of a set of rows, and the coverage check of its optimum estimator on the exploratory
curves."""

from collections.abc import Sequence

import numpy as np

from bob_sim.experiments.confirmatory import design
from bob_sim.experiments.confirmatory.measures import Pool, by_configuration, config_key, config_of, is_lost
from bob_sim.experiments.confirmatory.paper import Claims, Result
from bob_sim.experiments.confirmatory.peaks import coverage, fit_peak
from bob_sim.experiments.confirmatory.run import plan


def verdicts(rows: Sequence[dict], lost: bool = False) -> list[Result]:
    """The paper's claims decided on `rows`: without their lost runs (the primary estimand) or with `lost` all."""
    return Claims(Pool.of(rows, lost=lost)).all()


def lost_count(rows: Sequence[dict]) -> tuple[int, int]:
    """(lost runs, runs) among the rows, each replica of a configuration once."""
    groups = by_configuration(rows)
    return sum(is_lost(r, m) for m in groups.values() for r in m), sum(len(m) for m in groups.values())


def windows() -> list[tuple[str, tuple, dict, int]]:
    """(curve, window, overrides with the x axis under "x", replicas in the plan) of every pre-registered peak."""
    split = {"fleet.agents": 40, "fleet.fast": 10, "agent.t_mem": 20}
    found = [
        (
            f"k: fast={fast}, J={targets}",
            xs,
            {"agent.t_mem": 20, "fleet.fast": fast, "targets.count": targets, "x": "fleet.k"},
        )
        for (fast, targets), xs in design.K_WINDOWS.items()
    ]
    found += [
        (f"t_mem: fast={fast}", xs, {"fleet.k": 14, "fleet.fast": fast, "x": "agent.t_mem"})
        for fast, xs in design.MEMORY_WINDOWS.items()
    ]
    found += [
        (f"t_mem: v_max={v}", xs, {"fleet.k": 14, "fleet.v_slow": v, "x": "agent.t_mem"})
        for v, xs in list(design.SPEED_WINDOWS.items())[1:]
    ]
    found.append(("k_s = k_f (split-k)", design.DIAGONAL, {**split, "x": ("fleet.k", "fleet.k_fast")}))
    replicas: dict[str, int] = {}
    for planned in plan():
        key = config_key(planned.task.config)
        replicas[key] = replicas.get(key, 0) + 1
    return [(name, xs, spec, replicas[_key(spec, xs[0])]) for name, xs, spec in found]  # fmt: skip


def _key(spec: dict, x: int) -> str:
    """The configuration key of the window point at x."""
    fixed = {k: v for k, v in spec.items() if k != "x"}
    axes = spec["x"] if isinstance(spec["x"], tuple) else (spec["x"],)
    return config_key(config_of(design.SCENARIO, {**fixed, **dict.fromkeys(axes, x), "run.steps": design.STEPS}))


def coverage_table(exploratory: Sequence[dict], datasets: int = 1000) -> list[str]:
    """For every pre-registered window: how often the 95% intervals of the smoothed peak x* and of Theta there
    hold their estimands (and, for contrast, the grid argmax's percentile interval the true argmax), simulated with
    the plan's replicas drawn (a) from the exploratory runs of each window point, lost runs left out as the primary
    estimand does, and (b) from normal distributions of the same means and spreads."""
    groups = by_configuration(exploratory)
    rng = np.random.default_rng(0)
    lines = ["| curve | window | replicas | exploratory runs per point | smoothed x* | x* covered (runs / normal) | "
             "Theta* covered (runs / normal) | argmax covered (runs / normal) |",
             "|---|---|---|---|---|---|---|---|"]  # fmt: skip
    for seed, (name, xs, spec, replicas) in enumerate(windows()):
        xi_pools, theta_pools = [], []
        for x in xs:
            members = groups.get(_key(spec, x), [])
            kept = [r for r in members if not is_lost(r, members)]
            xi_pools.append(np.array([r["xi"] for r in kept]))
            theta_pools.append(np.array([r["theta"] for r in kept]))
        if any(p.size < 3 for p in xi_pools):
            lines.append(f"| {name} | {_span(xs)} | {replicas} | too few | | | | |")
            continue
        u, _ = fit_peak(xs, np.array([p.mean() for p in xi_pools]))
        runs = coverage(xs, xi_pools, replicas, datasets=datasets, seed=seed, theta_pools=theta_pools)
        normal = [[rng.normal(p.mean(), p.std(ddof=1), 5000) for p in pools] for pools in (xi_pools, theta_pools)]
        model = coverage(xs, normal[0], replicas, datasets=datasets, seed=seed, theta_pools=normal[1])
        sizes = sorted(p.size for p in xi_pools)
        cells = " | ".join(f"{runs[k]:.3f} / {model[k]:.3f}" for k in ("location", "theta", "argmax"))
        lines.append(f"| {name} | {_span(xs)} | {replicas} | {sizes[0]}..{sizes[-1]} | {np.exp(u):.2f} | {cells} |")
    return lines


def _span(xs: Sequence[int]) -> str:
    return f"{xs[0]}..{xs[-1]} ({len(xs)} points)"

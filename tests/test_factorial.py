"""`bob-sim factorial`: the 16 combinations of the four modelling choices, its cells, its gap measure, and its
effects read back from rows."""

import math

import numpy as np
import pytest

from bob_sim.experiments import factorial
from bob_sim.experiments.confirmatory import run
from bob_sim.experiments.sweep import Task
from bob_sim.scenario.model import scenario_from_dict


def test_sixteen_distinct_combinations_the_defaults_first() -> None:
    combos = factorial.combinations()
    assert len(combos) == 16 and len({c.name for c in combos}) == 16
    assert combos[0].labels == ("straight", "leaky", "synchronous", "0.5, 1")
    for combo in combos:  # each a valid scenario with its choices set
        scenario = scenario_from_dict(run.config_of("evasive", combo.overrides))
        assert scenario.targets.free_motion == combo.labels[0] and scenario.targets.counter == combo.labels[1]
        assert scenario.engine.update_order == combo.labels[2]
        assert (scenario.agent.c, scenario.agent.omega) == ((0.5, 1.0) if combo.labels[3] == "0.5, 1" else (2, 2))


def test_the_plan_runs_every_cell_at_every_combination_once() -> None:
    short = run.plan(factorial.families(True), factorial.STEPS, factorial.SEED)
    per_combo = len(factorial.SPLIT_CELLS) + sum(map(len, factorial.THETA_WINDOWS.values()))
    per_combo += len(factorial.SATURATION_ARENAS)
    assert len(short) == 16 * per_combo * factorial.REPLICAS
    lost = run.plan(factorial.families(False), factorial.LOST_STEPS, factorial.SEED)
    assert len(lost) == 16 * factorial.LOST_REPLICAS
    assert {p.task.config["run"]["seed"] for p in short + lost} == {factorial.SEED}


def test_gaps_are_long_unseen_stretches() -> None:
    unseen = np.array([1, 1, 1, 0, 1, 1, 1, 1, 1, 0, 1], dtype=bool)
    assert factorial.gap_count(unseen, 3) == 2 and factorial.gap_count(unseen, 5) == 1
    assert factorial.gap_count(unseen, 6) == 0


def test_a_measured_run_is_the_plain_run_with_its_longest_unseen_stretch() -> None:
    config = run.config_of("evasive", {"fleet.agents": 5, "fleet.k": 2, "world.arena": 40.0, "run.steps": 3000,
                                       "run.window": 100})  # fmt: skip
    row = factorial.run_measured(Task(0, {"fleet.k": 2}, 1, config))
    plain = run.run_task(Task(0, {"fleet.k": 2}, 1, config))
    assert row["xi"] == plain["xi"] and row["theta"] == plain["theta"]
    assert 0 <= row["longest_unseen_steps"] <= 3000 and row["longest_unseen_steps"] % 100 == 0
    assert row["gaps"] == 0  # 3,000 steps hold no 10,000-step gap


def _synthetic(planned: list, xi, lost_every: int = 0) -> list[dict]:
    rng = np.random.default_rng(4)
    rows = []
    for p in planned:
        value = xi(p.task.config) * (1 + 0.01 * rng.standard_normal())
        if lost_every and p.task.replica % lost_every == 0:
            value *= 0.3
        rows.append({"config": p.task.config, "replica": p.task.replica, "xi": value, "theta": value / 2,
                     "gaps": int(bool(lost_every and p.task.replica % lost_every == 0))})  # fmt: skip
    return rows


def test_the_effects_read_back_what_the_rows_hold(tmp_path) -> None:
    def xi(config: dict) -> float:
        fleet, arena = config["fleet"], config["world"]["arena"]
        if fleet["agents"] == 40:  # split-k: (6, 14) 20% above every common cell
            return 0.36 * (1.2 if (fleet["k"], fleet["k_fast"]) == (6, 14) else 1.0)
        if fleet["agents"] == 50 and fleet["fast"] == 0:  # saturation: Xi falls with the arena
            return min(0.999, 1.5 - 0.05 * arena)
        k, j = fleet["k"], config["targets"]["count"]
        return 0.5 - 0.1 * (math.log(k) - math.log(12 / j)) ** 2  # a peak at k = 12 / J

    short = _synthetic(run.plan(factorial.families(True), factorial.STEPS, factorial.SEED), xi)
    lost = _synthetic(run.plan(factorial.families(False), factorial.LOST_STEPS, factorial.SEED), lambda c: 0.8, 5)
    found = factorial.effects(short, lost)
    assert len(found) == 16
    for effect in found:
        assert effect.split_vs_paper.value == pytest.approx(math.log(1.2), abs=0.02)
        assert effect.peaks[0].location.value == pytest.approx(12, rel=0.05)
        assert effect.peaks[1].location.value == pytest.approx(4, rel=0.05)
        assert 50 / 10.68**2 < effect.saturation.value < 50 / 8.77**2  # Xi crosses 0.99 between these arenas
        assert effect.lost == (4, 20) and effect.gaps == (4, 20)
        assert factorial.persists(effect)["split-k"] is True
    assert "| straight | leaky | synchronous | 0.5, 1 |" in "\n".join(factorial.table(found))
    assert len(factorial.main_effects(found)) == 2 + 4
    decided = "\n".join(factorial.decisions(found))
    assert "**split-k**" in decided and "Holds at 16 of 16 combinations" in decided and "survives every" in decided
    assert "4 of 20 lost" not in decided and "32 of 160 lost" in decided  # 8 combinations of 20 runs, 4 lost each
    text = factorial.section(found, {"runs": 4160, "cpu_s": 3600.0, "versions": ["v"]}, "figures")
    assert text.startswith("## factorial:") and "![factorial](figures/factorial.png)" in text
    factorial.plot(found, tmp_path / "factorial.png")
    assert (tmp_path / "factorial.png").read_bytes()[:4] == b"\x89PNG"

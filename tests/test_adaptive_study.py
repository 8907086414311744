"""`bob-sim adaptive probe|tune`: where a rule puts kappa, and a rule's Xi against the best fixed k."""

import pytest

from bob_sim.cli import main
from bob_sim.experiments import adaptive_study as study
from bob_sim.experiments.figures import adaptive


def test_the_probe_reads_kappa_within_its_bounds() -> None:
    found = study.probe({"agent.adapt": "anchored", "run.replicas": 1, "run.seed": 3}, 1200)
    low, middle, high = found.kappa
    assert 1 <= low <= middle <= high <= 49
    assert 0 <= found.xi <= 1 and 0 <= found.theta <= 1
    fixed = study.probe({"fleet.k": 10, "run.replicas": 1, "run.seed": 3}, 1200)
    assert fixed.kappa == (10.0, 10.0, 10.0)  # a fixed k does not move


def test_tuning_ratios_are_against_the_best_fixed_k_of_each_condition() -> None:
    conditions = list(adaptive.TUNING)[:2]
    rules = study.anchored_rules([10.0], [0.2], [1.5, 3.0])
    found = study.tune(rules, steps=400, replicas=1, seed=5, conditions=conditions, fixed_k=(10, 14))
    assert [t.label for t in found] == ["fixed k = 10", "fixed k = 14", "engagement", *rules]
    by_label = {t.label: t for t in found}
    for i in range(len(conditions)):  # one of the two fixed k is the best: its ratio is 1
        assert max(by_label["fixed k = 10"].ratios[i], by_label["fixed k = 14"].ratios[i]) == pytest.approx(1.0)
    assert all(len(t.ratios) == 2 and t.worst <= t.mean for t in found)


def test_the_probe_command_refuses_a_fleet_it_cannot_have(capsys: pytest.CaptureFixture) -> None:
    assert main(["adaptive", "probe", "--fast", "60", "--steps", "10"]) == 2
    assert "--fast" in capsys.readouterr().err

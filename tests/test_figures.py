"""The figures of `bob-sim reproduce`: their definitions, and each claim check on synthetic data where the
claim is supported, not supported and undecided."""

import math

import numpy as np
import pytest

from bob_interfaces.validation import ParameterError
from bob_sim.experiments import figures as registry
from bob_sim.experiments.claims import Verdict
from bob_sim.experiments.figure import Cell, Data
from bob_sim.experiments.figures import (
    adaptive,
    density,
    fast_proportion,
    k_sweep,
    memory,
    memory_speed,
    sea,
    sea_k,
    split_k,
    theta_xi,
)
from bob_sim.experiments.report import grid_text
from bob_sim.experiments.statistics import Estimate
from bob_sim.experiments.sweep import plan

S, U, N = Verdict.SUPPORTED, Verdict.UNDECIDED, Verdict.NOT_SUPPORTED


def cell(xi: float, theta: float, se: float, replicas: int = 3) -> Cell:
    return Cell(Estimate(xi, se, replicas - 1.0), Estimate(theta, se, replicas - 1.0), replicas)


def synthetic(figure, means, se: float = 0.001, fresh_means=None) -> Data:
    """Grid cells of the given (Xi, Theta) means, and the held-out cells on 10 fresh replicas."""
    choice = {p: cell(*means(p), se) for p in figure.quick.grid}
    chosen = figure.held_out(choice)
    return Data(choice, {p: cell(*(fresh_means or means)(p), se, 10) for p in chosen})


def verdicts(findings) -> list[Verdict]:
    return [c.verdict for c in findings.claims]


PAPER = ["k-sweep", "theta-xi", "memory", "fast-proportion", "density", "memory-speed", "split-k"]
BEYOND = {
    "sea": sea.SEA_STEPS,
    "sea-k": sea.SEA_STEPS,
    "adaptive": adaptive.ADAPTIVE_STEPS,
}  # docs/model.md section 9, shorter runs


def test_every_figure_is_a_valid_sweep_in_both_modes() -> None:
    assert registry.names() == [*PAPER, *BEYOND]
    for figure in registry.FIGURES:
        if figure.name in PAPER:
            assert figure.full.steps == 400_000 and figure.full.replicas >= 3 and figure.full.fresh >= 10
        else:
            assert figure.full.steps == BEYOND[figure.name] and figure.full.replicas >= 3
        quick, full = figure.runs(True), figure.runs(False)
        smaller = 10 if figure.name in PAPER else 3  # quick mode's share of the full cost
        assert figure.quick.steps * sum(quick) < figure.full.steps * sum(full) / smaller
        for settings in (figure.quick, figure.full):
            assert all(isinstance(p, figure.point) for p in settings.grid)
            overrides = {**figure.fixed, "run.steps": settings.steps}
            tasks = plan(figure.scenario, overrides, [figure.overrides(p) for p in settings.grid], 1)
            assert len(tasks) == len(settings.grid)
    assert registry.select("all") == list(registry.FIGURES)
    assert registry.select("split-k") == [split_k.FIGURE]
    with pytest.raises(ParameterError, match="theta-xi"):
        registry.select("nope")


def test_the_report_names_every_figures_grid_an_unlimited_range_included() -> None:
    for figure in registry.FIGURES:
        for quick in (True, False):
            text = grid_text(figure, quick)
            assert all(f"{key} in " in text for key in figure.keys)
    assert "12.0, none}; radio.loss" in grid_text(sea.FIGURE, True)  # unlimited sorts last


def test_the_density_grid_spans_the_papers_range_finely_enough_for_a_factor_of_1_5() -> None:
    for settings in (density.FIGURE.quick, density.FIGURE.full):
        for agents, fast in density.SWARMS:
            arenas = sorted(p.arena for p in settings.grid if (p.agents, p.fast) == (agents, fast))
            assert arenas[0] == 4.0 and arenas[-1] == 445.0
            ratios = [(a / b) ** 2 for a, b in zip(arenas[1:], arenas, strict=False)]
            assert max(ratios) < 1.5


def test_split_k_holds_out_the_named_cells_and_the_best_of_each_kind() -> None:
    means = {p: (0.3, 0.3) for p in split_k.FIGURE.quick.grid}
    means[split_k.Point(2, 24)] = (0.5, 0.3)
    means[split_k.Point(18, 18)] = (0.45, 0.3)
    means[split_k.Point(24, 2)] = (0.4, 0.3)
    held = split_k.FIGURE.held({p: cell(*m, 0.001) for p, m in means.items()})
    named = [split_k.Point(*n) for n in split_k.NAMED]
    commons = [split_k.Point(k, k) for k in split_k.QUICK_K]
    best = {split_k.Point(2, 24), split_k.Point(18, 18), split_k.Point(24, 2)}  # of each kind
    assert len(held) == len(set(held)) == 10 and set(held) == {*best, *named, *commons}
    assert split_k.FIGURE.runs(False) == (432, 160) and split_k.FIGURE.full.fresh >= 10


def k_sweep_means(star: dict, floor: int = 0, j_sign: float = 1.0):
    """Xi(k) peaked at star[fast, J], falling with J (rising if j_sign < 0); up to k = floor a random-encounter
    floor: Xi the same for every J, Theta proportional to J."""

    def means(p):
        if p.k <= floor:
            return 0.05 + p.k / 100 + p.fast / 1000, 0.03 * p.k * p.targets
        base = 0.9 - j_sign * 0.1 * p.targets + p.fast / 100
        return base - abs(p.k - star[p.fast, p.targets]) / 100, 0.05 * p.targets + p.k / 100

    return means


STAR = {(0, 1): 16, (0, 2): 14, (0, 3): 12, (45, 1): 10, (45, 2): 8, (45, 3): 6}


def test_k_sweep_supported_with_a_named_random_encounter_floor() -> None:
    found = k_sweep.check(synthetic(k_sweep.FIGURE, k_sweep_means(STAR, floor=2)))
    assert {c: o.point.k for c, o in found.best.items()} == {k_sweep.Curve(*c): k for c, k in STAR.items()}
    assert verdicts(found) == [S] * 7, found.claims
    falls = found.claims[4]
    assert "random-encounter floor k <= 2" in falls.numbers and "Theta / J 0.030, 0.030, 0.030" in falls.numbers


def test_k_sweep_not_supported_when_xi_rises_with_j_and_k_star_with_it() -> None:
    star = {(f, j): k for (f, j), k in STAR.items()} | {(0, 3): 18, (45, 3): 12}
    found = k_sweep.check(synthetic(k_sweep.FIGURE, k_sweep_means(star, j_sign=-1.0)))
    claims = {c.text.split(" (")[0]: c.verdict for c in found.claims}
    assert claims["k* falls as the number of targets J grows."] is N
    assert claims["Xi falls as targets are added, at every k above the random-encounter floor."] is N


def test_k_sweep_undecided_when_noise_swamps_the_differences() -> None:
    found = k_sweep.check(synthetic(k_sweep.FIGURE, k_sweep_means(STAR), se=0.2))
    assert verdicts(found)[:5] == [U] * 5


def theta_xi_means(theta_star: dict[int, float]):
    """Xi peaked at k* = 14, 12, 10 for J = 1, 2, 3; Theta rising with k, equal to theta_star[J] at k*."""
    star = {1: 14, 2: 12, 3: 10}
    return lambda p: (0.8 - ((p.k - star[p.targets]) / 30) ** 2, theta_star[p.targets] + (p.k - star[p.targets]) / 100)


def test_theta_xi_balance_at_the_optimum_is_the_same_or_not() -> None:
    same = theta_xi.check(synthetic(theta_xi.FIGURE, theta_xi_means({1: 0.40, 2: 0.41, 3: 0.39})))
    assert verdicts(same) == [S, S]
    assert "J=2: Theta* 0.410 [0.390, 0.430] at k* = 12" in same.claims[0].numbers
    apart = theta_xi.check(synthetic(theta_xi.FIGURE, theta_xi_means({1: 0.30, 2: 0.45, 3: 0.60})))
    assert verdicts(apart)[0] is N
    noisy = theta_xi.check(synthetic(theta_xi.FIGURE, theta_xi_means({1: 0.40, 2: 0.41, 3: 0.39}), se=0.05))
    assert verdicts(noisy)[0] is U
    flat = theta_xi.check(synthetic(theta_xi.FIGURE, lambda p: (0.5, 0.1 * p.targets + p.k / 60)))
    assert verdicts(flat) == [U, U]  # Xi flat in k: k* could be anywhere, so Theta there cannot be told apart


MEMORY_SHAPE = {0: 0.05, 1: 0.3, 2: 0.45, 3: 0.5, 5: 0.55, 8: 0.6, 12: 0.58, 16: 0.55, 20: 0.52, 25: 0.48,
                30: 0.45, 40: 0.4, 50: 0.35}  # fmt: skip


def test_memory_claims_on_the_papers_shape_and_against_it() -> None:
    found = memory.check(
        synthetic(memory.FIGURE, lambda p: (MEMORY_SHAPE[p.t_mem] + p.fast / 100, 0.1 + p.t_mem / 100))
    )
    assert {f: o.point.t_mem for f, o in found.best.items()} == {0: 8, 15: 8}
    assert verdicts(found) == [S] * 4
    against = memory.check(synthetic(memory.FIGURE, lambda p: (0.4 + p.t_mem / 200, 0.6 - p.t_mem / 100)))
    assert verdicts(against) == [N, N, N, U]  # no failure at 0, no sharp gain, no degradation; the best is the last


def test_fast_proportion_claims() -> None:
    star = {0: 16, 15: 14, 30: 12, 45: 10}

    def means(p):
        theta = 0.2 + p.fast / 200
        if p.fast not in star:
            return 0.3 + p.fast / 100, theta
        return 0.3 + p.fast / 100 - abs(p.k - star[p.fast]) / 100, theta + (p.k - star[p.fast]) / 100

    found = fast_proportion.check(synthetic(fast_proportion.FIGURE, means))
    assert {f: o.point.k for f, o in found.best.items()} == star
    assert verdicts(found) == [S, S, S]
    flat = fast_proportion.check(
        synthetic(fast_proportion.FIGURE, lambda p: (0.5 - abs(p.k - 12) / 100, 0.4 - p.fast / 200))
    )
    assert verdicts(flat) == [N, N, N]  # Xi flat and Theta falling with the fast agents, k* staying at 12


def sigmoid(d: float, low: float, high: float) -> float:
    """Xi rising from 0.1 at density `low` to 0.99 at `high`, linear in log density between, flat outside."""
    u = (math.log(d) - math.log(low)) / (math.log(high) - math.log(low))
    return float(np.clip(0.1 + 0.89 * u, 0.0, 1.0))


def density_means(factor: float = 1.0, smaller: float = 0.0):
    """The reference swarm's boundaries at factor x the paper's; the smaller swarms `smaller` below it at the
    same density."""

    def means(p):
        xi = sigmoid(density.density(p), density.PAPER_LOW * factor, density.PAPER_HIGH * factor)
        return (xi if p.agents == 50 else max(0.0, xi - smaller)), 0.3

    return means


def test_density_boundaries_and_swarms_compared() -> None:
    found = density.check(synthetic(density.FIGURE, density_means()))
    assert verdicts(found) == [S, S, S, S, N, S]  # equal density matches; at equal arena the smaller swarms are
    low, high = found.boundaries[density.Swarm(50, 0)]  # sparser, and here their Xi is then 0.1 or more lower
    assert low.value == pytest.approx(0.03, rel=0.01) and 1 / 1.5 < high.value < 1.5  # placed within the grid step
    off = density.check(synthetic(density.FIGURE, density_means(factor=5.0)))
    assert [off.claims[1].verdict, off.claims[3].verdict] == [N, N]
    worse = density.check(synthetic(density.FIGURE, density_means(smaller=0.3)))
    assert [worse.claims[4].verdict, worse.claims[5].verdict] == [N, N]


def test_density_equal_arena_claim_when_the_smaller_swarms_keep_up() -> None:
    def means(p):
        return sigmoid(p.arena**-2 * 50, density.PAPER_LOW, density.PAPER_HIGH), 0.3  # Xi set by the arena alone

    assert density.check(synthetic(density.FIGURE, means)).claims[4].verdict is S


def test_memory_speed_optimum_the_same_or_not() -> None:
    def means(best: dict[float, int]):
        return lambda p: (0.5 + p.speed - abs(p.t_mem - best[p.speed]) / 100, 0.3)

    same = memory_speed.check(synthetic(memory_speed.FIGURE, means(dict.fromkeys(memory_speed.SPEEDS, 10))))
    assert verdicts(same) == [S]
    apart = memory_speed.check(synthetic(memory_speed.FIGURE, means({0.1: 2, 0.15: 5, 0.2: 20, 0.26: 50})))
    assert verdicts(apart) == [N]


def split_means(bonus: dict[tuple[int, int], float]):
    """Xi peaked at (10, 10), plus `bonus` at some cells."""
    return lambda p: (0.6 - ((p.k_s - 10) ** 2 + (p.k_f - 10) ** 2) / 1000 + bonus.get(tuple(p), 0.0), 0.3)


def test_split_k_supported_when_the_common_ten_is_best() -> None:
    found = split_k.check(synthetic(split_k.FIGURE, split_means({})))
    assert found.chosen[split_k.COMMON] == split_k.Point(10, 10)
    assert verdicts(found) == [S, S, N]


def test_split_k_not_supported_when_k_f_above_k_s_is_clearly_better() -> None:
    found = split_k.check(synthetic(split_k.FIGURE, split_means({(6, 14): 0.1})))
    assert found.chosen[split_k.MORE] == split_k.Point(6, 14)
    assert verdicts(found) == [N, N, S]


def test_split_k_values_the_chosen_cells_on_fresh_replicas_only() -> None:
    lucky = split_means({(6, 14): 0.1})  # the grid's replicas favour (6, 14) ...
    found = split_k.check(synthetic(split_k.FIGURE, lucky, fresh_means=split_means({})))  # ... fresh ones do not
    assert found.chosen[split_k.MORE] == split_k.Point(6, 14)
    assert verdicts(found) == [S, S, N]
    noisy = split_k.check(synthetic(split_k.FIGURE, split_means({(6, 14): 0.01}), se=0.05))
    assert verdicts(noisy) == [U, U, U]


def test_a_figures_data_keeps_fresh_rows_of_held_out_cells_only() -> None:
    figure = split_k.FIGURE
    first, *others = figure.quick.grid

    def rows(points, replicas, xi: float) -> list[dict]:
        return [{**figure.overrides(p), "replica": r, "xi": xi, "theta": 0.3} for p in points for r in replicas]

    grid = rows([first], range(4), 0.9) + rows(others, range(3), 0.3)  # the first cell is best, on 4 replicas
    held = set(figure.held_out(figure.table(grid)))
    stray = next(p for p in others if p not in held)
    data = figure.data(grid, rows([first, stray], range(1000, 1002), 0.5))
    assert first in held and data.choice[first].replicas == 4 and set(data.fresh) == {first}
    assert data.fresh[first].xi.value == 0.5 and data.fresh[first].replicas == 2


def test_a_check_refuses_an_optimum_without_fresh_replicas() -> None:
    data = synthetic(memory.FIGURE, lambda p: (MEMORY_SHAPE[p.t_mem], 0.3))
    with pytest.raises(ValueError, match="no fresh replicas"):
        memory.check(Data(data.choice, {}))


def test_sea_judges_each_degradation_from_the_ideal_end() -> None:
    def means(p):  # Xi falls with every degradation, except that pose noise does nothing
        cost = (0.0 if p.radio_range is None else 1.0 / p.radio_range) + p.loss + (1.0 - p.p_detect)
        return 0.6 - 0.4 * cost, 0.3

    found = sea.check(synthetic(sea.FIGURE, means))
    assert verdicts(found) == [S, S, N, S]  # range, loss, pose noise (flat: no fall), detection
    assert "unlimited" in "\n".join(found.details)
    assert sea.FIGURE.held_out({}) == [] and sea.FIGURE.runs(True)[1] == 0


def adaptive_means(engagement: float, anchored: float):
    """Xi(k) peaked at k = 8 in every condition; each adaptive rule at its ratio of that peak."""

    def means(p):
        top = 0.5 if adaptive.group(adaptive.condition(p)) == "tuning" else 0.3
        if p.adapt != "none":
            return top * {"engagement": engagement, "anchored": anchored}[p.adapt], 0.4
        return top - 0.002 * (p.k - 8) ** 2, 0.3

    return means


@pytest.mark.parametrize(
    ("engagement", "anchored", "expected"),
    [(0.99, 0.99, [S] * 12), (0.7, 0.7, [N] * 12), (0.7, 0.99, [N] * 6 + [S] * 6)],
)
def test_adaptive_compares_each_rule_with_the_best_fixed_k_and_k14_on_fresh_replicas(
    engagement: float, anchored: float, expected
) -> None:
    data = synthetic(adaptive.FIGURE, adaptive_means(engagement, anchored))
    assert len(data.fresh) == 4 * len(adaptive.SUITE) == 4 * 100
    found = adaptive.check(data)
    assert verdicts(found) == expected  # goal and "beats k = 14" per rule, for tuning, held-out and unseen
    groups = [adaptive.group(c) for c in adaptive.SUITE]
    assert [groups.count(g) for g in adaptive.GROUPS] == [12, 52, 36]
    assert list(adaptive.SUITE)[:64] == list(adaptive.TUNING | adaptive.HELD_OUT)  # the unseen ones append
    conditions = found.details[found.details.index("") + 3]
    assert conditions.endswith(f"| {engagement:.3f} | {anchored:.3f} |")  # each rule's ratio to the best fixed k
    baselines = {row.split(" | ")[0].strip("| "): row for row in found.table[2:]}
    assert list(baselines) == ["oracle", "k = 8 everywhere", "k = 14 everywhere", "`engagement`", "`anchored`"]
    assert "| 12 of 12; 1.00; 1.000 |" in baselines["k = 8 everywhere"]  # the peak is at k = 8 everywhere
    assert f"{engagement:.2f}; {engagement:.3f} |" in baselines["`engagement`"]
    summary = found.details[2 : found.details.index("")]
    assert len(summary) == 2 * len(set(adaptive.SUITE.values()))  # per departure and rule
    at_goal, above = 12 * (anchored >= 0.95), 12 * (anchored * 0.5 > 0.5 - 0.002 * 6**2)  # k = 14: 6 from the peak
    assert summary[1] == f"| tuning | anchored | 12 | {anchored:.3f} | {anchored:.3f} | {at_goal} | {above} |"


def test_adaptive_holds_out_the_preset_k_once_where_it_is_the_best_fixed_k() -> None:
    def means(p):  # Xi(k) peaked at the preset's k in every condition
        return (0.45 if p.adapt != "none" else 0.5 - 0.002 * (p.k - adaptive.PRESET_K) ** 2), 0.3

    data = synthetic(adaptive.FIGURE, means)
    assert len(data.fresh) == len(adaptive.FIGURE.held(data.choice)) == 3 * len(adaptive.SUITE)
    assert len(adaptive.FIGURE.held_out(data.choice)) == 4 * len(adaptive.SUITE)  # the preset's k named twice
    assert verdicts(adaptive.check(data)) == [N] * 12  # 0.9 of the best fixed k, and below k = 14


def test_sea_k_asks_whether_k_star_moves_with_range_and_noise() -> None:
    def means(p):  # k* = 8 on the ideal sea and with noise; 20 with a short range
        peak = 20 if p.radio_range == 3.0 else 8
        return 0.5 - 0.01 * (p.k - peak) ** 2, 0.3

    found = sea_k.check(synthetic(sea_k.FIGURE, means))
    assert verdicts(found) == [N, N, S, S]  # range: moves (both swarms); noise: stays (both swarms)


def test_sea_k_places_k_star_finer_than_its_margin_where_the_pose_noise_moves_it() -> None:
    def means(p):  # the peak moves by 1 from the ideal sea to sigma_p = 1: 15, 15, 16
        peak = 20 if p.radio_range == 3.0 else 15 + (p.pose_sigma == 1.0)
        return 0.5 - 0.01 * (p.k - peak) ** 2, 0.3

    found = sea_k.check(synthetic(sea_k.FIGURE, means, se=0.0005))
    assert verdicts(found)[2:] == [S, S]  # k* 15, 15, 16; on a grid stepping 14 -> 17 it would be 14, 14, 17
    assert "k*: ideal: 15, σ_p=0.5: 15, σ_p=1: 16" in found.claims[2].numbers

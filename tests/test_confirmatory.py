"""The pre-registered confirmatory analysis: its optimum estimator (and that estimator's coverage on plateaus),
its effects, its plan (a new seed, every configuration once) and its resumable run."""

import json
import math
from pathlib import Path

import numpy as np
import pytest

from bob_interfaces.randomness import run_key
from bob_interfaces.validation import ParameterError
from bob_sim.cli import main
from bob_sim.experiments.claims import Verdict
from bob_sim.experiments.confirmatory import design, paper, run
from bob_sim.experiments.confirmatory.measures import Cell, Pool, config_key, config_of, largest_fall, log_ratio
from bob_sim.experiments.confirmatory.peaks import coverage, fit_peak, peak
from bob_sim.experiments.statistics import Draws, Estimate


def test_the_peak_fit_finds_a_vertex_and_keeps_to_its_window() -> None:
    xs = [4, 6, 8, 10, 12, 16]
    u = np.log(xs)
    centre = math.log(9.0)
    u_star, top = fit_peak(xs, 0.5 - (u - centre) ** 2)
    assert math.exp(u_star) == pytest.approx(9.0) and top == pytest.approx(0.5)
    u_star, _ = fit_peak(xs, 0.5 - (u - math.log(30.0)) ** 2)  # the vertex beyond the window: its end
    assert math.exp(u_star) == pytest.approx(16.0)
    u_star, _ = fit_peak(xs, 0.5 + (u - math.log(6.0)) ** 2)  # convex: the better end, the farther one here
    assert math.exp(u_star) == pytest.approx(16.0)
    rows = np.stack([0.5 - (u - math.log(m)) ** 2 for m in (5.0, 7.0, 11.0)])  # one peak per row
    assert np.exp(fit_peak(xs, rows)[0]) == pytest.approx([5.0, 7.0, 11.0])
    with pytest.raises(ValueError):
        fit_peak([3, 2, 1], np.zeros(3))


def _plateau(shape: str, xs: list[int]) -> np.ndarray:
    """Mean Xi along a window: a flat top of +-0.002 over several points, symmetric or skewed."""
    u = np.log(np.asarray(xs, dtype=float)) - math.log(12.0)
    if shape == "flat":
        return 0.30 - 0.03 * np.maximum(np.abs(u) - 0.25, 0.0) ** 2
    return 0.30 - 0.08 * np.maximum(-u - 0.15, 0.0) ** 2 - 0.01 * np.maximum(u - 0.1, 0.0)  # steep left, slow right


@pytest.mark.parametrize("shape", ["flat", "skewed"])
def test_the_smoothed_peak_covers_its_estimand_on_a_plateau(shape: str) -> None:
    """Normal replicas (SD 0.01 around a plateau whose top is flat within noise): the 95% interval of the smoothed
    peak holds the estimand (the fit to the true means) about 95% of the time, at 10 and at 20 replicas."""
    xs = [6, 7, 8, 10, 12, 14, 16, 20, 25]
    truth = _plateau(shape, xs)
    rng = np.random.default_rng(1)
    pools = [rng.normal(m, 0.01, 4000) for m in truth]
    pools = [p - p.mean() + m for p, m in zip(pools, truth, strict=True)]  # the pool's mean is the truth exactly
    for replicas in (10, 20):
        held = coverage(xs, pools, replicas, datasets=300, draws=1000, seed=replicas)
        assert 0.90 <= held["location"] <= 0.99, held


def test_a_cells_redraws_follow_its_replicas_and_its_key() -> None:
    rng = np.random.default_rng(2)
    xi = rng.normal(0.3, 0.01, 20)
    cell = Cell("a", xi, 0.5 * xi + rng.normal(0, 0.001, 20))
    again = Cell("a", cell.xi_values, cell.theta_values)
    other = Cell("b", cell.xi_values, cell.theta_values)
    assert np.array_equal(cell.draws[0], again.draws[0]) and not np.array_equal(cell.draws[0], other.draws[0])
    assert np.std(cell.draws[0]) == pytest.approx(cell.xi.se * math.sqrt(19 / 17), rel=0.03)  # t(19)
    assert np.corrcoef(cell.draws[0], cell.draws[1])[0, 1] > 0.9  # Xi and Theta of a replica move together


def test_the_largest_fall_and_a_log_ratio() -> None:
    def fixed(values: list[float]) -> list[Draws]:
        return [Draws(v, np.full(4, v)) for v in values]

    assert largest_fall(fixed([1.0, 2.0, 3.0])).value == pytest.approx(math.log(2.0 / 3.0))  # rises: negative
    assert largest_fall(fixed([1.0, 4.0, 2.0, 3.0])).value == pytest.approx(math.log(2.0))  # 4 -> 2, not 4 -> 3
    assert largest_fall(fixed([3.0, 1.0, 2.0, 9.0])).value == pytest.approx(math.log(3.0))
    ratio = log_ratio(Estimate(0.2, 0.002, 9), Estimate(0.1, 0.001, 9))
    assert ratio.value == pytest.approx(math.log(2.0)) and ratio.se == pytest.approx(math.sqrt(2) * 0.01)


def test_a_test_decides_against_its_threshold() -> None:
    above = paper.Test("a", Estimate(0.05, 0.005, 20), design.NEGLIGIBLE)  # +5% against a 2% band
    small = paper.Test("b", Estimate(0.01, 0.002, 20), design.NEGLIGIBLE)  # a real but negligible +1%
    unsure = paper.Test("c", Estimate(0.02, 0.01, 20), design.NEGLIGIBLE)
    assert paper.result("X", "f", "s", [above]).verdict is Verdict.SUPPORTED
    assert paper.result("X", "f", "s", [above, small]).verdict is Verdict.NOT_SUPPORTED
    decided = paper.result("X", "f", "s", [above, unsure])
    assert decided.verdict is Verdict.UNDECIDED and decided.deciding.label == "c"
    upper = paper.Test("d", Estimate(0.05, 0.005, 20), design.NEGLIGIBLE, upper=True)
    assert paper.result("X", "f", "s", [upper]).verdict is Verdict.NOT_SUPPORTED


def _rows(overrides: dict, xi: np.ndarray, theta: np.ndarray, seed: int = design.SEED) -> list[dict]:
    config = config_of("evasive", {**overrides, "run.steps": design.STEPS, "run.seed": seed})
    return [{"config": config, "replica": r, "xi": float(x), "theta": float(t), "seed": seed, "version": "v"}
            for r, (x, t) in enumerate(zip(xi, theta, strict=True))]  # fmt: skip


def test_the_pool_finds_cells_by_configuration_and_leaves_lost_runs_out() -> None:
    xi = np.array([0.30, 0.31, 0.29, 0.30, 0.05])  # the last is lost (below 3/4 of the median)
    rows = _rows({"fleet.k": 9, "agent.t_mem": 20}, xi, xi / 2)
    found = Pool.of(rows).cell({"fleet.k": 9, "agent.t_mem": 20})
    assert found.replicas == 4 and found.xi.value == pytest.approx(0.30)
    assert Pool.of(rows, lost=True).cell({"fleet.k": 9, "agent.t_mem": 20}).replicas == 5
    with pytest.raises(KeyError, match="no rows"):
        Pool.of(rows).cell({"fleet.k": 10, "agent.t_mem": 20})


def test_k_falls_when_fast_agents_join_on_synthetic_curves() -> None:
    """P2 on made-up curves: peaks at k = 14 (50 BoB-0) and 9 (45 BoB-1), clearly apart: supported; the same peak:
    not supported (a shift inside the 5% band)."""
    rng = np.random.default_rng(3)

    def curves(peaks: dict[int, float]) -> list[dict]:
        rows = []
        for j in (1, 2, 3):
            for fast, top in peaks.items():
                for k in design.K_WINDOWS[(fast, j)]:
                    mean = 0.5 - 0.1 * (math.log(k) - math.log(top / j**0.3)) ** 2
                    xi = rng.normal(mean, 0.003, 10)
                    rows += _rows({"agent.t_mem": 20, "fleet.fast": fast, "targets.count": j, "fleet.k": k}, xi, xi)
        return rows

    assert paper.Claims(Pool.of(curves({0: 14.0, 45: 9.0}))).k_falls_with_fast().verdict is Verdict.SUPPORTED
    same = paper.Claims(Pool.of(curves({0: 10.0, 45: 10.0}))).k_falls_with_fast()
    assert same.verdict is Verdict.NOT_SUPPORTED


def test_the_plan_runs_each_configuration_once_on_keys_no_exploratory_run_used() -> None:
    planned = run.plan()
    keys = [(config_key(p.task.config), p.task.replica) for p in planned]
    assert len(keys) == len(set(keys))
    assert {p.task.config["run"]["seed"] for p in planned} == {design.SEED}
    assert {p.task.config["run"]["steps"] for p in planned} == {design.STEPS}
    exploratory = {run_key(0, r) for r in range(10_000)}  # grid 0.., fresh 1000.., split-k 2000.., --at up to 2559
    assert not exploratory & {run_key(design.SEED, p.task.replica) for p in planned}
    # a configuration two families need runs once, with the larger count (Figure 2's 15 BoB-1 at k = 12, J = 1)
    line = config_key(config_of("evasive", {"agent.t_mem": 20, "fleet.fast": 15, "fleet.k": 12,
                                           "run.steps": design.STEPS, "run.seed": design.SEED}))  # fmt: skip
    assert sum(config_key(p.task.config) == line for p in planned) == design.THETA_XI_REPLICAS


def test_a_small_design_runs_resumes_and_refuses_another(tmp_path: Path) -> None:
    small = (
        design.Family("a", {"fleet.agents": 6, "world.arena": 6.0}, ("fleet.k",), ((2,), (3,)), 2),
        design.Family("b", {"fleet.agents": 6, "world.arena": 6.0, "fleet.k": 3}, ("agent.t_mem",), ((20,), (5,)), 3),
    )
    out = tmp_path / "confirm"
    # (k=3, t_mem=20) is in both: it runs once, in family a, with b's 3 replicas
    assert run.run(out, 1, families=small, steps=300) == 2 + 3 + 3
    rows = run.stored_rows(out)
    assert len(rows) == 8 and {r["family"] for r in rows} == {"a", "b"}
    for row in rows:
        assert row["seed"] == design.SEED and row["version"] and row["config"]["fleet"]["agents"] == 6
    shared = [r for r in rows if r["family"] == "a" and r["fleet.k"] == 3]
    assert len(shared) == 3 and shared[0]["config"]["agent"]["t_mem"] == 20
    with (out / "b" / "results.jsonl").open("a") as handle:
        handle.write('{"cut short')  # a kill mid-line
    assert run.run(out, 1, families=small, steps=300) == 0
    assert len(run.stored_rows(out)) == 8
    lines = (out / "b" / "results.jsonl").read_text().splitlines()
    assert all(json.loads(line) for line in lines)
    other = (design.Family("a", {"fleet.agents": 6, "world.arena": 6.0}, ("fleet.k",), ((2,),), 2),)
    with pytest.raises(ParameterError, match="same confirmatory plan"):
        run.run(out, 1, families=other, steps=300)


def test_the_plan_command_prints_the_seed_and_the_runs(capsys: pytest.CaptureFixture) -> None:
    assert main(["confirm", "plan"]) == 0
    printed = capsys.readouterr().out
    assert f"seed {design.SEED}" in printed and f"{len(run.plan()):,} runs" in printed


def test_a_peak_reads_theta_where_xi_peaks() -> None:
    xs = [6, 8, 10, 12, 16]
    u = np.log(xs)
    cells = []
    for i, x in enumerate(xs):
        xi = np.full(10, 0.4 - (u[i] - math.log(10.0)) ** 2) + np.linspace(-1e-4, 1e-4, 10)
        cells.append(Cell(f"x={x}", xi, np.full(10, 0.01 * x) + np.linspace(-1e-4, 1e-4, 10)))
    found = peak(xs, cells)
    assert found.location.value == pytest.approx(10.0, rel=1e-3) and found.theta.value == pytest.approx(0.1, rel=1e-3)
    assert not found.at_edge()

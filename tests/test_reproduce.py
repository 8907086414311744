"""`bob-sim reproduce`: analysis functions on synthetic data with known answers, the claim checks, the
experiment definitions, and the command writing PNG + CSV + REPORT.md sections through Dask."""

import csv
import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from bob_sim.cli import main
from bob_sim.experiments import analysis, claims, figures
from bob_sim.experiments.analysis import Estimate
from bob_sim.experiments.sweep import plan

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def points_from(curve: dict[tuple, float], keys: tuple[str, ...], se: float = 0.001, theta=None) -> list[dict]:
    """Aggregated points with the given Xi means (and Theta means, default Xi / 2)."""
    return [
        {**dict(zip(keys, x, strict=True)), "replicas": 3, "xi_mean": xi, "xi_se": se,
         "theta_mean": xi / 2 if theta is None else theta[x], "theta_se": se}
        for x, xi in curve.items()
    ]  # fmt: skip


def test_mean_and_standard_error() -> None:
    estimate = analysis.mean_se([1.0, 2.0, 3.0])
    assert estimate.mean == 2.0 and estimate.se == pytest.approx(1 / math.sqrt(3))
    single = analysis.mean_se([0.5])
    assert single.mean == 0.5 and math.isnan(single.se) and single.spread == 0.0
    with pytest.raises(ValueError):
        analysis.mean_se([])


def test_aggregate_groups_replicas_by_point_in_first_seen_order() -> None:
    rows = [
        {"k": 2, "J": 1, "replica": 0, "xi": 0.2, "theta": 0.1},
        {"k": 1, "J": 1, "replica": 0, "xi": 0.5, "theta": 0.4},
        {"k": 2, "J": 1, "replica": 1, "xi": 0.4, "theta": 0.3},
        {"k": 1, "J": 1, "replica": 1, "xi": 0.7, "theta": 0.2},
    ]
    result = analysis.aggregate(rows, ("k", "J"))
    assert [(p["k"], p["J"], p["replicas"]) for p in result] == [(2, 1, 2), (1, 1, 2)]
    assert result[0]["xi_mean"] == pytest.approx(0.3) and result[0]["xi_se"] == pytest.approx(0.1)
    assert result[1]["theta_mean"] == pytest.approx(0.3) and result[1]["theta_se"] == pytest.approx(0.1)


def test_optimum_of_a_parabola_and_of_a_monotone_curve() -> None:
    xs = list(range(1, 31))
    peak = [Estimate(1 - (x - 12) ** 2 / 400, 0.001) for x in xs]
    best = analysis.optimum(xs, peak)
    assert best.x == 12 and best.interior and best.best.mean == 1.0
    assert best.low <= 12 <= best.high and set(best.near) == {11, 12, 13}  # 1/400 apart: beyond 2 SE beyond 13
    rising = analysis.optimum(xs, [Estimate(x / 30, 0.001) for x in xs])
    assert rising.x == 30 and not rising.interior
    noisy = analysis.optimum(xs, [Estimate(1 - (x - 12) ** 2 / 400, 0.5) for x in xs])
    assert noisy.x == 12 and not noisy.interior and len(noisy.near) == len(xs)


def test_exceeds_counts_two_combined_standard_errors() -> None:
    assert analysis.exceeds(Estimate(1.0, 0.1), Estimate(0.7, 0.1))  # 0.3 > 2 * 0.141
    assert not analysis.exceeds(Estimate(1.0, 0.1), Estimate(0.75, 0.1))  # 0.25 < 0.283
    assert analysis.exceeds(Estimate(1.0, math.nan), Estimate(0.99, math.nan))  # unknown SE counts as 0


def test_rank_correlation() -> None:
    assert analysis.rank_correlation([1, 2, 3, 4], [0.1, 0.5, 0.7, 2.0]) == pytest.approx(1.0)
    assert analysis.rank_correlation([1, 2, 3, 4], [9, 8, 7, 1]) == pytest.approx(-1.0)
    assert list(analysis.ranks([5, 1, 5, 3])) == [3.5, 1.0, 3.5, 2.0]
    assert math.isnan(analysis.rank_correlation([1, 2, 3], [4, 4, 4]))


def test_crossing_interpolates_where_the_grid_brackets_the_level() -> None:
    assert analysis.crossing([0, 1, 2, 3], [0.0, 0.2, 0.4, 0.6], 0.3, log_x=False) == pytest.approx(1.5)
    assert analysis.crossing([1, 10, 100], [0.0, 0.0, 1.0], 0.5) == pytest.approx(math.sqrt(1000))  # log midpoint
    assert analysis.crossing([3, 1, 2], [0.6, 0.0, 0.2], 0.4, log_x=False) == pytest.approx(2.5)  # unsorted input
    assert analysis.crossing([1, 2, 3], [0.5, 0.6, 0.7], 0.4) is None  # already above at the first x
    assert analysis.crossing([1, 2, 3], [0.1, 0.2, 0.3], 0.4) is None  # never reaches it


def sigmoid_in_log(density: np.ndarray, low: float, high: float) -> np.ndarray:
    """Xi rising from 0 to 1, crossing 0.1 at `low` and 0.9 at `high` (log-linear between)."""
    u = (np.log(density) - np.log(low)) / (np.log(high) - np.log(low))
    return np.clip(0.1 + 0.8 * u, 0.0, 1.0)


def test_phases_of_a_known_density_curve() -> None:
    densities = np.geomspace(1e-4, 10, 41)
    found = analysis.phases(densities, sigmoid_in_log(densities, 3e-2, 1.0))
    assert found.low == pytest.approx(3e-2, rel=1e-6) and found.high == pytest.approx(1.0, rel=1e-6)
    flat = analysis.phases(densities, np.full(densities.size, 0.95))
    assert flat.low is None and flat.high is None


def test_density_claims_on_a_curve_with_the_papers_boundaries() -> None:
    arenas = figures.arenas(30)
    curve = {}
    for agents, fast in figures.DENSITY_SWARMS:
        xi = sigmoid_in_log(np.array([agents / a**2 for a in arenas]), 3e-2 * agents / 50, 1.0 * agents / 50)
        curve.update({(agents, fast, a): float(x) for a, x in zip(arenas, xi, strict=True)})
    found = claims.check_density(points_from(curve, ("fleet.agents", "fleet.fast", "world.arena")))
    low, high, match = found.claims
    assert low.verdict == claims.SUPPORTED and high.verdict == claims.SUPPORTED
    assert "0.03 agents" in low.numbers and "boundary 1 agents" in high.numbers
    assert match.verdict == claims.SUPPORTED  # boundaries scaled with N: the same Xi in the same arena
    shifted = {key: (x if key[0] == 50 else 0.0) for key, x in curve.items()}
    found = claims.check_density(points_from(shifted, ("fleet.agents", "fleet.fast", "world.arena")))
    assert found.claims[2].verdict == claims.NOT_SUPPORTED


def test_split_k_claims_find_a_planted_optimum() -> None:
    ks = [2, 6, 10, 14, 18]
    keys = ("fleet.k", "fleet.k_fast")
    curve = {(a, b): 0.8 - ((a - 10) ** 2 + (b - 10) ** 2) / 1000 for a in ks for b in ks}
    found = claims.check_split_k(points_from(curve, keys))
    assert found.marks["optimum"] == (10, 10)
    assert [c.verdict for c in found.claims] == [claims.SUPPORTED, claims.SUPPORTED]
    curve[(6, 14)] = 0.95  # a differentiated strategy clearly better
    found = claims.check_split_k(points_from(curve, keys))
    assert found.marks["optimum"] == (6, 14)
    assert [c.verdict for c in found.claims] == [claims.NOT_SUPPORTED, claims.NOT_SUPPORTED]


def test_memory_claims_on_the_papers_shape() -> None:
    memory = [0, 1, 2, 3, 5, 8, 12, 20, 30, 50]
    shape = {0: 0.05, 1: 0.3, 2: 0.45, 3: 0.5, 5: 0.55, 8: 0.6, 12: 0.58, 20: 0.52, 30: 0.45, 50: 0.35}
    curve = {(f, t): shape[t] + f / 100 for f in (0, 15) for t in memory}
    theta = {(f, t): 0.1 + t / 100 for f in (0, 15) for t in memory}
    found = claims.check_memory(points_from(curve, ("fleet.fast", "agent.t_mem"), theta=theta))
    assert found.marks == {"0": 8, "15": 8}
    assert all(c.verdict == claims.SUPPORTED for c in found.claims), found.claims
    falling_theta = {key: 0.6 - key[1] / 100 for key in theta}
    found = claims.check_memory(points_from(curve, ("fleet.fast", "agent.t_mem"), theta=falling_theta))
    assert found.claims[-1].verdict == claims.NOT_SUPPORTED


def test_k_sweep_claims_read_k_star_per_curve() -> None:
    keys = ("fleet.fast", "targets.count", "fleet.k")
    star = {(0, 1): 15, (0, 2): 13, (0, 3): 11, (45, 1): 10, (45, 2): 9, (45, 3): 8}
    curve = {(f, j, k): 0.9 - 0.1 * j + f / 100 - ((k - star[f, j]) / 40) ** 2
             for (f, j) in star for k in range(1, 50)}  # fmt: skip
    theta = {key: 0.05 * key[1] + key[2] / 100 for key in curve}
    found = claims.check_k_sweep(points_from(curve, keys, theta=theta))
    assert found.marks["optima"] == {f"{f},{j}": k for (f, j), k in star.items()}
    assert all(c.verdict == claims.SUPPORTED for c in found.claims), found.claims


def test_every_grid_point_of_every_experiment_is_a_valid_scenario() -> None:
    for experiment in figures.EXPERIMENTS:
        assert experiment.full.steps == 400_000
        quick, full = experiment.quick, experiment.full
        assert quick.steps * quick.replicas * len(quick.points) < full.steps * full.replicas * len(full.points) / 10
        for settings in (quick, full):
            assert all(set(p) == set(experiment.keys) for p in settings.points)
            assert len(figures.unique(settings.points)) == len(settings.points)
            tasks = plan(experiment.scenario, {**experiment.overrides, "run.steps": settings.steps},
                         list(settings.points), 1)  # fmt: skip
            assert len(tasks) == len(settings.points)
    assert [e.name for e in figures.experiments("all")] == list(figures.NAMES)
    assert figures.arenas(5)[0] == 4.0 and figures.arenas(5)[-1] == 445.0


def test_unknown_figure_exits_2_naming_the_allowed_ones(capsys) -> None:
    assert main(["reproduce", "--figure", "nope", "--quick"]) == 2
    error = capsys.readouterr().err
    assert "--figure='nope'" in error and all(name in error for name in (*figures.NAMES, "all"))
    assert main(["reproduce", "--figure", "memory", "--workers", "0"]) == 2
    assert "--workers=0" in capsys.readouterr().err


TINY = {"fleet.agents": 10, "world.arena": 8.0}


def tiny(experiment: figures.Experiment, points: list[dict], **fixed) -> figures.Experiment:
    settings = figures.Settings(300, 2, tuple(points))
    return dataclasses.replace(experiment, overrides={**experiment.overrides, **TINY, **fixed}, quick=settings)


def test_the_command_writes_png_csv_and_report_sections(tmp_path: Path, monkeypatch, capsys) -> None:
    by_name = {e.name: e for e in figures.EXPERIMENTS}
    memory = tiny(
        by_name["memory"], figures.product(("fleet.fast", "agent.t_mem"), [0, 3], [0, 5, 20]), **{"fleet.k": 3}
    )
    split = tiny(by_name["split-k"], figures.product(("fleet.k", "fleet.k_fast"), [2, 3], [2, 4]), **{"fleet.fast": 3})
    monkeypatch.setattr(figures, "EXPERIMENTS", (memory, split))
    out, report = tmp_path / "runs", tmp_path / "docs"
    args = ["reproduce", "--quick", "--workers", "1", "--out", str(out), "--report", str(report), "--seed", "4"]
    assert main([*args, "--figure", "all"]) == 0
    for name, count in (("memory", 6), ("split-k", 4)):
        assert (report / "figures" / f"{name}.png").read_bytes()[:8] == PNG_SIGNATURE
        with (report / "figures" / f"{name}.csv").open() as handle:
            rows = list(csv.DictReader(handle))
        assert len(rows) == count and all(r["replicas"] == "2" and r["seed"] == "4" and r["version"] for r in rows)
        assert len((out / name / "results.jsonl").read_text().splitlines()) == 2 * count
    text = (report / "REPORT.md").read_text()
    assert f"`bob-sim reproduce --figure all --quick --out {out} --report {report} --seed 4`" in text
    assert "Mode **quick**: 6 points x 2 replicas, 300 steps per run, seed 4" in text
    assert text.index("## memory:") < text.index("## split-k:") < text.index("## Full-fidelity cost")
    assert "| Without memory (t_mem = 0)" in text and "| The optimum is at k_s = k_f = 10." in text
    assert "| split-k |" in text and "| **all** |" in text

    assert main([*args, "--figure", "all", "--resume"]) == 0  # nothing left to run: the same rows, re-plotted
    assert len((out / "memory" / "results.jsonl").read_text().splitlines()) == 2 * 6
    assert (out / "memory" / "wall.json").exists()

    report_only = report / "REPORT.md"
    before = report_only.read_text().split("<!-- section: split-k -->")[1].split("<!-- end -->")[0]
    assert main([*args, "--figure", "memory", "--out", str(tmp_path / "again")]) == 0
    after = report_only.read_text()
    assert "--figure memory" in after and after.count("## memory:") == 1 and before in after  # split-k section kept
    capsys.readouterr()

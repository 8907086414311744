"""Lost runs: a replica far below the others of its point is named, at points above the random-encounter floor."""

from bob_sim.experiments.figures import theta_xi
from bob_sim.experiments.lost import lost_runs
from bob_sim.experiments.report import lost_text, write_lost


def row(k: int, replica: int, xi: float) -> dict:
    return {"targets.count": 1, "fleet.k": k, "replica": replica, "xi": xi}


def test_a_run_below_three_quarters_of_its_points_median_is_lost() -> None:
    rows = [row(13, r, 0.52 + 0.001 * r) for r in range(9)] + [row(13, 9, 0.171)]
    rows += [row(14, r, 0.53) for r in range(9)] + [row(14, 9, 0.53 * 0.76)]  # 0.76 of the median: not lost
    lost = lost_runs(rows, ["targets.count", "fleet.k"])
    assert [(run.row["fleet.k"], run.row["replica"]) for run in lost] == [(13, 9)]
    assert abs(lost[0].median - 0.5235) < 1e-9


def test_at_the_random_encounter_floor_no_run_is_lost() -> None:
    rows = [row(1, r, 0.09) for r in range(5)] + [row(1, 5, 0.01)]
    assert lost_runs(rows, ["targets.count", "fleet.k"]) == []


def test_the_report_names_each_lost_run_or_says_none() -> None:
    rows = [row(13, r, 0.52) for r in range(3)] + [row(13, 3, 0.171)]
    text = lost_text(theta_xi.FIGURE, lost_runs(rows, list(theta_xi.FIGURE.keys)), len(rows))
    assert text.endswith(": 1 of 4, listed in `theta-xi-lost.csv` beside the points.")
    assert lost_text(theta_xi.FIGURE, [], 4).endswith(": none of 4.")


def test_the_lost_runs_csv_names_each_run(tmp_path) -> None:
    rows = [row(13, r, 0.52) for r in range(3)] + [row(13, 3, 0.171)]
    write_lost(tmp_path / "lost.csv", theta_xi.FIGURE, lost_runs(rows, list(theta_xi.FIGURE.keys)))
    lines = (tmp_path / "lost.csv").read_text().splitlines()
    assert lines == ["targets.count,fleet.k,replica,xi,median_xi", "1,13,3,0.171,0.52"]


def test_a_lost_replica_met_in_two_sweeps_is_named_and_counted_once() -> None:
    rows = [row(13, r, 0.52) for r in range(3)] + [row(13, 3, 0.171)]
    runs = theta_xi.FIGURE.distinct_runs(rows + rows[2:])  # replicas 2 and 3 again, from a second sweep
    assert [r["replica"] for r in runs] == [0, 1, 2, 3]
    assert len(lost_runs(runs, list(theta_xi.FIGURE.keys))) == 1

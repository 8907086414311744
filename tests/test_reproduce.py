"""`bob-sim reproduce` end to end on tiny grids: rows, fresh replicas, CSV, PNG, the quick and full reports side
by side, resume, and the run plan."""

import csv
import dataclasses
import json
import re
from pathlib import Path

import pytest

from bob_sim.cli import main
from bob_sim.experiments import figures as registry
from bob_sim.experiments.campaign import grown
from bob_sim.experiments.figure import FRESH_FIRST, Settings, grid
from bob_sim.experiments.figures import density, memory, split_k

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
TINY = {"fleet.agents": 10, "world.arena": 8.0}


def tiny(figure, points, **fixed):
    settings = Settings(300, tuple(points), replicas=2, fresh=3)
    return dataclasses.replace(figure, fixed={**figure.fixed, **TINY, **fixed}, quick=settings, full=settings)


@pytest.fixture
def tiny_figures(monkeypatch):
    memory_grid = grid(memory.Point, [0, 3], [0, 5, 20])
    split_grid = grid(split_k.Point, [2, 6], [2, 6])
    density_grid = [p for n, f in ((10, 0), (8, 3)) for p in grid(density.Point, [n], [f], [2.0, 4.0, 8.0, 16.0])]
    figures = (
        tiny(memory.FIGURE, memory_grid, **{"fleet.k": 3}),
        dataclasses.replace(tiny(density.FIGURE, density_grid, **{"fleet.k": 3}), fixed={"fleet.k": 3}),
        tiny(split_k.FIGURE, split_grid, **{"fleet.fast": 3}),
    )
    monkeypatch.setattr(registry, "FIGURES", figures)
    return figures


def flat(text: str) -> str:
    """The text with its line breaks and runs of spaces as single spaces (paragraphs are wrapped)."""
    return " ".join(text.split())


def rows(path: Path) -> list[dict]:
    return [json.loads(line) for line in path.read_text().splitlines()]


def test_the_command_writes_rows_fresh_replicas_figures_and_the_report(tmp_path: Path, tiny_figures, capsys) -> None:
    out, docs = tmp_path / "runs", tmp_path / "docs"
    args = ["reproduce", "--quick", "--workers", "1", "--out", str(out), "--report", str(docs), "--seed", "4"]
    assert main([*args, "--figure", "all"]) == 0
    for name, points in (("memory", 6), ("density", 8), ("split-k", 4)):
        grid_rows = rows(out / name / "results.jsonl")
        assert len(grid_rows) == 2 * points and {r["replica"] for r in grid_rows} == {0, 1}
        assert all("config" not in r and r["seed"] == 4 and r["version"] for r in grid_rows)  # compact rows
        manifest = json.loads((out / name / "sweep.json").read_text())
        assert manifest["config"]["run"]["seed"] == 4 and manifest["config"]["fleet"]["agents"] in (8, 10)
        assert (docs / "figures-quick" / f"{name}.png").read_bytes()[:8] == PNG_SIGNATURE
        with (docs / "figures-quick" / f"{name}.csv").open() as handle:
            points_csv = list(csv.DictReader(handle))
        grid_csv = [r for r in points_csv if r["replicas_of"] == "grid"]
        fresh_csv = [r for r in points_csv if r["replicas_of"] == "fresh"]
        assert len(grid_csv) == points and all(r["replicas"] == "2" and r["seed"] == "4" for r in grid_csv)
        assert all(float(r["xi_low"]) <= float(r["xi_mean"]) <= float(r["xi_high"]) for r in points_csv)
        fresh_file = out / name / "fresh" / "results.jsonl"
        if name == "density":  # nothing chosen, nothing held out
            assert not fresh_csv and not fresh_file.exists()
        else:
            fresh_rows = rows(fresh_file)
            assert {r["replica"] for r in fresh_rows} == {FRESH_FIRST, FRESH_FIRST + 1, FRESH_FIRST + 2}
            assert len(fresh_rows) == 3 * len(fresh_csv) and all(r["replicas"] == "3" for r in fresh_csv)
    text = (docs / "REPORT-quick.md").read_text()
    assert all(len(line) <= 400 for line in text.splitlines() if not line.startswith(("|", "<!--")))  # wrapped
    assert f"`bob-sim reproduce --figure all --quick --out {out} --report {docs} --seed 4`" in flat(text)
    assert "Mode **quick**: 6 points x 2 replicas (0..1), 300 steps per run, seed 4" in flat(text)
    assert f"ran again on 3 fresh replicas ({FRESH_FIRST}..{FRESH_FIRST + 2})" in flat(text)
    assert text.index("## memory:") < text.index("## density:") < text.index("## split-k:") < text.index("## Full-")
    verdicts = re.findall(r"\| \*\*(.*?)\*\* \|", text.split("<!-- section:", 1)[1].split("## Full-fidelity cost")[0])
    assert verdicts and set(verdicts) <= {"supported", "not supported", "undecided"}
    at_a_glance = text.split("### Verdicts at a glance")[1].split("<!-- section:")[0]
    for name in ("memory", "density", "split-k"):
        body = text.split(f"## {name}:")[1].split("<!-- section:")[0]
        counts = [body.count(f"| **{v}** |") for v in ("supported", "not supported", "undecided")]
        assert f"| {name} | {' | '.join(map(str, counts))} |" in at_a_glance
    total = [verdicts.count(v) for v in ("supported", "not supported", "undecided")]
    assert f"| **all** | {' | '.join(map(str, total))} |" in at_a_glance
    undecided = [line for line in text.splitlines() if "| **undecided** |" in line]
    assert undecided and all(re.search(r"; same means and spread: .* at \d+x the replicas \|$", x) for x in undecided)
    assert "![split-k](figures-quick/split-k.png)" in text and "| **all** |" in text
    assert "µs per step, CPU time of the runs)" in flat(text)  # load-independent costs
    assert "Load average on the machine at the start and end of the invocations that ran it: " in flat(text)
    assert flat(text).count("Rows from code version 0.") == 3
    assert text.count("Lost runs (Xi below 0.75 of the median of its point's replicas") == 3
    assert not (docs / "REPORT.md").exists()

    first_wall = json.loads((out / "memory" / "wall.json").read_text())["wall_s"]
    assert main([*args, "--figure", "all", "--resume"]) == 0  # nothing left to run: the same rows, re-analysed
    assert len(rows(out / "memory" / "results.jsonl")) == 12
    wall = json.loads((out / "memory" / "wall.json").read_text())
    assert len(wall["loads"]) == 2 and wall["wall_s"] == first_wall  # only invocations that ran count
    assert main([*args, "--figure", "memory", "--resume", "--workers", "2"]) == 0  # re-analysed on 2 workers: ran on 1
    assert json.loads((out / "memory" / "wall.json").read_text())["workers"] == 1
    memory_section = (docs / "REPORT-quick.md").read_text().split("## memory:")[1].split("## density:")[0]
    assert " on 1 worker, " in flat(memory_section)
    assert (docs / "REPORT-quick.md").read_text().split("## memory:")[1][:300] == text.split("## memory:")[1][:300]

    full = ["reproduce", "--workers", "1", "--out", str(tmp_path / "full"), "--report", str(docs), "--seed", "4"]
    assert main([*full, "--figure", "split-k"]) == 0  # the full report beside the quick one
    assert (docs / "figures" / "split-k.png").exists() and "Mode **full**" in (docs / "REPORT.md").read_text()
    assert (
        "## memory:" not in (docs / "REPORT.md").read_text() and "## memory:" in (docs / "REPORT-quick.md").read_text()
    )

    before = (docs / "REPORT-quick.md").read_text().split("<!-- section: split-k -->")[1].split("<!-- end -->")[0]
    assert main([*args, "--figure", "memory", "--out", str(tmp_path / "again")]) == 0
    after = (docs / "REPORT-quick.md").read_text()
    assert "--figure memory" in after and after.count("## memory:") == 1 and before in after  # split-k kept
    capsys.readouterr()


def test_more_replicas_on_resume_add_runs_and_keep_the_rows_already_made(tmp_path: Path, tiny_figures, capsys) -> None:
    out, docs = tmp_path / "runs", tmp_path / "docs"
    args = ["reproduce", "--figure", "split-k", "--quick", "--workers", "1", "--out", str(out), "--report", str(docs)]
    assert main(args) == 0
    before = {(r["point"], r["replica"]): r["xi"] for r in rows(out / "split-k" / "results.jsonl")}
    fresh_before = rows(out / "split-k" / "fresh" / "results.jsonl")
    assert main([*args, "--resume", "--replicas", "4"]) == 0
    after = {(r["point"], r["replica"]): r["xi"] for r in rows(out / "split-k" / "results.jsonl")}
    assert len(after) == 4 * 4 and {replica for _, replica in after} == {0, 1, 2, 3}
    assert all(after[key] == xi for key, xi in before.items())  # the first two replicas were not run again
    fresh_after = rows(out / "split-k" / "fresh" / "results.jsonl")
    assert fresh_after[: len(fresh_before)] == fresh_before  # an earlier fresh cell stays, even if no longer chosen
    text = (docs / "REPORT-quick.md").read_text()
    assert "Mode **quick**: 4 points x 4 replicas (0..3)" in flat(text)
    with (docs / "figures-quick" / "split-k.csv").open() as handle:
        assert {r["replicas"] for r in csv.DictReader(handle) if r["replicas_of"] == "grid"} == {"4"}

    assert main([*args, "--resume", "--replicas", "3"]) == 2  # fewer than the rows there: refused, rows kept
    assert "more replicas" in capsys.readouterr().err
    assert len(rows(out / "split-k" / "results.jsonl")) == 16


def test_more_replicas_at_chosen_points_join_their_cells_and_stay(tmp_path: Path, tiny_figures, capsys) -> None:
    out, docs = tmp_path / "runs", tmp_path / "docs"
    args = ["reproduce", "--figure", "split-k", "--quick", "--workers", "1", "--out", str(out), "--report", str(docs)]
    assert main(args) == 0
    grid_rows = rows(out / "split-k" / "results.jsonl")
    assert main([*args, "--resume", "--at", "k=6", "--at", "k_fast=2,6", "--at-replicas", "4"]) == 0
    extra = rows(out / "split-k" / "more" / "4" / "results.jsonl")
    assert sorted((r["fleet.k"], r["fleet.k_fast"], r["replica"]) for r in extra) == [
        (6, kf, replica) for kf in (2, 6) for replica in (2, 3)
    ]
    assert rows(out / "split-k" / "results.jsonl") == grid_rows  # the grid is left as it was

    def replicas() -> dict[tuple[str, str], str]:
        with (docs / "figures-quick" / "split-k.csv").open() as handle:
            found = csv.DictReader(handle)
            return {(r["fleet.k"], r["fleet.k_fast"]): r["replicas"] for r in found if r["replicas_of"] == "grid"}

    assert replicas() == {("2", "2"): "2", ("2", "6"): "2", ("6", "2"): "4", ("6", "6"): "4"}
    text = (docs / "REPORT-quick.md").read_text()
    assert "2 grid points have more replicas (`--at`; their counts are the CSV's `replicas` column)" in flat(text)
    assert main([*args, "--resume", "--at", "k=2,6", "--at", "k_fast=2", "--at-replicas", "3"]) == 0  # a second count
    assert replicas() == {("2", "2"): "3", ("2", "6"): "2", ("6", "2"): "4", ("6", "6"): "4"}
    assert main([*args, "--resume"]) == 0  # re-analysis without --at keeps the extra replicas
    assert replicas() == {("2", "2"): "3", ("2", "6"): "2", ("6", "2"): "4", ("6", "6"): "4"}
    assert len(rows(out / "split-k" / "more" / "4" / "results.jsonl")) == 4
    assert main([*args, "--resume", "--replicas", "3"]) == 0  # the grid grows into the extra replicas: counted once
    assert replicas() == {("2", "2"): "3", ("2", "6"): "3", ("6", "2"): "4", ("6", "6"): "4"}
    args += ["--resume", "--replicas", "3"]
    capsys.readouterr()
    assert main([*args, "--plan", "--at", "k=6", "--at", "k_fast=6", "--at-replicas", "6"]) == 0  # 4 of 6 there
    assert re.search(r"^more \(--at\) +2 +2  \(1 points\)$", capsys.readouterr().out, re.MULTILINE)
    assert main([*args, "--at", "k=6", "--at", "k_fast=6", "--at-replicas", "6"]) == 0  # on from more/4: none twice
    assert sorted(r["replica"] for r in rows(out / "split-k" / "more" / "6" / "results.jsonl")) == [4, 5]
    assert replicas()["6", "6"] == "6"
    capsys.readouterr()
    assert main([*args, "--at", "k=2", "--at", "k_fast=6", "--at-replicas", "6"]) == 2  # (2,6) has 3, more/6 has 4..
    assert "--at-replicas=6" in capsys.readouterr().err


def test_more_fresh_replicas_at_chosen_held_out_cells_value_them_and_stay(tmp_path: Path, tiny_figures, capsys) -> None:
    out, docs = tmp_path / "runs", tmp_path / "docs"
    args = ["reproduce", "--figure", "split-k", "--quick", "--workers", "1", "--out", str(out), "--report", str(docs)]
    fresh = ["--at", "k=6", "--at", "k_fast=6", "--at-fresh", "--at-replicas", "5"]
    assert main([*args, *fresh]) == 2  # no rows yet: no held-out cell to choose
    assert "at least one of the 0 cells that the rows in" in capsys.readouterr().err
    assert main(args) == 0
    grid_rows, fresh_rows = rows(out / "split-k" / "results.jsonl"), rows(out / "split-k" / "fresh" / "results.jsonl")
    capsys.readouterr()
    assert main([*args, "--plan", *fresh]) == 0
    assert "more fresh (--at)                               2           2  (1 points)" in capsys.readouterr().out
    assert main([*args, "--resume", *fresh]) == 0
    extra = rows(out / "split-k" / "fresh" / "more" / "5" / "results.jsonl")  # the common k = 6 is held out
    assert sorted((r["fleet.k"], r["fleet.k_fast"], r["replica"]) for r in extra) == [(6, 6, 1003), (6, 6, 1004)]
    assert rows(out / "split-k" / "results.jsonl") == grid_rows and not (out / "split-k" / "more").exists()
    assert rows(out / "split-k" / "fresh" / "results.jsonl") == fresh_rows

    def replicas() -> dict[tuple[str, str, str], str]:
        with (docs / "figures-quick" / "split-k.csv").open() as handle:
            return {(r["fleet.k"], r["fleet.k_fast"], r["replicas_of"]): r["replicas"] for r in csv.DictReader(handle)}

    assert replicas()["6", "6", "fresh"] == "5" and replicas()["2", "2", "fresh"] == "3"
    assert replicas()["6", "6", "grid"] == "2"
    assert "1 held-out cells have more fresh replicas" in flat((docs / "REPORT-quick.md").read_text())
    assert main([*args, "--resume"]) == 0  # re-analysis without --at keeps them
    assert replicas()["6", "6", "fresh"] == "5"
    assert main([*args, "--resume", "--at", "k=6", "--at-fresh", "--at-replicas", "3"]) == 2  # not above the fresh 3
    assert "--at-replicas=3" in capsys.readouterr().err


def test_the_plan_says_what_extra_replicas_at_chosen_points_would_decide(tmp_path: Path, tiny_figures, capsys) -> None:
    out, docs = tmp_path / "runs", tmp_path / "docs"
    args = ["reproduce", "--figure", "split-k", "--quick", "--out", str(out)]
    plan = [*args, "--plan", "--at", "k=6", "--at-replicas", "40"]
    assert main(plan) == 0
    assert f"No rows in {out / 'split-k'} yet" in capsys.readouterr().out
    assert main([*args, "--workers", "1", "--report", str(docs)]) == 0
    section = (docs / "REPORT-quick.md").read_text().split("<!-- section: split-k -->")[1]
    reported = re.findall(r"^\| (.+?) \| \*\*(supported|not supported|undecided)\*\* \|", section, re.MULTILINE)
    capsys.readouterr()
    assert main(plan) == 0
    lines = capsys.readouterr().out.splitlines()
    claims = lines[lines.index(f"With 40 replicas at the 2 points (means and spread as in {out / 'split-k'}):") + 1 :]
    assert len(claims) == len(reported) >= 2
    for line, (text, verdict) in zip(claims, reported, strict=True):  # each claim: its verdict now -> then
        then = re.match(rf"  {verdict} -> (supported|not supported|undecided): ", line)
        assert then and line[then.end() :].startswith(text), line
    assert not (out / "split-k" / "more").exists()  # nothing ran


def test_bad_at_arguments_exit_2_naming_the_allowed_values(tmp_path: Path, tiny_figures, capsys) -> None:
    base = ["reproduce", "--quick", "--workers", "1", "--out", str(tmp_path)]
    for extra, named in (
        (["--figure", "split-k", "--at", "k=6"], "together with --at-replicas"),
        (["--figure", "split-k", "--at-replicas", "4"], "together with --at-replicas"),
        (["--figure", "all", "--at", "k=6", "--at-replicas", "4"], "one figure with --at"),
        (["--figure", "split-k", "--at", "t_mem=6", "--at-replicas", "4"], "an axis of split-k: fleet.k, fleet.k_fast"),
        (["--figure", "split-k", "--at", "k=5", "--at-replicas", "4"], "at least one point of split-k"),
        (["--figure", "split-k", "--at", "k=6", "--at-replicas", "2"], "--at-replicas=2"),
        (["--figure", "split-k", "--at", "k", "--at-replicas", "4"], "KEY=VALUES"),
    ):
        assert main([*base, *extra]) == 2
        assert named in capsys.readouterr().err
    assert not any(tmp_path.iterdir())  # nothing ran


def test_the_fresh_cells_of_an_earlier_invocation_come_first(tmp_path: Path) -> None:
    (tmp_path / "sweep.json").write_text(json.dumps({"grid": [{"fleet.k": 4}, {"fleet.k": 6}]}))
    held_out = [{"fleet.k": 6}, {"fleet.k": 8}]  # more replicas moved an optimum from 4 to 8
    assert grown(tmp_path, held_out, resume=True)[0] == [{"fleet.k": 4}, {"fleet.k": 6}, {"fleet.k": 8}]
    assert grown(tmp_path, held_out, resume=False) == (held_out, {})


def test_the_plan_counts_runs_without_running(capsys) -> None:
    assert main(["reproduce", "--figure", "all", "--plan"]) == 0
    lines = capsys.readouterr().out.splitlines()
    table = {line.split()[0]: line.split()[1:] for line in lines[1:]}
    assert table["split-k"] == ["432", "160", "592", "400,000"]
    total = sum(int(f.runs(False)[0] + f.runs(False)[1]) for f in registry.FIGURES)
    assert table["all"] == [f"{total:,}"]
    assert main(["reproduce", "--figure", "density", "--plan", "--quick"]) == 0
    assert "density                 225                     0         225         25,000" in capsys.readouterr().out
    assert main(["reproduce", "--figure", "density", "--plan", "--replicas", "10"]) == 0
    assert "density                 750                     0         750        400,000" in capsys.readouterr().out
    assert main(["reproduce", "--figure", "density", "--plan", "--at", "fast=10", "--at-replicas", "5"]) == 0
    assert "more (--at)             100                               100  (50 points)" in capsys.readouterr().out


def test_bad_arguments_exit_2_naming_the_allowed_values(capsys) -> None:
    assert main(["reproduce", "--figure", "nope", "--quick"]) == 2
    error = capsys.readouterr().err
    assert "--figure='nope'" in error and all(name in error for name in (*registry.names(), "all"))
    assert main(["reproduce", "--figure", "memory", "--workers", "0"]) == 2
    assert "--workers=0" in capsys.readouterr().err
    assert main(["reproduce", "--figure", "memory", "--seed", "-1"]) == 2
    assert main(["reproduce", "--figure", "memory", "--replicas", "1"]) == 2
    assert "--replicas=1" in capsys.readouterr().err


def test_reproduce_through_a_real_scheduler_with_workers_in_separate_processes(
    tmp_path: Path, tiny_figures, dask_cluster: str, capsys
) -> None:
    common = ["reproduce", "--figure", "split-k", "--quick", "--report", str(tmp_path / "docs")]
    assert main([*common, "--scheduler", dask_cluster, "--out", str(tmp_path / "remote")]) == 0
    assert main([*common, "--workers", "1", "--out", str(tmp_path / "local")]) == 0

    def table(out: Path) -> list[tuple]:
        found = rows(out / "split-k" / "results.jsonl") + rows(out / "split-k" / "fresh" / "results.jsonl")
        return sorted((r["fleet.k"], r["fleet.k_fast"], r["replica"], r["xi"], r["theta"]) for r in found)

    held_out = 4  # the best k_f > k_s and k_f < k_s cells, and both common-k cells, one of them the best
    assert len(table(tmp_path / "remote")) == 2 * 4 + 3 * held_out
    assert table(tmp_path / "remote") == table(tmp_path / "local")
    capsys.readouterr()

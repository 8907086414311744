"""`bob-sim export RUN`: a run's series as CSV, with the seed, version and config."""

import csv
import io
import json
from pathlib import Path

from bob_sim.cli import main


def write(run: Path, name: str, record: dict) -> Path:
    run.mkdir(parents=True, exist_ok=True)
    (run / name).write_text(json.dumps(record))
    return run


def table(text: str) -> tuple[list[str], list[dict]]:
    comments = [line for line in text.splitlines() if line.startswith("# ")]
    rows = list(csv.DictReader(io.StringIO("\n".join(line for line in text.splitlines() if not line.startswith("#")))))
    return comments, rows


def test_a_fleet_run_is_exported_with_its_provenance(tmp_path: Path, capsys) -> None:
    config = {"run": {"seed": 3}, "world": {"arena": 8.0}}
    series = {"step": [1000, 1500], "xi": [0.25, 0.125], "theta": [0.5, 0.75]}
    run = write(tmp_path / "run", "run.json", {"seed": 3, "version": "0.1.0+gabc", "config": config, "series": series})
    assert main(["export", str(run)]) == 0
    assert capsys.readouterr().out.strip() == f"{run / 'series.csv'} (2 rows)"
    comments, rows = table((run / "series.csv").read_text())
    assert comments == ["# seed: 3", "# version: 0.1.0+gabc", f"# config: {json.dumps(config, sort_keys=True)}"]
    assert rows == [
        {"step": "1000", "replica": "0", "xi": "0.25", "theta": "0.5"},
        {"step": "1500", "replica": "0", "xi": "0.125", "theta": "0.75"},
    ]


def test_a_batch_run_exports_every_replica_to_stdout(tmp_path: Path, capsys) -> None:
    series = {"step": [10, 20], "xi": [[0.1, 0.2], [0.3, 0.4]], "theta": [[0.5, 0.6], [0.7, 0.8]]}
    run = write(tmp_path / "run", "result.json", {"seed": 1, "version": "v", "config": {}, "series": series})
    assert main(["export", str(run), "--out", "-"]) == 0
    _, rows = table(capsys.readouterr().out)
    assert [(r["step"], r["replica"], r["xi"]) for r in rows] == [
        ("10", "0", "0.1"), ("10", "1", "0.3"), ("20", "0", "0.2"), ("20", "1", "0.4"),
    ]  # fmt: skip


def test_a_directory_without_a_series_is_refused_in_one_line(tmp_path: Path, capsys) -> None:
    assert main(["export", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "RUN=" in err[0] and "run.json" in err[0]
    bad = write(tmp_path / "bad", "run.json", {"series": {"step": [1, 2], "xi": [0.1], "theta": [0.2]}})
    assert main(["export", str(bad)]) == 2
    assert "series" in capsys.readouterr().err and not (bad / "series.csv").exists()

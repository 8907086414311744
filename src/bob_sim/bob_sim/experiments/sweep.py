"""Parameter sweeps through Dask: one task per (grid point, replica), rows streamed to disk as they finish.

The same code path serves a LocalCluster on this machine and an existing cluster (`scheduler`
address). Rows go to `results.jsonl` and `results.csv` as each task completes, so an interrupted
sweep loses nothing; `resume` re-reads them and runs only what is missing. The manifest `sweep.json`
holds the full configuration of the first grid point; a `compact` sweep leaves the configuration out
of its rows (each row's is that one with the row's grid values) and writes JSON lines only, small
enough to commit.
"""

import csv
import json
import os
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from bob_interfaces.validation import ParameterError
from bob_sim.scenario.loading import apply_overrides, read_config
from bob_sim.scenario.model import scenario_from_dict
from bob_sim.version import code_version

MANIFEST = "sweep.json"
ROWS_JSONL = "results.jsonl"
ROWS_CSV = "results.csv"


@dataclass(frozen=True)
class Task:
    """One replica of one grid point: the full configuration it runs."""

    point: int
    values: dict[str, object]
    replica: int
    config: dict


def run_task(task: Task) -> dict:
    """Run one replica with the batch engine (in a Dask worker); the result row."""
    from bob_sim.engine.batch import BatchSimulation
    from bob_sim.engine.compiled import use_threads

    use_threads(1)  # one task per worker thread; replicas parallelise across tasks
    scenario = scenario_from_dict(task.config)
    started, cpu = time.perf_counter(), time.process_time()
    sim = BatchSimulation(scenario, replicas=1, first_replica=task.replica)
    sim.advance(scenario.run.steps)
    return {
        "point": task.point,
        **task.values,
        "replica": task.replica,
        "seed": scenario.run.seed,
        "steps": scenario.run.steps,
        "xi": sim.xi_per_replica()[0],
        "theta": sim.theta_per_replica()[0],
        "elapsed_s": time.perf_counter() - started,
        "cpu_s": time.process_time() - cpu,  # the worker's CPU: unlike elapsed_s, not inflated by other load
        "version": code_version(),
        "config": scenario.to_dict(),
    }


def plan(
    scenario: str, overrides: dict[str, object], grid: list[dict[str, object]], replicas: int, first_replica: int = 0
) -> list[Task]:
    """Every task of the sweep (replicas first_replica ..), each with its validated full configuration."""
    base = apply_overrides(read_config(scenario), overrides)
    tasks = []
    for index, values in enumerate(grid):
        config = scenario_from_dict(apply_overrides(base, values)).to_dict()  # validates the point
        tasks.extend(Task(index, values, r, config) for r in range(first_replica, first_replica + replicas))
    return tasks


class RowStore:
    """The results table on disk: JSON lines (the record) and CSV (the same rows, config as JSON)."""

    def __init__(self, out: Path, columns: list[str] | None) -> None:
        """`columns` of the CSV file, or None for JSON lines only."""
        self.out, self.columns = out, columns
        self.jsonl, self.csv = out / ROWS_JSONL, out / ROWS_CSV

    def load(self) -> list[dict]:
        """The complete rows written so far (a line cut short by a kill is dropped)."""
        rows = []
        if self.jsonl.exists():
            for line in self.jsonl.read_text().splitlines():
                try:
                    rows.append(json.loads(line))
                except json.JSONDecodeError:
                    continue
        return rows

    def rewrite(self, rows: list[dict]) -> None:
        """Start both files afresh with `rows` (after a resume, to drop partial lines)."""
        self.jsonl.write_text("".join(json.dumps(r) + "\n" for r in rows))
        if self.columns is None:
            return
        with self.csv.open("w", newline="") as handle:
            writer = csv.DictWriter(handle, self.columns)
            writer.writeheader()
            for row in rows:
                writer.writerow(self._flat(row))

    def append(self, row: dict) -> None:
        with self.jsonl.open("a") as handle:
            handle.write(json.dumps(row) + "\n")
            handle.flush()
            os.fsync(handle.fileno())
        if self.columns is None:
            return
        with self.csv.open("a", newline="") as handle:
            csv.DictWriter(handle, self.columns).writerow(self._flat(row))

    def _flat(self, row: dict) -> dict:
        return {**row, "config": json.dumps(row["config"], sort_keys=True)}


def run_sweep(
    scenario: str,
    overrides: dict[str, object],
    grid: list[dict[str, object]],
    replicas: int,
    out: Path,
    scheduler: str | None = None,
    workers: int | None = None,
    resume: bool = False,
    progress: Callable[[int, int], None] | None = None,
    first_replica: int = 0,
    compact: bool = False,
) -> list[dict]:
    """Run (or complete) a sweep; every row of the finished table, in (point, replica) order."""
    tasks = plan(scenario, overrides, grid, replicas, first_replica)
    keys = list(grid[0]) if grid else []
    manifest = {"scenario": scenario, "overrides": overrides, "grid": grid, "replicas": replicas,
                "first_replica": first_replica}  # fmt: skip
    out.mkdir(parents=True, exist_ok=True)
    columns = ["point", *keys, "replica", "seed", "steps", "xi", "theta", "elapsed_s", "cpu_s", "version", "config"]
    store = RowStore(out, None if compact else columns)
    _check_manifest(out / MANIFEST, manifest, tasks[0].config if tasks else None, resume)
    rows = store.load() if resume else []
    store.rewrite(rows)
    done = {(r["point"], r["replica"]) for r in rows}
    todo = [t for t in tasks if (t.point, t.replica) not in done]
    if progress:
        progress(len(tasks) - len(todo), len(tasks))
    if todo:
        with _client(scheduler, workers) as client:
            from dask.distributed import as_completed

            futures = client.map(run_task, todo, pure=False)
            for future in as_completed(futures):
                row = future.result()
                if compact:
                    del row["config"]
                store.append(row)
                rows.append(row)
                if progress:
                    progress(len(rows), len(tasks))
    return sorted(rows, key=lambda r: (r["point"], r["replica"]))


def _check_manifest(path: Path, manifest: dict, config: dict | None, resume: bool) -> None:
    """A resumed sweep must be the one in `path`'s directory, or that sweep grown: more replicas, or grid points
    appended after its own (the rows already there keep their meaning)."""
    record = {**manifest, "config": config, "version": code_version()}
    if resume and path.exists():
        previous, now = json.loads(path.read_text()), json.loads(json.dumps(manifest))
        if all(previous.get(key) == value for key, value in now.items()):
            return  # the same sweep: its manifest keeps the code version that started or last grew it
        for key in now:
            was = previous.get(key)
            grown = (key == "replicas" and isinstance(was, int) and was <= now[key]) or (
                key == "grid" and isinstance(was, list) and now[key][: len(was)] == was
            )
            if was != now[key] and not grown:
                raise ParameterError(
                    "--resume", str(path.parent),
                    f"the same sweep as before, or it with more replicas or points added at the end ({key} differs)",
                )  # fmt: skip
    elif not resume and (path.parent / ROWS_JSONL).exists() and (path.parent / ROWS_JSONL).stat().st_size:
        raise ParameterError("--out", str(path.parent), "an empty directory, or --resume to complete that sweep")
    path.write_text(json.dumps(record, indent=2) + "\n")


class _client:
    """A Dask client on the given scheduler, or on a LocalCluster of `workers` processes."""

    def __init__(self, scheduler: str | None, workers: int | None) -> None:
        self.scheduler, self.workers, self.cluster = scheduler, workers, None

    def __enter__(self):
        from dask.distributed import Client, LocalCluster

        if self.scheduler:
            self.client = Client(self.scheduler, timeout=30)
        else:
            self.cluster = LocalCluster(
                n_workers=self.workers or os.cpu_count() or 1, threads_per_worker=1, processes=True,
                host="127.0.0.1", dashboard_address="127.0.0.1:0",
            )  # fmt: skip
            self.client = Client(self.cluster)
        return self.client

    def __exit__(self, *exc) -> None:
        self.client.close()
        if self.cluster is not None:
            self.cluster.close()

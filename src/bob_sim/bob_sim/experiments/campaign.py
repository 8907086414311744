"""A figure's campaign for `bob-sim reproduce`: its sweeps on disk, grown over invocations, and its report section.

The results layout under a figure's directory OUT/<figure>/: the grid's rows (results.jsonl, sweep.json), the
extra replicas of points chosen with --at in more/R/ (one sweep per count R: those points have R replicas in all),
the held-out cells' fresh replicas in fresh/ and their extra ones in fresh/more/R/, and wall.json (the wall time,
loads and workers of the invocations that ran runs). `reproduce` runs what is missing (with `resume`, completing
an earlier invocation's sweeps), then judges, plots and writes the figure's CSV and report section.
"""

import contextlib
import csv
import json
import os
import sys
import time
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path

from bob_interfaces.validation import ParameterError, check_int
from bob_sim.experiments.claims import Verdict
from bob_sim.experiments.figure import FRESH_FIRST, Cell, Data, Figure, Settings
from bob_sim.experiments.grid import parse_axis
from bob_sim.experiments.lost import lost_runs
from bob_sim.experiments.projection import at_points, with_projections
from bob_sim.experiments.report import Timing, figures_name, section, write_lost
from bob_sim.experiments.statistics import LEVEL
from bob_sim.experiments.sweep import MANIFEST, RowStore, plan, run_sweep
from bob_sim.version import code_version

WALL = "wall.json"  # a figure's wall seconds so far, the load while it ran and its workers, over resumed invocations
FRESH = "fresh"  # the sub-directory of a figure's rows holding its held-out cells' fresh replicas
MORE = "more"  # the sub-directory of the extra replicas of the points chosen by --at: one sweep per count R


@dataclass(frozen=True)
class More:
    """Points to be given `replicas` replicas in all (--at, --at-replicas): grid points, or with `fresh` held-out
    cells, whose fresh replicas these are (--at-fresh)."""

    points: list[tuple]
    replicas: int
    fresh: bool = False


def chosen_points(figure: Figure, at: Sequence[str], replicas: int, fresh: bool, quick: bool, out: Path) -> More:
    """The points the `at` specifications (KEY=VALUES, all must match) choose, to be given `replicas` in all:
    checked against the figure's grid, or with `fresh` against the cells that the rows in `out` hold out."""
    axes = [parse_axis(spec, "--at") for spec in at]
    for key, _ in axes:
        if key not in figure.keys:
            raise ParameterError("--at", key, f"an axis of {figure.name}: {', '.join(figure.keys)}")
    settings = figure.settings(quick)
    least = settings.fresh if fresh else settings.replicas
    replicas = check_int("--at-replicas", replicas, least + 1)
    if fresh:
        grid_rows, _ = stored_rows(out / figure.name)
        candidates = figure.held(figure.table(grid_rows)) if grid_rows else []
        what = f"of the {len(candidates)} cells that the rows in {out / figure.name} hold out"
    else:
        candidates, what = list(settings.grid), f"point of {figure.name}"
    points = figure.where(axes, candidates)
    if not points:
        raise ParameterError("--at", " ".join(at), f"values that choose at least one {what}")
    return More(points, replicas, fresh)


def plan_table(chosen: list[Figure], quick: bool, more: More | None = None, out: Path = Path("results")) -> str:
    """A table of the runs each figure needs in this mode (held-out cells counted as if none coincide), and the
    extra runs of the points --at chooses (counted from the replicas they have in `out`, as the run would)."""
    lines = ["figure            grid runs  fresh runs (at most)  total runs  steps per run"]
    total = 0
    for figure in chosen:
        grid, fresh = figure.runs(quick)
        total += grid + fresh
        lines.append(
            f"{figure.name:<17} {grid:>9,}  {fresh:>20,}  {grid + fresh:>10,}  {figure.settings(quick).steps:>13,}"
        )
    if more:
        where = extra_root(out / chosen[0].name, chosen[0].settings(quick), more.fresh)
        asked = where[0] / str(more.replicas)
        sweeps = more_sweeps(chosen[0], more, *where, resume=True)
        extra = len(more.points) * next(replicas for path, _, replicas, _ in sweeps if path == asked)
        total += extra
        runs = f"{extra:,}"
        label, grid, fresh = ("more fresh (--at)", "", runs) if more.fresh else ("more (--at)", runs, "")
        lines.append(f"{label:<17} {grid:>9}  {fresh:>20}  {extra:>10,}  ({len(more.points)} points)")
    lines.append(f"{'all':<17} {'':>9}  {'':>20}  {total:>10,}")
    return "\n".join(lines)


def what_more_decides(figure: Figure, directory: Path, more: More) -> str:
    """Each claim's verdict on the rows so far, and what it would be if the points --at chooses had --at-replicas
    replicas with their means and spread as measured (a planning figure, like the report's projections)."""
    grid_rows, fresh_rows = stored_rows(directory)
    if not grid_rows:
        return f"No rows in {directory} yet: run the figure first to see what the extra replicas would decide."
    try:
        data = figure.data(grid_rows, fresh_rows)
        grown_data = at_points(data, more.points, more.replicas, more.fresh)
        now, then = figure.check(data).claims, figure.check(grown_data).claims
    except (KeyError, ValueError) as error:  # a held-out cell without its fresh replicas yet
        return f"The rows in {directory} cannot be judged yet ({error!r}): complete the figure with --resume first."
    lines = [f"With {more.replicas} replicas at the {len(more.points)} points (means and spread as in {directory}):"]
    for a, b in zip(now, then, strict=True):
        numbers = f" ({b.numbers})" if a.verdict != b.verdict or b.verdict is Verdict.UNDECIDED else ""
        lines.append(f"  {a.verdict} -> {b.verdict}: {a.text}{numbers}")
    return "\n".join(lines)


def stored_rows(directory: Path) -> tuple[list[dict], list[dict]]:
    """A figure's rows on disk: its grid's and its fresh ones, each with the extra replicas of --at (more/R) joined."""
    return _joined(directory), _joined(directory / FRESH)


def _joined(directory: Path) -> list[dict]:
    rows = RowStore(directory, None).load()
    for extra in sorted(path for path in (directory / MORE).glob("*") if path.is_dir()):
        rows += RowStore(extra, None).load()
    return rows


@contextlib.contextmanager
def cluster(scheduler: str | None, workers: int | None) -> Iterator[tuple[str, int]]:
    """(scheduler address, worker count): the given scheduler, or one LocalCluster for every figure."""
    from dask.distributed import Client, LocalCluster

    if scheduler:
        with Client(scheduler, timeout=30) as client:
            yield scheduler, len(client.scheduler_info()["workers"])
        return
    count = workers or os.cpu_count() or 1
    with LocalCluster(
        n_workers=count, threads_per_worker=1, processes=True, host="127.0.0.1", dashboard_address="127.0.0.1:0"
    ) as local:
        yield local.scheduler_address, count


def reproduce(
    figure: Figure,
    mode: str,
    seed: int,
    out: Path,
    report_dir: Path,
    address: str,
    workers: int,
    resume: bool,
    more: More | None = None,
) -> str:
    """Run one figure's grid, the extra replicas of the points chosen by --at (and by earlier invocations), then its
    held-out cells on fresh replicas (and the extra ones --at-fresh asks for); write its CSV and PNG; return its
    report section."""
    settings = figure.settings(mode == "quick")
    overrides = {**figure.fixed, "run.steps": settings.steps, "run.seed": seed}
    directory = out / figure.name
    record = directory / WALL
    earlier = json.loads(record.read_text()) if resume and record.exists() else {}
    started, load = time.perf_counter(), os.getloadavg()[0]
    ran = 0  # runs made by this invocation

    def sweep(label: str, grid: list[dict], replicas: int, where: Path, first_replica: int = 0) -> list[dict]:
        from tqdm import tqdm

        nonlocal ran
        done_so_far: list[int] = []  # the first call reports the runs already done
        with tqdm(unit="run", file=sys.stderr, dynamic_ncols=True, desc=label) as bar:

            def progress(done: int, total: int) -> None:
                done_so_far.append(done)
                bar.total, bar.n = total, done
                bar.refresh()

            rows = run_sweep(figure.scenario, overrides, grid, replicas, where, address, None, resume, progress,
                             first_replica=first_replica, compact=True)  # fmt: skip
        ran += done_so_far[-1] - done_so_far[0]
        return rows

    grid_more, fresh_more = (None, more) if more and more.fresh else (more, None)
    rows = sweep(figure.name, [figure.overrides(p) for p in settings.grid], settings.replicas, directory)
    for where, cells, replicas, first in more_sweeps(figure, grid_more, *extra_root(directory, settings), resume):
        rows += sweep(f"{figure.name} more", cells, replicas, where, first)
    choice = figure.table(rows)
    held_out = list(figure.held(choice))
    fresh_grid, _ = grown(directory / FRESH, [figure.overrides(p) for p in held_out], resume)
    fresh_rows = (
        sweep(f"{figure.name} fresh", fresh_grid, settings.fresh, directory / FRESH, FRESH_FIRST) if held_out else []
    )
    fresh_sweeps = more_sweeps(figure, fresh_more, *extra_root(directory, settings, True), resume)
    for where, cells, replicas, first in fresh_sweeps:
        fresh_rows += sweep(f"{figure.name} fresh more", cells, replicas, where, first)
    fresh_rows = figure.at(fresh_rows, held_out)
    wall = earlier.get("wall_s", 0.0) + (time.perf_counter() - started if ran else 0.0)  # re-analysis is free
    loads = earlier.get("loads", []) + ([load, os.getloadavg()[0]] if ran else [])
    ran_on = workers if ran else earlier.get("workers", workers)  # a re-analysis keeps the workers that ran it
    record.write_text(json.dumps({"wall_s": wall, "loads": loads, "workers": ran_on}) + "\n")
    data = figure.data(rows, fresh_rows)
    found = with_projections(figure.check(data), data, figure.check)
    pictures = report_dir / figures_name(mode)
    write_points(pictures / f"{figure.name}.csv", figure, data, settings.steps, seed)
    fresh = f", {settings.fresh} fresh at held-out cells" if held_out else ""
    title = (
        f"{figure.title} ({mode}: {settings.steps:,} steps, {settings.replicas} replicas{fresh}; bands: {LEVEL:.0%} CI)"
    )
    figure.plot(data, found, title, pictures / f"{figure.name}.png")
    every = rows + fresh_rows
    cpu = all("cpu_s" in r for r in every)  # rows written before the CPU time was recorded have only elapsed_s
    core_s = sum(r["cpu_s"] if cpu else r["elapsed_s"] for r in every)
    versions = tuple(sorted({r["version"] for r in every}))
    timing = Timing(wall, core_s, len(every), settings.steps, ran_on, "CPU" if cpu else "wall", tuple(loads), versions)
    judged = figure.distinct_runs(rows), figure.distinct_runs(fresh_rows)
    lost = lost_runs(judged[0], figure.keys) + lost_runs(judged[1], figure.keys)
    write_lost(pictures / f"{figure.name}-lost.csv", figure, lost)
    extra = {p: c.replicas for p, c in choice.items() if c.replicas > settings.replicas}
    fresh_extra = {p: c.replicas for p, c in data.fresh.items() if c.replicas > settings.fresh}
    return section(figure, mode, found, timing, seed, len(held_out), (lost, sum(map(len, judged))), extra, fresh_extra)


def extra_root(directory: Path, settings: Settings, fresh: bool = False) -> tuple[Path, int, int]:
    """(directory, the first replica's number, the replicas so far) of a figure's sweeps of extra grid replicas,
    or with `fresh` of extra fresh ones."""
    if fresh:
        return directory / FRESH / MORE, FRESH_FIRST, settings.fresh
    return directory / MORE, 0, settings.replicas


def more_sweeps(
    figure: Figure, more: More | None, root: Path, base: int, replicas: int, resume: bool
) -> list[tuple[Path, list[dict], int, int]]:
    """(directory, grid, replicas, first replica) of each sweep of extra replicas: one directory per count R under
    `root`, whose points get R replicas in all, numbered from `base` (0 for the grid's, FRESH_FIRST for fresh ones);
    those of earlier invocations (with --resume) and the one --at asks for, grown by its points. A new sweep starts
    from the fewest replicas its points have so far (`replicas`, or an earlier sweep's smaller R), so that no run
    is made twice; a point added to an earlier sweep must have as many as that sweep started from."""
    asked = {root / str(more.replicas): [figure.overrides(p) for p in more.points]} if more else {}
    earlier = {path: json.loads((path / MANIFEST).read_text())["grid"] for path in root.glob("*")
               if (path / MANIFEST).exists()} if resume else {}  # fmt: skip

    def reached(cell: dict, below: int) -> int:
        """The replicas a point has: the grid's, or those of the largest earlier sweep of fewer than `below`."""
        stored = json.loads(json.dumps(cell))
        return max([replicas, *(int(path.name) for path, grid in earlier.items()
                                if int(path.name) < below and stored in grid)])  # fmt: skip

    sweeps = []
    for where in sorted({*earlier, *asked}):
        cells, before = grown(where, asked.get(where, []), resume)
        total = int(where.name)
        first = before.get("first_replica", base + replicas) if before else base + min(reached(c, total) for c in cells)
        short = [c for c in cells if reached(c, total) < first - base]
        if short:
            allowed = f"a count whose sweep (from replica {first}) its points reach: {len(short)} have fewer replicas"
            raise ParameterError("--at-replicas", total, allowed)
        sweeps.append((where, cells, total - (first - base), first))
    return sweeps


def grown(where: Path, cells: list[dict], resume: bool) -> tuple[list[dict], dict]:
    """A sub-sweep's grid (fresh replicas, or extra ones): the cells an earlier invocation ran there first (more
    replicas of the grid can move an optimum), then the new cells not among them; and that earlier manifest."""
    path = where / MANIFEST
    earlier = json.loads(path.read_text()) if resume and path.exists() else {}
    grid = earlier.get("grid", [])
    return grid + [cell for cell in cells if json.loads(json.dumps(cell)) not in grid], earlier


def write_points(path: Path, figure: Figure, data: Data, steps: int, seed: int) -> None:
    """The points as CSV (the grid's, then the held-out cells' fresh ones), with steps, seed and code version."""
    path.parent.mkdir(parents=True, exist_ok=True)
    version = code_version()
    with path.open("w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow([*figure.keys, "replicas_of", "replicas", *_columns("xi"), *_columns("theta"), "steps", "seed",
                         "version"])  # fmt: skip
        for kind, cells in (("grid", data.choice), ("fresh", data.fresh)):
            for point, cell in cells.items():
                writer.writerow([*point, kind, cell.replicas, *_values(cell, "xi"), *_values(cell, "theta"), steps,
                                 seed, version])  # fmt: skip


def _columns(metric: str) -> list[str]:
    return [f"{metric}_mean", f"{metric}_se", f"{metric}_low", f"{metric}_high"]


def _values(cell: Cell, metric: str) -> list[float]:
    value = getattr(cell, metric)
    return [value.value, value.se, *value.interval()]


def stored_replicas(directory: Path) -> int | None:
    """The grid replicas of a figure's rows in `directory` (what `--replicas` made them with), None without rows."""
    manifest = directory / MANIFEST
    return json.loads(manifest.read_text())["replicas"] if manifest.exists() else None


def pending(figure: Figure, quick: bool, seed: int, out: Path) -> int:
    """The runs `reproduce` with `resume` would make for the figure's rows in `out` (its grid, the extra replicas of
    earlier --at sweeps, the fresh replicas of the cells its rows hold out and their extra ones), running none."""
    settings = figure.settings(quick)
    overrides = {**figure.fixed, "run.steps": settings.steps, "run.seed": seed}
    directory = out / figure.name

    def missing(grid: list[dict], replicas: int, where: Path, first: int = 0) -> int:
        done = {(r["point"], r["replica"]) for r in RowStore(where, None).load()}
        return sum((t.point, t.replica) not in done for t in plan(figure.scenario, overrides, grid, replicas, first))

    count = missing([figure.overrides(p) for p in settings.grid], settings.replicas, directory)
    for where, cells, replicas, first in more_sweeps(figure, None, *extra_root(directory, settings), resume=True):
        count += missing(cells, replicas, where, first)
    grid_rows, _ = stored_rows(directory)
    held_out = figure.held(figure.table(grid_rows))
    if held_out:
        fresh_grid, _ = grown(directory / FRESH, [figure.overrides(p) for p in held_out], resume=True)
        count += missing(fresh_grid, settings.fresh, directory / FRESH, FRESH_FIRST)
    for where, cells, replicas, first in more_sweeps(figure, None, *extra_root(directory, settings, True), True):
        count += missing(cells, replicas, where, first)
    return count

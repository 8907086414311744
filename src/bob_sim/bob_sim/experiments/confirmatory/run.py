"""Running the confirmatory design: every (configuration, replica) once, on a local process pool, resumable.

Rows go to OUT/<family>/results.jsonl as each run finishes (with the full configuration, the seed and the code
version, as `bob_sim.experiments.sweep.run_task` writes them). A configuration that two families need runs once,
in the first family that lists it, with the larger replica count. The plan is recorded in OUT/plan.json; a
resumed run must have the same plan. The pool is concurrent.futures': nothing in it keeps time, so the run
survives being stopped (SIGSTOP) and continued (SIGCONT) for as long as it takes.
"""

import json
import multiprocessing
from collections.abc import Callable, Iterable
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from bob_interfaces.validation import ParameterError
from bob_sim.experiments.confirmatory import design
from bob_sim.experiments.confirmatory.measures import config_key, config_of
from bob_sim.experiments.sweep import MANIFEST, RowStore, Task, run_task
from bob_sim.version import code_version

PLAN = "plan.json"


@dataclass(frozen=True)
class Planned:
    family: str
    task: Task


def plan(families: Iterable[design.Family] | None = None, steps: int = design.STEPS,
         seed: int = design.SEED) -> list[Planned]:  # fmt: skip
    """Every run of the design, in order: each configuration once, with the most replicas any family asks."""
    families = tuple(families if families is not None else design.families())
    most: dict[str, int] = {}
    configs: dict[tuple[str, tuple], dict] = {}
    for family in families:
        for point in family.points:
            config = config_of(design.SCENARIO, {**family.overrides(point), "run.steps": steps, "run.seed": seed})
            configs[(family.name, point)] = config
            key = config_key(config)
            most[key] = max(most.get(key, 0), family.replicas)
    planned, seen = [], set()
    for family in families:
        for index, point in enumerate(family.points):
            config = configs[(family.name, point)]
            key = config_key(config)
            if key in seen:
                continue
            seen.add(key)
            values = dict(zip(family.keys, point, strict=True))
            planned += [Planned(family.name, Task(index, values, r, config)) for r in range(most[key])]
    return planned


def describe(planned: list[Planned]) -> list[dict]:
    """The plan as JSON-able records: family, point values and replica count of every configuration."""
    records: dict[tuple, dict] = {}
    for p in planned:
        ident = (p.family, p.task.point)
        records.setdefault(ident, {"family": p.family, "values": p.task.values, "replicas": 0})["replicas"] += 1
    return list(records.values())


def run(out: Path, workers: int, progress: Callable[[int, int], None] | None = None,
        families: Iterable[design.Family] | None = None, steps: int = design.STEPS, seed: int = design.SEED,
        task: Callable[[Task], dict] = run_task) -> int:  # fmt: skip
    """Run (or, with rows in `out`, complete) the plan of `families` (default: the confirmatory design) with its
    runs made by `task`; the number of runs made now."""
    planned = plan(families, steps, seed)
    record = {"seed": seed, "steps": steps, "scenario": design.SCENARIO, "plan": describe(planned)}
    out.mkdir(parents=True, exist_ok=True)
    path = out / PLAN
    if path.exists():
        before = json.loads(path.read_text())
        if {k: before.get(k) for k in record} != json.loads(json.dumps(record)):
            raise ParameterError("--out", str(out), "the directory of this same confirmatory plan, or an empty one")
    else:
        path.write_text(json.dumps({**record, "version": code_version()}, indent=1) + "\n")
    stores, done = {}, set()
    for name in dict.fromkeys(p.family for p in planned):
        store = RowStore(out / name, None)
        (out / name).mkdir(parents=True, exist_ok=True)
        rows = store.load()
        store.rewrite(rows)  # drops a line cut short by a kill
        stores[name] = store
        done |= {(name, r["point"], r["replica"]) for r in rows}
        manifest = out / name / MANIFEST
        if not manifest.exists():
            manifest.write_text(json.dumps({"scenario": design.SCENARIO, "seed": seed, "steps": steps,
                                            "version": code_version()}, indent=1) + "\n")  # fmt: skip
    todo = [p for p in planned if (p.family, p.task.point, p.task.replica) not in done]
    if progress:
        progress(len(planned) - len(todo), len(planned))
    if not todo:
        return 0
    finished = len(planned) - len(todo)
    context = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(max_workers=workers, mp_context=context) as pool:
        futures = {pool.submit(task, p.task): p.family for p in todo}
        for future in as_completed(futures):
            stores[futures[future]].append({"family": futures[future], **future.result()})
            finished += 1
            if progress:
                progress(finished, len(planned))
    return len(todo)


def stored_rows(out: Path) -> list[dict]:
    """Every complete row of a confirmatory directory."""
    return [row for path in sorted(out.rglob(MANIFEST)) for row in RowStore(path.parent, None).load()]


def exploratory_rows(roots: Iterable[Path]) -> list[dict]:
    """The rows of the sweeps under the roots (every sweep.json with its results.jsonl), each with its full
    configuration: its own, or a compact row's from its sweep's manifest."""
    rows = []
    for root in roots:
        for manifest in sorted(root.rglob(MANIFEST)):
            spec = json.loads(manifest.read_text())
            compact = "overrides" in spec and "grid" in spec
            keys = list(spec["grid"][0]) if compact and spec["grid"] else []
            configs: dict[str, dict] = {}
            for row in RowStore(manifest.parent, None).load():
                if "config" not in row:
                    if not compact:
                        continue
                    values = {k: row[k] for k in keys}
                    ident = json.dumps(values, sort_keys=True)
                    if ident not in configs:
                        configs[ident] = config_of(spec["scenario"], {**spec["overrides"], **values})
                    row = {**row, "config": configs[ident]}
                rows.append(row)
    return rows


def cost(planned: list[Planned], exploratory: list[dict]) -> tuple[float, int]:
    """(estimated core-seconds, configurations without exploratory rows): each run costs the lower quartile of
    the CPU seconds of the exploratory runs of its configuration (the current code, not an older slower one),
    or the median over all planned configurations' estimates where there are none."""
    by_key: dict[str, list[float]] = {}
    for row in exploratory:
        if "cpu_s" in row and row.get("steps") == planned[0].task.config["run"]["steps"]:
            by_key.setdefault(config_key(row["config"]), []).append(row["cpu_s"])
    estimates = {k: float(np.quantile(v, 0.25)) for k, v in by_key.items()}
    keys = [config_key(p.task.config) for p in planned]
    known = [estimates[k] for k in keys if k in estimates]
    fallback = float(np.median(known)) if known else 0.0
    missing = len({k for k in keys if k not in estimates})
    return sum(estimates.get(k, fallback) for k in keys), missing

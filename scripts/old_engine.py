"""The batch engine of an earlier git revision, loaded for benchmarks only (nothing of it is kept).

Used by scripts/bench.py and scripts/bench_reproduce.py (both `--old REV`) to time today's engine against
an earlier one in the same command. The revision's own engine/batch.py runs on its own kernels.py and
sea.py (where it has one), so that the earlier engine builds its records and picks its loop as it did then.
Their imports of each other are redirected to the loaded copies; their other imports must still resolve
today (as they do for bac3a33 and later).
"""

import importlib.util
import re
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path
from types import ModuleType

import numba

from bob_sim.scenario import Scenario

ROOT = Path(__file__).resolve().parent.parent
ENGINE = "src/bob_sim/bob_sim/engine"
LOADED = ("kernels", "sea", "batch")  # in the order they import each other


def old_engine(rev: str, where: Path) -> Callable[[Scenario, int], tuple[float, int, int]]:
    """A runner of revision `rev`'s engine: scenario, steps -> (CPU seconds, covered, tracking), one replica."""
    loaded: list[str] = []
    for name in LOADED:
        source = show(rev, f"{ENGINE}/{name}.py")
        if source is not None:
            load(where, f"old_{name}", redirected(source, loaded))
            loaded.append(name)
    old = sys.modules["old_batch"]

    def run(scenario: Scenario, steps: int) -> tuple[float, int, int]:
        numba.set_num_threads(1)
        sim = old.BatchSimulation(scenario, replicas=1)
        started = time.process_time()
        sim.advance(steps)
        return time.process_time() - started, int(sim.win_covered.sum()), int(sim.win_tracking.sum())

    return run


def redirected(source: str, loaded: list[str]) -> str:
    """`source` importing the loaded copies (old_kernels, ...) instead of today's engine modules of those names."""

    def engine_import(match: re.Match) -> str:
        names = [n.strip() for n in match[1].split(",")]
        return "\n".join(f"import old_{n} as {n}" if n in loaded else f"from bob_sim.engine import {n}" for n in names)

    source = re.sub(r"^from bob_sim\.engine import ([\w, ]+)$", engine_import, source, flags=re.MULTILINE)
    for name in loaded:
        source = source.replace(f"from bob_sim.engine.{name} import", f"from old_{name} import")
    return source


def show(rev: str, path: str) -> str | None:
    """A file's text at a revision (None: the revision has no such file)."""
    done = subprocess.run(["git", "-C", str(ROOT), "show", f"{rev}:{path}"], capture_output=True, text=True)
    if done.returncode == 0:
        return done.stdout
    if "exists on disk, but not in" in done.stderr or "does not exist in" in done.stderr:
        return None
    sys.exit(f"old_engine: git show {rev}:{path} failed: {done.stderr.strip()}")


def load(where: Path, name: str, source: str) -> ModuleType:
    """`source` as module `name` (a file in `where`, so that numba can cache its kernels)."""
    path = where / f"{name}.py"
    path.write_text(source)
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module

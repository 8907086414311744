"""The batch engine of an earlier git revision, loaded for benchmarks only (nothing of it is kept).

Used by scripts/bench.py and scripts/bench_reproduce.py (both `--old REV`) to time today's engine against
an earlier one in the same command. The revision's own engine/batch.py runs, on its own kernels.py, so
that the earlier engine builds its records and picks its loop as it did then. It fits revisions whose
batch.py imports its kernels as `from bob_sim.engine import kernels` (as every one has, bac3a33 included)
and whose other imports still resolve today.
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
KERNELS_IMPORT = re.compile(r"^from bob_sim\.engine import kernels\b(, )?", re.MULTILINE)


def old_engine(rev: str, where: Path) -> Callable[[Scenario, int], tuple[float, int, int]]:
    """A runner of revision `rev`'s engine: scenario, steps -> (CPU seconds, covered, tracking), one replica."""
    load(where, "old_kernels", show(rev, f"{ENGINE}/kernels.py"))
    batch_source, found = KERNELS_IMPORT.subn(
        lambda m: "import old_kernels as kernels" + ("\nfrom bob_sim.engine import " if m[1] else ""),
        show(rev, f"{ENGINE}/batch.py"),
    )
    if found != 1:
        sys.exit(f"old_engine: {rev}'s engine/batch.py imports no `from bob_sim.engine import kernels` to redirect")
    old = load(where, "old_batch", batch_source)

    def run(scenario: Scenario, steps: int) -> tuple[float, int, int]:
        numba.set_num_threads(1)
        sim = old.BatchSimulation(scenario, replicas=1)
        started = time.process_time()
        sim.advance(steps)
        return time.process_time() - started, int(sim.win_covered.sum()), int(sim.win_tracking.sum())

    return run


def show(rev: str, path: str) -> str:
    """A file's text at a revision."""
    return subprocess.run(["git", "-C", str(ROOT), "show", f"{rev}:{path}"], capture_output=True, text=True,
                          check=True).stdout  # fmt: skip


def load(where: Path, name: str, source: str) -> ModuleType:
    """`source` as module `name` (a file in `where`, so that numba can cache its kernels)."""
    path = where / f"{name}.py"
    path.write_text(source)
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module

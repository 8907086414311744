"""The batch kernels of an earlier git revision, loaded for benchmarks only (nothing of them is kept).

Used by scripts/bench.py and scripts/bench_reproduce.py (both `--old REV`) to time today's engine against
an earlier one in the same command. It fits revisions whose kernels take one `order` array per agent
(as of bac3a33, the engine before issue 11's speed-up).
"""

import importlib.util
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numba
import numpy as np

from bob_sim.engine.batch import BatchSimulation
from bob_sim.scenario import Scenario

ROOT = Path(__file__).resolve().parent.parent


def old_engine(rev: str, where: Path) -> Callable[[Scenario, int], tuple[float, int, int]]:
    """A runner of revision `rev`'s kernels: scenario, steps -> (CPU seconds, covered, tracking), one replica."""
    source = subprocess.run(
        ["git", "-C", str(ROOT), "show", f"{rev}:src/bob_sim/bob_sim/engine/kernels.py"],
        capture_output=True, text=True, check=True,
    ).stdout  # fmt: skip
    path = where / "old_kernels.py"
    path.write_text(source)
    spec = importlib.util.spec_from_file_location("old_kernels", path)
    old = importlib.util.module_from_spec(spec)
    sys.modules["old_kernels"] = old
    spec.loader.exec_module(old)

    def run(scenario: Scenario, steps: int) -> tuple[float, int, int]:
        numba.set_num_threads(1)
        sim = BatchSimulation(scenario, replicas=1)
        n = scenario.agents
        order = np.array([[[o for o in range(n) if o != i] for i in range(n)]], dtype=np.int64)
        sim._ensure_windows(steps)
        state = (sim.agents, sim.targets, order, sim.agent_k, sim.agent_vmax, sim.params, sim.keys)
        started = time.process_time()
        old.advance(*state, 0, steps, sim.window, sim.win_covered, sim.win_tracking)
        return time.process_time() - started, int(sim.win_covered.sum()), int(sim.win_tracking.sum())

    return run

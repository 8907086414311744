"""The metrics node with a named reader that must get every value (bob-fleet --record's recorder)."""

import json
import subprocess
from pathlib import Path

import pytest
from agent_driver import leased_domain, ros_args, start, stop
from conftest import PY

READER = Path(__file__).parent / "late_metrics_reader.py"
PARAMS = {"targets": 1, "sensing_radius": 1.0, "steps": 3, "agents": 0}


@pytest.mark.parametrize("value_reader", ["late_reader", ""])
def test_values_wait_for_the_named_reader(value_reader: str) -> None:
    """Held for `late_reader`, all 3 steps' values reach it, in order; without it they were lost to it."""
    with leased_domain() as env:
        params = {**PARAMS, "value_reader": value_reader} if value_reader else PARAMS
        metrics = start([PY, "-m", "bob_metrics.ros.node", *ros_args("/", params)], env)
        try:
            done = subprocess.run([PY, str(READER)], env=env, capture_output=True, text=True, timeout=120)
        finally:
            log = stop(metrics)
    assert done.returncode == 0, done.stdout + done.stderr + log
    got = json.loads(done.stdout.strip().splitlines()[-1])
    if value_reader:
        assert got["xi"] == [0.0, 0.5, 1 / 3]  # covered at step 2 of 3
        assert got["theta"] == [0.0, 0.25, 1 / 6]  # one of two buoys tracking at step 2
    else:
        assert got["xi"] == got["theta"] == []
    assert got["early_xi"] == [0.0, 0.5, 1 / 3]  # computed either way

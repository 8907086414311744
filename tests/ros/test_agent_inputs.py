"""Bad inputs to an agent of a running fleet are rejected per reason, and the counts the agent publishes
reach the metrics summary and run.json."""

import json
import subprocess
from pathlib import Path

from conftest import PY, domain_env, start_fleet, wait_for_json

INJECT = Path(__file__).parent / "inject_agent.py"


def test_an_agents_rejections_are_counted_per_reason_in_run_json(tmp_path: Path) -> None:
    run_dir = tmp_path / "run"
    fleet = start_fleet(run_dir, "--agents", "3", "--k", "2", "--arena", "8", "--steps", "2500", "--seed", "4")
    info = wait_for_json(run_dir / "fleet.json")
    inject = subprocess.run(
        [PY, str(INJECT)], env=domain_env(info["domain_id"]), capture_output=True, text=True, timeout=120
    )
    assert inject.returncode == 0, inject.stderr[-2000:]
    out, err = fleet.communicate(timeout=300)
    assert fleet.returncode == 0, out[-3000:] + err[-2000:]
    result = json.loads(out)
    # An injected inbox makes bob_1 decide early; the world's inbox then decides the step again, so bob_1
    # always answers (before that, a step could end without its command and bob_1 was declared dead).
    # The world may still take the early command, so the run is not compared with the batch simulator.
    assert result["ok"] and result["dead_nodes"] == []
    counts = result["rejected"]["agents"]["bob_1"]
    for reason in ("beacon_unknown_sender", "beacon_future", "beacon_own_id", "beacon_non_finite",
                   "pose_wrong_frame", "detections_outside_arena"):  # fmt: skip
        assert counts.get(reason) == 3, counts
    assert set(result["rejected"]["agents"]) == {"bob_1"}  # the others received nothing bad
    metrics = json.loads((run_dir / "metrics.json").read_text())
    assert metrics["agents_rejected"] == result["rejected"]["agents"]

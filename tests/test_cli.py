"""`bob-sim run`: the JSON record, the results file, and clear exit-2 errors that write nothing."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

from bob_sim.cli import main

SMALL = ["--agents", "10", "--k", "3", "--arena", "8", "--steps", "300"]


def run_json(capsys, *args: str) -> dict:
    assert main(["run", *SMALL, "--json", *args]) == 0
    return json.loads(capsys.readouterr().out)


def test_json_record_has_results_seed_config_and_version(capsys) -> None:
    result = run_json(capsys, "--replicas", "2", "--seed", "4", "--fast", "3", "--targets", "2", "--memory", "7")
    for key in ("xi", "theta", "xi_per_replica", "theta_per_replica", "steps", "seed", "config", "version"):
        assert key in result
    assert len(result["xi_per_replica"]) == 2
    assert result["xi"] == pytest.approx(sum(result["xi_per_replica"]) / 2)
    assert result["seed"] == 4 and result["steps"] == 300
    config = result["config"]
    assert config["fleet"]["fast"] == 3 and config["targets"]["count"] == 2 and config["agent"]["t_mem"] == 7
    assert config["run"]["seed"] == 4 and config["world"]["arena"] == 8.0
    assert result["version"].startswith("0.1.0")


def test_set_overrides_any_parameter(capsys) -> None:
    result = run_json(capsys, "--set", "targets.counter=strict", "--set", "omega=0.5", "--k-fast", "2", "--fast", "2")
    assert result["config"]["targets"]["counter"] == "strict"
    assert result["config"]["agent"]["omega"] == 0.5
    assert result["config"]["fleet"]["k_fast"] == 2


def test_reference_engine_gives_the_batch_numbers(capsys) -> None:
    batch = run_json(capsys, "--seed", "2")
    reference = run_json(capsys, "--seed", "2", "--engine", "reference")
    assert batch["xi"] == reference["xi"] and batch["theta"] == reference["theta"]


def test_out_writes_the_record_and_series(tmp_path: Path, capsys) -> None:
    out = tmp_path / "run1"
    assert main(["run", *SMALL, "--set", "window=100", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "Xi" in text and "Theta" in text
    saved = json.loads((out / "result.json").read_text())
    assert saved["seed"] == 0 and saved["config"]["run"]["window"] == 100
    assert saved["series"]["step"] == [100, 200, 300]
    assert len(saved["series"]["xi"][0]) == 3
    assert sum(saved["series"]["xi"][0]) / 3 == pytest.approx(saved["xi"])


@pytest.mark.parametrize(
    ("args", "names"),
    [
        (["--k", "10"], "fleet.k=10"),
        (["--k", "0"], "fleet.k=0"),
        (["--fast", "11"], "fleet.fast=11"),
        (["--set", "v_slow=-0.1"], "fleet.v_slow=-0.1"),
        (["--target-speed", "nan"], "targets.speed=nan"),
        (["--memory", "-1"], "agent.t_mem=-1"),
        (["--arena", "0.9"], "world.arena=0.9"),
        (["--set", "no_such_thing=1"], "no_such_thing=1"),
        (["--set", "agent.bogus=1"], "agent.bogus=1"),
        (["--scenario", "no-such-preset"], "scenario='no-such-preset'"),
        (["--set", "speed_rule=fast"], "agent.speed_rule='fast'"),
        (["--set", "policy=hide"], "targets.policy='hide'"),
        (["--steps", "0"], "run.steps=0"),
        (["--set", "k"], "--set='k'"),
        (["--set", "agent.k_repulsion=10"], "agent.k_repulsion=10"),  # at most N - 1 = 9
        (["--set", "agent.k_repulsion=-1"], "agent.k_repulsion=-1"),
        (["--set", "agent.k_repulsion=2.5"], "agent.k_repulsion=2.5"),
        (["--set", "agent.network=ring"], "agent.network='ring'"),
        (["--set", "agent.network=symmetric", "--radio-range", "3"], "agent.network='symmetric'"),
        (["--set", "agent.peer_k=3"], "agent.peer_k=3"),
    ],
)
def test_bad_input_exits_2_with_one_line_and_writes_nothing(tmp_path: Path, args, names) -> None:
    out = tmp_path / "never"
    done = subprocess.run(
        [sys.executable, "-m", "bob_sim.cli", "run", *SMALL, *args, "--out", str(out)],
        capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert done.returncode == 2
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and names in lines[0]
    assert not out.exists()


def test_bad_yaml_file_is_a_clear_error(tmp_path: Path, capsys) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text("fleet: [1, 2\n")
    assert main(["run", "--scenario", str(bad)]) == 2
    assert "valid YAML" in capsys.readouterr().err
    bad.write_text("fleet:\n  agents: 10\n  k: 20\n")
    assert main(["run", "--scenario", str(bad)]) == 2
    assert "fleet.k=20" in capsys.readouterr().err


def test_user_yaml_file_overrides_the_defaults(tmp_path: Path, capsys) -> None:
    mine = tmp_path / "mine.yaml"
    mine.write_text("name: mine\nfleet:\n  agents: 8\n  k: 2\nworld:\n  arena: 6\nrun:\n  steps: 100\n")
    assert main(["run", "--scenario", str(mine), "--json"]) == 0
    config = json.loads(capsys.readouterr().out)["config"]
    assert config["name"] == "mine" and config["fleet"]["agents"] == 8 and config["agent"]["t_mem"] == 0 + 20

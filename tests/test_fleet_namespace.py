"""A fleet namespace (`bob-fleet --namespace NS`): its validation, the remap rules, the params file's
node and QoS keys, and the domain lease that lets namespaced runs share a domain."""

import subprocess
import sys
from pathlib import Path

import pytest

from bob_interfaces import topics
from bob_interfaces.ros import qos
from bob_interfaces.validation import ParameterError
from bob_sim.ros.fleet.domain import DomainLease
from bob_sim.ros.fleet.files import node_parameters
from bob_sim.ros.world_node.settings import WorldSettings
from bob_sim.scenario import load_scenario

SHARED_DOMAIN = 229  # outside the automatic range 1..100, so no automatic lease takes it


@pytest.mark.parametrize(
    ("given", "qualified"),
    [("", ""), ("fleet_a", "/fleet_a"), ("/fleet_a", "/fleet_a"), ("sea/_b2", "/sea/_b2"), ("A/b/C9", "/A/b/C9")],
)
def test_a_namespace_of_name_tokens_is_fully_qualified(given: str, qualified: str) -> None:
    assert topics.fleet_namespace(given) == qualified


@pytest.mark.parametrize("bad", ["1fleet", "a//b", "a/", "/", "fleet-a", "a b", "a/2b", "ä", "~/a", "a" * 101])
def test_a_bad_namespace_is_refused_naming_the_allowed_form(bad: str) -> None:
    with pytest.raises(ParameterError) as error:
        topics.fleet_namespace(bad)
    assert error.value.name == "--namespace"
    assert "letters, digits and underscores, not starting with a digit, joined by '/'" in str(error.value)


def test_bob_fleet_exits_2_for_a_bad_namespace_before_starting_anything(tmp_path: Path) -> None:
    fleet = [sys.executable, "-m", "bob_sim.ros.fleet.cli"]
    run = [*fleet, "--namespace", "9lives", "--out", str(tmp_path / "run")]
    done = subprocess.run(run, capture_output=True, text=True, timeout=120)
    assert done.returncode == 2
    assert "--namespace='9lives'" in done.stderr and "not starting with a digit" in done.stderr
    assert not (tmp_path / "run").exists()


def test_every_fleet_wide_name_is_remapped_under_the_namespace() -> None:
    assert topics.remap_arguments("") == []
    rules = topics.fleet_remaps("/fleet_a")
    assert dict(rules) == {name: f"/fleet_a{name}" for name in topics.FLEET_WIDE}
    assert {topics.CLOCK, topics.DIAGNOSTICS, topics.SWARM_MARKERS} <= set(dict(rules))
    assert {name for name, _ in qos.contract(3, 2).items() if not name.startswith(("/bob_", "/target_"))} <= set(
        topics.FLEET_WIDE
    )  # every fleet-wide name of the contract has a rule
    arguments = topics.remap_arguments("/fleet_a")
    assert arguments[:2] == ["-r", "/clock:=/fleet_a/clock"] and len(arguments) == 2 * len(rules)


def parameters(namespace: str) -> dict[str, dict]:
    scenario = load_scenario("evasive", {"agents": 3, "k": 2, "targets.count": 2, "steps": 10})
    settings = WorldSettings(mode="lockstep")
    return node_parameters(scenario, settings, Path("/tmp/run"), True, {"storage": "sqlite3"}, namespace)


def test_the_params_file_keys_nodes_and_qos_overrides_in_the_namespace() -> None:
    root, spaced = parameters(""), parameters("/sea/fleet_a")
    assert set(root) == {"/world", "/recorder", "/metrics", "/target_0/target", "/target_1/target"} | {
        f"/bob_{i}/agent" for i in range(3)
    }
    assert set(spaced) == {f"/sea/fleet_a{name}" for name in root}
    for i in range(3):
        assert set(root[f"/bob_{i}/agent"]["qos_overrides"]) == {f"/bob_{i}/pose", f"/bob_{i}/detections"}
        assert set(spaced[f"/sea/fleet_a/bob_{i}/agent"]["qos_overrides"]) == {
            f"/sea/fleet_a/bob_{i}/pose", f"/sea/fleet_a/bob_{i}/detections"
        }  # fmt: skip
    for name, values in root.items():  # the same parameters, only the keys move
        spaced_values = spaced[f"/sea/fleet_a{name}"]
        assert {k: v for k, v in spaced_values.items() if k != "qos_overrides"} == {
            k: v for k, v in values.items() if k != "qos_overrides"
        }


def test_namespaced_runs_share_a_domain_with_disjoint_participant_ids() -> None:
    first = DomainLease(SHARED_DOMAIN, "/fleet_a")
    try:
        second = DomainLease(SHARED_DOMAIN, "/fleet_b")
        try:
            ids_a, ids_b = first.participant_ids(5, 120), second.participant_ids(4, 120)
            assert ids_a == [0, 1, 2, 3, 4] and ids_b == [5, 6, 7, 8]
            with pytest.raises(ParameterError, match="a namespace no other bob-fleet run uses in domain 229"):
                DomainLease(SHARED_DOMAIN, "/fleet_a")
            with pytest.raises(ParameterError, match="a domain id no other bob-fleet run is using"):
                DomainLease(SHARED_DOMAIN)  # a run without a namespace wants the domain to itself
            third = DomainLease(SHARED_DOMAIN, "/fleet_c")
            with pytest.raises(ParameterError, match="a domain with 120 free participant ids"):
                third.participant_ids(120, 120)
        finally:
            second.release()
        fourth = DomainLease(SHARED_DOMAIN, "/fleet_b")  # released: its namespace and ids are free again
        assert fourth.participant_ids(2, 120) == [5, 6]
        fourth.release()
    finally:
        first.release()
    alone = DomainLease(SHARED_DOMAIN)  # every shared lease released: the domain is free
    assert alone.participant_ids(3, 120) == [0, 1, 2]
    alone.release()


def test_a_process_started_again_gets_a_spare_participant_id_from_the_top() -> None:
    first, second = DomainLease(SHARED_DOMAIN, "/fleet_a"), DomainLease(SHARED_DOMAIN, "/fleet_b")
    try:
        assert first.participant_ids(3, 10) == [0, 1, 2]
        assert [first.spare_participant_id(10), second.spare_participant_id(10)] == [9, 8]
        assert second.participant_ids(5, 10) == [3, 4, 5, 6, 7]  # 8 and 9 spare ids of the two runs
        assert second.spare_participant_id(10) is None
    finally:
        first.release()
        second.release()
    alone = DomainLease(SHARED_DOMAIN)
    try:
        assert alone.participant_ids(3, 5) == [0, 1, 2]
        assert [alone.spare_participant_id(5), alone.spare_participant_id(5), alone.spare_participant_id(5)] == [
            4, 3, None
        ]  # fmt: skip
    finally:
        alone.release()

"""The model is pure Python: every module outside the ROS adapters and the compiled engine imports
neither rclpy nor numba (checked in a fresh interpreter per module), and the engine never loads rclpy.

A new module counts as pure until it is listed below as a ROS adapter or as compiled-engine code.
"""

import importlib
import pkgutil
import subprocess
import sys

PACKAGES = ("bob_interfaces", "bob_agent", "bob_target", "bob_metrics", "bob_sim")
ROS_SIDE = {
    "bob_interfaces.counts", "bob_interfaces.messages", "bob_interfaces.ros_params", "bob_interfaces.spinning",
    "bob_interfaces.topics", "bob_agent.handling", "bob_agent.lifecycle", "bob_agent.node", "bob_target.handling",
    "bob_target.node", "bob_metrics.node", "bob_sim.ros.agent_host", "bob_sim.ros.bag", "bob_sim.ros.fleet_files",
    "bob_sim.ros.orchestrator", "bob_sim.ros.recorder", "bob_sim.ros.world_node", "bob_sim.ros.fleet_inputs",
    "bob_sim.ros.markers", "bob_sim.ros.snapshots", "bob_sim.ros.view_node", "bob_sim.viewing.replay",
    "bob_interfaces.diagnostics", "bob_agent.diagnostics", "bob_sim.ros.world_diagnostics", "bob_sim.ros.handshake",
}  # fmt: skip
# The compiled twin and what runs it (commands, drawing of batch runs): numba, never rclpy.
COMPILED = {
    "bob_sim.engine.batch", "bob_sim.engine.compiled", "bob_sim.engine.jit_random", "bob_sim.engine.kernels",
    "bob_sim.engine.sea", "bob_sim.cli",
    "bob_sim.commands.run", "bob_sim.experiments.drawing", "bob_sim.commands.adaptive", "bob_sim.commands.lost_runs",
    "bob_sim.experiments.adaptive_study", "bob_sim.experiments.lost_replay", "bob_sim.experiments.factorial",
    "bob_sim.commands.factorial",
}  # fmt: skip


def modules() -> list[str]:
    names = []
    for package in PACKAGES:
        names.append(package)
        path = importlib.import_module(package).__path__
        names += [info.name for info in pkgutil.walk_packages(path, package + ".")]
    return names


def loaded_by(names: list[str]) -> set[str]:
    """Which of rclpy and numba a fresh interpreter has loaded after importing `names`."""
    probe = f"import sys, {', '.join(names)}; print(' '.join(m for m in ('rclpy', 'numba') if m in sys.modules))"
    done = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, timeout=120, check=True)
    return set(done.stdout.split())


def test_the_model_modules_load_neither_rclpy_nor_numba() -> None:
    pure = [m for m in modules() if m not in ROS_SIDE | COMPILED]
    if loaded_by(pure):  # name the culprits, one fresh interpreter each
        assert {m: loaded_by([m]) for m in pure if loaded_by([m])} == {}


def test_the_compiled_engine_never_loads_rclpy() -> None:
    assert loaded_by(sorted(COMPILED)) == {"numba"}


def test_the_lists_name_only_modules_that_exist_and_the_core_is_among_the_pure() -> None:
    names = set(modules())
    assert names >= ROS_SIDE | COMPILED
    core = {"bob_sim.world.step", "bob_sim.engine.reference", "bob_agent.buoy", "bob_target.target"}
    assert core | {"bob_sim.ros.barrier"} <= names - ROS_SIDE - COMPILED

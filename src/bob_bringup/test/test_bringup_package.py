"""bob_bringup's files agree with what they drive: launch arguments are bob-fleet options, fleet.rviz
subscribes to the markers as they are published. (`ros2 launch` itself: tests/ros/test_bringup.py.)"""

import ast
from pathlib import Path

import yaml

from bob_interfaces import topics
from bob_interfaces.ros import messages
from bob_interfaces.steps import StepClock
from bob_sim.ros.fleet import cli, options
from bob_sim.ros.viewers import markers
from bob_sim.viewing.frames import FrameAssembler

PACKAGE = Path(__file__).resolve().parents[1]


def assigned(path: Path, name: str):
    """The literal value assigned to `name` at the top of a launch file."""
    for node in ast.parse(path.read_text()).body:
        if isinstance(node, ast.Assign) and any(getattr(t, "id", None) == name for t in node.targets):
            return ast.literal_eval(node.value)
    raise AssertionError(f"{path.name} assigns no {name}")


def declared(path: Path) -> set[str]:
    """The names of the DeclareLaunchArgument calls of a launch file (literal first arguments)."""
    return {
        node.args[0].value
        for node in ast.walk(ast.parse(path.read_text()))
        if isinstance(node, ast.Call) and getattr(node.func, "id", None) == "DeclareLaunchArgument"
        and node.args and isinstance(node.args[0], ast.Constant)
    }  # fmt: skip


def test_every_fleet_launch_argument_is_a_bob_fleet_option_and_its_default_is_accepted() -> None:
    fleet = PACKAGE / "launch" / "fleet.launch.py"
    scenario, own = assigned(fleet, "SCENARIO"), assigned(fleet, "FLEET")
    assert {"agents", "fast", "targets", "k", "steps", "seed"} <= set(scenario) and {"mode", "rate"} <= set(own)
    argv = [item for default, _, option in scenario.values() if default for item in (option, default)]
    argv += options.launch_argv("record_trajectory", "true") + options.launch_argv("mode", "")
    parsed = vars(cli.build_parser().parse_args(argv))  # exits (fails) on an unknown option
    assert parsed["agents"] == int(scenario["agents"][0]) and parsed["record_trajectory"]
    assert scenario["steps"][0] == ""  # not restated: bob-fleet's own defaults apply
    assert parsed["mode"] == "lockstep" and set(own) <= set(options.OPTIONS)


def test_the_buoy_launch_declares_its_arguments() -> None:
    assert declared(PACKAGE / "launch" / "buoy.launch.py") == {"config", "namespace", "fleet_size", "autostart"}


def test_fleet_rviz_shows_the_markers_topic_in_the_map_frame() -> None:
    config = yaml.safe_load((PACKAGE / "rviz" / "fleet.rviz").read_text())["Visualization Manager"]
    assert config["Global Options"]["Fixed Frame"] == topics.FRAME
    (display,) = [d for d in config["Displays"] if d["Class"] == "rviz_default_plugins/MarkerArray"]
    assert display["Topic"]["Value"] == markers.TOPIC
    assert (
        display["Topic"]["Durability Policy"]
        == "Transient Local"
        == markers.QOS.durability.name.title().replace("_", " ")
    )
    assert set(display["Namespaces"]) == published_namespaces()


def published_namespaces() -> set[str]:
    """The marker namespaces of a frame with one buoy, one target and the buoy's repulsion ring."""
    frames = FrameAssembler()
    for part, rows in (("agents", [(0.0, 0.0)]), ("targets", [(1.0, 1.0)]), ("modes", [0])):
        frame = frames.add(part, 1, rows)
    built = markers.MarkerBuilder(arena=10.0, rho=1.0).build(frame, messages.step_stamp(StepClock(1.0), 1), {0: 2.0})
    return {marker.ns for marker in built.markers}

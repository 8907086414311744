"""The BoB fleet on a stock ROS 2 Jazzy install: world, metrics, targets and agents, one process each.

    ros2 launch bob_bringup fleet.launch.py agents:=10 fast:=3 steps:=500 seed:=2
    ros2 launch bob_bringup fleet.launch.py mode:=realtime rate:=10 markers:=true
    ros2 launch bob_bringup fleet.launch.py namespace:=fleet_a   # everything under /fleet_a

The scenario and the nodes' parameters are written by bob_sim (the files bob-fleet writes, in
`out`, default results/fleet-<time>-d<domain>), so a lockstep launch equals `bob-fleet` with the same
options and seed. The launch ends when the metrics node has recorded the last step (or the world
stops). The ROS domain is the caller's (bob-fleet picks its own: export ROS_DOMAIN_ID). So is the
transport, unless `transport:=profile`: then each process gets its own Fast DDS profile as bob-fleet
gives it (shared memory only, explicit participant ids 0, 1, ... in launch order, the world's
segment sized from the fleet; in `out`/dds), which wants a domain no other participant uses, and a
watching `ros2` needs FASTDDS_BUILTIN_TRANSPORTS=SHM.
"""

from launch import LaunchDescription
from launch.actions import (
    DeclareLaunchArgument,
    EmitEvent,
    OpaqueFunction,
    RegisterEventHandler,
    TimerAction,
    UnsetEnvironmentVariable,
)
from launch.event_handlers import OnProcessExit
from launch.events import Shutdown
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

# Scenario shortcuts, name: (default, description, the bob-fleet option it sets). An empty value is not passed
# on: the scenario's (or bob-fleet's) own default applies. A launch starts 10 buoys by default.
SCENARIO = {
    "agents": ("10", "number of buoys N", "--agents"),
    "fast": ("", "how many of the N are fast BoB-1 buoys (empty: the scenario's)", "--fast"),
    "targets": ("", "number of targets J (empty: the scenario's)", "--targets"),
    "k": ("", "topological neighbours of a slow buoy (empty: the scenario's)", "--k"),
    "steps": ("", "steps to run (empty: bob-fleet's default)", "--steps"),
    "seed": ("", "run seed (empty: the scenario's)", "--seed"),
    "scenario": ("", "preset name or scenario YAML file (empty: bob-fleet's default, evasive)", "--scenario"),
    "arena": ("", "arena side L (empty: the scenario's)", "--arena"),
}
# bob-fleet's own options that a launch passes on, declared with their facts in bob_sim.ros.fleet.options
# (default empty: bob-fleet's default applies).
FLEET = ("mode", "rate", "namespace", "out", "record_trajectory")
TRANSPORTS = ("caller", "profile")


def is_true(name: str, context) -> bool:
    """Whether launch argument `name` is set to true (true, 1 or yes)."""
    return LaunchConfiguration(name).perform(context).lower() in ("true", "1", "yes")


def fleet_options(context) -> list[str]:
    from bob_sim.ros.fleet.options import launch_argv

    argv = []
    for name, (_, _, option) in SCENARIO.items():
        value = LaunchConfiguration(name).perform(context)
        if value:
            argv += [option, value]
    for name in FLEET:
        argv += launch_argv(name, LaunchConfiguration(name).perform(context))
    return argv


def launch_fleet(context):
    from bob_interfaces import topics
    from bob_sim.ros.fleet.inputs import launch_profiles, write_fleet_inputs
    from bob_sim.ros.fleet.processes import default_spawn_gap

    transport = LaunchConfiguration("transport").perform(context)  # one of TRANSPORTS (the argument's choices)
    fleet = topics.fleet_namespace(LaunchConfiguration("namespace").perform(context), "namespace")
    run_dir, params, scenario = write_fleet_inputs(fleet_options(context))
    # In a fleet namespace: the root nodes in /NS, buoys and targets below it, fleet-wide names remapped.
    placed = {"parameters": [str(params)], "remappings": topics.fleet_remaps(fleet)}
    root = {**placed, "namespace": fleet or None}
    processes = {  # process name -> (package, executable, Node arguments), in launch order
        "world": ("bob_sim", "bob-world", {**root, "output": "screen"}),
        "metrics": ("bob_metrics", "bob-metrics", {**root, "output": "screen"}),
    }
    for m in range(scenario.target_count):
        processes[f"target_{m}"] = (
            "bob_target",
            "bob-target",
            {**placed, "namespace": topics.target_namespace(m, fleet)},
        )
    for i in range(scenario.agents):
        processes[f"bob_{i}"] = ("bob_agent", "bob-agent", {**placed, "namespace": topics.buoy_namespace(i, fleet)})
    repulsion = is_true("markers_repulsion", context)
    if repulsion or is_true("markers", context):
        markers = {"scenario_file": str(run_dir / "scenario.yaml"), "repulsion": int(repulsion)}
        processes["markers"] = ("bob_sim", "bob-markers", {**root, "parameters": [markers]})
    environments = launch_profiles(run_dir, list(processes), scenario) if transport == "profile" else {}
    nodes = {
        name: Node(package=package, executable=executable, additional_env=environments.get(name), **arguments)
        for name, (package, executable, arguments) in processes.items()
    }
    done = [
        RegisterEventHandler(OnProcessExit(target_action=nodes[name], on_exit=[EmitEvent(event=Shutdown(reason=why))]))
        for name, why in (("metrics", "the metrics node finished"), ("world", "the world stopped"))
    ]
    # With the profile, its transports and not the caller's built-in ones (as bob-fleet's with_profile).
    before = [UnsetEnvironmentVariable("FASTDDS_BUILTIN_TRANSPORTS")] if environments else []
    gap = default_spawn_gap(explicit_ids=bool(environments))  # as bob-fleet: spaced only where ids are probed
    staggered = [TimerAction(period=gap * n, actions=[node]) for n, node in enumerate(nodes.values())]
    return [*before, *done, *staggered]


def generate_launch_description() -> LaunchDescription:
    from bob_sim.ros.fleet.options import OPTIONS

    declared = [DeclareLaunchArgument(n, default_value=d, description=text) for n, (d, text, _) in SCENARIO.items()]
    declared += [
        DeclareLaunchArgument(name, default_value="", description=f"{OPTIONS[name].help} (empty: bob-fleet's default)")
        for name in FLEET
    ]
    markers = DeclareLaunchArgument("markers", default_value="false", description="publish /swarm/markers for RViz")
    repulsion = DeclareLaunchArgument(
        "markers_repulsion", default_value="false", description="the markers with each buoy's repulsion radius"
    )
    transport = DeclareLaunchArgument(
        "transport", default_value="caller", choices=list(TRANSPORTS),
        description="caller: the caller's Fast DDS settings; profile: a profile per process, as bob-fleet",
    )  # fmt: skip
    return LaunchDescription([*declared, markers, repulsion, transport, OpaqueFunction(function=launch_fleet)])

"""One whole buoy from its YAML: the agent as a lifecycle node (`bob-agent-lifecycle`, brought to active
unless autostart:=false), the GPS, sensor and drive bridges and the safety gate (bob_buoy).

    ros2 launch bob_bringup buoy.launch.py config:=my_buoy.yaml namespace:=/fleet_a/bob_3
    ros2 launch bob_bringup buoy.launch.py namespace:=/bob_3 autostart:=false   # then: ros2 lifecycle set

`config` is the buoy's YAML (default: bob_bringup's config/buoy.yaml; docs/DEPLOY.md describes it),
checked whole before anything starts (a bad field stops the launch, naming it and its allowed values).
`fleet_size` overrides the YAML's. Every node runs in `namespace` (/bob_<i>, or /NS/bob_<i> in a fleet
namespace NS); with a fleet namespace, /diagnostics and /clock are remapped under it, as in a fleet.
With autostart the launch asks for `configure` at start and for `activate` once the agent is inactive;
a supervisor that manages the transitions itself passes autostart:=false.
"""

from pathlib import Path

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, EmitEvent, OpaqueFunction, RegisterEventHandler
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import LifecycleNode, Node
from launch_ros.event_handlers import OnStateTransition
from launch_ros.events.lifecycle import ChangeState
from lifecycle_msgs.msg import Transition

from bob_buoy import config
from bob_interfaces import topics
from bob_interfaces.validation import ParameterError

BRIDGES = {"gps_bridge": "bob-gps-bridge", "sensor_bridge": "bob-sensor-bridge",
           "drive_bridge": "bob-drive-bridge", "gate": "bob-gate"}  # fmt: skip


def transition(node: LifecycleNode, transition_id: int) -> EmitEvent:
    """Ask for `transition_id` of `node` (a lifecycle_msgs/Transition id)."""
    change = ChangeState(lifecycle_node_matcher=lambda action: action is node, transition_id=transition_id)
    return EmitEvent(event=change)


def default_config() -> str:
    return str(Path(get_package_share_directory("bob_bringup")) / "config" / "buoy.yaml")


def launch_buoy(context):
    path = LaunchConfiguration("config").perform(context) or default_config()
    try:
        nodes = config.load(path)
    except ParameterError as error:
        raise RuntimeError(f"buoy config {path}: {error}") from None
    if fleet_size := LaunchConfiguration("fleet_size").perform(context):
        nodes["agent"]["fleet_size"] = int(fleet_size)
    namespace = topics.fleet_namespace(LaunchConfiguration("namespace").perform(context), "namespace")
    fleet = namespace.rsplit("/", 1)[0]  # /NS of /NS/bob_<i> ("" at the root)
    remaps = topics.fleet_remaps(fleet)
    agent = LifecycleNode(
        package="bob_agent", executable="bob-agent-lifecycle", name="agent", namespace=namespace,
        parameters=[nodes["agent"]], remappings=remaps, output="screen",
    )  # fmt: skip
    actions = [agent]
    for name, executable in BRIDGES.items():
        actions.append(Node(package="bob_buoy", executable=executable, name=name, namespace=namespace,
                            parameters=[nodes[name]], remappings=remaps, output="screen"))  # fmt: skip
    if LaunchConfiguration("autostart").perform(context).lower() in ("true", "1", "yes"):
        then_activate = [transition(agent, Transition.TRANSITION_ACTIVATE)]
        activate = OnStateTransition(target_lifecycle_node=agent, goal_state="inactive", entities=then_activate)
        actions += [RegisterEventHandler(activate), transition(agent, Transition.TRANSITION_CONFIGURE)]
    return actions


def generate_launch_description() -> LaunchDescription:
    return LaunchDescription(
        [
            DeclareLaunchArgument("config", default_value="", description="the buoy YAML (default: config/buoy.yaml)"),
            DeclareLaunchArgument("namespace", default_value="/bob_0", description="/bob_<i> or /NS/bob_<i>"),
            DeclareLaunchArgument("fleet_size", default_value="", description="buoys in the fleet (default: YAML)"),
            DeclareLaunchArgument("autostart", default_value="true", description="configure and activate at start"),
            OpaqueFunction(function=launch_buoy),
        ]
    )

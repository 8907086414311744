"""One buoy's agent as a lifecycle node (`bob-agent-lifecycle`), brought to active unless autostart:=false.

    ros2 launch bob_bringup buoy.launch.py namespace:=/bob_3 params_file:=buoy.yaml
    ros2 launch bob_bringup buoy.launch.py namespace:=/bob_3 autostart:=false   # then: ros2 lifecycle set

With autostart the launch asks for `configure` at start and for `activate` once the node is inactive;
a supervisor that manages the transitions itself passes autostart:=false. The buoy's parameters come
from `params_file` (a ROS params file; see docs/DEPLOY.md) and `fleet_size`.
"""

from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, EmitEvent, OpaqueFunction, RegisterEventHandler
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import LifecycleNode
from launch_ros.event_handlers import OnStateTransition
from launch_ros.events.lifecycle import ChangeState
from lifecycle_msgs.msg import Transition


def transition(node: LifecycleNode, transition_id: int) -> EmitEvent:
    """Ask for `transition_id` of `node` (a lifecycle_msgs/Transition id)."""
    change = ChangeState(lifecycle_node_matcher=lambda action: action is node, transition_id=transition_id)
    return EmitEvent(event=change)


def launch_buoy(context):
    params: list = [{"fleet_size": int(LaunchConfiguration("fleet_size").perform(context))}]
    if params_file := LaunchConfiguration("params_file").perform(context):
        params.insert(0, params_file)
    node = LifecycleNode(
        package="bob_agent", executable="bob-agent-lifecycle", name="agent",
        namespace=LaunchConfiguration("namespace").perform(context), parameters=params, output="screen",
    )  # fmt: skip
    actions = [node]
    if LaunchConfiguration("autostart").perform(context).lower() in ("true", "1", "yes"):
        then_activate = [transition(node, Transition.TRANSITION_ACTIVATE)]
        activate = OnStateTransition(target_lifecycle_node=node, goal_state="inactive", entities=then_activate)
        actions += [RegisterEventHandler(activate), transition(node, Transition.TRANSITION_CONFIGURE)]
    return actions


def generate_launch_description() -> LaunchDescription:
    return LaunchDescription(
        [
            DeclareLaunchArgument("namespace", default_value="/bob_0", description="the buoy's namespace /bob_<i>"),
            DeclareLaunchArgument("params_file", default_value="", description="ROS params file of the agent"),
            DeclareLaunchArgument("fleet_size", default_value="0", description="buoys in the fleet (0: any id)"),
            DeclareLaunchArgument("autostart", default_value="true", description="configure and activate at start"),
            OpaqueFunction(function=launch_buoy),
        ]
    )

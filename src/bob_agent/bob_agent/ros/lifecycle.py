"""The agent as a managed (lifecycle) node, for a buoy's supervisor: `bob-agent-lifecycle`.

unconfigured --configure--> inactive: parameters are read and checked, topics are created, nothing
is published. From then on the parameters are read-only: a `ros2 param set` is refused, naming why
(it would change nothing until the next configure); after cleanup they can be set again.
inactive --activate--> active: the agent acts as `bob-agent` does. active --deactivate--> inactive:
one zero cmd_vel, then no command at all (the buoy holds station); inputs are ignored, the strategy
state is kept. cleanup drops the topics and the state; shutdown ends.

    bob-agent-lifecycle --ros-args -r __ns:=/bob_3 -p fleet_size:=50
    ros2 lifecycle set /bob_3/agent configure && ros2 lifecycle set /bob_3/agent activate
"""

import sys

from rcl_interfaces.msg import SetParametersResult
from rclpy.lifecycle import LifecycleNode, LifecycleState, TransitionCallbackReturn
from rclpy.parameter import Parameter

from bob_agent.ros.node import PARAMETERS, AgentPorts, core_from
from bob_interfaces.ros import spinning
from bob_interfaces.ros.parameters import declare, values
from bob_interfaces.validation import ParameterError


class LifecycleAgentNode(LifecycleNode):
    """Parameters are declared at construction (so they can be set while unconfigured) and read on configure."""

    def __init__(self, namespace: str | None = None) -> None:
        super().__init__("agent", namespace=namespace or "")
        declare(self, PARAMETERS, read_only=False)
        self.ports: AgentPorts | None = None
        self.finished = False  # shut down: the program ends
        self.add_on_set_parameters_callback(self.refuse_once_configured)

    def refuse_once_configured(self, parameters: list[Parameter]) -> SetParametersResult:
        """Parameters are read on configure: while configured a change would be silently ignored, so it is
        refused, naming why and what to do."""
        if self.ports is None:
            return SetParametersResult(successful=True)
        names = ", ".join(p.name for p in parameters)
        reason = (f"{names}: the agent read its parameters when it was configured and is still configured; "
                  "deactivate and clean it up (ros2 lifecycle set ... cleanup), set them, then configure again")
        return SetParametersResult(successful=False, reason=reason)

    def on_configure(self, state: LifecycleState) -> TransitionCallbackReturn:
        try:
            value = values(self, PARAMETERS)
            core = core_from(self, value)
            self.ports = AgentPorts(self, core, value["rate"], value["pose_type"], active=False)
        except ParameterError as error:
            self.get_logger().error(f"configure failed: parameter rejected: {error}")
            return TransitionCallbackReturn.FAILURE
        return TransitionCallbackReturn.SUCCESS

    def on_activate(self, state: LifecycleState) -> TransitionCallbackReturn:
        self.ports.active = True
        return TransitionCallbackReturn.SUCCESS

    def on_deactivate(self, state: LifecycleState) -> TransitionCallbackReturn:
        self.ports.hold_station()
        return TransitionCallbackReturn.SUCCESS

    def on_cleanup(self, state: LifecycleState) -> TransitionCallbackReturn:
        self._drop_ports()
        return TransitionCallbackReturn.SUCCESS

    def on_shutdown(self, state: LifecycleState) -> TransitionCallbackReturn:
        if self.ports is not None and self.ports.active:
            self.ports.hold_station()
        self._drop_ports()
        self.finished = True
        return TransitionCallbackReturn.SUCCESS

    def _drop_ports(self) -> None:
        if self.ports is not None:
            self.ports.destroy()
            self.ports = None


def main(args: list[str] | None = None) -> int:
    nodes: list[LifecycleAgentNode] = []

    def make() -> list[LifecycleAgentNode]:
        nodes.append(LifecycleAgentNode())
        return nodes

    return spinning.run("bob-agent-lifecycle", make, args, done=lambda: nodes[0].finished)


if __name__ == "__main__":
    sys.exit(main())

"""Host several agent nodes in one process (simulation only; a buoy runs one agent alone).

Fewer processes mean fewer DDS participants: measured here, grouping agents per process makes
discovery fast and reliable at 50 buoys and more, and lowers CPU per agent.

    python -m bob_sim.ros.fleet.agent_host --ids 0,1,2 [--namespace /NS] --ros-args --params-file params.yaml

Each agent runs in its own namespace, /bob_<i> or, in a fleet namespace, /NS/bob_<i> (a `__ns` remap
would put them all in one).
"""

import argparse
import sys

from rclpy.utilities import remove_ros_args

from bob_agent.ros.node import AgentNode
from bob_interfaces import topics
from bob_interfaces.ros import spinning


def main(args: list[str] | None = None) -> int:
    argv = sys.argv if args is None else args
    parser = argparse.ArgumentParser(prog="bob-agent-host")
    parser.add_argument("--ids", required=True, help="comma-separated buoy indices, e.g. 0,1,2")
    parser.add_argument("--namespace", default="", help="the fleet namespace /NS (default: none)")
    options = parser.parse_args(remove_ros_args(argv)[1:])
    fleet = topics.fleet_namespace(options.namespace)
    ids = [int(i) for i in options.ids.split(",")]
    nodes = lambda: [AgentNode(namespace=topics.buoy_namespace(i, fleet)) for i in ids]  # noqa: E731
    return spinning.run("bob-agent-host", nodes, argv)


if __name__ == "__main__":
    sys.exit(main())

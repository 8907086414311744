"""A buoy whose inbox never reaches its agent: a real AgentNode whose inbox messages are dropped on
arrival. Every endpoint is matched (the world sees a subscriber on /bob_<i>/inbox), yet the node hears
nothing there: the signature of the deaf nodes that matched endpoints alone let through.

    python tests/ros/deaf_agent.py --ros-args -r __ns:=/bob_1 --params-file params.yaml
"""

import sys

from bob_agent.ros.node import AgentNode
from bob_interfaces import topics
from bob_interfaces.ros import spinning


def deaf() -> list[AgentNode]:
    node = AgentNode()
    heard = node.ports.handle
    node.ports.handle = lambda topic, method, msg: None if topic == topics.INBOX else heard(topic, method, msg)
    return [node]


if __name__ == "__main__":
    sys.exit(spinning.run("deaf-agent", deaf, sys.argv))

"""Why a node the world declared dead went silent: its process exited, or it was alive but unheard.

The orchestrator notes every process exit it sees (`ExitLog.note`, polled); when the world declares a
node dead, `ExitLog.cause` says "exited" if the node's process exited since the node was last declared
dead (a restarted process may already run in its place), else "unheard": a live process the world could
not hear (a deaf transport, an overloaded host, a stopped process), which must not pass for success.
"""

from collections.abc import Iterable
from dataclasses import dataclass, field

EXITED, UNHEARD = "exited", "unheard"


def process_of(node: str, processes: dict[str, list[int]]) -> str:
    """The name of the process hosting `node` (bob_<i> in a group process or its own; target_<m>)."""
    if node.startswith("bob_"):
        buoy = int(node.removeprefix("bob_"))
        return next((name for name, ids in processes.items() if buoy in ids), node)
    return node


@dataclass
class ExitLog:
    exits: dict[str, list[tuple[int, int]]] = field(default_factory=dict)  # process -> (exit order, status)
    seen: set[int] = field(default_factory=set)  # pids already noted
    last_dead: dict[str, int] = field(default_factory=dict)  # node -> exit order when last declared dead

    def note(self, children: Iterable) -> None:
        """Record the exits of children (with .name, .pid, .process) not noted before."""
        for child in children:
            status = child.process.poll()
            if status is not None and child.pid not in self.seen:
                self.seen.add(child.pid)
                self.exits.setdefault(child.name, []).append((len(self.seen), status))

    def cause(self, node: str, process: str) -> dict[str, object]:
        """{"cause": "exited", "exit_status": s} or {"cause": "unheard"} for `node`, just declared dead."""
        since = self.last_dead.get(node, 0)
        self.last_dead[node] = len(self.seen)
        exits = [status for order, status in self.exits.get(process, []) if order > since]
        return {"cause": EXITED, "exit_status": exits[-1]} if exits else {"cause": UNHEARD}

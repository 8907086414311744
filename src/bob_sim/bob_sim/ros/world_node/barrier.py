"""The lockstep barrier and the liveness of a fleet's nodes, without ROS.

A lockstep step has three rounds (Phase): the targets answer with their commands, the agents with
their beacons, the agents with their commands. A round waits for every live member of its group until
a deadline `timeout` seconds after it opened; members still silent then are declared dead. Every
member says hello before the run starts (ready); a dead agent that says hello again (a restarted
process) is readmitted at the start of the next step. In realtime mode there are no rounds: a member
silent for `timeout` seconds is dead. Times are passed in (seconds on a monotonic clock).
"""

from dataclasses import dataclass
from enum import Enum


class Phase(Enum):
    STARTUP = "startup"
    TARGETS = "targets"  # targets answer with their commands
    PERCEIVE = "perceive"  # agents answer with their beacons
    DECIDE = "decide"  # agents answer with their commands
    RUNNING = "running"  # realtime: no rounds
    DONE = "done"


ROUNDS = (Phase.TARGETS, Phase.PERCEIVE, Phase.DECIDE)


class Group(Enum):
    AGENTS = "agents"
    TARGETS = "targets"


@dataclass
class Member:
    """A node the world steps with: its name, liveness, readiness, and when it was last heard."""

    name: str
    heard: float
    alive: bool = True
    ready: bool = False
    rejoining: bool = False


class Barrier:
    def __init__(self, agents: list[str], targets: list[str], timeout: float, now: float) -> None:
        self.groups = {
            Group.AGENTS: [Member(name, now) for name in agents],
            Group.TARGETS: [Member(name, now) for name in targets],
        }
        self.timeout = timeout
        self.phase = Phase.STARTUP
        self.waiting: set[int] = set()
        self.deadline = 0.0

    @property
    def agents(self) -> list[Member]:
        return self.groups[Group.AGENTS]

    @property
    def targets(self) -> list[Member]:
        return self.groups[Group.TARGETS]

    def all_ready(self) -> bool:
        return all(m.ready for members in self.groups.values() for m in members)

    def not_ready(self) -> list[str]:
        return [m.name for members in self.groups.values() for m in members if not m.ready]

    def heard(self, group: Group, index: int, now: float) -> None:
        self.groups[group][index].heard = now

    def hello(self, group: Group, index: int, now: float) -> None:
        """A member announces itself: ready; a dead agent asks to rejoin (readmitted by `readmit`)."""
        member = self.groups[group][index]
        member.heard, member.ready = now, True
        if not member.alive and group is Group.AGENTS and self.phase is not Phase.DONE:
            member.rejoining = True

    # ---- lockstep rounds ----

    def open(self, phase: Phase, now: float) -> None:
        """Start a round: wait for every live member of its group until now + timeout."""
        group = Group.TARGETS if phase is Phase.TARGETS else Group.AGENTS
        self.phase = phase
        self.waiting = {i for i, m in enumerate(self.groups[group]) if m.alive}
        self.deadline = now + self.timeout

    @property
    def complete(self) -> bool:
        """The current round has every answer it waits for."""
        return self.phase in ROUNDS and not self.waiting

    def answer(self, phase: Phase, index: int, now: float) -> bool:
        """A member answers in `phase`: True if the round was waiting for it (the answer counts)."""
        if self.phase is not phase or index not in self.waiting:
            return False
        self.waiting.discard(index)
        self.heard(Group.TARGETS if phase is Phase.TARGETS else Group.AGENTS, index, now)
        return True

    def overdue(self, now: float) -> list[tuple[Group, int]]:
        """Past the round's deadline: the members still silent, now declared dead (the round is complete)."""
        if self.phase not in ROUNDS or now <= self.deadline or not self.waiting:
            return []
        group = Group.TARGETS if self.phase is Phase.TARGETS else Group.AGENTS
        dead = [(group, i) for i in sorted(self.waiting)]
        self.waiting.clear()
        return self._kill(dead)

    # ---- realtime and readmission ----

    def silent(self, now: float) -> list[tuple[Group, int]]:
        """Realtime: the live members not heard for `timeout` seconds, now declared dead."""
        return self._kill(
            [
                (g, i)
                for g, members in self.groups.items()
                for i, m in enumerate(members)
                if m.alive and now - m.heard > self.timeout
            ]
        )

    def readmit(self, now: float) -> list[int]:
        """Bring back the dead agents that said hello again; their indices."""
        back = [i for i, m in enumerate(self.agents) if m.rejoining]
        for i in back:
            member = self.agents[i]
            member.alive, member.rejoining, member.heard = True, False, now
        return back

    def _kill(self, dead: list[tuple[Group, int]]) -> list[tuple[Group, int]]:
        for group, index in dead:
            member = self.groups[group][index]
            member.alive, member.rejoining = False, False
        return dead

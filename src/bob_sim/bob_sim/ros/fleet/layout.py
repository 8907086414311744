"""Which processes a fleet run has, in spawn order: the world, metrics, viewers, targets, agent groups, recorder.

A process's DDS participant id is its index in this order (bob_sim.ros.fleet.placement).
"""

from dataclasses import dataclass, field
from enum import Enum

from bob_interfaces.validation import ParameterError
from bob_sim.ros.fleet.dds_profile import MAX_PARTICIPANTS
from bob_sim.ros.fleet.options import FleetOptions
from bob_sim.scenario import Scenario

# Measured here (docs/fleet.md): with one process per buoy, 50 buoys took 12 s to discover each other and
# in about one run in three a pair never matched; 10 agent nodes per process discovered in about 1 s every
# time and ran 45% faster. So small fleets get a process per buoy, larger ones groups.
SOLO_UP_TO = 10
GROUP_SIZE = 10


class Kind(Enum):
    WORLD = "world"
    METRICS = "metrics"
    VIEW = "view"
    MARKERS = "markers"
    TARGET = "target"
    AGENTS = "agents"
    RECORDER = "recorder"


@dataclass(frozen=True)
class Planned:
    """One process of the run: its name, what it runs, and the buoy (or target) indices it hosts."""

    name: str
    kind: Kind
    ids: list[int] = field(default_factory=list)

    @property
    def buoys(self) -> list[int]:
        """The buoys it hosts (none but in an agent process)."""
        return self.ids if self.kind is Kind.AGENTS else []


def agent_groups(agents: int, per: int) -> list[list[int]]:
    """The buoy indices of each agent process (`per` of them each; 0: automatic)."""
    per = per or (1 if agents <= SOLO_UP_TO else GROUP_SIZE)
    return [list(range(s, min(s + per, agents))) for s in range(0, agents, per)]


def group_name(ids: list[int]) -> str:
    """The process name of an agent group: bob_<i> for one buoy, agents_<first>-<last> for several."""
    return f"bob_{ids[0]}" if len(ids) == 1 else f"agents_{ids[0]}-{ids[-1]}"


def plan(scenario: Scenario, options: FleetOptions) -> list[Planned]:
    """The run's processes in spawn order."""
    processes = [Planned("world", Kind.WORLD), Planned("metrics", Kind.METRICS)]
    processes += [Planned("view", Kind.VIEW)] * (options.view is not None)
    processes += [Planned("markers", Kind.MARKERS)] * options.wants_markers
    processes += [Planned(f"target_{m}", Kind.TARGET, [m]) for m in range(scenario.target_count)]
    groups = agent_groups(scenario.agents, options.agents_per_process)
    processes += [Planned(group_name(ids), Kind.AGENTS, ids) for ids in groups]
    return processes + [Planned("recorder", Kind.RECORDER)] * options.record


def process_names(scenario: Scenario, options: FleetOptions) -> list[str]:
    return [process.name for process in plan(scenario, options)]


def check_process_count(scenario: Scenario, options: FleetOptions) -> None:
    """ParameterError if the run would have more processes than a domain has participant ids."""
    count = len(plan(scenario, options))
    if count > MAX_PARTICIPANTS:
        raise ParameterError(
            "--agents-per-process", options.agents_per_process,
            f"a grouping that gives at most {MAX_PARTICIPANTS} processes (this run would have {count})",
        )  # fmt: skip

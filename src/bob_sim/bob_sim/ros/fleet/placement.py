"""Where each process of a fleet run runs and how it talks: its host and its DDS environment.

Each process gets a Fast DDS profile in <run>/dds/ (its participant id, shared memory only, a segment
sized from the fleet; bob_sim.ros.fleet.dds_profile). With `--hosts netns` each agent process runs on a
host of its own, a network namespace (bob_sim.ros.fleet.netns), and the world, targets and metrics on
one more; their profiles are UDP only, discovery by initial peers. With `--transport builtin-shm` every
process takes Fast DDS's built-in shared memory with probed ids.
"""

from pathlib import Path

from bob_interfaces import topics
from bob_sim.ros.fleet import netns
from bob_sim.ros.fleet.dds_profile import (
    MAX_PARTICIPANTS,
    segment_bytes,
    with_profile,
    write_profile,
    write_udp_profile,
)
from bob_sim.ros.fleet.domain import DomainLease, fleet_environment
from bob_sim.ros.fleet.layout import Kind, Planned
from bob_sim.ros.fleet.options import FleetOptions
from bob_sim.scenario import Scenario


class Placement:
    def __init__(
        self,
        scenario: Scenario,
        options: FleetOptions,
        processes: list[Planned],
        run_dir: Path,
        domain_id: int,
        participants: list[int] | None = None,
        lease: DomainLease | None = None,
    ) -> None:
        """`participants`: the DDS participant id of each process, in spawn order (default 0, 1, ...);
        `lease`: the domain's lease, which gives a process started again a fresh id (without it, its own)."""
        self.scenario, self.options, self.dds_dir, self.domain_id, self.lease = (
            scenario, options, run_dir / "dds", domain_id, lease
        )  # fmt: skip
        names = [p.name for p in processes]
        self.participant_ids = dict(zip(names, participants or range(len(names)), strict=True))
        agent_processes = [p.name for p in processes if p.kind is Kind.AGENTS]
        self.network = netns.HostNetwork(len(agent_processes)) if options.hosts == "netns" else None
        self.host_of = {name: f"buoy{k}" for k, name in enumerate(agent_processes, start=1)}

    def env_for(self, name: str, agents: int = 0) -> dict[str, str]:
        """The environment of process `name` (hosting `agents` buoys): its own DDS profile, with its participant id."""
        if self.options.transport == "builtin-shm":
            return fleet_environment(self.domain_id)
        participant = self.participant_ids[name]
        if self.network is not None:
            peers = [(self.address_of(other), i) for other, i in self.participant_ids.items() if other != name]
            profile = write_udp_profile(
                self.dds_dir, name, participant, self.domain_id, self.address_of(name), peers
            )  # fmt: skip
            return with_profile(fleet_environment(self.domain_id), profile)
        segment = segment_bytes(name, self.scenario.agents, self.scenario.target_count, agents)
        return with_profile(fleet_environment(self.domain_id), write_profile(self.dds_dir, name, participant, segment))

    def host(self, name: str) -> str:
        """The host process `name` runs on (--hosts netns)."""
        return self.host_of.get(name, netns.SHORE)

    def address_of(self, name: str) -> str:
        return self.network.hosts[self.host(name)].address

    def on_host(self, name: str, command: list[str]) -> list[str]:
        """`command` as run on process `name`'s host (inside its namespace with --hosts netns)."""
        return command if self.network is None else self.network.command_on(self.host(name), command)

    def fresh_environment(self, name: str, agents: int) -> dict[str, str] | None:
        """The environment of a process started again: its profile with a participant id no process of the
        run has had (whatever stalled it may lie in the shared-memory ports of its old id); None (its old
        environment) where ids are probed, or peers know it by its id (--hosts netns), or none is left."""
        if self.lease is None or self.options.transport == "builtin-shm" or self.network is not None:
            return None
        participant = self.lease.spare_participant_id(MAX_PARTICIPANTS)
        if participant is None:
            return None
        self.participant_ids[name] = participant
        return self.env_for(name, agents)

    def watch_command(self) -> str:
        """The command to watch the run's buoy 0 with `ros2 topic echo`: with the built-in shared memory, or,
        with --hosts netns, from the shore host with a profile of its own (the participant id after the
        fleet's, the fleet's processes as initial peers)."""
        beacon = f"{topics.buoy_namespace(0, self.options.namespace)}/{topics.BEACON}"
        if self.network is None:
            return f"ROS_DOMAIN_ID={self.domain_id} FASTDDS_BUILTIN_TRANSPORTS=SHM ros2 topic echo {beacon}"
        watcher = len(self.participant_ids)
        if watcher >= MAX_PARTICIPANTS:
            return f"(no participant id left for a watcher: the run has {watcher} processes)"
        peers = [(self.address_of(name), i) for name, i in self.participant_ids.items()]
        profile = write_udp_profile(self.dds_dir, "watch", watcher, self.domain_id, self.address_of("world"), peers)
        shore = self.network.hosts[netns.SHORE].namespace
        return (
            f"ip netns exec {shore} env ROS_DOMAIN_ID={self.domain_id} FASTRTPS_DEFAULT_PROFILES_FILE={profile} "
            f"ros2 topic echo {beacon}"
        )

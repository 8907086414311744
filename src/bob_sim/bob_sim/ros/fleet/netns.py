"""Hosts of a multi-host rehearsal (`bob-fleet --hosts netns`): Linux network namespaces joined by a bridge.

Each host is a network namespace with one interface, `eth0`, holding the host's address, and `lo`. Its
veth peer sits in the run's `radio` namespace, enslaved to the bridge `radio` there: so nothing of a
run is in the caller's namespace, two runs never share a link or an address, and deleting a run's
namespaces deletes everything it made (veths and bridge go with their namespace). Names carry the
orchestrator's pid and start time, `bobfleet-<pid>-<start>-<role>`, so a later run can tell a dead
run's leftovers (its orchestrator gone, or the pid reused by a process started later) from a live
one's, and removes them, stopping first any process still inside them (the dead run's orphans).
"""

import contextlib
import ipaddress
import os
import re
import shutil
import signal
import subprocess
from dataclasses import dataclass

from bob_interfaces.validation import ParameterError
from bob_sim.ros.fleet.shm_files import start_time

PREFIX = "bobfleet"
NAME = re.compile(rf"{PREFIX}-(\d+)-(\d+)-([a-z0-9]+)")
RADIO = "radio"  # the namespace of the bridge, and the bridge's name
SHORE = "shore"  # the host of the world, the targets and the metrics node
INTERFACE = "eth0"  # every host's link to the radio
SUBNET_BASE = "10.77.0.0"  # private; every run has its own, inside its own namespaces


class HostNetworkError(RuntimeError):
    """An `ip` command failed (its command line and message)."""


@dataclass(frozen=True)
class Host:
    role: str  # "shore" or "buoy<k>"
    namespace: str
    address: str
    peer: str  # the veth end on the bridge


def subnet_for(hosts: int) -> ipaddress.IPv4Network:
    """A private subnet with room for `hosts` addresses: a /24 up to 254 hosts, else a /16."""
    prefix = 24 if hosts <= 254 else 16
    if hosts > 2 ** (32 - prefix) - 2:
        raise ParameterError("hosts", hosts, "at most 65534 hosts")
    return ipaddress.IPv4Network(f"{SUBNET_BASE}/{prefix}")


def run_prefix(pid: int | None = None) -> str:
    """The name prefix of this process's run: `bobfleet-<pid>-<start time in clock ticks>`."""
    pid = os.getpid() if pid is None else pid
    return f"{PREFIX}-{pid}-{start_time(pid)}"


def check_available() -> None:
    """ParameterError naming --hosts if network namespaces cannot be made here (not root, no `ip`)."""
    if os.geteuid() != 0:
        raise ParameterError("--hosts", "netns", "single, unless run as root (network namespaces need root)")
    if shutil.which("ip") is None:
        raise ParameterError("--hosts", "netns", "single, unless iproute2's `ip` is installed")


def ip(*args: str) -> str:
    """Run `ip ARGS`; its stdout, or HostNetworkError with its message."""
    done = subprocess.run(["ip", *args], capture_output=True, text=True)
    if done.returncode != 0:
        raise HostNetworkError(f"ip {' '.join(args)}: {done.stderr.strip()}")
    return done.stdout


def namespaces() -> list[str]:
    """The names of the network namespaces `ip netns` knows."""
    return [line.split()[0] for line in ip("netns", "list").splitlines() if line.strip()]


class HostNetwork:
    """A run's hosts: `shore` and `buoy1`..`buoy<n>`, at .1, .2, ... of the subnet, on one bridge."""

    def __init__(self, buoy_hosts: int, prefix: str | None = None) -> None:
        self.prefix = prefix or run_prefix()
        roles = [SHORE] + [f"buoy{k}" for k in range(1, buoy_hosts + 1)]
        self.subnet = subnet_for(len(roles))
        addresses = self.subnet.hosts()
        self.hosts = {
            role: Host(role, f"{self.prefix}-{role}", str(next(addresses)), f"h{k}") for k, role in enumerate(roles)
        }
        self.radio = f"{self.prefix}-{RADIO}"
        self.created: list[str] = []

    def create(self) -> None:
        """Make the radio namespace with its bridge, then each host with its link and address (all up)."""
        self._add(self.radio)
        ip("-n", self.radio, "link", "add", RADIO, "type", "bridge")
        ip("-n", self.radio, "link", "set", RADIO, "up")
        for host in self.hosts.values():
            self._add(host.namespace)
            ip("-n", self.radio, "link", "add", host.peer, "type", "veth", "peer", "name", INTERFACE,
               "netns", host.namespace)  # fmt: skip
            ip("-n", self.radio, "link", "set", host.peer, "master", RADIO, "up")
            ip("-n", host.namespace, "addr", "add", f"{host.address}/{self.subnet.prefixlen}", "dev", INTERFACE)
            ip("-n", host.namespace, "link", "set", INTERFACE, "up")
            ip("-n", host.namespace, "link", "set", "lo", "up")

    def _add(self, namespace: str) -> None:
        self.created.append(namespace)
        ip("netns", "add", namespace)

    def command_on(self, role: str, command: list[str]) -> list[str]:
        """`command` run inside host `role`'s namespace."""
        return ["ip", "netns", "exec", self.hosts[role].namespace, *command]

    def set_link(self, role: str, up: bool) -> None:
        """Take host `role`'s link down (its radio off) or bring it back up."""
        ip("-n", self.hosts[role].namespace, "link", "set", INTERFACE, "up" if up else "down")

    def remove(self) -> list[str]:
        """Delete every namespace this run made (stopping what still runs inside); the names deleted."""
        return [name for name in reversed(self.created) if _delete(name)]

    def describe(self) -> dict[str, dict[str, str]]:
        """Each host's namespace, address and interface (for fleet.json)."""
        return {
            h.role: {"namespace": h.namespace, "address": h.address, "interface": INTERFACE}
            for h in self.hosts.values()
        }


def owner_alive(pid: int, started: int) -> bool:
    """Whether the orchestrator that named a namespace still runs (same pid, same start time)."""
    return start_time(pid) == started


def clean_stale() -> list[str]:
    """Delete the namespaces of dead bob-fleet runs (and stop their orphaned processes); the names deleted.
    Names of live runs, and names not made by bob-fleet, are left alone."""
    if os.geteuid() != 0 or shutil.which("ip") is None:
        return []
    stale = [n for n in namespaces() if (m := NAME.fullmatch(n)) and not owner_alive(int(m[1]), int(m[2]))]
    return [name for name in stale if _delete(name)]


def _delete(namespace: str) -> bool:
    """SIGKILL the processes inside `namespace`, then delete it; False if it was already gone."""
    with contextlib.suppress(HostNetworkError):
        for pid in ip("netns", "pids", namespace).split():
            with contextlib.suppress(ProcessLookupError):
                os.kill(int(pid), signal.SIGKILL)
    try:
        ip("netns", "delete", namespace)
    except HostNetworkError:
        return False
    return True

"""Run isolation: a ROS domain id leased for the run's lifetime, and the environment of its nodes.

A run has its domain to itself, unless it runs in a fleet namespace on a domain it names
(`bob-fleet --namespace NS --domain-id ID`): such runs share the domain, each with a namespace no other
run there uses and participant ids no other run there uses (leased too, so the DDS profiles'
explicit ids never collide).
"""

import fcntl
import os
import tempfile
from pathlib import Path

from bob_interfaces.validation import ParameterError

LOCK_DIR = Path(tempfile.gettempdir()) / "bob-fleet-domains"
DOMAIN_RANGE = range(1, 101)  # 0 is everybody's default; Fast DDS maps ids up to 232, 101 is safe everywhere


class DomainLease:
    """A lock on a domain id, held (by open files) until `release` or process exit: exclusive, or shared
    by runs in distinct fleet namespaces (`namespace`, with a `wanted` domain)."""

    def __init__(self, wanted: int | None = None, namespace: str = "") -> None:
        LOCK_DIR.mkdir(exist_ok=True)
        self._handles: list = []
        self._participants: set[int] = set()  # the participant ids given to the run
        self.shared = bool(namespace) and wanted is not None
        if wanted is not None:
            if wanted not in range(0, 233):
                raise ParameterError("--domain-id", wanted, "an integer in [0, 232]")
            if self.shared:
                return self._share(wanted, namespace)
            if not self._try(wanted):
                raise ParameterError(
                    "--domain-id", wanted,
                    "a domain id no other bob-fleet run is using (or shared by namespaced runs: give --namespace)",
                )  # fmt: skip
            return
        start = os.getpid() % len(DOMAIN_RANGE)
        for offset in range(len(DOMAIN_RANGE)):
            if self._try(DOMAIN_RANGE[(start + offset) % len(DOMAIN_RANGE)]):
                return
        raise ParameterError("--domain-id", None, "a free domain id, but all of 1..100 are leased")

    def _share(self, domain: int, namespace: str) -> None:
        """The domain shared with other namespaced runs, and `namespace` in it to this run alone."""
        if not self._lock(f"{domain}.lock", fcntl.LOCK_SH):
            self.release()
            raise ParameterError("--domain-id", domain, "a domain id no un-namespaced bob-fleet run is using")
        if not self._lock(f"{domain}{namespace.replace('/', '.')}.namespace.lock", fcntl.LOCK_EX):
            self.release()
            allowed = f"a namespace no other bob-fleet run uses in domain {domain}"
            raise ParameterError("--namespace", namespace, allowed)
        self.domain_id = domain

    def _try(self, domain: int) -> bool:
        if not self._lock(f"{domain}.lock", fcntl.LOCK_EX):
            return False
        self.domain_id = domain
        return True

    def _lock(self, name: str, mode: int) -> bool:
        """Take lock file `name` in `mode` (kept open for the lease); False if another run holds it."""
        handle = open(LOCK_DIR / name, "w")  # noqa: SIM115 - held open for the lease
        try:
            fcntl.flock(handle, mode | fcntl.LOCK_NB)
        except BlockingIOError:
            handle.close()
            return False
        self._handles.append(handle)
        return True

    def participant_ids(self, count: int, limit: int) -> list[int]:
        """`count` DDS participant ids below `limit` for the run's processes: 0..count-1 on a domain of
        its own; on a shared domain, the lowest ones no other run holds (leased until `release`)."""
        ids: list[int] = []
        for participant in range(limit):
            if len(ids) == count:
                break
            if self._take(participant):
                ids.append(participant)
        if len(ids) < count:
            self.release()
            raise ParameterError(
                "--domain-id", self.domain_id,
                f"a domain with {count} free participant ids for this run (the runs sharing it leave {len(ids)})",
            )  # fmt: skip
        return ids

    def spare_participant_id(self, limit: int) -> int | None:
        """One more participant id below `limit`, for a process started again: the highest one not yet
        the run's nor another run's (watchers probe for ids, and other runs lease them, from the lowest
        up); None if none is left."""
        return next((p for p in reversed(range(limit)) if self._take(p)), None)

    def _take(self, participant: int) -> bool:
        """Take `participant` for the run unless it is the run's already or (on a shared domain) leased."""
        if participant in self._participants:
            return False
        if self.shared and not self._lock(f"{self.domain_id}.participant{participant}.lock", fcntl.LOCK_EX):
            return False
        self._participants.add(participant)
        return True

    def release(self) -> None:
        for handle in self._handles:
            handle.close()
        self._handles, self._participants = [], set()


def fleet_environment(domain_id: int) -> dict[str, str]:
    """The environment of a fleet's nodes: its own domain, discovery and data on this host only.

    Shared-memory-only transport: nothing leaves the host, and (measured here) all of 50+ processes
    are discovered at once, where ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST found only 32 of 50. bob-fleet
    replaces FASTDDS_BUILTIN_TRANSPORTS by a profile per process (bob_sim.ros.fleet.dds_profile.with_profile).
    """
    env = dict(os.environ)
    env.update(
        {
            "ROS_DOMAIN_ID": str(domain_id),
            "FASTDDS_BUILTIN_TRANSPORTS": "SHM",
            "RMW_IMPLEMENTATION": "rmw_fastrtps_cpp",
            "PYTHONUNBUFFERED": "1",
        }
    )
    env.pop("ROS_AUTOMATIC_DISCOVERY_RANGE", None)
    env.pop("ROS_STATIC_PEERS", None)
    return env

"""Run isolation: a ROS domain id leased for the run's lifetime, and the environment of its nodes."""

import fcntl
import os
import tempfile
from pathlib import Path

from bob_interfaces.validation import ParameterError

LOCK_DIR = Path(tempfile.gettempdir()) / "bob-fleet-domains"
DOMAIN_RANGE = range(1, 101)  # 0 is everybody's default; Fast DDS maps ids up to 232, 101 is safe everywhere


class DomainLease:
    """An exclusive lock on a domain id, held (by an open file) until `release` or process exit."""

    def __init__(self, wanted: int | None = None) -> None:
        LOCK_DIR.mkdir(exist_ok=True)
        if wanted is not None:
            if wanted not in range(0, 233):
                raise ParameterError("--domain-id", wanted, "an integer in [0, 232]")
            if not self._try(wanted):
                raise ParameterError("--domain-id", wanted, "a domain id no other bob-fleet run is using")
            return
        start = os.getpid() % len(DOMAIN_RANGE)
        for offset in range(len(DOMAIN_RANGE)):
            if self._try(DOMAIN_RANGE[(start + offset) % len(DOMAIN_RANGE)]):
                return
        raise ParameterError("--domain-id", None, "a free domain id, but all of 1..100 are leased")

    def _try(self, domain: int) -> bool:
        handle = open(LOCK_DIR / f"{domain}.lock", "w")  # noqa: SIM115 - held open for the lease
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            handle.close()
            return False
        self.domain_id, self._handle = domain, handle
        return True

    def release(self) -> None:
        self._handle.close()


def fleet_environment(domain_id: int) -> dict[str, str]:
    """The environment of a fleet's nodes: its own domain, discovery and data on this host only.

    Shared-memory-only transport: nothing leaves the host, and (measured here) all of 50+ processes
    are discovered at once, where ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST found only 32 of 50.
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

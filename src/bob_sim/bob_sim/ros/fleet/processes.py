"""Child processes of a fleet run: each in its own process group, stopped by group, never by name."""

import contextlib
import os
import queue
import signal
import subprocess
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path

# Seconds between two spawns where participant ids are probed (--transport builtin-shm). Fast DDS gives a
# participant without an explicit id the first free one by probing; processes starting at the same
# instant raced for one, and about one fleet in five here had a node whose endpoints matched but which
# received nothing. 0.25 s apart: none in 25 runs. With the per-process profiles every process has its
# participant id (bob_sim.ros.fleet.dds_profile), and 100 start-ups with no gap had no deaf node.
SPAWN_GAP_S = 0.25


def default_spawn_gap(explicit_ids: bool) -> float:
    """Seconds between two spawns unless asked: none where every process has its participant id."""
    return 0.0 if explicit_ids else SPAWN_GAP_S


@dataclass
class Child:
    """A spawned node process; its stdout JSON lines (if piped) go to the shared queue."""

    name: str
    process: subprocess.Popen
    log: Path
    command: list[str]
    env: dict[str, str]
    ids: list[int] = field(default_factory=list)

    @property
    def pid(self) -> int:
        return self.process.pid

    def alive(self) -> bool:
        return self.process.poll() is None

    def cpu_seconds(self) -> float | None:
        """User + system CPU time so far, from /proc (None once the process is gone)."""
        try:
            fields = Path(f"/proc/{self.pid}/stat").read_text().rsplit(")", 1)[1].split()
        except OSError:
            return None
        return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def spawn(
    name: str,
    command: list[str],
    env: dict[str, str],
    log_dir: Path,
    events: queue.Queue | None,
    gap: float = SPAWN_GAP_S,
) -> Child:
    """Start `command` in a new session (its own process group); stderr (and stdout unless piped) to a
    log; then wait `gap` seconds."""
    log_dir.mkdir(parents=True, exist_ok=True)
    log = log_dir / f"{name}.log"
    log_file = open(log, "w")  # noqa: SIM115 - the child writes to it for its lifetime
    process = subprocess.Popen(
        command,
        env=env,
        stdin=subprocess.DEVNULL,
        stdout=subprocess.PIPE if events is not None else log_file,
        stderr=log_file,
        start_new_session=True,
        text=True,
    )
    log_file.close()
    time.sleep(gap)
    child = Child(name, process, log, command, env)
    if events is not None:
        threading.Thread(target=_forward, args=(child, events), daemon=True).start()
    return child


def respawn(child: Child, label: str, events: queue.Queue | None = None, env: dict[str, str] | None = None) -> Child:
    """Start a dead child's command again (same ids, same environment unless `env`; its stdout to
    `events` if it was piped before); its log is `<name>.<label>.log`."""
    piped = events if child.process.stdout is not None else None
    again = spawn(f"{child.name}.{label}", child.command, env or child.env, child.log.parent, piped)
    again.name, again.ids = child.name, child.ids
    return again


def _forward(child: Child, events: queue.Queue) -> None:
    for line in child.process.stdout:
        events.put((child.name, line.rstrip("\n")))
    events.put((child.name, None))


def stop_all(children: list[Child], grace: float = 8.0) -> list[str]:
    """SIGTERM every child's process group, SIGKILL what is left after `grace` s; the names killed."""
    for child in children:
        if child.process.poll() is None:
            _signal_group(child, signal.SIGTERM)
    deadline = time.monotonic() + grace
    for child in children:
        with contextlib.suppress(subprocess.TimeoutExpired):
            child.process.wait(timeout=max(0.0, deadline - time.monotonic()))
    killed = []
    for child in children:
        if child.process.poll() is None:  # not reaped, so its pid (= group id) cannot have been reused
            killed.append(child.name)
            _signal_group(child, signal.SIGKILL)
            child.process.wait()
    return killed


def kill(child: Child) -> None:
    """SIGKILL the child's process group and reap the child."""
    _signal_group(child, signal.SIGKILL)
    child.process.wait()


def _signal_group(child: Child, sig: int) -> None:
    with contextlib.suppress(ProcessLookupError, PermissionError):
        os.killpg(child.pid, sig)

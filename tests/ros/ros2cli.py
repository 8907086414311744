"""The real ROS 2 Jazzy command line (.ros2cli, installed by scripts/setup.sh from ../shared/tools/ros2cli),
run as a user runs it: in its own environment, through the daemon, on the fleet's domain."""

import contextlib
import os
import signal
import subprocess
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
CLI_BIN = ROOT / ".ros2cli" / "bin"
START_ATTEMPTS = 3
DAEMON_BASE_PORT = 11511  # ros2cli.daemon.get_port: 11511 + ROS_DOMAIN_ID, on 127.0.0.1


def cli_env(domain_id: int, home: Path) -> dict[str, str]:
    """A user's shell for the fleet: the CLI first on PATH, the fleet's domain and its SHM transport."""
    return {
        "PATH": f"{CLI_BIN}:/usr/bin:/bin", "HOME": str(home), "ROS_DOMAIN_ID": str(domain_id),
        "FASTDDS_BUILTIN_TRANSPORTS": "SHM", "RMW_IMPLEMENTATION": "rmw_fastrtps_cpp", "PYTHONUNBUFFERED": "1",
    }  # fmt: skip


def command(args: list[str], workspace: Path | None = None) -> list[str]:
    """`ros2 ARGS`, with a colcon workspace's install/setup.bash sourced first when given."""
    line = " ".join(["exec", "ros2", *(f"'{a}'" for a in args)])
    if workspace is not None:
        line = f"source '{workspace}/install/setup.bash' && {line}"
    return ["bash", "-c", line]


def ros2(args: list[str], env: dict[str, str], timeout: float = 60, workspace: Path | None = None) -> str:
    """Run `ros2 ARGS` to completion; its stdout (a non-zero exit fails, with the output)."""
    done = subprocess.run(command(args, workspace), env=env, capture_output=True, text=True, timeout=timeout)
    assert done.returncode == 0, f"ros2 {' '.join(args)}: {done.returncode}\n{done.stdout[-2000:]}{done.stderr[-2000:]}"
    return done.stdout


def poll(args: list[str], env: dict[str, str], ok, timeout: float = 30.0) -> str:
    """Run `ros2 ARGS` until it succeeds with `ok(stdout)` (a node is still starting, discovery takes a
    moment); the last stdout and stderr."""
    deadline = time.monotonic() + timeout
    while True:
        done = subprocess.run(command(args), env=env, capture_output=True, text=True, timeout=60)
        if (done.returncode == 0 and ok(done.stdout)) or time.monotonic() > deadline:
            return done.stdout + done.stderr
        time.sleep(0.5)


def _listener_pid(port: int) -> int | None:
    """The process listening on 127.0.0.1:`port` (from /proc/net/tcp and the processes' socket fds)."""
    inodes = set()
    for line in Path("/proc/net/tcp").read_text().splitlines()[1:]:
        fields = line.split()
        if int(fields[1].rsplit(":", 1)[1], 16) == port and fields[3] == "0A":  # LISTEN
            inodes.add(f"socket:[{fields[9]}]")
    for proc in Path("/proc").iterdir():
        if not proc.name.isdigit():
            continue
        with contextlib.suppress(OSError):
            for fd in (proc / "fd").iterdir():
                with contextlib.suppress(OSError):
                    if os.readlink(fd) in inodes:
                        return int(proc.name)
    return None


def _daemons_of(owner: str) -> set[int]:
    """The live ros2 daemons whose environment carries BOB_DAEMON_OWNER=`owner`."""
    mark, found = f"BOB_DAEMON_OWNER={owner}".encode(), set()
    for proc in Path("/proc").iterdir():
        with contextlib.suppress(OSError, ValueError):
            environment, command_line = (proc / "environ").read_bytes(), (proc / "cmdline").read_bytes()
            if mark in environment.split(b"\0") and b"ros2-daemon" in command_line:
                found.add(int(proc.name))
    return found


class Daemon:
    """`ros2 daemon start` in the CLI's environment; at exit every daemon it started is stopped by PID,
    also one from an attempt that came up too late (found by a mark in its environment)."""

    def __init__(self, env: dict[str, str]) -> None:
        self.owner = f"{os.getpid()}-{time.monotonic_ns()}"
        self.env = {**env, "BOB_DAEMON_OWNER": self.owner}
        self.port = DAEMON_BASE_PORT + int(env["ROS_DOMAIN_ID"])

    def __enter__(self) -> "Daemon":
        assert _listener_pid(self.port) is None, f"a daemon already serves domain {self.env['ROS_DOMAIN_ID']}"
        self.pid, outputs = None, []
        for _ in range(START_ATTEMPTS):  # `daemon start` gives up after 10 s, which a loaded machine can take
            start = command(["daemon", "start"])
            done = subprocess.run(start, env=self.env, capture_output=True, text=True, timeout=60)
            outputs.append(f"{done.returncode}: {done.stdout[-500:]}{done.stderr[-500:]}")
            deadline = time.monotonic() + 10
            while (pid := _listener_pid(self.port)) is None and time.monotonic() < deadline:
                time.sleep(0.2)
            if pid is not None:
                self.pid = pid
                break
        assert self.pid is not None, "ros2 daemon start left no daemon listening:\n" + "\n".join(outputs)
        cmdline = Path(f"/proc/{self.pid}/cmdline").read_bytes().split(b"\0")
        assert b"ros2-daemon" in cmdline and self.env["ROS_DOMAIN_ID"].encode() in cmdline, cmdline
        return self

    def __exit__(self, *_: object) -> None:
        deadline, sent = time.monotonic() + 10, signal.SIGTERM
        while daemons := _daemons_of(self.owner):
            for pid in daemons:
                with contextlib.suppress(ProcessLookupError):
                    os.kill(pid, sent)
            if time.monotonic() > deadline:
                sent = signal.SIGKILL
            time.sleep(0.1)


def _group_members(group: int) -> set[int]:
    """The live processes of process group `group` (from /proc)."""
    members = set()
    for stat in Path("/proc").glob("[0-9]*/stat"):
        with contextlib.suppress(OSError, IndexError, ValueError):
            fields = stat.read_text().rsplit(")", 1)[1].split()
            if int(fields[2]) == group and fields[0] != "Z":
                members.add(int(stat.parent.name))
    return members


def stop_launch(launch: subprocess.Popen, timeout: float = 60.0) -> bool:
    """Stop a `ros2 launch` started in a session of its own as a terminal's Ctrl-C does (SIGINT to its
    process group: the launch and its nodes), then SIGKILL whatever is left of the group, so no node of it
    outlives the test into the next one on the domain. Whether its nodes (every member but the launch
    itself, which can hang in shutdown: launch_ros#199) had exited by themselves within `timeout` s."""
    nodes_gone = True
    if launch.poll() is None:
        os.killpg(launch.pid, signal.SIGINT)
        deadline = time.monotonic() + timeout
        while _group_members(launch.pid) - {launch.pid} and time.monotonic() < deadline:
            time.sleep(0.2)
        nodes_gone = not _group_members(launch.pid) - {launch.pid}
        with contextlib.suppress(subprocess.TimeoutExpired):
            launch.wait(timeout=max(1.0, deadline - time.monotonic()))
    with contextlib.suppress(ProcessLookupError):
        os.killpg(launch.pid, signal.SIGKILL)
    launch.wait(timeout=30)
    return nodes_gone

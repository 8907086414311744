"""Fast DDS's shared-memory files of a fleet run, and their removal once the run is dead.

A Fast DDS participant creates, in /dev/shm, its segment `fastrtps_<id>` and ports `fastrtps_port<N>`
(each with a lock file `..._el` or `..._sl` it keeps open, and a `sem.fastrtps_port<N>_mutex`); a process
that is SIGKILLed leaves them behind. Once the fleet is up, bob-fleet registers the files its processes
hold open (their own, never those they only read) in REGISTRY_DIR/<pid>.json, with each file's inode and
the processes' pids and start times. A later run removes a registry's files only when every process
it names is dead, and each file only if it is still the same file (same inode) and no live process has
it open or mapped: so only this project's dead runs' files go, never another program's.

One kind of file goes whoever left it: an unborn port, a `fastrtps_port<N>` of size 0 that nobody has open
or mapped. Its creator died between creating the file and sizing it (seen here after fleets torn down
during start-up), and every participant that later opens port N waits for it forever inside Fast DDS
(boost's open-or-create spins while the file is empty). It can hold nothing, so no program loses by it.
Ports 7000 and up are not a domain's: every run's participants share them, so an unborn one left by one
run's teardown (a process SIGKILLed while it wrote to a peer that had gone) stalls the next run at once.
bob-fleet removes unborn ports when it starts and again once its own processes are gone.
"""

import contextlib
import json
import os
import re
import tempfile
import time
from collections.abc import Iterable
from pathlib import Path

SHM = Path("/dev/shm")
REGISTRY_DIR = Path(tempfile.gettempdir()) / "bob-fleet-shm"
LOCK = re.compile(r"fastrtps_(\w+?)_(el|sl)")
PORT = re.compile(r"fastrtps_port\d+")
UNBORN_AGE_S = 1.0  # an empty port this young may be in creation (its creator holds it open, but be safe)
BLOCKED_AFTER_S = 3.0  # a process holding an empty port this old open is not creating it: it waits for it


def start_time(pid: int) -> int | None:
    """The start time of process `pid` (clock ticks since boot), None if there is no such process or it
    is a zombie (dead, not yet reaped)."""
    try:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    except OSError:
        return None
    return None if fields[0] in ("Z", "X") else int(fields[19])


def alive(pid: int, started: int) -> bool:
    """Whether the process `pid` that started at `started` still runs (not a reuse of its pid)."""
    return start_time(pid) == started


def open_files(pid: int) -> list[Path]:
    """The /dev/shm files process `pid` has open (none if there is no such process)."""
    found: list[Path] = []
    with contextlib.suppress(OSError):
        for fd in os.scandir(f"/proc/{pid}/fd"):
            with contextlib.suppress(OSError):
                target = Path(os.readlink(fd.path))
                if target.parent == SHM:
                    found.append(target)
    return found


def owned(pid: int) -> set[str]:
    """The Fast DDS files in /dev/shm process `pid` owns: those whose lock file it holds open."""
    names: set[str] = set()
    for target in open_files(pid):
        match = LOCK.fullmatch(target.name)
        if match:
            base = f"fastrtps_{match.group(1)}"
            names |= {base, match.group(0)}
            if base.startswith("fastrtps_port"):
                names.add(f"sem.{base}_mutex")
    return names


def in_use() -> set[str]:
    """The /dev/shm files some live process has open or mapped (every process this user may inspect)."""
    used: set[str] = set()
    prefix = f"{SHM}/"
    for proc in Path("/proc").iterdir():
        if not proc.name.isdigit():
            continue
        with contextlib.suppress(OSError):
            for line in (proc / "maps").read_text().splitlines():
                parts = line.split(maxsplit=5)
                path = parts[5] if len(parts) == 6 else ""
                if path.startswith(prefix):
                    used.add(path.removeprefix(prefix).removesuffix(" (deleted)"))
        used |= {target.name for target in open_files(int(proc.name))}
    return used


def blocked_port(pid: int, min_age_s: float = BLOCKED_AFTER_S) -> str | None:
    """The unborn port process `pid` holds open (a port of size 0 older than `min_age_s`): a participant
    waiting inside Fast DDS for a file whose creator died, for ever; None if it holds none."""
    now = time.time()
    for target in open_files(pid):
        with contextlib.suppress(OSError):
            if PORT.fullmatch(target.name):
                info = target.stat()
                if info.st_size == 0 and now - info.st_mtime > min_age_s:
                    return target.name
    return None


def snapshot(pids: dict[str, int]) -> dict:
    """Fast DDS's files in /dev/shm (size, seconds since modified) and those each named process holds
    open: the evidence of a start-up that failed."""
    now, files = time.time(), {}
    for entry in os.scandir(SHM):
        with contextlib.suppress(OSError):
            if "fastrtps" in entry.name:
                info = entry.stat()
                files[entry.name] = {"bytes": info.st_size, "age_s": round(now - info.st_mtime, 1)}
    held = {name: sorted(target.name for target in open_files(pid)) for name, pid in pids.items()}
    return {"files": files, "held_open": held}


def register(pids: Iterable[int], registry_dir: Path = REGISTRY_DIR) -> Path:
    """Write (or rewrite) this run's registry: the files its processes `pids` own, with their inodes."""
    registry_dir.mkdir(exist_ok=True)
    processes = {pid: start_time(pid) for pid in [os.getpid(), *pids]}
    path = registry_dir / f"{os.getpid()}.json"
    previous = _read(path).get("files", {}) if path.exists() else {}
    files = dict(previous)
    for pid in processes:
        for name in owned(pid):
            with contextlib.suppress(OSError):
                files[name] = (SHM / name).stat().st_ino
    record = {"processes": {str(p): t for p, t in processes.items() if t is not None}, "files": files}
    path.write_text(json.dumps(record, indent=1))
    return path


def clean_stale(registry_dir: Path = REGISTRY_DIR, own: bool = False) -> list[str]:
    """Remove the files of dead runs' registries (with `own`, also this run's, its processes now gone);
    the names removed."""
    removed: list[str] = []
    if not registry_dir.is_dir():
        return removed
    used: set[str] | None = None
    for path in sorted(registry_dir.glob("*.json")):
        record = _read(path)
        processes = record.get("processes", {})
        mine = path.stem == str(os.getpid())
        if mine and not own:
            continue
        if any(
            alive(int(pid), started) for pid, started in processes.items() if not (mine and int(pid) == os.getpid())
        ):
            continue
        used = in_use() if used is None else used
        for name, inode in record.get("files", {}).items():
            file = SHM / name
            with contextlib.suppress(OSError):
                if "/" not in name and name not in used and file.stat().st_ino == inode:
                    file.unlink()
                    removed.append(name)
        path.unlink(missing_ok=True)
    return removed


def _read(path: Path) -> dict:
    try:
        record = json.loads(path.read_text())
    except (OSError, json.JSONDecodeError):
        return {}
    return record if isinstance(record, dict) else {}


def clean_unborn_ports(min_age_s: float = UNBORN_AGE_S) -> list[str]:
    """Remove every unborn port (size 0, older than `min_age_s`, open or mapped by no one) and its
    unused creation mutex; the names removed."""
    now, unborn, removed = time.time(), [], []
    for entry in os.scandir(SHM):
        with contextlib.suppress(OSError):
            info = entry.stat()
            if PORT.fullmatch(entry.name) and info.st_size == 0 and now - info.st_mtime > min_age_s:
                unborn.append(entry.name)
    used = in_use() if unborn else set()  # the scan of every process only when there is something to remove
    for port in unborn:
        with contextlib.suppress(OSError):
            if (SHM / port).stat().st_size:  # sized since the scan: born after all
                continue
        for name in (port, f"sem.{port}_mutex"):
            with contextlib.suppress(OSError):
                if name not in used and (SHM / name).exists():
                    (SHM / name).unlink()
                    removed.append(name)
    return removed

"""Unborn Fast DDS ports (created, never sized) are removed at a fleet's start; nothing else is."""

import os
import time

from bob_sim.ros.fleet import shm_files


def test_only_old_empty_ports_that_no_one_holds_are_removed_with_their_mutex() -> None:
    base = 60000 + os.getpid() % 5000
    names = {kind: f"fastrtps_port{base + k}" for k, kind in enumerate(("unborn", "young", "sized", "held"))}
    paths = {kind: shm_files.SHM / name for kind, name in names.items()}
    mutex = shm_files.SHM / f"sem.{names['unborn']}_mutex"
    old = time.time() - 3600
    held = None
    try:
        for kind, path in paths.items():
            path.write_bytes(b"x" * 64 if kind == "sized" else b"")
            if kind != "young":
                os.utime(path, (old, old))
        mutex.write_bytes(b"\0" * 32)
        held = open(paths["held"], "rb")  # noqa: SIM115 - held open across the clean-up
        removed = shm_files.clean_unborn_ports()
        assert {names["unborn"], mutex.name} <= set(removed)
        assert not paths["unborn"].exists() and not mutex.exists()
        assert all(paths[kind].exists() for kind in ("young", "sized", "held"))
        assert not set(removed) & {names[kind] for kind in ("young", "sized", "held")}
    finally:
        if held:
            held.close()
        for path in [*paths.values(), mutex]:
            path.unlink(missing_ok=True)


def test_a_process_holding_an_old_empty_port_is_blocked_on_it_and_not_on_a_young_or_sized_one() -> None:
    base = 65000 + os.getpid() % 500
    paths = [shm_files.SHM / f"fastrtps_port{base + k}" for k in range(3)]
    old = time.time() - 3600
    try:
        for path, content in zip(paths, (b"", b"", b"x" * 64), strict=True):
            path.write_bytes(content)
        os.utime(paths[0], (old, old))
        os.utime(paths[2], (old, old))
        for path, expected in zip(paths, (paths[0].name, None, None), strict=True):
            with open(path, "rb"):
                assert shm_files.blocked_port(os.getpid()) == expected
        assert shm_files.blocked_port(os.getpid()) is None  # holding nothing
    finally:
        for path in paths:
            path.unlink(missing_ok=True)

"""Unborn Fast DDS ports (created, never sized) are removed at a fleet's start; nothing else is."""

import os
import time

from bob_sim.ros import shm_files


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

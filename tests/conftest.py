"""Fixtures shared by the whole suite: the colcon workspace built once, and a real Dask cluster of
separate processes on loopback (the sweep and reproduction tests)."""

import os
import signal
import socket
import subprocess
import sys
from pathlib import Path

import pytest
from workspace import build_workspace

BIN = Path(sys.executable).parent


@pytest.fixture(scope="session")
def built_workspace(tmp_path_factory) -> Path:
    """ros2_ws/src built with `colcon build` into a temporary workspace, once per test session."""
    return build_workspace(tmp_path_factory.mktemp("ws"))


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture
def dask_cluster():
    port = free_port()
    address = f"tcp://127.0.0.1:{port}"
    common = {"stdout": subprocess.DEVNULL, "stderr": subprocess.DEVNULL, "start_new_session": True}
    scheduler = subprocess.Popen(
        [
            str(BIN / "dask"),
            "scheduler",
            "--host",
            "127.0.0.1",
            "--port",
            str(port),
            "--dashboard-address",
            "127.0.0.1:0",
        ],
        **common,
    )
    workers = [
        subprocess.Popen(
            [str(BIN / "dask"), "worker", address, "--nthreads", "1", "--no-dashboard", "--host", "127.0.0.1"], **common
        )
        for _ in range(2)
    ]
    from dask.distributed import Client

    with Client(address, timeout=60) as client:
        client.wait_for_workers(2, timeout=60)
    yield address
    for process in [*workers, scheduler]:
        os.killpg(process.pid, signal.SIGTERM)
    for process in [*workers, scheduler]:
        process.wait(timeout=30)

"""A colcon-built copy of the workspace (ros2_ws/src), and the bare environment tests run it in."""

import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ["bob_interfaces", "bob_agent", "bob_target", "bob_metrics", "bob_sim", "bob_buoy", "bob_bringup"]
VENV_BIN = Path(sys.executable).parent


def workspace_env(workspace: Path) -> dict[str, str]:
    """A bare environment (the venv's tools first, nothing of this session's ROS settings)."""
    return {"PATH": f"{VENV_BIN}:/usr/bin:/bin", "HOME": str(workspace)}


def build_workspace(workspace: Path) -> Path:
    """Copy every package into `workspace`/src and `colcon build` it."""
    ignore = shutil.ignore_patterns("__pycache__", "*.egg-info", "build", "install", "log")
    for name in PACKAGES:
        shutil.copytree(ROOT / "ros2_ws" / "src" / name, workspace / "src" / name, symlinks=False, ignore=ignore)
    done = subprocess.run(
        [str(VENV_BIN / "colcon"), "build", "--event-handlers", "console_direct-"],
        cwd=workspace, env=workspace_env(workspace), capture_output=True, text=True, timeout=600,
    )  # fmt: skip
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
    assert f"Summary: {len(PACKAGES)} packages finished" in done.stdout
    return workspace

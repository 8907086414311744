"""Every package is a real ament_python ROS 2 package that colcon builds and installs."""

import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ["bob_interfaces", "bob_agent", "bob_target", "bob_metrics", "bob_sim"]
VENV_BIN = Path(sys.executable).parent


@pytest.mark.parametrize("name", PACKAGES)
def test_package_manifest_is_format_3_ament_python(name: str) -> None:
    folder = ROOT / "ros2_ws" / "src" / name
    manifest = ET.parse(folder / "package.xml").getroot()
    assert manifest.get("format") == "3"
    assert manifest.findtext("name") == name
    assert manifest.find("export/build_type").text == "ament_python"
    assert (folder / "resource" / name).is_file()
    assert (folder / "setup.py").is_file() and (folder / name / "__init__.py").is_file()


@pytest.fixture(scope="module")
def built_workspace(tmp_path_factory) -> Path:
    workspace = tmp_path_factory.mktemp("ws")
    ignore = shutil.ignore_patterns("__pycache__", "*.egg-info", "build", "install", "log")
    for name in PACKAGES:
        shutil.copytree(ROOT / "ros2_ws" / "src" / name, workspace / "src" / name, symlinks=False, ignore=ignore)
    env = {"PATH": f"{VENV_BIN}:/usr/bin:/bin", "HOME": str(workspace)}
    done = subprocess.run(
        [str(VENV_BIN / "colcon"), "build", "--event-handlers", "console_direct-"],
        cwd=workspace, env=env, capture_output=True, text=True, timeout=600,
    )  # fmt: skip
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
    assert f"Summary: {len(PACKAGES)} packages finished" in done.stdout
    return workspace


@pytest.mark.slow
def test_colcon_builds_and_installs_every_package(built_workspace: Path) -> None:
    install = built_workspace / "install"
    for name in PACKAGES:
        assert (install / name / "share" / name / "package.xml").is_file()
        assert (install / name / "share" / "ament_index" / "resource_index" / "packages" / name).is_file()
    assert (install / "bob_sim" / "share" / "bob_sim" / "config" / "evasive.yaml").is_file()


@pytest.mark.slow
def test_installed_entry_point_runs_from_the_install_space(built_workspace: Path) -> None:
    script = (
        "source install/setup.bash && "
        "python -c 'import bob_sim, bob_sim.scenario.loading as s; print(bob_sim.__file__); print(s.config_dirs()[0])'"
        " && "
        "install/bob_sim/lib/bob_sim/bob-sim run --agents 5 --k 2 --steps 50 --json"
    )
    env = {"PATH": f"{VENV_BIN}:/usr/bin:/bin", "HOME": str(built_workspace)}
    done = subprocess.run(
        ["bash", "-c", script], cwd=built_workspace, env=env, capture_output=True, text=True, timeout=300
    )
    assert done.returncode == 0, done.stderr[-3000:]
    module, config_dir, record = done.stdout.strip().splitlines()[:3]
    assert module.startswith(str(built_workspace / "install"))
    assert config_dir == str(built_workspace / "install" / "bob_sim" / "share" / "bob_sim" / "config")
    assert '"steps": 50' in record


@pytest.mark.slow
@pytest.mark.parametrize(
    ("package", "command", "args", "status", "expect"),
    [
        ("bob_sim", "bob-fleet", ["--help"], 0, "--agents-per-process"),
        ("bob_sim", "bob-world", ["--ros-args", "-p", "mode:=bogus"], 2, "mode"),
        ("bob_agent", "bob-agent", ["--ros-args", "-r", "__ns:=/bob_0", "-p", "k:=0"], 2, "k"),
        ("bob_target", "bob-target", ["--ros-args", "-p", "policy:=hide"], 2, "policy"),
        ("bob_metrics", "bob-metrics", ["--ros-args", "-p", "targets:=0"], 2, "targets"),
    ],
)
def test_installed_node_entry_points_start(built_workspace: Path, package, command, args, status, expect) -> None:
    script = f"source install/setup.bash && install/{package}/lib/{package}/{command} {' '.join(args)}"
    env = {"PATH": f"{VENV_BIN}:/usr/bin:/bin", "HOME": str(built_workspace)}
    done = subprocess.run(
        ["bash", "-c", script], cwd=built_workspace, env=env, capture_output=True, text=True, timeout=120
    )
    assert done.returncode == status, done.stderr[-2000:]
    assert expect in done.stdout + done.stderr


def test_bob_sim_console_command_is_installed_in_the_venv() -> None:
    done = subprocess.run([str(VENV_BIN / "bob-sim"), "run", "--help"], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0 and "--scenario" in done.stdout and "--replicas" in done.stdout

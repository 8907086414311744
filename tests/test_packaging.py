"""Every package is a real ament_python ROS 2 package that colcon builds, installs and tests."""

import ast
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
from workspace import PACKAGES, ROOT, VENV_BIN, workspace_env


@pytest.mark.parametrize("name", PACKAGES)
def test_package_manifest_is_format_3_ament_python(name: str) -> None:
    folder = ROOT / "ros2_ws" / "src" / name
    manifest = ET.parse(folder / "package.xml").getroot()
    assert manifest.get("format") == "3"
    assert manifest.findtext("name") == name
    assert manifest.find("export/build_type").text == "ament_python"
    assert (folder / "resource" / name).is_file()
    assert (folder / "setup.py").is_file() and (folder / name / "__init__.py").is_file()


@pytest.mark.slow
def test_colcon_builds_and_installs_every_package(built_workspace: Path) -> None:
    install = built_workspace / "install"
    for name in PACKAGES:
        assert (install / name / "share" / name / "package.xml").is_file()
        assert (install / name / "share" / "ament_index" / "resource_index" / "packages" / name).is_file()
    assert (install / "bob_sim" / "share" / "bob_sim" / "config" / "evasive.yaml").is_file()
    share = install / "bob_bringup" / "share" / "bob_bringup"
    assert {p.name for p in (share / "launch").glob("*.py")} == {"fleet.launch.py", "buoy.launch.py"}
    assert (share / "rviz" / "fleet.rviz").is_file()
    static = next((install / "bob_sim" / "lib").glob("python3*/site-packages/bob_sim/viewing/static"))
    assert {p.name for p in static.iterdir() if p.is_file()} == {"index.html", "view.js", "view.css"}


@pytest.mark.slow
def test_installed_entry_point_runs_from_the_install_space(built_workspace: Path) -> None:
    script = (
        "source install/setup.bash && "
        "python -c 'import bob_sim, bob_sim.scenario.loading as s; print(bob_sim.__file__); print(s.config_dirs()[0])'"
        " && "
        "install/bob_sim/lib/bob_sim/bob-sim run --agents 5 --k 2 --steps 50 --json"
    )
    env = workspace_env(built_workspace)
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
    env = workspace_env(built_workspace)
    done = subprocess.run(
        ["bash", "-c", script], cwd=built_workspace, env=env, capture_output=True, text=True, timeout=120
    )
    assert done.returncode == status, done.stderr[-2000:]
    assert expect in done.stdout + done.stderr


def test_bob_sim_console_command_is_installed_in_the_venv() -> None:
    done = subprocess.run([str(VENV_BIN / "bob-sim"), "run", "--help"], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0 and "--scenario" in done.stdout and "--replicas" in done.stdout


# The rosdep key of each third-party import (ROS packages are their own key).
ROSDEP_KEYS = {
    "numpy": "python3-numpy", "yaml": "python3-yaml", "numba": "python3-numba", "matplotlib": "python3-matplotlib",
    "dask": "python3-dask", "tqdm": "python3-tqdm", "rosbags": "python3-rosbags-pip",
    "pymap3d": "python3-pymap3d",
}  # fmt: skip
SOURCES = {"bob_bringup": "launch"}  # where a package's code is, if not in its Python package


def imported_modules(folder: Path) -> set[str]:
    """Top-level names of every non-standard-library module imported by the .py files under `folder`."""
    names = set()
    for path in folder.rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Import):
                names |= {alias.name.split(".")[0] for alias in node.names}
            elif isinstance(node, ast.ImportFrom) and node.level == 0:
                names.add(node.module.split(".")[0])
    return {name for name in names if name not in sys.stdlib_module_names}


@pytest.mark.parametrize("name", PACKAGES)
def test_package_manifest_declares_every_import(name: str) -> None:
    folder = ROOT / "ros2_ws" / "src" / name
    manifest = ET.parse(folder / "package.xml").getroot()
    declared = {e.text for tag in ("depend", "exec_depend") for e in manifest.findall(tag)}
    needed = {ROSDEP_KEYS.get(m, m) for m in imported_modules(folder / SOURCES.get(name, name))} - {name}
    assert needed <= declared, f"{name}/package.xml lacks {sorted(needed - declared)}"
    assert manifest.find("maintainer").get("email") and manifest.findtext("maintainer").strip()


@pytest.mark.slow
def test_colcon_test_runs_every_package_test_folder(built_workspace: Path) -> None:
    env = workspace_env(built_workspace)
    done = subprocess.run([str(VENV_BIN / "colcon"), "test"], cwd=built_workspace, env=env, capture_output=True,
                          text=True, timeout=600)  # fmt: skip
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
    for name in PACKAGES:
        results = ET.parse(built_workspace / "build" / name / "pytest.xml").getroot()
        suite = results if results.tag == "testsuite" else results.find("testsuite")
        tests, failed = int(suite.get("tests")), int(suite.get("failures")) + int(suite.get("errors"))
        assert tests >= 1 and failed == 0 and int(suite.get("skipped")) == 0, (name, tests, failed)

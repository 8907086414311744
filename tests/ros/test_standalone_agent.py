"""The agent installs and runs alone: a fresh virtual environment with only the pinned ROS wheels it
needs, bob_interfaces and bob_agent (not editable, no bob_sim), whose console script then steps against
a scripted buoy exactly as the pure handling says it should."""

import subprocess
import sys
from pathlib import Path

import pytest
from agent_driver import AGENT_PARAMS, check_event_run, drive, leased_domain, ros_args, start

ROOT = Path(__file__).resolve().parents[2]
# The ROS wheels the agent imports (rclpy with Fast DDS, the message packages of its topics), and the
# build tools of the two packages.
WHEELS = ("ros-jazzy-rclpy", "ros-jazzy-std-msgs", "ros-jazzy-geometry-msgs", "ros-jazzy-rosgraph-msgs")
WHEELS += ("ros-jazzy-nav-msgs", "ros-jazzy-diagnostic-msgs")
WHEELS += ("setuptools", "wheel")
PIP_TIMEOUT_S = 900


def pinned_requirements() -> list[str]:
    lines = (ROOT / "scripts" / "requirements.txt").read_text().splitlines()
    pins = [line.strip() for line in lines if line.strip().split("[")[0].split("==")[0] in WHEELS]
    assert len(pins) == len(WHEELS), pins
    return pins


def run(command: list[str], what: str, timeout: float = 120) -> subprocess.CompletedProcess:
    """Run a setup command; fail naming it, with its output, if it fails or does not finish."""
    try:
        done = subprocess.run(command, capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired as error:
        pytest.fail(f"{what} did not finish within {timeout:.0f} s: {' '.join(command)}\n{error.stdout or ''}")
    assert done.returncode == 0, f"{what} failed ({done.returncode}):\n{done.stdout[-3000:]}\n{done.stderr[-3000:]}"
    return done


@pytest.fixture(scope="module")
def venv(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("standalone") / "venv"
    run([sys.executable, "-m", "venv", str(path)], "python -m venv")
    pip = [str(path / "bin" / "python"), "-m", "pip", "install", "--disable-pip-version-check", "--default-timeout=60"]
    run([*pip, *pinned_requirements()], "pip install of the ROS wheels", PIP_TIMEOUT_S)
    packages = [str(ROOT / "interfaces" / "bob_interfaces"), str(ROOT / "src" / "bob_agent")]
    run([*pip, "--no-deps", "--no-build-isolation", *packages], "pip install of bob_interfaces and bob_agent")
    return path


def test_the_installed_agent_has_no_bob_sim_and_declares_what_it_needs(venv: Path) -> None:
    probe = (
        "import importlib.metadata as m, importlib.util as u, bob_agent.ros.node, bob_agent.ros.lifecycle;"
        "print(u.find_spec('bob_sim')); print(bob_agent.ros.node.__file__);"
        "print(sorted(m.requires('bob_agent') or []), sorted(m.requires('bob_interfaces') or []))"
    )
    done = run([str(venv / "bin" / "python"), "-c", probe], "importing the installed agent")
    found, module, requires = done.stdout.strip().splitlines()
    assert found == "None"  # bob_sim cannot be imported there
    assert "site-packages" in module and str(ROOT) not in module  # a real install, not the checkout
    only = "[\"pytest ; extra == 'test'\", 'setuptools']"  # setuptools; pytest only for `colcon test`
    assert requires == f"{only} {only}"
    for script in ("bob-agent", "bob-agent-lifecycle"):
        assert (venv / "bin" / script).is_file()


def test_the_installed_agent_steps_against_a_scripted_buoy(venv: Path) -> None:
    with leased_domain() as env:
        env.pop("PYTHONPATH", None)
        env.pop("VIRTUAL_ENV", None)
        agent = start([str(venv / "bin" / "bob-agent"), *ros_args("/bob_0", AGENT_PARAMS)], env)
        report = drive(env, "event", "--base", "40", "--steps", "10", agents=[agent])
    check_event_run(report, 10, AGENT_PARAMS)

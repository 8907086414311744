"""What a buoy installs: bob_agent and bob_interfaces declare exactly the packages they import (in
package.xml, for rosdep and colcon) and nothing from bob_sim."""

import ast
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

from bob_agent.ros.node import PARAMETERS

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = {"bob_agent": ROOT / "src" / "bob_agent", "bob_interfaces": ROOT / "interfaces" / "bob_interfaces"}
# Declared though never imported by name: rclpy reads /clock (rosgraph_msgs) when use_sim_time is set,
# and rclpy.lifecycle serves lifecycle_msgs services.
RUNTIME_ONLY = {"bob_agent": {"rosgraph_msgs", "lifecycle_msgs"}, "bob_interfaces": set()}
ROSDEP_KEYS = {"numpy": "python3-numpy"}  # a Python package's rosdep key where it is not its import name


def imported_packages(folder: Path, own: str) -> set[str]:
    """Top-level names imported by the package's modules, less the standard library and itself."""
    names = set()
    for path in (folder / own).rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Import):
                names.update(alias.name.split(".")[0] for alias in node.names)
            elif isinstance(node, ast.ImportFrom) and node.level == 0:
                names.add(node.module.split(".")[0])
    return {ROSDEP_KEYS.get(n, n) for n in names if n not in sys.stdlib_module_names and n != own}


@pytest.mark.parametrize("name", sorted(PACKAGES))
def test_package_xml_declares_exactly_what_the_package_imports(name: str) -> None:
    folder = PACKAGES[name]
    manifest = ET.parse(folder / "package.xml").getroot()
    declared = {e.text for e in manifest.findall("exec_depend")}
    imported = imported_packages(folder, name)
    assert "bob_sim" not in imported and not any(d.startswith("bob_sim") for d in declared)
    assert declared == imported | RUNTIME_ONLY[name]


def test_the_agent_setup_installs_both_console_scripts_and_requires_nothing_from_pypi() -> None:
    tree = ast.parse((PACKAGES["bob_agent"] / "setup.py").read_text())
    setup = next(n for n in ast.walk(tree) if isinstance(n, ast.Call) and getattr(n.func, "id", "") == "setup")
    keywords = {k.arg: k.value for k in setup.keywords}
    assert ast.literal_eval(keywords["install_requires"]) == ["setuptools"]
    scripts = ast.literal_eval(keywords["entry_points"])["console_scripts"]
    assert scripts == ["bob-agent = bob_agent.ros.node:main", "bob-agent-lifecycle = bob_agent.ros.lifecycle:main"]


def test_deploy_md_has_the_agent_parameter_table_derived_from_the_parameters() -> None:
    done = subprocess.run(
        [sys.executable, str(ROOT / "scripts" / "parameter_tables.py"), "--check"], capture_output=True, text=True
    )
    assert done.returncode == 0, done.stderr
    table = (ROOT / "docs" / "DEPLOY.md").read_text()
    assert all(f"| `{name}` |" in table for name in PARAMETERS)

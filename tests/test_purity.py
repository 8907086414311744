"""Where code may import ROS or numba is a place in the tree, checked by path:

- ROS (rclpy, a ROS message package, launch, and the packages' own `ros` sub-packages) only inside a
  sub-package named `ros` of a package;
- numba only inside bob_sim.engine (the compiled twin);
- everything else is plain Python: it neither imports ROS or numba itself nor loads them through what it
  imports (checked in a fresh interpreter);
- a package that does not depend on bob_sim (its package.xml) never loads it, nor numba: so what a buoy
  runs installs and runs without the simulator.
The packages are found from their package.xml files, so a new package is checked without being listed.
"""

import ast
import subprocess
import sys
import xml.etree.ElementTree as ElementTree
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
MANIFESTS = {path.parent: ElementTree.parse(path).getroot() for path in ROOT.glob("*/*/package.xml")}
# Python packages with modules of their own (bob_bringup's is an empty marker: its launch files are data).
PACKAGES = sorted(folder.name for folder in MANIFESTS if len(list((folder / folder.name).glob("**/*.py"))) > 1)
FOLDERS = {folder.name: folder for folder in MANIFESTS}
DEPENDS = {folder.name: {tag.text for tag in root} for folder, root in MANIFESTS.items()}
WITHOUT_SIM = [name for name in PACKAGES if name != "bob_sim" and "bob_sim" not in DEPENDS[name]]
ROS_MODULES = (
    "rclpy", "launch", "launch_ros", "builtin_interfaces", "rosgraph_msgs", "rcl_interfaces", "rosidl_runtime_py",
)  # fmt: skip
WATCHED = ("rclpy", "std_msgs", "geometry_msgs", "numba", "bob_sim")
ROS_LOADED = {"rclpy", "std_msgs", "geometry_msgs"}


def is_ros(name: str) -> bool:
    """A ROS module: rclpy, a message package, launch, or a project package's `ros` sub-package."""
    top = name.split(".")[0]
    return top in ROS_MODULES or top.endswith(("_msgs", "_srvs")) or in_ros_place(name)


def modules() -> dict[str, Path]:
    """Every module of the packages' source trees, by dotted name, with its file."""
    found = {}
    for package in PACKAGES:
        folder = FOLDERS[package]
        for path in sorted((folder / package).glob("**/*.py")):
            parts = path.relative_to(folder).with_suffix("").parts
            found[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = path
    return found


def in_ros_place(name: str) -> bool:
    return "ros" in name.split(".")[1:]


def in_engine(name: str) -> bool:
    return name == "bob_sim.engine" or name.startswith("bob_sim.engine.")


def imported(path: Path) -> set[str]:
    """The modules a file imports by name (absolute imports)."""
    names = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            names |= {alias.name for alias in node.names}
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names.add(node.module)
    return names


def loaded_by(names: list[str]) -> set[str]:
    """Which of rclpy, numba and bob_sim a fresh interpreter has loaded after importing `names`."""
    probe = f"import sys, {', '.join(names)}; print(' '.join(m for m in {WATCHED!r} if m in sys.modules))"
    done = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, timeout=120, check=True)
    return set(done.stdout.split())


def test_ros_is_imported_only_inside_ros_sub_packages() -> None:
    outside = {
        name: sorted(filter(is_ros, imported(path)))
        for name, path in modules().items()
        if not in_ros_place(name) and any(map(is_ros, imported(path)))
    }
    assert outside == {}


def test_numba_is_imported_only_by_the_compiled_engine() -> None:
    outside = {name for name, path in modules().items() if not in_engine(name) and "numba" in imported(path)}
    assert outside == set()


def test_the_plain_modules_load_no_ros_through_their_imports() -> None:
    plain = [name for name in modules() if not in_ros_place(name)]
    if loaded_by(plain) & ROS_LOADED:  # name the culprits, one fresh interpreter each
        assert {m: loaded_by([m]) & ROS_LOADED for m in plain if loaded_by([m]) & ROS_LOADED} == {}


def test_the_packages_without_the_simulator_load_neither_it_nor_numba() -> None:
    assert {"bob_interfaces", "bob_agent"} <= set(WITHOUT_SIM)
    plain = [name for name in modules() if name.split(".")[0] in WITHOUT_SIM and not in_ros_place(name)]
    assert loaded_by(plain) == set()
    nodes = [name for name in modules() if name.split(".")[0] in WITHOUT_SIM and in_ros_place(name)]
    assert not loaded_by(nodes) & {"numba", "bob_sim"}


def test_the_compiled_engine_never_loads_ros() -> None:
    engine = [name for name in modules() if in_engine(name)]
    assert not loaded_by(engine) & ROS_LOADED

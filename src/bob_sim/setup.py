"""BoB world, batch simulator, scenarios and experiments."""

from glob import glob

from setuptools import find_packages, setup

PACKAGE = "bob_sim"

setup(
    name=PACKAGE,
    version="0.1.0",
    description="BoB world, batch simulator, scenarios and experiments.",
    license="Apache-2.0",
    python_requires=">=3.11",
    packages=find_packages(exclude=["test"]),
    package_data={"bob_sim.viewing": ["static/*.html", "static/*.js", "static/*.css"]},
    data_files=[
        ("share/ament_index/resource_index/packages", [f"resource/{PACKAGE}"]),
        (f"share/{PACKAGE}", ["package.xml"]),
        (f"share/{PACKAGE}/config", glob("config/*.yaml")),
    ],
    install_requires=["setuptools"],
    extras_require={"test": ["pytest"]},  # colcon test runs pytest on test/
    zip_safe=False,
    entry_points={
        "console_scripts": [
            "bob-sim = bob_sim.cli:main",
            "bob-fleet = bob_sim.ros.fleet.cli:main",
            "bob-world = bob_sim.ros.world_node.node:main",
            "bob-agent-host = bob_sim.ros.fleet.agent_host:main",
            "bob-markers = bob_sim.ros.viewers.markers:main",
            "bob-view = bob_sim.ros.viewers.view:main",
        ]
    },
)

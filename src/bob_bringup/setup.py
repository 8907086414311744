"""BoB bringup: launch files for the fleet and for one buoy, and the RViz configuration."""

from glob import glob

from setuptools import find_packages, setup

PACKAGE = "bob_bringup"

setup(
    name=PACKAGE,
    version="0.1.0",
    description="BoB bringup: launch files for the fleet and for one buoy, and the RViz configuration.",
    license="Apache-2.0",
    python_requires=">=3.11",
    packages=find_packages(exclude=["test"]),
    data_files=[
        ("share/ament_index/resource_index/packages", [f"resource/{PACKAGE}"]),
        (f"share/{PACKAGE}", ["package.xml"]),
        (f"share/{PACKAGE}/launch", glob("launch/*.launch.py")),
        (f"share/{PACKAGE}/rviz", glob("rviz/*.rviz")),
        (f"share/{PACKAGE}/config", glob("config/*.yaml")),
    ],
    install_requires=["setuptools"],
    extras_require={"test": ["pytest"]},  # colcon test runs pytest on test/
    zip_safe=False,
)

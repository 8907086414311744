"""BoB buoy hardware boundary: GPS, sensor and drive bridges and the safety gate."""

from setuptools import find_packages, setup

PACKAGE = "bob_buoy"

setup(
    name=PACKAGE,
    version="0.1.0",
    description="BoB buoy hardware boundary: GPS, sensor and drive bridges and the safety gate.",
    license="Apache-2.0",
    python_requires=">=3.11",
    packages=find_packages(exclude=["test"]),
    data_files=[
        ("share/ament_index/resource_index/packages", [f"resource/{PACKAGE}"]),
        (f"share/{PACKAGE}", ["package.xml"]),
    ],
    install_requires=["setuptools"],
    extras_require={"test": ["pytest"]},  # colcon test runs pytest on test/
    zip_safe=False,
    entry_points={
        "console_scripts": [
            "bob-gps-bridge = bob_buoy.ros.gps_bridge:main",
            "bob-sensor-bridge = bob_buoy.ros.sensor_bridge:main",
            "bob-drive-bridge = bob_buoy.ros.drive_bridge:main",
            "bob-gate = bob_buoy.ros.gate_node:main",
            "bob-buoy-config = bob_buoy.config:main",
        ]
    },
)

"""BoB search-and-track strategy and agent node."""

from setuptools import find_packages, setup

PACKAGE = "bob_agent"

setup(
    name=PACKAGE,
    version="0.1.0",
    description="BoB search-and-track strategy and agent node.",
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
        "console_scripts": ["bob-agent = bob_agent.ros.node:main", "bob-agent-lifecycle = bob_agent.ros.lifecycle:main"]
    },
)

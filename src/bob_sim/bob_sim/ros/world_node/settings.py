"""The world node's settings, declared once: its ROS parameters, the orchestrator's checks of the
matching bob-fleet options, and the params file it writes all derive from these fields. (The model's
options, the radio's and the sensors' included, come with the scenario file.)"""

from dataclasses import dataclass

from bob_interfaces.node_params import SCENARIO_FILE, SECONDS_PER_STEP
from bob_interfaces.params import check_fields, field_of, param
from bob_interfaces.validation import ParameterError
from bob_sim.scenario import Scenario, load_scenario

MODES = ("lockstep", "realtime")


@dataclass(frozen=True)
class WorldSettings:
    scenario_file: str = field_of(SCENARIO_FILE)
    mode: str = param("lockstep", "lockstep: wait for every live node each step; realtime: tick at `rate`",
                      choices=MODES)  # fmt: skip
    rate: float = param(10.0, "realtime: steps per second of wall time", unit="Hz", low=1e-3, high=1e4)
    timeout: float = param(5.0, "silence before a node is declared dead", unit="s", low=0.01, high=3600.0)
    startup_timeout: float = param(120.0, "time for every node to be ready", unit="s", low=1.0, high=36000.0)
    seconds_per_step: float = field_of(SECONDS_PER_STEP)
    out_dir: str = param("", "where to write world.json (and trajectory.npz)")
    record_trajectory: bool = param(False, "save every step's positions to trajectory.npz")
    progress_every: float = param(1.0, "time between progress events", unit="s", low=0.05, high=3600.0)
    clock_reader: str = param("", "a node whose /clock subscription step 1 waits for (bob-fleet --record: recorder)")
    snapshot_reader: str = param("", "a node whose /swarm/* subscriptions step 1 waits for (bob-fleet: metrics)")

    def __post_init__(self) -> None:
        check_fields(self)


def check_fleet(scenario: Scenario) -> Scenario:
    """The scenario, if a fleet can run it as it says; else ParameterError naming the option and why."""
    if scenario.engine.update_order != "synchronous":
        raise ParameterError(
            "engine.update_order", scenario.engine.update_order,
            "synchronous in a fleet (buoys act in parallel; sequential is an option of bob-sim run only)",
        )  # fmt: skip
    if scenario.run.replicas != 1:
        raise ParameterError("run.replicas", scenario.run.replicas, "1 in a fleet (a fleet runs replica 0 only)")
    return scenario


def fleet_scenario(path: str) -> Scenario:
    """The scenario file a fleet's world node runs, checked by `check_fleet`."""
    if not path:
        raise ParameterError("scenario_file", path, "the path of a scenario YAML file")
    return check_fleet(load_scenario(path))

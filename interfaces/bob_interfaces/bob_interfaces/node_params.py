"""The parameter facts that several nodes declare, written once (bob_interfaces.params): each node's
dataclass field or parameter table takes the Param from here."""

from bob_interfaces.params import Param
from bob_interfaces.validation import INT64_MAX

SEED = Param(0, "run seed: every random draw is a pure function of it and its counters", low=0, high=INT64_MAX)
SECONDS_PER_STEP = Param(
    1.0, "seconds of ROS time per model step (at least 1 ns: stamps are whole nanoseconds)", unit="s",
    low=1e-9, high=1e6,
)  # fmt: skip
BUOY_ID = Param(-1, "this buoy's index in the fleet (-1: from the last namespace component, bob_<i>)", low=-1)
FLEET_SIZE = Param(
    0, "buoys in the fleet: beacons from ids outside 0..fleet_size-1 are rejected; 0 accepts any id (a warning "
    "is logged): always set it on a buoy", low=0,
)  # fmt: skip
SCENARIO_FILE = Param("", "resolved scenario YAML (bob-fleet writes it)")

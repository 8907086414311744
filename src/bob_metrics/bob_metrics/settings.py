"""The metrics node's settings, declared once: its ROS parameters and the params file bob-fleet writes
derive from these fields."""

from dataclasses import dataclass

from bob_interfaces.node_params import SECONDS_PER_STEP
from bob_interfaces.params import check_fields, field_of, param


@dataclass(frozen=True)
class MetricsSettings:
    targets: int = param(1, "number of targets J", low=1)
    sensing_radius: float = param(1.0, "coverage radius rho", unit="model units", low=0.0, low_open=True)
    steps: int = param(1000, "steps of the run; the summary is written after the last", low=1)
    window: int = param(1000, "steps per window of the series", low=1)
    seconds_per_step: float = field_of(SECONDS_PER_STEP)
    out_file: str = param("", "where to write the summary JSON")
    progress_every: float = param(1.0, "seconds between progress events", unit="s", low=0.05, high=3600.0)
    agents: int = param(0, "buoys whose rejection counts (/bob_<i>/rejected) go into the summary", low=0)
    value_reader: str = param("", "a node that must get every value: they wait until it is matched (--record: "
                              "recorder)")  # fmt: skip

    def __post_init__(self) -> None:
        check_fields(self)

"""What the world, metrics and view nodes report to bob-fleet, typed: one dataclass per event that bob-fleet
acts on, read from a stdout line of the protocol (bob_interfaces.events)."""

from dataclasses import dataclass

from bob_interfaces import events
from bob_interfaces.events import Event


@dataclass(frozen=True)
class Ready:
    startup_s: float


@dataclass(frozen=True)
class Waiting:
    elapsed_s: float
    missing: list[str]


@dataclass(frozen=True)
class StartupFailed:
    missing: list[str]
    unmatched: list[str]


@dataclass(frozen=True)
class Progress:
    fields: dict  # step, steps_per_second


@dataclass(frozen=True)
class Dead:
    node: str
    step: int


@dataclass(frozen=True)
class Rejoined:
    node: str
    step: int


@dataclass(frozen=True)
class WorldDone:
    summary: dict  # the world's summary (world.json)


@dataclass(frozen=True)
class MetricsProgress:
    fields: dict  # step, xi, theta


@dataclass(frozen=True)
class MetricsDone:
    fields: dict  # xi, theta, steps


@dataclass(frozen=True)
class ViewUp:
    url: str


Report = (
    Ready | Waiting | StartupFailed | Progress | Dead | Rejoined | WorldDone | MetricsProgress | MetricsDone | ViewUp
)


def read(line: str | None) -> Report | None:
    """The report of a stdout line, or None for a log line, an end of output or an event bob-fleet ignores."""
    parsed = events.parse(line) if line else None
    if parsed is None:
        return None
    kind, f = parsed
    match kind:
        case Event.READY:
            return Ready(f["startup_s"])
        case Event.WAITING:
            return Waiting(f["elapsed_s"], f["missing"])
        case Event.STARTUP_FAILED:
            return StartupFailed(f["missing"], f["unmatched"])
        case Event.PROGRESS:
            return Progress(f)
        case Event.DEAD:
            return Dead(f["node"], f["step"])
        case Event.REJOINED:
            return Rejoined(f["node"], f["step"])
        case Event.DONE:
            return WorldDone(f)
        case Event.METRICS:
            return MetricsProgress(f)
        case Event.METRICS_DONE:
            return MetricsDone(f)
        case Event.VIEW:
            return ViewUp(f["url"])
    return None

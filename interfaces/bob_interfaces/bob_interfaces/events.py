"""The event protocol between a fleet's node programs and the orchestrator: one JSON object per line
on the program's stdout, `{"event": <kind>, ...fields}`. Defined here once; nodes `emit`, the
orchestrator `parse`s."""

import json
from enum import StrEnum


class Event(StrEnum):
    READY = "ready"  # world: every node is ready; startup_s
    STARTUP_FAILED = "startup_failed"  # world: missing (nodes), unmatched (topics)
    WAITING = "waiting"  # world, every WAITING_EVERY_S of the start-up: elapsed_s, missing (nodes not ready)
    PROGRESS = "progress"  # world: step, steps_per_second
    DEAD = "dead"  # world: node, step, cause
    REJOINED = "rejoined"  # world: node, step
    DONE = "done"  # world: its summary
    METRICS = "metrics"  # metrics: step, xi, theta
    METRICS_DONE = "metrics_done"  # metrics: xi, theta, steps
    RECORDER_READY = "recorder_ready"  # recorder: startup_s, topics
    RECORDER_DONE = "recorder_done"  # recorder: its summary
    VIEW = "view"  # view node: url of the live browser view


WAITING_EVERY_S = 2.0


def emit(event: Event, **fields: object) -> None:
    """Write one event line to stdout, flushed at once."""
    print(json.dumps({"event": event.value, **fields}), flush=True)


def parse(line: str) -> tuple[Event, dict] | None:
    """The event of a stdout line and its fields, or None for a line that is no event (a log line)."""
    try:
        record = json.loads(line)
    except json.JSONDecodeError:
        return None
    if not isinstance(record, dict):
        return None
    try:
        kind = Event(record.pop("event", None))
    except ValueError:
        return None
    return kind, record

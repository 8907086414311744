"""The agent's /diagnostics status: rejected inputs by reason, age of the newest beacon held, last step,
mode and repulsion radius (in metres; the markers node can draw it). WARN while inputs are being
rejected (more since the previous report), else OK."""

from diagnostic_msgs.msg import DiagnosticStatus

from bob_agent.core import AgentCore
from bob_interfaces import topics
from bob_interfaces.ros import diagnostics

MODE_NAMES = {None: "none", topics.SEARCH: "search", topics.TRACK: "track"}
DOING = {None: "perceived", topics.SEARCH: "searching", topics.TRACK: "tracking"}


class AgentDiagnostics:
    def __init__(self, name: str, hardware_id: str, core: AgentCore) -> None:
        self.name, self.hardware_id, self.core = name, hardware_id, core
        self.reported: dict[str, int] = {}

    def newest_beacon_age(self) -> int | None:
        """Steps since the newest beacon held was sent (None before any beacon or any step)."""
        heard = self.core.heard
        if not heard or self.core.now is None:
            return None
        return self.core.now - max(row.step for row in heard.values())

    def report(self, active: bool) -> list[DiagnosticStatus]:
        core = self.core
        counts = dict(core.rejected)
        before = self.reported
        new = {reason: n - before.get(reason, 0) for reason, n in counts.items() if n > before.get(reason, 0)}
        self.reported = counts
        age = self.newest_beacon_age()
        state = core.state
        values = {
            "active": active,
            "mode": MODE_NAMES[core.mode],
            "last_step": "none" if core.perceived is None else core.perceived,
            "newest_beacon_age_steps": "none" if age is None else age,
            "beacons_held": len(core.heard),
            diagnostics.REPULSION_RADIUS: "none" if state is None else state.radius * core.rules.metres_per_unit,
            "rejected_total": sum(counts.values()),
            **{f"rejected.{reason}": n for reason, n in sorted(counts.items())},
        }
        if new:
            level = diagnostics.WARN
            message = "rejected since the last report: " + ", ".join(f"{r} {n}" for r, n in sorted(new.items()))
        else:
            level = diagnostics.OK
            message = self._state(active)
        return [diagnostics.status(level, self.name, message, self.hardware_id, values)]

    def _state(self, active: bool) -> str:
        if not active:
            return "inactive: holding station"
        if self.core.perceived is None:
            return "waiting for the first step"
        return f"{DOING[self.core.mode]} at step {self.core.perceived}"

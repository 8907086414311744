"""The agent's /diagnostics status: rejected inputs by reason, age of the newest beacon held, last step,
mode and repulsion radius (in metres; the markers node can draw it); in timer mode also the age of the
newest pose and inbox. ERROR while the GPS is lost (timer mode: no step), WARN while inputs are being
rejected (more since the previous report) or the agent decides alone (no inbox), else OK."""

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

    def report(self, active: bool, clock_ns: int) -> list[DiagnosticStatus]:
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
            **self._timer_values(clock_ns),
            "rejected_total": sum(counts.values()),
            **{f"rejected.{reason}": n for reason, n in sorted(counts.items())},
        }
        if core.rules.timed and active and core.gps_lost(clock_ns):
            level = diagnostics.ERROR
            age = core.pose_age_ns(clock_ns)
            message = "GPS lost: " + ("no pose yet" if age is None else f"the newest pose is {age / 1e9:.1f} s old")
        elif new:
            level = diagnostics.WARN
            message = "rejected since the last report: " + ", ".join(f"{r} {n}" for r, n in sorted(new.items()))
        elif core.rules.timed and active and core.alone(clock_ns):
            level = diagnostics.WARN
            message = f"inbox silent: deciding alone; {self._state(active)}"
        else:
            level = diagnostics.OK
            message = self._state(active)
        return [diagnostics.status(level, self.name, message, self.hardware_id, values)]

    def _timer_values(self, clock_ns: int) -> dict[str, object]:
        core = self.core
        if not core.rules.timed:
            return {}
        pose, inbox = core.pose_age_ns(clock_ns), core.inbox_age_ns(clock_ns)
        return {
            "gps": "lost" if core.gps_lost(clock_ns) else "ok",
            "pose_age_s": "none" if pose is None else pose / 1e9,
            "alone": core.alone(clock_ns),
            "inbox_age_s": "none" if inbox is None else inbox / 1e9,
        }

    def _state(self, active: bool) -> str:
        if not active:
            return "inactive: holding station"
        if self.core.perceived is None:
            return "waiting for the first step"
        return f"{DOING[self.core.mode]} at step {self.core.perceived}"

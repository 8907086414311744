"""The world's /diagnostics: one status per fleet node (OK, STALE when alive but silent for half the
timeout or not ready yet, ERROR when dead) and one for the world itself (step, liveness, and in
realtime how late the ticks of the last period fired: WARN when one was a whole tick late)."""

from diagnostic_msgs.msg import DiagnosticStatus

from bob_interfaces.ros import diagnostics
from bob_sim.ros.world_node.barrier import Barrier, Member, Phase
from bob_sim.ros.world_node.record import WorldRecord
from bob_sim.ros.world_node.settings import WorldSettings

NAME = "/world"


class WorldDiagnostics:
    def __init__(self, settings: WorldSettings, barrier: Barrier, record: WorldRecord) -> None:
        self.settings, self.barrier, self.record = settings, barrier, record
        self.stale_after = settings.timeout / 2
        self.lateness_seen = 0  # ticks already reported

    def report(self, step: int, now: float) -> list[DiagnosticStatus]:
        members = [m for group in self.barrier.groups.values() for m in group]
        return [self._world(step, members), *(self._member(m, now) for m in members)]

    def _member(self, member: Member, now: float) -> DiagnosticStatus:
        silent = now - member.heard
        values = {"alive": member.alive, "ready": member.ready, "silent_s": round(silent, 3)}
        if not member.alive:
            died = [d["step"] for d in self.record.dead if d["node"] == member.name]
            level, message = diagnostics.ERROR, f"dead since step {died[-1] if died else '?'}"
            values["rejoining"] = member.rejoining
        elif not member.ready:
            level, message = diagnostics.STALE, "not ready: no hello yet"
        elif silent > self.stale_after and self.barrier.phase is not Phase.DONE:
            level, message = diagnostics.STALE, f"silent for {silent:.1f} s"
        else:
            level, message = diagnostics.OK, "alive"
        return diagnostics.status(level, f"{NAME}: {member.name}", message, member.name, values)

    def _world(self, step: int, members: list[Member]) -> DiagnosticStatus:
        values: dict[str, object] = {
            "mode": self.settings.mode,
            "phase": self.barrier.phase.value,
            "step": step,
            "alive_nodes": sum(m.alive for m in members),
            "dead_nodes": sum(not m.alive for m in members),
            "rejoined_nodes": len(self.record.rejoined),
        }
        level, message = diagnostics.OK, f"{self.barrier.phase.value} at step {step}"
        if self.settings.mode == "realtime":
            recent = self.record.lateness[self.lateness_seen :]
            self.lateness_seen = len(self.record.lateness)
            worst = max(recent, default=0.0)
            values["lateness_max_s"] = worst
            values["lateness_mean_s"] = sum(recent) / len(recent) if recent else 0.0
            values["lateness_max_run_s"] = max(self.record.lateness, default=0.0)
            period = 1.0 / self.settings.rate
            if worst > period:
                level, message = diagnostics.WARN, f"a tick fired {worst:.3f} s late (period {period:g} s)"
        return diagnostics.status(level, NAME, message, "world", values)

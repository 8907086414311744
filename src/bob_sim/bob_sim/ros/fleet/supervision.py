"""The supervision of a fleet run's processes: why a dead node went silent, restarts of agent processes that
died (--restart), and start-up respawns of processes that stalled or wait for an unborn port."""

import queue
import time
from collections.abc import Callable

from bob_interfaces import topics
from bob_sim.ros.fleet import shm_files
from bob_sim.ros.fleet.exits import ExitLog, process_of
from bob_sim.ros.fleet.options import FleetOptions
from bob_sim.ros.fleet.placement import Placement
from bob_sim.ros.fleet.processes import Child, kill, respawn

# A start-up process none of whose nodes is ready after this long (or a quarter of the start-up timeout, if
# less) while most nodes are is killed and started again, once: seen here, an agent host that spun but never
# heard the world's probes. (A process waiting for an unborn port is started again sooner: respawn_blocked.)
STALLED_AFTER_S = 30.0


class Supervision:
    def __init__(
        self, options: FleetOptions, nodes: int, placement: Placement, events: queue.Queue, say: Callable[[str], None]
    ) -> None:
        """`nodes`: the run's agents and targets; `events`: where piped processes' stdout lines go; `say`: a
        line for the user."""
        self.options, self.nodes, self.placement, self.events, self.say = options, nodes, placement, events, say
        self.children: list[Child] = []
        self.exit_log = ExitLog()
        self.dead: list[dict] = []  # node, step, cause (and exit_status)
        self.restarts: list[dict] = []
        self.startup_respawns: list[dict] = []  # processes killed and started again at start-up
        self.started = time.monotonic()

    def named(self, name: str) -> Child | None:
        return next((child for child in self.children if child.name == name), None)

    def note_exits(self) -> None:
        self.exit_log.note(self.children)

    # ---- dead nodes ----

    def node_dead(self, node: str, step: int) -> dict:
        """Note that the world declared `node` dead at `step`, with the cause; the record."""
        self.note_exits()
        self.dead.append({"node": node, "step": step, **self.cause_of(node)})
        return self.dead[-1]

    def cause_of(self, node: str) -> dict[str, object]:
        """Why `node`, just declared dead, went silent (see bob_sim.ros.fleet.exits)."""
        return self.exit_log.cause(node, process_of(node, {child.name: child.ids for child in self.children}))

    def dead_nodes(self, world: dict) -> list[dict]:
        """The world's dead nodes, each with its cause ("exited" with the exit status, or "unheard")."""
        causes = {(d["node"], d["step"]): d for d in self.dead}
        return [
            {**d, **(causes.get((d["node"], d["step"])) or self.cause_of(d["node"]))}
            for d in world.get("dead_nodes", self.dead)
        ]

    # ---- restarts ----

    def restart_dead_agents(self, step: int) -> None:
        """Respawn agent processes that exited, up to --max-restarts each; their buoys rejoin with empty memory."""
        for index, child in enumerate(self.children):
            if not child.ids or child.alive():
                continue
            attempt = 1 + sum(r["process"] == child.name for r in self.restarts)
            if attempt > self.options.max_restarts:
                continue
            self.exit_log.note([child])  # before its replacement hides it
            self.children[index] = respawn(child, f"restart{attempt}")
            status = child.process.returncode
            self.restarts.append({"process": child.name, "attempt": attempt, "exit_status": status, "step": step})
            self.say(f"{child.name} exited ({status}); restarted")

    # ---- start-up respawns ----

    def respawn_blocked(self) -> None:
        """Kill every process waiting for an unborn port (whose creator died before sizing it), remove the
        port, and start the processes again, once each; several wait for one port when it is the lowest
        free one of the ports from 7000 up that every run's participants share."""
        done = self.respawned()
        blocked = [c for c in self.children if c.name not in done and shm_files.blocked_port(c.pid)]
        if not blocked:
            return
        for child in blocked:
            kill(child)
        shm_files.clean_unborn_ports()
        for child in blocked:
            self.replace(child, "blocked on an unborn port")

    def respawn_stalled(self, elapsed: float, missing: list[str]) -> None:
        """Kill and start again, once, each process none of whose nodes is ready after STALLED_AFTER_S
        of start-up while most nodes are (the replacement proves itself to the world the same way)."""
        if elapsed < min(STALLED_AFTER_S, self.options.startup_timeout / 4) or len(missing) > self.nodes / 2:
            return
        done = self.respawned()
        for child in list(self.children):
            hosted = [topics.buoy_name(i) for i in child.ids] if child.ids else [child.name]
            if child.name in done or not set(hosted) <= set(missing):
                continue
            kill(child)
            self.replace(child, "not ready")

    def respawned(self) -> set[str]:
        return {r["process"] for r in self.startup_respawns}

    def replace(self, child: Child, reason: str) -> None:
        """Start a killed start-up process again in its place, with a fresh participant id, and note it."""
        fresh = self.placement.fresh_environment(child.name, len(child.ids))
        self.children[self.children.index(child)] = respawn(child, "startup-respawn", self.events, fresh)
        elapsed = time.monotonic() - self.started
        participant = self.placement.participant_ids[child.name]
        self.startup_respawns.append(
            {"process": child.name, "after_s": round(elapsed, 1), "reason": reason, "participant": participant}
        )
        self.say(f"{child.name} {reason} after {elapsed:.0f} s; started again")

"""What every node does with its inputs before the model sees them: count the rejected ones, and
assemble the parts of each step (a pose and its detections, a target's pose, contacts and others,
a snapshot's agents, targets and modes) until a step has them all."""

from collections.abc import Sequence


class Rejections(dict[str, int]):
    """Dropped inputs counted per reason ({reason: count}, as nodes publish and report them)."""

    def reject(self, reason: str) -> None:
        self[reason] = self.get(reason, 0) + 1


class StepAssembly:
    """Collects the named parts of each step's input; a step is released once all its parts arrived.

    A part for a step at or before the last one released is stale, and a part that would open more
    than `max_pending` incomplete steps is a backlog (a flood of bad stamps): both are rejected as
    `<part>_stale` / `<part>_backlog`. `in_order` releases steps one after another only (a metrics
    series); otherwise the newest complete step is released and older incomplete ones are dropped.
    """

    def __init__(
        self, parts: Sequence[str], rejections: Rejections, max_pending: int = 16, in_order: bool = False
    ) -> None:
        self.parts, self.rejections = tuple(parts), rejections
        self.max_pending, self.in_order = max_pending, in_order
        self.released = 0  # the last step released
        self.pending: dict[int, dict[str, object]] = {}

    def add(self, step: int, part: str, value: object) -> list[tuple[int, dict[str, object]]]:
        """Store `value` as `part` of `step`; the steps completed by it, in order, with their parts."""
        if step <= self.released:
            self.rejections.reject(f"{part}_stale")
            return []
        if step not in self.pending and len(self.pending) >= self.max_pending:
            self.rejections.reject(f"{part}_backlog")
            return []
        self.pending.setdefault(step, {})[part] = value
        if self.in_order:
            done = []
            while self._complete(self.released + 1):
                self.released += 1
                done.append((self.released, self.pending.pop(self.released)))
            return done
        if not self._complete(step):
            return []
        self.released = step
        got = self.pending.pop(step)
        self.pending = {s: v for s, v in self.pending.items() if s > step}
        return [(step, got)]

    def _complete(self, step: int) -> bool:
        got = self.pending.get(step)
        return got is not None and len(got) == len(self.parts)

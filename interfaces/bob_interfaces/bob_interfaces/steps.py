"""Model steps and ROS time in integer nanoseconds: step t is t * seconds_per_step of ROS time, exact for
whole nanoseconds per step."""

from bob_interfaces.beacon import MessageError

NS_PER_S = 1_000_000_000


class StepClock:
    """Step t <-> t * ns_per_step nanoseconds."""

    def __init__(self, seconds_per_step: float) -> None:
        self.ns_per_step = round(seconds_per_step * NS_PER_S)
        if self.ns_per_step <= 0:
            raise ValueError("seconds_per_step must be at least 1 ns")

    def ns(self, step: int) -> int:
        """The stamp of step `step`, in ns."""
        return step * self.ns_per_step

    def step_of(self, ns: int) -> int:
        """The step a stamp (ns) marks; MessageError unless it lies on a step boundary."""
        if ns < 0 or ns % self.ns_per_step:
            raise MessageError("stamp_not_on_a_step")
        return ns // self.ns_per_step

    def step_within(self, ns: int) -> int:
        """The step a stamp (ns) falls in (for sources that do not stamp on step boundaries)."""
        if ns < 0:
            raise MessageError("negative_stamp")
        return ns // self.ns_per_step

    def step_at(self, ns: int) -> int:
        """The step a clock reading (ns) falls in."""
        return ns // self.ns_per_step

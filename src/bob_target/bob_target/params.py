"""The parameters of the target policies (MODEL.md section 4), validated on construction."""

from dataclasses import dataclass

from bob_interfaces.validation import check_choice, check_float, check_int

POLICIES = ("evasive", "waypoint", "flee")
COUNTERS = ("leaky", "strict")
FREE_MOTIONS = ("straight", "waypoint")


@dataclass(frozen=True)
class TargetParams:
    """One target's policy parameters; defaults are the paper's evasive target."""

    policy: str = "evasive"
    speed: float = 0.3
    t_limit: int = 10
    t_evade: int = 30
    d_tt: float = 1.0
    repulsion_radius: float = 1.0
    exponent: float = 6.0
    eps: float = 1e-9
    counter: str = "leaky"
    free_motion: str = "straight"
    waypoint_reach: float = 1.5
    waypoint_timeout: int = 200

    def __post_init__(self) -> None:
        for name, value in [
            ("policy", check_choice("policy", self.policy, POLICIES)),
            ("speed", check_float("speed", self.speed, 0.0, low_open=True)),
            ("t_limit", check_int("t_limit", self.t_limit, 1)),
            ("t_evade", check_int("t_evade", self.t_evade, 1)),
            ("d_tt", check_float("d_tt", self.d_tt, 0.0)),
            ("repulsion_radius", check_float("repulsion_radius", self.repulsion_radius, 0.0, low_open=True)),
            ("exponent", check_float("exponent", self.exponent, 0.0, 64.0, low_open=True)),
            ("eps", check_float("eps", self.eps, 0.0, 1.0, low_open=True)),
            ("counter", check_choice("counter", self.counter, COUNTERS)),
            ("free_motion", check_choice("free_motion", self.free_motion, FREE_MOTIONS)),
            ("waypoint_reach", check_float("waypoint_reach", self.waypoint_reach, 0.0)),
            ("waypoint_timeout", check_int("waypoint_timeout", self.waypoint_timeout, 1)),
        ]:
            object.__setattr__(self, name, value)

"""The parameters of the target policies (docs/model.md section 4), declared once with their facts."""

from dataclasses import dataclass

from bob_interfaces.params import check_fields, param

POLICIES = ("evasive", "waypoint", "flee")
COUNTERS = ("leaky", "strict")
FREE_MOTIONS = ("straight", "waypoint")


@dataclass(frozen=True)
class TargetParams:
    """One target's policy parameters; defaults are the paper's evasive target."""

    policy: str = param("evasive", "the target's policy", choices=POLICIES)
    speed: float = param(0.3, "maximum speed v_o", unit="model units per step", low=0.0, low_open=True)
    t_limit: int = param(10, "encounters that start an escape", unit="steps", low=1)
    t_evade: int = param(30, "length of an escape", unit="steps", low=1)
    d_tt: float = param(1.0, "distance below which targets repel each other", unit="model units", low=0.0)
    repulsion_radius: float = param(1.0, "rho_R of the target's repulsion from agents", unit="model units",
                                    low=0.0, low_open=True)  # fmt: skip
    exponent: float = param(6.0, "repulsion exponent d", low=0.0, high=64.0, low_open=True)
    eps: float = param(1e-9, "distance floor of the repulsion", unit="model units", low=0.0, high=1.0, low_open=True)
    counter: str = param("leaky", "encounter counter when free: leaky (e - 1) or strict (reset)", choices=COUNTERS)
    free_motion: str = param("straight", "free motion: straight on, or steer to waypoints", choices=FREE_MOTIONS)
    waypoint_reach: float = param(1.5, "distance at which a waypoint counts as reached", unit="model units", low=0.0)
    waypoint_timeout: int = param(200, "steps before a new waypoint is drawn", unit="steps", low=1)

    def __post_init__(self) -> None:
        check_fields(self)

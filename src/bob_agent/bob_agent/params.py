"""The parameters of one agent's strategy (MODEL.md sections 2-3), validated on construction."""

from dataclasses import dataclass

from bob_interfaces.validation import check_choice, check_float, check_int

SPEED_RULES = ("cap", "normalise")


@dataclass(frozen=True)
class AgentParams:
    """One agent's strategy parameters; defaults are the `evasive` preset's slow agent (BoB-0)."""

    k: int = 14
    t_mem: int = 20
    v_max: float = 0.1
    omega: float = 1.0
    c: float = 0.5
    r_min: float = 2.0
    r_max: float = 12.0
    dr_search: float = 0.1
    dr_track: float = 0.75
    exponent: float = 6.0
    eps: float = 1e-9
    speed_rule: str = "cap"

    def __post_init__(self) -> None:
        for name, value in [
            ("k", check_int("k", self.k, 1)),
            ("t_mem", check_int("t_mem", self.t_mem, 0)),
            ("v_max", check_float("v_max", self.v_max, 0.0, low_open=True)),
            ("omega", check_float("omega", self.omega)),
            ("c", check_float("c", self.c, 0.0)),
            ("r_min", check_float("r_min", self.r_min, 0.0, low_open=True)),
            ("r_max", check_float("r_max", self.r_max, self.r_min)),
            ("dr_search", check_float("dr_search", self.dr_search, 0.0)),
            ("dr_track", check_float("dr_track", self.dr_track, 0.0)),
            ("exponent", check_float("exponent", self.exponent, 0.0, 64.0, low_open=True)),
            ("eps", check_float("eps", self.eps, 0.0, 1.0, low_open=True)),
            ("speed_rule", check_choice("speed_rule", self.speed_rule, SPEED_RULES)),
        ]:
            object.__setattr__(self, name, value)

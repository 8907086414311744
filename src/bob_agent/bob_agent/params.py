"""The parameters of one agent's strategy (docs/model.md sections 2-3), declared once with their facts."""

from dataclasses import dataclass

from bob_interfaces.params import check_fields, param
from bob_interfaces.validation import check_float

SPEED_RULES = ("cap", "normalise")
ADAPT_RULES = ("none", "engagement", "anchored")  # docs/model.md 9.3; docs/ADAPTIVE.md describes the rule
NETWORKS = ("knn", "symmetric")  # docs/SPLIT-K.md
PEER_FIELDS = ("peer_k", "peer_k_fast", "peer_first_fast")  # set per buoy from fleet.* (Scenario.agent_params)


@dataclass(frozen=True)
class AgentParams:
    """One agent's strategy parameters; defaults are the `evasive` preset's slow agent (BoB-0)."""

    k: int = param(14, "topological neighbours used for sharing and repulsion", low=1)
    t_mem: int = param(20, "memory length: steps a sighting or attraction point stays usable", unit="steps", low=0)
    v_max: float = param(0.1, "maximum speed", unit="model units per step", low=0.0, low_open=True)
    omega: float = param(1.0, "inertia weight of the last velocity")
    c: float = param(0.5, "attraction gain", low=0.0)
    r_min: float = param(2.0, "smallest repulsion radius", unit="model units", low=0.0, low_open=True)
    r_max: float = param(12.0, "largest repulsion radius (at least r_min)", unit="model units", low=0.0, low_open=True)
    dr_search: float = param(
        0.1, "repulsion radius growth per step while searching", unit="model units per step", low=0.0
    )
    dr_track: float = param(
        0.75, "repulsion radius shrink per step while tracking", unit="model units per step", low=0.0
    )
    exponent: float = param(6.0, "repulsion exponent d", low=0.0, high=64.0, low_open=True)
    eps: float = param(1e-9, "distance floor of the repulsion", unit="model units", low=0.0, high=1.0, low_open=True)
    speed_rule: str = param("cap", "cap: limit the speed to v_max; normalise: always at v_max", choices=SPEED_RULES)
    adapt: str = param("none", "none: a fixed k; engagement: each agent tunes its own k; anchored: the same, "
                       "within a band around a reference k (docs/ADAPTIVE.md)", choices=ADAPT_RULES)  # fmt: skip
    adapt_target: float = param(0.33, "adaptive k: the share of tracking agents it steers k to, with one target "
                                "in sight", low=0.0, high=1.0)  # fmt: skip
    adapt_per_target: float = param(0.1, "adaptive k: how much that share rises per further target in sight",
                                    low=0.0, high=1.0)  # fmt: skip
    adapt_separation: float = param(2.0, "adaptive k: sightings farther apart than this are of different targets",
                                    unit="model units", low=0.0)  # fmt: skip
    adapt_rate: float = param(0.05, "adaptive k: weight of the newest step in the running share", low=0.0, high=1.0,
                              low_open=True)  # fmt: skip
    adapt_gain: float = param(0.02, "adaptive k: relative change of k per step and unit of share error", low=0.0)
    adapt_k_ref: float = param(12.0, "anchored: the reference k with one target in sight", low=1.0)
    adapt_k_fall: float = param(0.2, "anchored: the reference k is divided by 1 + this per further target in sight",
                                low=0.0)  # fmt: skip
    adapt_band: float = param(1.5, "anchored: k stays within the reference k divided or multiplied by this", low=1.0)
    k_repulsion: int = param(0, "neighbours used for repulsion, nearest first (0: the buoy's own k_i, as before)",
                             low=0)  # fmt: skip
    network: str = param("knn", "knn: a buoy hears its k nearest; symmetric: also every buoy that has it among "
                         "its own k nearest (docs/SPLIT-K.md)", choices=NETWORKS)  # fmt: skip
    peer_k: int = param(0, "symmetric network: the k of the fleet's slow buoys, from fleet.k (0: this buoy's k)",
                        low=0)  # fmt: skip
    peer_k_fast: int = param(0, "symmetric network: the k of the fleet's fast buoys, from fleet.k_fast (0: peer_k)",
                             low=0)  # fmt: skip
    peer_first_fast: int = param(-1, "symmetric network: the index of the first fast buoy (-1: none is fast)",
                                 low=-1)  # fmt: skip

    def __post_init__(self) -> None:
        check_fields(self)
        object.__setattr__(self, "r_max", check_float("r_max", self.r_max, self.r_min))

    def repulsion_k(self, k: int) -> int:
        """How many of the nearest neighbours repel, for a buoy whose k_i is `k`."""
        return k if self.k_repulsion == 0 else self.k_repulsion

    def k_of(self, sender: int) -> int:
        """The k of buoy `sender` as the fleet configured it (the symmetric network's peer_* fields)."""
        slow = self.peer_k or self.k
        return (self.peer_k_fast or slow) if 0 <= self.peer_first_fast <= sender else slow

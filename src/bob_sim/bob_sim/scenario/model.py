"""The parameters of a run, grouped by what owns them, with the checks that span groups."""

from collections.abc import Mapping
from dataclasses import asdict, dataclass, field, replace

from bob_agent.params import PEER_FIELDS, AgentParams
from bob_interfaces.node_params import SEED
from bob_interfaces.params import check_fields, field_of, param, params_of
from bob_interfaces.validation import ParameterError, check_float, check_int
from bob_sim.scenario.sea import RadioParams, SensingParams
from bob_target.params import TargetParams

UPDATE_ORDERS = ("synchronous", "sequential")
MAX_SEED = SEED.high
SECTIONS = ("world", "fleet", "agent", "targets", "radio", "sensing", "engine", "run")


@dataclass(frozen=True)
class WorldParams:
    """The arena [-L/2, L/2]^2, the agents' wall margin, and the sensing/coverage radius rho."""

    arena: float = param(30.0, "side L of the square arena (more than twice wall_margin)", unit="model units",
                         low=0.0, low_open=True)  # fmt: skip
    wall_margin: float = param(0.5, "agents stay this far inside the arena's walls", unit="model units", low=0.0)
    sensing_radius: float = param(1.0, "rho: sensing and coverage radius", unit="model units", low=0.0, low_open=True)

    def __post_init__(self) -> None:
        margin = check_float("world.wall_margin", self.wall_margin, 0.0)
        check_fields(self, "world.", low={"arena": 2 * margin})  # room inside the margins


@dataclass(frozen=True)
class FleetParams:
    """How many buoys, how many of them fast (the last indices), and each type's k and v_max."""

    agents: int = param(50, "number of buoys N", low=2)
    fast: int = param(0, "how many of the N are fast BoB-1 buoys (the last indices; at most N)", low=0)
    k: int = param(14, "topological neighbours of slow buoys (at most N - 1)", low=1)
    k_fast: int | None = param(None, "topological neighbours of fast buoys (at most N - 1; null: k)", low=1,
                               optional=True, kind=int)  # fmt: skip
    v_slow: float = param(0.1, "v_max of slow buoys (BoB-0)", unit="model units per step", low=0.0, low_open=True)
    v_fast: float = param(0.26, "v_max of fast buoys (BoB-1)", unit="model units per step", low=0.0, low_open=True)

    def __post_init__(self) -> None:
        n = check_int("fleet.agents", self.agents, 2)
        check_fields(self, "fleet.", high={"fast": n, "k": n - 1, "k_fast": n - 1})


@dataclass(frozen=True)
class EngineParams:
    """How agents are updated within a step (docs/model.md section 3)."""

    update_order: str = param("synchronous", "synchronous reads, or agents in index order (the reference code)",
                              choices=UPDATE_ORDERS)  # fmt: skip

    def __post_init__(self) -> None:
        check_fields(self, "engine.")


@dataclass(frozen=True)
class RunParams:
    """Length, seed, replicas, and the window of the metric series."""

    steps: int = param(400_000, "steps per replica", unit="steps", low=1)
    seed: int = field_of(SEED)
    replicas: int = param(1, "independent replicas", low=1)
    window: int = param(1000, "steps per window of the metric series", unit="steps", low=1)

    def __post_init__(self) -> None:
        check_fields(self, "run.")


@dataclass(frozen=True)
class Scenario:
    """A whole run: world, fleet, the agents' common strategy, the targets, the buoys' radio and sensors
    (docs/model.md section 9), engine and run settings.

    `agent` holds the strategy parameters shared by every buoy; its k and v_max are replaced per
    buoy from `fleet` (see `agent_params`).
    """

    name: str
    world: WorldParams
    fleet: FleetParams
    agent: AgentParams
    targets: TargetParams
    target_count: int
    engine: EngineParams
    run: RunParams
    radio: RadioParams = field(default_factory=RadioParams)
    sensing: SensingParams = field(default_factory=SensingParams)

    def __post_init__(self) -> None:
        if not isinstance(self.name, str):
            raise ParameterError("name", self.name, "a string")
        _store(self, target_count=check_int("targets.count", self.target_count, 1))
        spec = params_of(AgentParams)["k_repulsion"]
        spec.check("agent.k_repulsion", self.agent.k_repulsion, high=self.agents - 1)
        ideal = self.radio.ideal and self.sensing == SensingParams() and self.agent.adapt == "none"
        if self.engine.update_order == "sequential" and not ideal:
            raise ParameterError(
                "engine.update_order", "sequential", "synchronous with radio.*, sensing.* or agent.adapt set (each "
                "agent of a sequential step hears the others as they stand, which no radio or sensor delivers)"
            )  # fmt: skip
        if self.agent.network == "symmetric" and not ideal:
            raise ParameterError("agent.network", "symmetric", "knn with radio.*, sensing.* or agent.adapt set (the "
                                 "symmetric network is defined on the ideal sea: each buoy hears all)")  # fmt: skip
        if self.agent.network == "symmetric" and self.engine.update_order == "sequential":
            raise ParameterError("agent.network", "symmetric", "knn with engine.update_order sequential (a "
                                 "symmetric network is built from one snapshot of the whole fleet)")  # fmt: skip

    @property
    def agents(self) -> int:
        return self.fleet.agents

    def is_fast(self, index: int) -> bool:
        """Fast agents (BoB-1) are the last `fleet.fast` indices."""
        return index >= self.fleet.agents - self.fleet.fast

    def agent_params(self, index: int) -> AgentParams:
        """Buoy `index`'s parameters: the common strategy with its type's k and v_max."""
        fleet = self.fleet
        k_fast = fleet.k if fleet.k_fast is None else fleet.k_fast
        agent = self.agent
        if agent.network == "symmetric":  # each buoy knows the k of every other (docs/SPLIT-K.md)
            first_fast = fleet.agents - fleet.fast if fleet.fast else -1
            agent = replace(agent, peer_k=fleet.k, peer_k_fast=k_fast, peer_first_fast=first_fast)
        if self.is_fast(index):
            return replace(agent, k=k_fast, v_max=fleet.v_fast)
        return replace(agent, k=fleet.k, v_max=fleet.v_slow)

    def to_dict(self) -> dict:
        """The full resolved configuration, in the nested form the YAML files use."""
        agent = asdict(self.agent)
        for owned in ("k", "v_max", *PEER_FIELDS):
            del agent[owned]
        return {
            "name": self.name,
            "world": asdict(self.world),
            "fleet": asdict(self.fleet),
            "agent": agent,
            "targets": {"count": self.target_count, **asdict(self.targets)},
            "radio": asdict(self.radio),
            "sensing": asdict(self.sensing),
            "engine": asdict(self.engine),
            "run": asdict(self.run),
        }


def scenario_from_dict(config: Mapping) -> Scenario:
    """Build and validate a Scenario from the nested form; anything malformed raises ParameterError."""
    if not isinstance(config, Mapping):
        raise ParameterError("scenario", config, "a mapping of sections among " + ", ".join(SECTIONS))
    for key, value in config.items():
        if key != "name" and key not in SECTIONS:
            raise ParameterError(_key_text(key), value, "a section among name, " + ", ".join(SECTIONS))
    sections = {section: _section(section, config.get(section)) for section in SECTIONS}
    agent, targets = sections["agent"], sections["targets"]
    for owned in ("k", "v_max", *PEER_FIELDS):
        if owned in agent:
            raise ParameterError(f"agent.{owned}", agent[owned], "set per buoy type in fleet.* instead")
    count = targets.pop("count", 1)
    return Scenario(
        name=config.get("name", "custom"),
        world=_build("world", WorldParams, sections["world"]),
        fleet=_build("fleet", FleetParams, sections["fleet"]),
        agent=_build("agent", AgentParams, agent),
        targets=_build("targets", TargetParams, targets),
        target_count=count,
        engine=_build("engine", EngineParams, sections["engine"]),
        run=_build("run", RunParams, sections["run"]),
        radio=_build("radio", RadioParams, sections["radio"]),
        sensing=_build("sensing", SensingParams, sections["sensing"]),
    )


def _section(section: str, values: object) -> dict:
    """A copy of one section's `name: value` mapping; a missing or empty (null) section means defaults."""
    if values is None:
        return {}
    if not isinstance(values, Mapping):
        raise ParameterError(section, values, f"a mapping of {section} parameters (name: value)")
    return dict(values)


def _build(section: str, cls: type, values: dict):
    known = set(cls.__dataclass_fields__)
    for key, value in values.items():
        if key not in known:
            raise ParameterError(f"{section}.{_key_text(key)}", value, "a parameter among " + ", ".join(sorted(known)))
    try:
        return cls(**values)
    except ParameterError as error:
        if error.name.startswith(section + "."):
            raise
        raise ParameterError(f"{section}.{error.name}", error.value, error.allowed) from None


def _key_text(key: object) -> str:
    """A mapping key as an error names it: plain text as it is, anything else (empty, padded, 5) as a repr."""
    plain = isinstance(key, str) and key and key.strip() == key
    return key if plain else repr(key)


def _store(params: object, **values: object) -> None:
    """Set a frozen dataclass's fields to their validated, normalised values (int, float, str)."""
    for name, value in values.items():
        object.__setattr__(params, name, value)

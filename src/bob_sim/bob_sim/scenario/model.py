"""The parameters of a run, grouped by what owns them, with the checks that span groups."""

from collections.abc import Mapping
from dataclasses import asdict, dataclass, replace

from bob_agent.params import AgentParams
from bob_interfaces.validation import ParameterError, check_choice, check_float, check_int
from bob_target.params import TargetParams

UPDATE_ORDERS = ("synchronous", "sequential")
MAX_SEED = 2**63 - 1
SECTIONS = ("world", "fleet", "agent", "targets", "engine", "run")


@dataclass(frozen=True)
class WorldParams:
    """The arena [-L/2, L/2]^2, the agents' wall margin, and the sensing/coverage radius rho."""

    arena: float = 30.0
    wall_margin: float = 0.5
    sensing_radius: float = 1.0

    def __post_init__(self) -> None:
        margin = check_float("world.wall_margin", self.wall_margin, 0.0)
        _store(
            self,
            wall_margin=margin,
            sensing_radius=check_float("world.sensing_radius", self.sensing_radius, 0.0, low_open=True),
            arena=check_float("world.arena", self.arena, 2 * margin, low_open=True),  # room inside the margins
        )


@dataclass(frozen=True)
class FleetParams:
    """How many buoys, how many of them fast (the last indices), and each type's k and v_max."""

    agents: int = 50
    fast: int = 0
    k: int = 14
    k_fast: int | None = None
    v_slow: float = 0.1
    v_fast: float = 0.26

    def __post_init__(self) -> None:
        agents = check_int("fleet.agents", self.agents, 2)
        _store(
            self,
            agents=agents,
            fast=check_int("fleet.fast", self.fast, 0, agents),
            k=check_int("fleet.k", self.k, 1, agents - 1),
            k_fast=None if self.k_fast is None else check_int("fleet.k_fast", self.k_fast, 1, agents - 1),
            v_slow=check_float("fleet.v_slow", self.v_slow, 0.0, low_open=True),
            v_fast=check_float("fleet.v_fast", self.v_fast, 0.0, low_open=True),
        )


@dataclass(frozen=True)
class EngineParams:
    """How agents are updated within a step (MODEL.md section 3)."""

    update_order: str = "synchronous"

    def __post_init__(self) -> None:
        _store(self, update_order=check_choice("engine.update_order", self.update_order, UPDATE_ORDERS))


@dataclass(frozen=True)
class RunParams:
    """Length, seed, replicas, and the window of the metric series."""

    steps: int = 400_000
    seed: int = 0
    replicas: int = 1
    window: int = 1000

    def __post_init__(self) -> None:
        _store(
            self,
            steps=check_int("run.steps", self.steps, 1),
            seed=check_int("run.seed", self.seed, 0, MAX_SEED),
            replicas=check_int("run.replicas", self.replicas, 1),
            window=check_int("run.window", self.window, 1),
        )


@dataclass(frozen=True)
class Scenario:
    """A whole run: world, fleet, the agents' common strategy, the targets, engine and run settings.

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

    def __post_init__(self) -> None:
        if not isinstance(self.name, str):
            raise ParameterError("name", self.name, "a string")
        _store(self, target_count=check_int("targets.count", self.target_count, 1))

    @property
    def agents(self) -> int:
        return self.fleet.agents

    def is_fast(self, index: int) -> bool:
        """Fast agents (BoB-1) are the last `fleet.fast` indices."""
        return index >= self.fleet.agents - self.fleet.fast

    def agent_params(self, index: int) -> AgentParams:
        """Buoy `index`'s parameters: the common strategy with its type's k and v_max."""
        fleet = self.fleet
        if self.is_fast(index):
            k = fleet.k if fleet.k_fast is None else fleet.k_fast
            return replace(self.agent, k=k, v_max=fleet.v_fast)
        return replace(self.agent, k=fleet.k, v_max=fleet.v_slow)

    def to_dict(self) -> dict:
        """The full resolved configuration, in the nested form the YAML files use."""
        agent = asdict(self.agent)
        del agent["k"], agent["v_max"]
        return {
            "name": self.name,
            "world": asdict(self.world),
            "fleet": asdict(self.fleet),
            "agent": agent,
            "targets": {"count": self.target_count, **asdict(self.targets)},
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
    for owned in ("k", "v_max"):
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

"""The files a fleet run starts from: the resolved scenario and the ROS params file of every node.

Each node's parameters are the fields of the dataclasses that declare them (bob_interfaces.params),
so what is written here is exactly what the nodes declare and check.
"""

import dataclasses
from pathlib import Path

import yaml

from bob_agent.core import Rules
from bob_interfaces import topics
from bob_interfaces.params import params_of
from bob_interfaces.ros import qos
from bob_metrics.settings import MetricsSettings
from bob_sim.ros.world_node.settings import WorldSettings
from bob_sim.scenario import Scenario
from bob_sim.version import code_version
from bob_target.core import TargetSetup

# Standard deviations of sensor noise a perceived position may lie beyond the arena (P < 1e-15 per axis).
NOISE_REACH = 8.0


def fields(instance: object) -> dict[str, object]:
    """The declared parameters of a dataclass instance, by name."""
    return {name: getattr(instance, name) for name in params_of(type(instance))}


def node_parameters(
    scenario: Scenario,
    settings: WorldSettings,
    run_dir: Path,
    record: bool,
    recorder: dict[str, object],
    namespace: str = "",
) -> dict[str, dict[str, object]]:
    """Fully qualified node name -> its parameters, for every node of the fleet (`recorder`: the
    recorder's options, with `record`; `namespace`: the fleet namespace /NS, or "")."""
    sc, scenario_file = scenario, str(run_dir / "scenario.yaml")
    world = dataclasses.replace(
        settings,
        scenario_file=scenario_file,
        out_dir=str(run_dir),
        clock_reader="recorder" if record else "",
        snapshot_reader="metrics",
    )  # step 1 waits for the metrics node's snapshot subscriptions and the recorder's /clock one
    params = {f"{namespace}/world": fields(world)}
    if record:
        params[f"{namespace}/recorder"] = {
            "scenario_file": scenario_file,
            "bag_dir": str(run_dir / "bag"),
            "version": code_version(),
            **recorder,
        }
    metrics = MetricsSettings(
        targets=sc.target_count,
        sensing_radius=sc.world.sensing_radius,
        steps=sc.run.steps,
        window=sc.run.window,
        out_file=str(run_dir / "metrics.json"),
        agents=sc.agents,  # whose rejection counts it collects
        value_reader="recorder" if record else "",  # the bag gets every value
    )
    params[f"{namespace}/metrics"] = fields(metrics)
    for m in range(sc.target_count):
        setup = TargetSetup(target_id=m, seed=sc.run.seed, arena=sc.world.arena)
        params[f"{topics.target_namespace(m, namespace)}/target"] = {**fields(setup), **fields(sc.targets)}
    # Realtime delivers a step's inbox after the next pose may have arrived: one more step of age.
    max_age = sc.radio.max_age + (1 if settings.mode == "realtime" else 0)
    # Positions beyond the arena are bad input, except as far as the sensors' noise can take them.
    arena = sc.world.arena + 2 * NOISE_REACH * max(sc.sensing.pose_sigma, sc.sensing.detect_sigma)
    for i in range(sc.agents):
        rules = Rules(buoy_id=i, fleet_size=sc.agents, arena=arena, beacon_max_age=max_age)
        ns = topics.buoy_namespace(i, namespace)
        # The world publishes pose and detections RELIABLE: the agent subscribes so too, and lockstep
        # never loses one (an agent's default accepts a BEST_EFFORT driver, and may drop under load).
        overrides = {**qos.reliability_override(f"{ns}/{topics.POSE}"),
                     **qos.reliability_override(f"{ns}/{topics.DETECTIONS}")}  # fmt: skip
        agent = {**fields(sc.agent_params(i)), **fields(rules), "seed": sc.run.seed, "use_sim_time": True,
                 "qos_overrides": overrides}  # fmt: skip
        params[f"{ns}/agent"] = agent
    return params


def write_fleet_inputs(scenario: Scenario, run_dir: Path, params: dict[str, dict[str, object]]) -> Path:
    """Write scenario.yaml and params.yaml (`params`: from node_parameters) into `run_dir`; the params
    file's path."""
    run_dir.mkdir(parents=True, exist_ok=True)
    (run_dir / "scenario.yaml").write_text(yaml.safe_dump(scenario.to_dict(), sort_keys=False))
    path = run_dir / "params.yaml"
    path.write_text(yaml.safe_dump({name: {"ros__parameters": v} for name, v in params.items()}, sort_keys=False))
    return path

"""The compiled twin's records come from the model's declarations (bob_sim.engine.layout): every parameter of
every section reaches the kernels' record, and the agents' and targets' states go in and come out whole."""

from dataclasses import dataclass, fields

import numpy as np
import pytest

from bob_agent.params import PEER_FIELDS
from bob_agent.strategy import AgentState
from bob_interfaces.beacon import Sighting
from bob_interfaces.params import params_of
from bob_interfaces.validation import ParameterError
from bob_sim.engine import layout
from bob_sim.engine.batch import BatchSimulation
from bob_sim.scenario import Scenario
from bob_sim.scenario.model import SECTIONS, scenario_from_dict
from bob_sim.world.kinematics import agent_bound
from bob_target.policy import TargetState

BASE = {"fleet": {"agents": 20, "k": 5}}
PER_BUOY = {"k", "v_max", *PEER_FIELDS}  # reach the kernels per buoy, as agent_k and agent_vmax
SECTION_TYPES = {f.name: f.type for f in fields(Scenario)}


def every_parameter() -> list[tuple[str, str]]:
    """(section, parameter) for every Param field of every section of a Scenario, but the per-buoy ones."""
    names = [(section, name) for section in SECTIONS for name in params_of(SECTION_TYPES[section])]
    return [(section, name) for section, name in names if not (section == "agent" and name in PER_BUOY)]


def changed(section: str, name: str) -> tuple[Scenario, object]:
    """BASE with one parameter set to an allowed value other than its default, and that value."""
    spec = params_of(SECTION_TYPES[section])[name]
    d = spec.default
    if spec.choices:
        candidates = [c for c in spec.choices if c != d]
    elif spec.type is bool:
        candidates = [not d]
    elif d is None:
        candidates = [spec.type((spec.low or 0) + 2)]
    else:
        candidates = [spec.type(v) for v in (d * 1.5, d + 1, d - 1, d / 2, (spec.low or 0) + 0.5)]
    for value in candidates:
        if value == d:
            continue
        try:
            return scenario_from_dict({**BASE, section: {**BASE.get(section, {}), name: value}}), value
        except ParameterError:
            continue
    raise AssertionError(f"no allowed value other than the default for {section}.{name}")


def test_every_parameter_but_the_per_buoy_ones_has_a_column_of_its_own() -> None:
    expected = {f"{section}_{name}" for section, name in every_parameter()}
    assert set(layout.PARAMS_DTYPE.names) == expected | set(layout.DERIVED)
    assert len(expected) > 50  # all sections' parameters, not a few


@pytest.mark.parametrize(("section", "name"), every_parameter())
def test_a_parameter_set_in_the_scenario_reaches_its_column_and_no_other(section: str, name: str) -> None:
    base = layout.params_record(scenario_from_dict(BASE))[0]
    scenario, value = changed(section, name)
    record = layout.params_record(scenario)[0]
    column = f"{section}_{name}"
    spec = params_of(SECTION_TYPES[section])[name]
    assert record[column] == (spec.choices.index(value) if spec.choices else value) != base[column]
    others = [c for c in layout.PARAMS_DTYPE.names if c != column and c not in layout.DERIVED]
    assert [record[c] for c in others] == [base[c] for c in others]


def test_the_per_buoy_parameters_reach_the_kernels_as_arrays() -> None:
    fleet = {"agents": 6, "fast": 2, "k": 3, "k_fast": 4, "v_slow": 0.125, "v_fast": 0.25}
    sim = BatchSimulation(scenario_from_dict({"fleet": fleet}), replicas=1)
    assert sim.agent_k.tolist() == [3, 3, 3, 3, 4, 4]
    assert sim.agent_vmax.tolist() == [0.125] * 4 + [0.25] * 2


def test_an_unset_optional_parameter_and_the_derived_quantities() -> None:
    scenario = scenario_from_dict({**BASE, "world": {"arena": 12.0, "wall_margin": 1.5}})
    record = layout.params_record(scenario)[0]
    assert record["radio_range"] == record["fleet_k_fast"] == layout.UNSET  # both null
    assert record["bound"] == agent_bound(12.0, 1.5)
    assert record["k_max"] == 19


def test_a_choice_column_lists_its_codes_so_that_changed_choices_change_the_kernels_signature() -> None:
    choices = {f"{s}.{n}": params_of(SECTION_TYPES[s])[n].choices for s, n in every_parameter()}
    choices = {name: values for name, values in choices.items() if values}
    assert {"agent.adapt", "agent.network", "targets.policy", "engine.update_order"} <= set(choices)
    for name, values in choices.items():
        codes = [layout.code(name, value) for value in values]
        assert codes == list(range(len(values)))
        title = layout.PARAMS_DTYPE.fields[name.replace(".", "_")][2]
        assert title == f"{name}: " + " ".join(f"{c}={v}" for c, v in zip(codes, values, strict=True))
    with pytest.raises(ValueError, match=r"agent.adapt has no choice 'sideways' \(its choices: none, engagement"):
        layout.code("agent.adapt", "sideways")


def test_states_go_into_their_records_and_come_out_whole() -> None:
    agents = [
        AgentState(1.5, -2.0, 0.25, -0.125, True, 3.0, Sighting(4.0, 5.0, 7), Sighting(-4.0, -5.0, 6), 9.5, 0.4, 2.0),
        AgentState(0.5, 0.75, 0.0, 0.0, False, 2.0, None, None),
        AgentState(0.5, 0.75, 0.0, 0.0, False, 2.0, None, Sighting(1.0, 1.5, 3)),
    ]
    rows = np.array([layout.AGENTS.pack(a) for a in agents], layout.AGENTS.dtype)
    assert [layout.AGENTS.unpack(r) for r in rows] == agents
    assert rows["sighting_time"].tolist() == [7, 0, 0] and rows["has_attraction"].tolist() == [True, False, True]
    target = TargetState(1.0, 2.0, 90.0, 0.5, -0.5, 3.0, 4.0, 5, 6, 7)
    row = np.array(layout.TARGETS.pack(target), layout.TARGETS.dtype)
    assert layout.TARGETS.unpack(row) == target


def test_a_field_a_record_cannot_hold_is_named() -> None:
    @dataclass
    class Odd:
        x: float
        path: list

    with pytest.raises(TypeError, match=r"Odd.path is <class 'list'>: a state record holds floats"):
        layout.StateRecord(Odd)

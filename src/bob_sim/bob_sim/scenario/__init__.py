"""Scenarios: the whole configuration of a run, its presets, and how users override it."""

from bob_sim.scenario.loading import load_scenario, preset_names
from bob_sim.scenario.model import EngineParams, FleetParams, RunParams, Scenario, WorldParams

__all__ = [
    "EngineParams",
    "FleetParams",
    "RunParams",
    "Scenario",
    "WorldParams",
    "load_scenario",
    "preset_names",
]

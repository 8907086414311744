"""The chain rehearsed without ROS (bob_sim.engine.chain): every buoy's GPS fix in latitude/longitude, its
contacts in the body frame and its drive in forward speed and yaw rate, through the bridges' cores and the
gate, equals the reference engine (itself equal to the batch engine bit for bit) up to the conversion
error; and that error grows only as the model grows any difference."""

import numpy as np

from bob_buoy.geodesy import Datum
from bob_sim.engine.chain import ChainWorld
from bob_sim.engine.reference import ReferenceWorld
from bob_sim.scenario import load_scenario

SCENARIO = {"agents": 20, "steps": 400, "seed": 3}


def test_the_chain_equals_the_reference_engine_up_to_the_conversion_error() -> None:
    """At a datum at (0, 0) degrees a fix resolves a position to about 1e-15 m: 400 steps of 20 buoys stay
    within 1e-6 m of the reference, with the same coverage and modes every step (so the same Xi and Theta)."""
    scenario = load_scenario("evasive", SCENARIO)
    reference, chain = ReferenceWorld(scenario), ChainWorld(scenario, Datum(0.0, 0.0))
    worst, tracked = 0.0, 0
    for _ in range(scenario.run.steps):
        want, got = reference.step(), chain.step()
        assert got == want  # coverage per target and recorded modes
        tracked += sum(want.tracking)
        worst = max(worst, float(np.abs(np.array(reference.world.agents) - np.array(chain.world.agents)).max()))
    assert worst < 1e-6 and tracked > 0  # and the buoys did track: the comparison bites
    assert max(abs(h) for h in chain.drivers.headings) > 0.1  # the hulls turned: the body frames were exercised


def test_the_model_itself_grows_a_femtometre_to_more_than_a_micrometre() -> None:
    """Why the chain's horizon is the model's: the reference engine against itself with one buoy's start
    moved by 1e-12 m differs by more than 1e-6 m within 500 steps (the chaos of the swarm's repulsion and
    tracking), so no conversion that is not exact to the bit keeps 1e-6 m over 1000 steps."""
    scenario = load_scenario("evasive", {**SCENARIO, "steps": 500})
    a, b = ReferenceWorld(scenario), ReferenceWorld(scenario)
    x, y = b.world.agents[0]
    b.world.agents[0] = (x + 1e-12, y)
    for _ in range(scenario.run.steps):
        a.step()
        b.step()
    assert np.abs(np.array(a.world.agents) - np.array(b.world.agents)).max() > 1e-6

"""`bob-sim composition`: the windows of the composition curves, the runs still needed, and k* read back."""

import math

import numpy as np
import pytest

from bob_sim.experiments import composition
from bob_sim.experiments.confirmatory import run
from bob_sim.experiments.confirmatory.design import K_WINDOWS
from bob_sim.experiments.confirmatory.measures import Pool


def test_known_curves_keep_their_window_and_new_ones_surround_the_interpolated_peak() -> None:
    assert composition.window(0, 1) == K_WINDOWS[(0, 1)]
    window = composition.window(20, 1)  # between 15 (k* 11.6) and 30 (10.5): about 11.2
    assert min(window) >= 0.65 * 11.2 - 0.1 and max(window) <= 1.6 * 11.2 + 0.1 and len(window) >= 5


def test_with_no_rows_every_window_point_is_needed() -> None:
    needed = composition.families(Pool())
    points = sum(len(f.points) for f in needed)
    assert points == sum(len(composition.window(f, j)) for f in composition.COMPOSITIONS for j in composition.TARGETS)
    assert all(f.replicas == composition.REPLICAS for f in needed)


def test_the_curves_read_each_peak_back(tmp_path) -> None:
    rng = np.random.default_rng(6)
    rows = []
    for targets in composition.TARGETS:
        for fast in composition.COMPOSITIONS:
            top = 14.0 * (1 - 0.006 * fast) / targets**0.4
            for k in composition.window(fast, targets):
                config = run.config_of("evasive", {**composition.overrides(fast, targets, k), "run.steps": 400_000})
                for r in range(8):
                    xi = 0.5 - 0.2 * (math.log(k) - math.log(top)) ** 2 + 0.002 * rng.standard_normal()
                    rows.append({"config": config, "replica": r, "xi": xi, "theta": 0.02 * k})
    found = composition.curves(Pool.of(rows))
    by = {(c.fast, c.targets): c for c in found}
    assert by[(50, 1)].peak.location.value == pytest.approx(14.0 * 0.7, rel=0.05)
    assert by[(0, 3)].peak.location.value == pytest.approx(14.0 / 3**0.4, rel=0.05)
    assert by[(0, 1)].peak.theta.value == pytest.approx(0.02 * 14.0, rel=0.1)  # Theta is linear in k here
    assert len(composition.table(found)) == 2 + len(composition.COMPOSITIONS)
    assert composition.fits(found)[1][0] < 0  # k* falls with the share of fast agents
    text = composition.section(found, {"new": 776}, "figures")
    assert "k* x 0.70 from 0 to 50 fast" in text and text.count("\n| ") == 1 + len(composition.COMPOSITIONS)
    composition.plot(found, tmp_path / "composition.png")
    assert (tmp_path / "composition.png").read_bytes()[:4] == b"\x89PNG"

"""bob_metrics as installed (`colcon test`): Xi and Theta of a known sequence, and its windows."""

from bob_metrics.metrics import TrackingMetrics


def test_xi_and_theta_count_covered_target_steps_and_tracking_agent_steps() -> None:
    metrics = TrackingMetrics(targets=2, window=2)
    metrics.record([True, False], [True, False, False])
    metrics.record([True, True], [True, True, False])
    metrics.record([False, False], [False, False])  # a buoy died: two live agents
    assert metrics.xi == 3 / 6
    assert metrics.theta == 3 / 8
    assert metrics.series() == {"step": [2, 3], "xi": [3 / 4, 0.0], "theta": [3 / 6, 0.0]}

"""The statistics and verdict rules of `bob-sim reproduce`, on numbers whose answers are known."""

import math

import numpy as np
import pytest

from bob_sim.experiments.claims import NEGLIGIBLE, Comparison, Verdict, decide, rising, tally, within
from bob_sim.experiments.statistics import (
    Draws,
    Estimate,
    crossing,
    crossings,
    estimate,
    interpolate,
    peak,
    redraw,
    t_quantile,
)


def test_t_quantiles_equal_the_closed_forms() -> None:
    for p in (0.6, 0.975, 0.995, 1 - 0.05 / 240):
        assert t_quantile(p, 1) == pytest.approx(math.tan(math.pi * (p - 0.5)), rel=1e-9)  # Cauchy
        q = 2 * p - 1
        assert t_quantile(p, 2) == pytest.approx(q * math.sqrt(2 / (1 - q * q)), rel=1e-9)
    assert t_quantile(0.975, 10) == pytest.approx(2.228138852, rel=1e-8)  # tables
    assert t_quantile(0.975, 1e7) == pytest.approx(1.959963985, rel=1e-6)  # the normal limit
    assert t_quantile(0.025, 4) == -t_quantile(0.975, 4)
    for bad in ((0.0, 3), (1.0, 3), (0.5, 0.5), (0.9, math.inf)):
        with pytest.raises(ValueError):
            t_quantile(*bad)


def test_an_estimate_is_mean_se_and_n_minus_1_degrees_of_freedom() -> None:
    e = estimate([1.0, 2.0, 3.0])
    assert (e.value, e.df) == (2.0, 2.0) and e.se == pytest.approx(1 / math.sqrt(3))
    low, high = e.interval()
    assert high - 2.0 == pytest.approx(4.302653 / math.sqrt(3), rel=1e-6) and low == pytest.approx(4.0 - high)
    assert estimate([0.5, 0.5]).interval() == (0.5, 0.5)  # no spread: a point
    with pytest.raises(ValueError):
        estimate([1.0])


def test_a_difference_has_welch_satterthwaite_degrees_of_freedom() -> None:
    a, b = Estimate(1.0, 0.3, 2.0), Estimate(0.4, 0.1, 9.0)
    d = a - b
    welch = (0.09 + 0.01) ** 2 / (0.09**2 / 2 + 0.01**2 / 9)
    assert d.value == pytest.approx(0.6) and d.se == pytest.approx(math.sqrt(0.1)) and d.df == pytest.approx(welch)
    three = 0.5 * a + 0.5 * b - Estimate(0.2, 0.2, 4.0)  # composes pairwise like the full formula
    variances = [(0.25 * 0.09, 2), (0.25 * 0.01, 9), (0.04, 4)]
    full = sum(v for v, _ in variances) ** 2 / sum(v**2 / df for v, df in variances)
    assert three.df == pytest.approx(full) and three.value == pytest.approx(0.5)
    shifted = 0.1 - a + 1.0
    assert (shifted.value, shifted.se, shifted.df) == pytest.approx((0.1, 0.3, 2.0))


def test_the_t_interval_holds_the_mean_95_percent_of_the_time_at_3_replicas() -> None:
    rng = np.random.default_rng(1)
    samples = rng.normal(0.3, 0.05, size=(4000, 3))
    held = np.mean([lo <= 0.3 <= hi for lo, hi in (estimate(s).interval() for s in samples)])
    assert 0.94 <= held <= 0.96
    two_se = np.mean([abs(s.mean() - 0.3) <= 2 * s.std(ddof=1) / math.sqrt(3) for s in samples])
    assert two_se < 0.85  # the old 2-SE rule at n = 3 held it far less often


def test_peak_locates_the_maximum_and_reads_a_companion_there_with_the_locations_uncertainty() -> None:
    xs = list(range(1, 21))
    theta = [Estimate(x / 20, 0.001, 2.0) for x in xs]  # rises steeply with x
    sharp = [Estimate(1 - (x - 8) ** 2 / 50, 0.001, 2.0) for x in xs]
    where, there = peak(xs, sharp, "sharp", theta)
    assert where.value == 8 and where.interval() == (8, 8)
    assert there.value == 0.4 and there.interval()[1] - there.interval()[0] < 0.02  # Theta's own spread only
    flat = [Estimate(0.5, 0.05, 2.0) for _ in xs]
    where, there = peak(xs, flat, "flat", theta)
    assert where.interval()[0] <= 3 and where.interval()[1] >= 18  # every x could be the peak ...
    assert there.interval()[0] <= 0.15 and there.interval()[1] >= 0.9  # ... so Theta there is just as uncertain
    assert peak(xs, sharp, "sharp")[1].value == 1.0  # without a companion: the curve's own value


def test_a_points_redraws_depend_on_its_own_estimate_and_key_alone() -> None:
    curve = [Estimate(0.5, 0.01, 9.0), Estimate(0.6, 0.02, 9.0), Estimate(0.4, 0.01, 9.0)]
    keys = ["k=1", "k=2", "k=3"]
    drawn = redraw(curve, keys, count=500)
    more = redraw([curve[0], Estimate(0.61, 0.005, 639.0), curve[2]], keys, count=500)  # more replicas at k = 2
    assert np.array_equal(drawn[:, [0, 2]], more[:, [0, 2]]) and not np.array_equal(drawn[:, 1], more[:, 1])
    assert np.array_equal(redraw(curve[2:], keys[2:], count=500)[:, 0], drawn[:, 2])  # nor on the other points
    assert not np.array_equal(redraw(curve, ["a", "b", "c"], count=500), drawn)  # another key, another stream
    assert abs(np.corrcoef(drawn[:, 0], drawn[:, 2])[0, 1]) < 0.2  # equal estimates, independent redraws
    with pytest.raises(ValueError):
        redraw(curve, ["k=1", "k=1", "k=3"])


def test_crossings_interpolate_in_log_x_and_mark_the_grid_ends() -> None:
    xs = [1.0, 10.0, 100.0]
    ys = np.array([[0.0, 0.0, 1.0], [0.6, 0.8, 0.9], [0.1, 0.2, 0.3], [0.0, 0.5, 1.0]])
    found = crossings(xs, ys, 0.5)
    assert found[0] == pytest.approx(math.sqrt(1000)) and found[1] == 0.0 and found[2] == math.inf
    assert found[3] == pytest.approx(10.0)
    curve = crossing([100.0, 1.0, 10.0], [Estimate(y, 0.01, 2.0) for y in (1.0, 0.0, 0.0)], 0.5, "curve")
    assert curve.value == pytest.approx(math.sqrt(1000))  # unsorted input
    low, high = curve.interval()
    assert 10 < low < curve.value < high < 100


def test_interpolation_in_log_x_is_a_weighted_estimate() -> None:
    xs = [1.0, 100.0]
    value = interpolate(xs, [Estimate(0.2, 0.1, 2.0), Estimate(0.6, 0.1, 2.0)], 10.0)
    assert value.value == pytest.approx(0.4) and value.se == pytest.approx(0.1 * math.sqrt(0.5))
    assert interpolate(xs, [Estimate(0.2, 0.1, 2.0), Estimate(0.6, 0.0, 2.0)], 1.0).value == pytest.approx(0.2)
    with pytest.raises(ValueError):
        interpolate(xs, [Estimate(0.2, 0.1, 2.0)] * 2, 1000.0)


def test_a_test_is_supported_not_supported_or_undecided() -> None:
    assert Comparison(Estimate(0.1, 0.01, 4.0)).outcome(1) is Verdict.SUPPORTED
    assert Comparison(Estimate(-0.1, 0.01, 4.0)).outcome(1) is Verdict.NOT_SUPPORTED  # beyond noise the other way
    assert Comparison(Estimate(0.001, 0.001, 4.0), NEGLIGIBLE).outcome(1) is Verdict.NOT_SUPPORTED  # no difference
    assert Comparison(Estimate(0.001, 0.001, 4.0)).outcome(1) is Verdict.UNDECIDED  # without a margin: cannot tell
    assert Comparison(Estimate(0.02, 0.02, 4.0), NEGLIGIBLE).outcome(1) is Verdict.UNDECIDED
    # against the claim needs the family level: -0.1 with SE 0.03 is below 0 at 95% but not at 1 - 0.05/50
    weak = Comparison(Estimate(-0.1, 0.03, 4.0))
    assert weak.outcome(1) is Verdict.NOT_SUPPORTED and weak.outcome(50) is Verdict.UNDECIDED
    assert Comparison(Draws(2.0, np.array([1.0, 2.0, 3.0] * 100))).outcome(1) is Verdict.SUPPORTED


def test_a_claim_needs_every_test_and_fails_on_any_against() -> None:
    up, down, unsure = Estimate(0.1, 0.01, 4.0), Estimate(-0.1, 0.01, 4.0), Estimate(0.0, 0.05, 4.0)
    assert decide([Comparison(up), Comparison(up)]) is Verdict.SUPPORTED
    assert decide([Comparison(up), Comparison(unsure)]) is Verdict.UNDECIDED
    assert decide([Comparison(up), Comparison(unsure), Comparison(down)]) is Verdict.NOT_SUPPORTED
    assert decide([]) is Verdict.UNDECIDED
    assert tally([Comparison(up), Comparison(down, label="J=2")]) == "1 of 2 tests hold, 1 against (J=2)"
    mixed = [Comparison(unsure, label="k=3->4"), Comparison(down, label="J=2"), Comparison(unsure, label="k=4->5")]
    assert tally(mixed) == "0 of 3 tests hold, 1 against (J=2), 2 undecided (k=3->4, k=4->5)"
    assert Verdict.SUPPORTED.negated() is Verdict.NOT_SUPPORTED and Verdict.UNDECIDED.negated() is Verdict.UNDECIDED


def test_within_is_two_one_sided_tests() -> None:
    assert decide(within(Estimate(0.01, 0.005, 9.0), 0.05)) is Verdict.SUPPORTED
    assert decide(within(Estimate(0.2, 0.005, 9.0), 0.05)) is Verdict.NOT_SUPPORTED
    assert decide(within(Estimate(-0.2, 0.005, 9.0), 0.05)) is Verdict.NOT_SUPPORTED
    assert decide(within(Estimate(0.04, 0.05, 9.0), 0.05)) is Verdict.UNDECIDED
    assert decide(within(Draws(3.0, np.full(100, 3.0)), 5)) is Verdict.SUPPORTED


def test_rising_allows_a_plateau_but_not_a_fall() -> None:
    def curve(values, se=0.001):
        return [Estimate(v, se, 4.0) for v in values]

    xs = [1, 2, 3, 4, 5]
    assert decide(rising(curve([0.1, 0.2, 0.3, 0.3, 0.3]), xs)) is Verdict.SUPPORTED
    assert decide(rising(curve([0.1, 0.3, 0.2, 0.3, 0.4]), xs)) is Verdict.NOT_SUPPORTED  # falls by 0.1 once
    assert decide(rising(curve([0.3, 0.3, 0.3, 0.3, 0.3]), xs)) is Verdict.NOT_SUPPORTED  # flat: no rise
    assert decide(rising(curve([0.1, 0.2, 0.3, 0.4, 0.5], se=0.05), xs)) is Verdict.UNDECIDED
    with pytest.raises(ValueError):
        rising(curve([0.1]), [1])

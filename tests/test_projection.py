"""What more replicas would decide: a check run again with every point's replicas multiplied."""

import pytest

from bob_sim.experiments.claims import Comparison, Findings, Verdict, claim
from bob_sim.experiments.figure import Cell, Data
from bob_sim.experiments.projection import FACTORS, at_points, multiplied, projected, with_projections
from bob_sim.experiments.statistics import Estimate


def cell(xi: float, se: float, replicas: int = 10) -> Cell:
    return Cell(Estimate(xi, se, replicas - 1.0), Estimate(xi / 2, se, replicas - 1.0), replicas)


def check(data: Data) -> Findings:
    """Two claims on points a, b, c: "b beats a" and "c beats a"."""
    a, b, c = (data.choice[p].xi for p in "abc")
    return Findings([claim("b beats a", [Comparison(b - a, label="b-a")]), claim("c beats a", [Comparison(c - a)])])


def test_a_multiplied_cell_keeps_its_means_and_shrinks_its_errors() -> None:
    grown = multiplied(cell(0.3, 0.02), 4)
    assert grown.replicas == 40 and (grown.xi.value, grown.theta.value) == (0.3, 0.15)
    assert grown.xi.se == pytest.approx(0.01) and grown.xi.df == grown.theta.df == 39.0
    data = projected(Data({"a": cell(0.3, 0.02)}, {"a": cell(0.2, 0.04, 20)}), 16)
    assert data.choice["a"].xi.se == pytest.approx(0.005) and data.fresh["a"].replicas == 320


def test_the_points_chosen_get_the_replicas_asked_for_and_the_rest_stay_as_measured() -> None:
    data = Data({"a": cell(0.3, 0.02), "b": cell(0.4, 0.02), "c": cell(0.5, 0.02, 40)}, {"a": cell(0.2, 0.04)})
    grown = at_points(data, {"a", "c"}, 40)
    a = grown.choice["a"]
    assert (a.replicas, a.xi.value, a.xi.df, a.theta.df) == (40, 0.3, 39.0, 39.0)
    assert a.xi.se == pytest.approx(0.01) and a.theta.se == pytest.approx(0.01)
    assert grown.choice["b"] == data.choice["b"]  # not chosen
    assert grown.choice["c"] == data.choice["c"]  # has as many already
    assert grown.fresh == data.fresh


def test_with_fresh_the_chosen_held_out_cells_get_the_fresh_replicas_and_the_grid_stays() -> None:
    data = Data({"a": cell(0.3, 0.02), "b": cell(0.4, 0.02)}, {"a": cell(0.2, 0.04), "b": cell(0.5, 0.04)})
    grown = at_points(data, {"a", "z"}, 160, fresh=True)  # "z" is held out nowhere: left out
    assert grown.fresh["a"].replicas == 160 and grown.fresh["a"].xi.se == pytest.approx(0.01)
    assert grown.fresh["b"] == data.fresh["b"] and grown.choice == data.choice and "z" not in grown.fresh


def test_an_undecided_claim_says_at_which_multiple_it_would_be_decided() -> None:
    # b - a = 0.025 with SE 0.0141 and 18 degrees of freedom: the 95% interval reaches 0.025 - 0.030 < 0 at 10
    # replicas; at 2x, SE 0.01 and 38 degrees of freedom, it starts at 0.025 - 0.020 > 0.
    data = Data({"a": cell(0.30, 0.01), "b": cell(0.325, 0.01), "c": cell(0.30, 0.01)})
    found = check(data)
    assert [c.verdict for c in found.claims] == [Verdict.UNDECIDED, Verdict.UNDECIDED]
    before = found.claims[0].numbers
    projected_claims = with_projections(found, data, check).claims
    assert [c.verdict for c in projected_claims] == [Verdict.UNDECIDED, Verdict.UNDECIDED]  # the verdicts stay
    assert projected_claims[0].numbers == f"{before}; same means and spread: supported at 2x the replicas"
    # c = a exactly, no band of negligible values: no number of replicas decides it.
    assert projected_claims[1].numbers.endswith(f"still undecided at {FACTORS[-1]}x the replicas")


def test_a_decided_claim_is_left_as_it_is() -> None:
    data = Data({"a": cell(0.30, 0.001), "b": cell(0.40, 0.001), "c": cell(0.50, 0.001)})
    found = check(data)
    assert with_projections(found, data, check).claims == found.claims


def test_a_claim_that_more_replicas_would_refute_says_so() -> None:
    data = Data({"a": cell(0.30, 0.01), "b": cell(0.29, 0.01), "c": cell(0.40, 0.001)})
    assert check(data).claims[0].verdict is Verdict.UNDECIDED
    assert "not supported at" in with_projections(check(data), data, check).claims[0].numbers

"""Verdicts: how a claim of the paper is decided from uncertain quantities.

A claim is a set of tests, each of the form "this quantity is > 0" (a difference of two points, a point
minus a level, the distance of a boundary from the paper's value...). The rules, fixed before any run:
- supported: every test's 95% interval lies above 0. (An intersection-union test: a claim that needs all
  of its tests errs at most 5% of the time without any correction.)
- not supported: some test's interval at the family level 1 - 0.05/m (Bonferroni over the claim's m tests)
  lies below 0, or lies inside the test's band of negligible values (-margin, +margin): "no difference".
- undecided: neither. More replicas or longer runs may decide it (`projection` tells how many).
"Equal within a margin" is two such tests (margin - d > 0 and d + margin > 0, the two one-sided tests).
"""

import itertools
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from enum import StrEnum

from bob_sim.experiments.statistics import LEVEL, Draws, Estimate, Uncertain

NEGLIGIBLE = 0.01  # a difference in Xi or Theta (fractions) smaller than this makes no difference
SAME = 0.05  # the tolerance of claims that two Xi or Theta values are "the same" or that one "matches" another


class Verdict(StrEnum):
    SUPPORTED = "supported"
    NOT_SUPPORTED = "not supported"
    UNDECIDED = "undecided"

    def negated(self) -> "Verdict":
        """The verdict on the opposite claim."""
        swap = {Verdict.SUPPORTED: Verdict.NOT_SUPPORTED, Verdict.NOT_SUPPORTED: Verdict.SUPPORTED}
        return swap.get(self, self)


@dataclass(frozen=True)
class Comparison:
    """The claim "quantity > 0"; values within +-margin count as no difference."""

    quantity: Uncertain
    margin: float = 0.0
    label: str = ""

    def outcome(self, family: int) -> Verdict:
        """This test's verdict as one of `family` tests of a claim."""
        if self.quantity.interval(LEVEL)[0] > 0:
            return Verdict.SUPPORTED
        low, high = self.quantity.interval(1 - (1 - LEVEL) / family)
        if high < 0 or (-self.margin <= low and high <= self.margin):
            return Verdict.NOT_SUPPORTED
        return Verdict.UNDECIDED


def decide(tests: Sequence[Comparison]) -> Verdict:
    """The verdict of a claim made of `tests` (undecided if it has none)."""
    outcomes = [t.outcome(len(tests)) for t in tests]
    if outcomes and all(o is Verdict.SUPPORTED for o in outcomes):
        return Verdict.SUPPORTED
    return Verdict.NOT_SUPPORTED if Verdict.NOT_SUPPORTED in outcomes else Verdict.UNDECIDED


def tally(tests: Sequence[Comparison]) -> str:
    """How the tests came out, naming those against the claim and those undecided:
    'x of n tests hold, y against (...), z undecided (...)'."""
    if not tests:
        return "no test is possible on this grid"
    outcomes = [t.outcome(len(tests)) for t in tests]
    text = f"{outcomes.count(Verdict.SUPPORTED)} of {len(tests)} tests hold"
    for outcome, word in ((Verdict.NOT_SUPPORTED, "against"), (Verdict.UNDECIDED, "undecided")):
        labels = [t.label for t, o in zip(tests, outcomes, strict=True) if o is outcome]
        if labels:
            text += f", {len(labels)} {word} ({', '.join(labels[:6])}{', ...' if len(labels) > 6 else ''})"
    return text


def within(difference: Estimate | Draws, margin: float, label: str = "") -> list[Comparison]:
    """The claim |difference| <= margin, as its two one-sided tests (labelled with the side each bounds)."""
    below, above = (f"{label} ({side}{margin:g})".strip() for side in ("<= +", ">= -"))
    return [Comparison(margin - difference, label=below), Comparison(difference + margin, label=above)]


def alike(values: Mapping[str, Estimate] | Mapping[str, Draws], margin: float) -> list[Comparison]:
    """The claim "all these are the same within margin": every pair, by the two one-sided tests."""
    return [
        test
        for a, b in itertools.combinations(values, 2)
        for test in within(values[a] - values[b], margin, f"{a} vs {b}")
    ]


def rising(values: Sequence[Estimate] | Sequence[Draws], xs: Sequence[object], label: str = "") -> list[Comparison]:
    """The claim "rises along xs": the last value beats the first beyond a negligible difference, and no step
    from one x to the next falls by more than a negligible amount."""
    if len(values) < 2 or len(values) != len(xs):
        raise ValueError("rising needs one value per x, at least two")
    steps = [
        Comparison((b - a) + NEGLIGIBLE, label=f"{label} {x}->{y}".strip())
        for (a, x), (b, y) in itertools.pairwise(zip(values, xs, strict=True))
    ]
    return [Comparison(values[-1] - values[0], NEGLIGIBLE, f"{label} {xs[0]}->{xs[-1]}".strip()), *steps]


@dataclass(frozen=True)
class Claim:
    text: str
    verdict: Verdict
    numbers: str
    tests: tuple[Comparison, ...] = ()
    negated: bool = False  # the verdict is that of the opposite of the tests' claim

    @property
    def deciding(self) -> Comparison | None:
        """The test that decides the tests' claim: the most contrary one where it is not supported, else the
        weakest one (None without tests)."""
        if not self.tests:
            return None
        own = self.verdict.negated() if self.negated else self.verdict
        if own is Verdict.NOT_SUPPORTED:
            level = 1 - (1 - LEVEL) / len(self.tests)
            return min(self.tests, key=lambda t: t.quantity.interval(level)[1])
        return min(self.tests, key=lambda t: t.quantity.interval(LEVEL)[0])


def claim(text: str, tests: Sequence[Comparison], numbers: str = "") -> Claim:
    """A claim decided by its tests, its numbers followed by the tally."""
    return Claim(text, decide(tests), "; ".join(filter(None, [numbers, tally(tests)])), tuple(tests))


@dataclass
class Findings:
    """What a figure's check found: the claims with verdicts, a markdown table of the key numbers (shown before
    the verdicts) and any long table of details (shown after them)."""

    claims: list[Claim] = field(default_factory=list)
    table: list[str] = field(default_factory=list)
    details: list[str] = field(default_factory=list)


def fmt(quantity: Uncertain, digits: int = 3) -> str:
    """'value [low, high]' with the 95% interval."""
    low, high = quantity.interval()
    return f"{quantity.value:.{digits}f} [{low:.{digits}f}, {high:.{digits}f}]"


def fmt_location(location: Uncertain) -> str:
    """A grid location (an optimum's k or t_mem) with its 95% interval: '10 [8, 12]'."""
    low, high = location.interval()
    return f"{location.value:g} [{low:g}, {high:g}]"


def table(header: Sequence[str], rows: Iterable[Sequence[object]]) -> list[str]:
    """A markdown table."""
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    return lines + ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]


def composition(fast: int, agents: int = 50) -> str:
    return f"{agents} BoB-0" if fast == 0 else f"{fast} BoB-1 + {agents - fast} BoB-0"

"""The paper's claims as pre-registered tests on a pool of cells (docs/PREREGISTRATION.md states each in words).

Every test is "effect > threshold" (or "< threshold") on a relative effect: a log ratio of two means, of two
optimum locations, of a boundary to the paper's value, or the largest relative fall along a curve. A claim's
verdict comes from its tests by the rules of `bob_sim.experiments.claims`: supported when every test's 95%
interval clears its threshold (an intersection-union test), not supported when some test's interval at the
claim's Bonferroni level lies wholly on the wrong side, else undecided.
"""

import itertools
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from bob_sim.experiments.claims import Comparison, Verdict, decide, tally
from bob_sim.experiments.confirmatory import design as d
from bob_sim.experiments.confirmatory.measures import (
    Cell,
    Pool,
    largest_fall,
    log_draws,
    log_estimate,
    log_ratio,
    mean_draws,
)
from bob_sim.experiments.confirmatory.peaks import Peak, peak
from bob_sim.experiments.statistics import LEVEL, Draws, Estimate, Uncertain, crossings, interpolate


@dataclass(frozen=True)
class Test:
    """The test "effect > threshold" (`upper`: "effect < threshold"); the effect is a log ratio."""

    label: str
    effect: Uncertain
    threshold: float
    upper: bool = False

    def comparison(self) -> Comparison:
        margin = self.threshold - self.effect if self.upper else self.effect - self.threshold
        return Comparison(margin, label=self.label)


@dataclass(frozen=True)
class Result:
    """One claim of the paper, decided."""

    id: str
    figure: str
    statement: str
    verdict: Verdict
    tests: tuple[Test, ...]
    numbers: str

    @property
    def deciding(self) -> Test:
        """The test that decides: the most contrary one of a claim not supported, else the weakest."""
        family = len(self.tests)
        if self.verdict is Verdict.NOT_SUPPORTED:
            level = 1 - (1 - LEVEL) / family
            return min(self.tests, key=lambda t: t.comparison().quantity.interval(level)[1])
        return min(self.tests, key=lambda t: t.comparison().quantity.interval()[0])

    @property
    def tally(self) -> str:
        return tally([t.comparison() for t in self.tests])


def result(id: str, figure: str, statement: str, tests: Sequence[Test], numbers: str = "") -> Result:
    return Result(id, figure, statement, decide([t.comparison() for t in tests]), tuple(tests), numbers)


def percent(effect: Uncertain, level: float = LEVEL) -> str:
    """A log ratio as a relative change with its interval: '+12.3% [+10.1%, +14.6%]'."""
    low, high = effect.interval(level)
    return f"{_pct(effect.value)} [{_pct(low)}, {_pct(high)}]"


def _pct(log_ratio_value: float) -> str:
    if math.isinf(log_ratio_value):
        return "+inf" if log_ratio_value > 0 else "-100%"
    return f"{100 * (math.exp(log_ratio_value) - 1):+.1f}%"


def located(p: Peak, digits: int = 1) -> str:
    low, high = p.location.interval()
    return f"{p.location.value:.{digits}f} [{low:.{digits}f}, {high:.{digits}f}]"


def valued(quantity: Uncertain, digits: int = 3) -> str:
    low, high = quantity.interval()
    return f"{quantity.value:.{digits}f} [{low:.{digits}f}, {high:.{digits}f}]"


def swarm(fast: int, agents: int = 50) -> str:
    return f"{agents} BoB-0" if fast == 0 else f"{fast} BoB-1 + {agents - fast} BoB-0"


class Claims:
    """The paper's claims read from one pool."""

    def __init__(self, pool: Pool) -> None:
        self.pool = pool
        self._peaks: dict[tuple, Peak] = {}

    # cells and curves

    def k_cell(self, fast: int, targets: int, k: int) -> Cell:
        return self.pool.cell({"agent.t_mem": 20, "fleet.fast": fast, "targets.count": targets, "fleet.k": k})

    def memory_cell(self, fast: int, t_mem: int, v_max: float = 0.1) -> Cell:
        return self.pool.cell({"fleet.k": 14, "fleet.fast": fast, "agent.t_mem": t_mem, "fleet.v_slow": v_max})

    def density_cell(self, agents: int, fast: int, arena: float) -> Cell:
        return self.pool.cell({"fleet.k": 14, "agent.t_mem": 20, "fleet.agents": agents, "fleet.fast": fast,
                               "world.arena": arena})  # fmt: skip

    def split_cell(self, k_s: int, k_f: int) -> Cell:
        return self.pool.cell({"fleet.agents": 40, "fleet.fast": 10, "agent.t_mem": 20, "fleet.k": k_s,
                               "fleet.k_fast": k_f})  # fmt: skip

    def k_peak(self, fast: int, targets: int) -> Peak:
        return self._peak(("k", fast, targets), d.K_WINDOWS[(fast, targets)], lambda k: self.k_cell(fast, targets, k))

    def memory_peak(self, fast: int) -> Peak:
        return self._peak(("memory", fast), d.MEMORY_WINDOWS[fast], lambda t: self.memory_cell(fast, t))

    def speed_peak(self, v_max: float) -> Peak:
        return self._peak(("speed", v_max), d.SPEED_WINDOWS[v_max], lambda t: self.memory_cell(0, t, v_max))

    def diagonal_peak(self) -> Peak:
        return self._peak(("diagonal",), d.DIAGONAL, lambda k: self.split_cell(k, k))

    def _peak(self, key: tuple, xs: Sequence[int], cell: Callable[[int], Cell]) -> Peak:
        if key not in self._peaks:
            self._peaks[key] = peak(xs, [cell(x) for x in xs])
        return self._peaks[key]

    # the claims, in the paper's order

    def all(self) -> list[Result]:
        return [
            self.optimum_exists(), self.k_falls_with_fast(), self.k_falls_with_targets(), self.fast_better_every_k(),
            self.xi_falls_with_targets(), self.theta_rises_with_k(), self.theta_rises_with_targets(),
            self.balance_same_across_targets(), self.k_falls_with_targets_15(), self.no_memory_fails(),
            self.little_memory_helps(), self.long_memory_degrades(), self.theta_rises_with_memory(),
            self.memory_optimum_same_across_speeds(), self.fast_line_rises(), self.k_falls_0_to_45(),
            self.balance_rises_with_fast(), self.low_phase(), self.low_boundary(), self.saturated_phase(),
            self.saturation_boundary(), self.smaller_match_same_arena(), self.smaller_match_same_density(),
            self.split_optimum_10_10(), self.no_differentiated_beats_common(),
        ]  # fmt: skip

    def _curves(self) -> list[tuple[int, int]]:
        return [(f, j) for f in (0, 45) for j in (1, 2, 3)]

    def optimum_exists(self) -> Result:
        tests = []
        for f, j in self._curves():
            top = log_draws(self.k_peak(f, j).xi)
            for k in (d.K_GRID[0], d.K_GRID[-1]):
                end = log_draws(mean_draws(self.k_cell(f, j, k), "xi"))
                tests.append(Test(f"{swarm(f)}, J={j}: peak vs k={k}", top - end, d.NEGLIGIBLE))
        peaks = "; ".join(f"{swarm(f)}, J={j}: k* {located(self.k_peak(f, j))}" for f, j in self._curves())
        return result("P1", "k-sweep", "An optimum k* exists: Xi(k) peaks inside 1 < k < 49, for both swarms and "
                      "every J.", tests, peaks)  # fmt: skip

    def k_falls_with_fast(self) -> Result:
        tests = [
            Test(f"J={j}", log_draws(self.k_peak(0, j).location) - log_draws(self.k_peak(45, j).location),
                 d.LOCATION_SHIFT)
            for j in (1, 2, 3)
        ]  # fmt: skip
        numbers = "; ".join(f"J={j}: {located(self.k_peak(0, j))} -> {located(self.k_peak(45, j))}" for j in (1, 2, 3))
        return result("P2", "k-sweep", "k* falls when fast agents replace slow ones (45 BoB-1 + 5 BoB-0 vs 50 BoB-0).",
                      tests, numbers)  # fmt: skip

    def k_falls_with_targets(self) -> Result:
        tests = [
            Test(f"{swarm(f)} J={j}->{j + 1}",
                 log_draws(self.k_peak(f, j).location) - log_draws(self.k_peak(f, j + 1).location), d.LOCATION_SHIFT)
            for f in (0, 45) for j in (1, 2)
        ]  # fmt: skip
        numbers = "; ".join(
            f"{swarm(f)}: " + " -> ".join(f"{self.k_peak(f, j).location.value:.1f}" for j in (1, 2, 3)) for f in (0, 45)
        )
        return result("P3", "k-sweep", "k* falls as the number of targets J grows (each step J -> J + 1).", tests,
                      numbers)  # fmt: skip

    def fast_better_every_k(self) -> Result:
        tests = [
            Test(f"J={j} k={k}", log_ratio(self.k_cell(45, j, k).xi, self.k_cell(0, j, k).xi), d.NEGLIGIBLE)
            for j in (1, 2, 3) for k in d.K_GRID
        ]  # fmt: skip
        return result("P4", "k-sweep", "45 BoB-1 + 5 BoB-0 track better than 50 BoB-0 at every k and J.", tests)

    def xi_falls_with_targets(self) -> Result:
        tests = [
            Test(f"{swarm(f)} k={k} J={j}->{j + 1}",
                 log_ratio(self.k_cell(f, j, k).xi, self.k_cell(f, j + 1, k).xi), d.NEGLIGIBLE)
            for f in (0, 45) for k in d.K_GRID for j in (1, 2)
        ]  # fmt: skip
        return result("P5", "k-sweep", "Xi falls as targets are added, regardless of k.", tests)

    def theta_rises_with_k(self) -> Result:
        tests = []
        for f, j in self._curves():
            tests += self._rising(f"{swarm(f)}, J={j}", [mean_draws(self.k_cell(f, j, k), "theta") for k in d.K_GRID])
        return result("P6", "k-sweep", "Theta rises with k (for both swarms and every J).", tests,
                      "; ".join(self._fall_text(f"{swarm(f)} J={j}", [self.k_cell(f, j, k).theta for k in d.K_GRID],
                                                d.K_GRID, "k") for f, j in self._curves()))  # fmt: skip

    def theta_rises_with_targets(self) -> Result:
        tests = [
            Test(f"{swarm(f)} k={k} J={j}->{j + 1}",
                 log_ratio(self.k_cell(f, j + 1, k).theta, self.k_cell(f, j, k).theta), d.NEGLIGIBLE)
            for f in (0, 45) for k in d.K_GRID for j in (1, 2)
        ]  # fmt: skip
        return result("P7", "k-sweep", "Theta rises with J, at every k.", tests)

    def balance_same_across_targets(self) -> Result:
        tests = []
        for a, b in itertools.combinations((1, 2, 3), 2):
            effect = log_draws(self.k_peak(15, a).theta) - log_draws(self.k_peak(15, b).theta)
            tests += [Test(f"J={a} vs J={b} (<= +10%)", effect, d.SAME, upper=True),
                      Test(f"J={a} vs J={b} (>= -10%)", effect, -d.SAME)]  # fmt: skip
        numbers = "; ".join(
            f"J={j}: Theta* {valued(self.k_peak(15, j).theta)} at k* {located(self.k_peak(15, j))}" for j in (1, 2, 3)
        )
        return result("P8", "theta-xi", "The optimum balance (Theta at k*) stays the same whatever J (15 BoB-1 + "
                      "35 BoB-0; within 10%).", tests, numbers)  # fmt: skip

    def k_falls_with_targets_15(self) -> Result:
        tests = [
            Test(f"J={j}->{j + 1}",
                 log_draws(self.k_peak(15, j).location) - log_draws(self.k_peak(15, j + 1).location), d.LOCATION_SHIFT)
            for j in (1, 2)
        ]  # fmt: skip
        numbers = "k* " + " -> ".join(located(self.k_peak(15, j)) for j in (1, 2, 3))
        return result("P9", "theta-xi", "k* falls as J grows (15 BoB-1 + 35 BoB-0).", tests, numbers)

    def no_memory_fails(self) -> Result:
        tests = [
            Test(swarm(f), log_draws(self.memory_peak(f).xi) + math.log(0.5)
                 - log_draws(mean_draws(self.memory_cell(f, 0), "xi")), d.NEGLIGIBLE)
            for f in (0, 15)
        ]  # fmt: skip
        numbers = "; ".join(f"{swarm(f)}: Xi(0) {valued(self.memory_cell(f, 0).xi)}, Xi at t_mem* "
                            f"{valued(self.memory_peak(f).xi)}" for f in (0, 15))  # fmt: skip
        return result("P10", "memory", "Without memory (t_mem = 0) the swarm fails to track: Xi(0) is below half of "
                      "the best Xi.", tests, numbers)  # fmt: skip

    def little_memory_helps(self) -> Result:
        tests = []
        for f in (0, 15):
            half = _scaled(mean_draws(self.memory_cell(f, 0), "xi") + self.memory_peak(f).xi, 0.5)
            effect = log_draws(mean_draws(self.memory_cell(f, d.LITTLE), "xi")) - log_draws(half)
            tests.append(Test(swarm(f), effect, d.NEGLIGIBLE))
        return result("P11", "memory", f"A little memory helps sharply: half of the gain is reached by t_mem = "
                      f"{d.LITTLE}.", tests)  # fmt: skip

    def long_memory_degrades(self) -> Result:
        tests = [
            Test(swarm(f), log_draws(self.memory_peak(f).xi)
                 - log_draws(mean_draws(self.memory_cell(f, d.LONGEST), "xi")), d.NEGLIGIBLE)
            for f in (0, 15)
        ]  # fmt: skip
        return result("P12", "memory", f"Memory longer than the optimum degrades Xi (at t_mem = {d.LONGEST}).", tests)

    def theta_rises_with_memory(self) -> Result:
        tests, notes = [], []
        for f in (0, 15):
            start = self.memory_peak(f).location.value
            ts = [t for t in d.MEMORY_GRID if t >= start]
            tests += self._rising(swarm(f), [mean_draws(self.memory_cell(f, t), "theta") for t in ts])
            notes.append(self._fall_text(swarm(f), [self.memory_cell(f, t).theta for t in ts], ts, "t_mem"))
        return result("P13", "memory", "... while Theta keeps rising with t_mem (from the optimum t_mem* on).", tests,
                      "; ".join(notes))  # fmt: skip

    def memory_optimum_same_across_speeds(self) -> Result:
        tests = []
        for a, b in itertools.combinations(d.SPEEDS, 2):
            effect = log_draws(self.speed_peak(a).location) - log_draws(self.speed_peak(b).location)
            tests += [Test(f"v={a} vs v={b} (<= x1.5)", effect, d.LOCATION_SAME, upper=True),
                      Test(f"v={a} vs v={b} (>= /1.5)", effect, -d.LOCATION_SAME)]  # fmt: skip
        numbers = "t_mem* " + "; ".join(f"v={v}: {located(self.speed_peak(v))}" for v in d.SPEEDS)
        return result("P14", "memory-speed", "The optimum memory length does not change with the agents' maximum "
                      "speed (within a factor 1.5).", tests, numbers)  # fmt: skip

    def fast_line_rises(self) -> Result:
        cells = [self.k_cell(f, 1, d.LINE_K) for f in d.LINE_FAST]
        tests = self._rising("Xi", [mean_draws(c, "xi") for c in cells])
        tests += self._rising("Theta", [mean_draws(c, "theta") for c in cells])
        numbers = (f"Xi {valued(cells[0].xi)} -> {valued(cells[-1].xi)}, Theta {valued(cells[0].theta)} -> "
                   f"{valued(cells[-1].theta)} ({d.LINE_FAST[0]} -> {d.LINE_FAST[-1]} fast)")  # fmt: skip
        return result("P15", "fast-proportion", f"Xi and Theta rise as BoB-1 replace BoB-0 (k = {d.LINE_K}).", tests,
                      numbers)  # fmt: skip

    def k_falls_0_to_45(self) -> Result:
        effect = log_draws(self.k_peak(0, 1).location) - log_draws(self.k_peak(45, 1).location)
        numbers = ", ".join(f"{f} fast: k* {located(self.k_peak(f, 1))}" for f in (0, 15, 30, 45))
        return result("P16", "fast-proportion", "k* falls as fast agents replace slow ones, from about 15 (50 BoB-0) "
                      "to about 10 (45 BoB-1 + 5 BoB-0).", [Test("0 vs 45 fast", effect, d.LOCATION_SHIFT)],
                      numbers)  # fmt: skip

    def balance_rises_with_fast(self) -> Result:
        fasts = (0, 15, 30, 45)
        tests = self._rising("Theta*", [self.k_peak(f, 1).theta for f in fasts])
        numbers = ", ".join(f"{f} fast: {valued(self.k_peak(f, 1).theta)}" for f in fasts)
        return result("P17", "fast-proportion", "The optimum engagement ratio (Theta at k*) rises with the number of "
                      "fast agents.", tests, numbers)  # fmt: skip

    def _density_curve(self, agents: int, fast: int) -> tuple[list[float], list[Cell]]:
        arenas = d.ARENAS if agents == 50 else d.SMALL_ARENAS
        pairs = sorted((agents / a**2, self.density_cell(agents, fast, a)) for a in arenas)
        return [p for p, _ in pairs], [c for _, c in pairs]

    def _boundary(self, agents: int, fast: int, level: float) -> Draws:
        densities, cells = self._density_curve(agents, fast)
        value = crossings(densities, np.array([c.xi.value for c in cells]), level)[0]
        draws = crossings(densities, np.stack([c.draws[0] for c in cells], axis=-1), level)
        return Draws(float(value), draws)

    def low_phase(self) -> Result:
        densities, cells = self._density_curve(50, 0)
        below = d.PAPER_LOW / math.exp(d.FACTOR)
        tests = [
            Test(f"{density:.3g}", math.log(d.LOW_XI) - log_estimate(c.xi), d.NEGLIGIBLE)
            for density, c in zip(densities, cells, strict=True) if density < below
        ]  # fmt: skip
        text = (f"A low phase: below about {d.PAPER_LOW:g} agents per unit area the swarm cannot track (50 BoB-0: "
                f"Xi < {d.LOW_XI:g} at every density below {below:g}).")  # fmt: skip
        return result("P18", "density", text, tests)

    def low_boundary(self) -> Result:
        return self._agrees("P19", "low-phase", self._boundary(50, 0, d.LOW_XI), d.PAPER_LOW)

    def saturated_phase(self) -> Result:
        densities, cells = self._density_curve(50, 0)
        above = d.PAPER_HIGH * math.exp(d.FACTOR)
        tests = [
            Test(f"{density:.3g}", math.log(1 - d.SATURATED) - _log_miss(c.xi), d.NEGLIGIBLE)
            for density, c in zip(densities, cells, strict=True) if density > above
        ]  # fmt: skip
        return result("P20", "density", f"A saturated phase: above about {d.PAPER_HIGH:g} agent per unit area the "
                      f"target is tracked constantly (50 BoB-0: Xi >= {d.SATURATED:g} at every density above "
                      f"{above:g}).", tests)  # fmt: skip

    def saturation_boundary(self) -> Result:
        return self._agrees("P21", "saturation", self._boundary(50, 0, d.SATURATED), d.PAPER_HIGH)

    def _agrees(self, id: str, kind: str, boundary: Draws, paper: float) -> Result:
        ratio = log_draws(boundary) - math.log(paper)
        tests = [Test(f"{kind} (<= x2)", ratio, d.FACTOR, upper=True), Test(f"{kind} (>= /2)", ratio, -d.FACTOR)]
        return result(id, "density", f"The {kind} boundary is at about {paper:g} agents per unit area (within a "
                      f"factor of 2).", tests, f"50 BoB-0: {valued(boundary, 4)}")  # fmt: skip

    def _transition(self) -> list[tuple[float, float, Cell]]:
        """(arena, density, cell) of 50 BoB-0 in the paper's transition, PAPER_LOW <= density <= PAPER_HIGH."""
        return [(a, 50 / a**2, self.density_cell(50, 0, a)) for a in d.ARENAS
                if d.PAPER_LOW <= 50 / a**2 <= d.PAPER_HIGH]  # fmt: skip

    def smaller_match_same_arena(self) -> Result:
        tests = [
            Test(f"{swarm(f, n)} L={a:g}", log_ratio(self.density_cell(n, f, a).xi, cell.xi), -d.SAME)
            for n, f in d.DENSITY_SWARMS[1:] for a, _, cell in self._transition()
        ]  # fmt: skip
        return result("P22", "density", "In the transition, the smaller swarms with BoB-1 (40 and 30 agents) match "
                      "or exceed 50 BoB-0 in the same arena (Xi at most 10% lower).", tests)  # fmt: skip

    def smaller_match_same_density(self) -> Result:
        tests = []
        for n, f in d.DENSITY_SWARMS[1:]:
            densities, cells = self._density_curve(n, f)
            for _, density, cell in self._transition():
                theirs = interpolate(densities, [c.xi for c in cells], density)
                tests.append(Test(f"{swarm(f, n)} at {density:.3g}", log_ratio(theirs, cell.xi), -d.SAME))
        return result("P23", "density", "... and at the same density (Xi interpolated in log density; at most 10% "
                      "lower).", tests)  # fmt: skip

    def _split_cells(self) -> list[tuple[int, int]]:
        return sorted({*((k, k) for k in d.DIAGONAL), *d.DIFFERENTIATED})

    def split_optimum_10_10(self) -> Result:
        paper = self.split_cell(10, 10).xi
        tests = [
            Test(f"({a},{b})", log_ratio(paper, self.split_cell(a, b).xi), -d.NEGLIGIBLE)
            for a, b in self._split_cells() if (a, b) != (10, 10)
        ]  # fmt: skip
        best = max(self._split_cells(), key=lambda c: self.split_cell(*c).xi.value)
        numbers = f"Xi(10,10) {valued(paper)}; highest mean ({best[0]},{best[1]}) {valued(self.split_cell(*best).xi)}"
        return result("P24", "split-k", "The split-k optimum is at k_s = k_f = 10 (no cell better by more than 2%).",
                      tests, numbers)  # fmt: skip

    def no_differentiated_beats_common(self) -> Result:
        common = log_draws(self.diagonal_peak().xi)
        tests = [
            Test(f"({a},{b})", log_draws(mean_draws(self.split_cell(a, b), "xi")) - common, d.NEGLIGIBLE, upper=True)
            for a, b in d.DIFFERENTIATED
        ]  # fmt: skip
        numbers = (f"best common k (smoothed) {located(self.diagonal_peak())}, Xi there "
                   f"{valued(self.diagonal_peak().xi)}; " + ", ".join(
                       f"({a},{b}) {valued(self.split_cell(a, b).xi)}" for a, b in d.DIFFERENTIATED))  # fmt: skip
        return result("P25", "split-k", "No differentiated strategy (k_s != k_f) beats the best common k by more "
                      "than 2% (the project's question, k_f > k_s beats it, is this claim's negation).", tests,
                      numbers)  # fmt: skip

    # helpers

    def _rising(self, label: str, values: Sequence[Draws]) -> list[Test]:
        """The claim "rises along the sequence": the last beats the first by more than NEGLIGIBLE, and no later
        value falls below an earlier one by more than NEGLIGIBLE (the largest relative fall, over every pair)."""
        overall = log_draws(values[-1]) - log_draws(values[0])
        return [Test(f"{label}: overall", overall, d.NEGLIGIBLE),
                Test(f"{label}: largest fall", largest_fall(values), d.NEGLIGIBLE, upper=True)]  # fmt: skip

    @staticmethod
    def _fall_text(label: str, values: Sequence[Estimate], xs: Sequence, name: str) -> str:
        """Where the largest fall of the means lies: 'label: largest fall 3.4% (k=16 -> 45)'."""
        logs = np.log([v.value for v in values])
        best, where = -math.inf, (xs[0], xs[0])
        for i, j in itertools.combinations(range(len(xs)), 2):
            if logs[i] - logs[j] > best:
                best, where = logs[i] - logs[j], (xs[i], xs[j])
        if best <= 0:
            return f"{label}: no fall"
        return f"{label}: largest fall {100 * (1 - math.exp(-best)):.1f}% ({name}={where[0]} -> {where[1]})"


def _scaled(values: Draws, factor: float) -> Draws:
    return Draws(values.value * factor, values.draws * factor)


def _log_miss(xi: Estimate) -> Estimate:
    """log(1 - Xi), the log of the share of the time the target is not covered (-inf when always covered)."""
    miss = 1 - xi
    if miss.value <= 0:
        return Estimate(-math.inf, 0.0, max(xi.df, 1.0))
    return log_estimate(miss)

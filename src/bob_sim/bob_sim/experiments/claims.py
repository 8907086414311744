"""The paper's claims, checked against aggregated sweep points: one `check_<figure>` per experiment.

Each returns `Findings`: the claims with a verdict and the numbers behind it, a markdown table of the
key numbers, and the marks the plot draws (optima, phase boundaries). The criteria are fixed here,
before any run: "beyond noise" is two combined standard errors (analysis.Z), a trend is a Spearman
rank correlation of at least 0.8, and a density boundary "agrees" within a factor of 2.
"""

import itertools
import math
from collections.abc import Callable
from dataclasses import dataclass, field

from bob_sim.experiments import analysis
from bob_sim.experiments.analysis import Estimate, Optimum, exceeds, optimum, rank_correlation, series, where

SUPPORTED, PARTLY, NOT_SUPPORTED = "supported", "partly supported", "not supported"
TREND = 0.8  # rank correlation that counts as a rising trend
FACTOR = 2.0  # a phase boundary agrees with the paper's within this factor
PAPER_LOW_DENSITY, PAPER_HIGH_DENSITY = 3e-2, 1.0


@dataclass(frozen=True)
class Claim:
    text: str
    verdict: str
    numbers: str


@dataclass
class Findings:
    claims: list[Claim] = field(default_factory=list)
    table: list[str] = field(default_factory=list)
    marks: dict = field(default_factory=dict)


def fmt(e: Estimate) -> str:
    return f"{e.mean:.3f} ± {e.se:.2g}" if not math.isnan(e.se) else f"{e.mean:.3f} (1 replica)"


def count_verdict(hits: int, total: int) -> str:
    return SUPPORTED if hits == total else (NOT_SUPPORTED if hits == 0 else PARTLY)


def composition(fast: int, agents: int = 50) -> str:
    return f"{agents} BoB-0" if fast == 0 else f"{fast} BoB-1 + {agents - fast} BoB-0"


def _curve_optimum(points: list[dict], x: str) -> tuple[Optimum, dict]:
    xs, xi = series(points, x)
    best = optimum(xs, xi)
    return best, next(p for p in points if p[x] == best.x)


def _estimate(point: dict, metric: str = "xi") -> Estimate:
    return Estimate(point[f"{metric}_mean"], point[f"{metric}_se"])


def check_k_sweep(points: list[dict]) -> Findings:
    found = Findings(
        table=["| swarm | J | k* | k within noise of k* | Xi at k* | Theta at k* |", "|---|---|---|---|---|---|"]
    )
    fasts = sorted({p["fleet.fast"] for p in points})
    counts = sorted({p["targets.count"] for p in points})
    best: dict[tuple[int, int], Optimum] = {}
    for fast in fasts:
        for j in counts:
            curve = where(points, {"fleet.fast": fast, "targets.count": j})
            opt, at = _curve_optimum(curve, "fleet.k")
            best[fast, j] = opt
            found.table.append(
                f"| {composition(fast)} | {j} | {opt.x} | {opt.low}..{opt.high} | {fmt(opt.best)} "
                f"| {fmt(_estimate(at, 'theta'))} |"
            )
    found.marks["optima"] = {f"{f},{j}": o.x for (f, j), o in best.items()}
    interior = sum(o.interior for o in best.values())
    found.claims.append(
        Claim(
            "An optimum k* exists: Xi(k) peaks inside the k range, for both swarms and every J.",
            count_verdict(interior, len(best)),
            f"interior optimum beyond noise in {interior} of {len(best)} curves",
        )
    )
    hom, het = fasts[0], fasts[-1]
    lower = [j for j in counts if best[het, j].x < best[hom, j].x]
    found.claims.append(
        Claim(
            f"k* falls when fast agents replace slow ones ({composition(het)} vs {composition(hom)}).",
            count_verdict(len(lower), len(counts)),
            "; ".join(f"J={j}: k* {best[hom, j].x} -> {best[het, j].x}" for j in counts),
        )
    )
    falling = [f for f in fasts if best[f, counts[-1]].x < best[f, counts[0]].x]
    found.claims.append(
        Claim(
            "k* falls as the number of targets J grows.",
            count_verdict(len(falling), len(fasts)),
            "; ".join(f"{composition(f)}: k* " + " -> ".join(str(best[f, j].x) for j in counts) for f in fasts),
        )
    )
    pairs = [
        (a, b) for j in counts for a, b in _matched(points, {"targets.count": j}, "fleet.fast", het, hom, "fleet.k")
    ]
    better = sum(a.mean > b.mean for a, b in pairs)
    clear = sum(exceeds(a, b) for a, b in pairs)
    found.claims.append(
        Claim(
            "The heterogeneous swarm tracks better than the homogeneous one at every k (no change of strategy needed).",
            count_verdict(better, len(pairs)),
            f"higher Xi at {better} of {len(pairs)} (J, k) points, {clear} beyond noise",
        )
    )
    steps = [
        (a, b)
        for f in fasts
        for j1, j2 in itertools.pairwise(counts)
        for a, b in _matched(points, {"fleet.fast": f}, "targets.count", j1, j2, "fleet.k")
    ]
    drops = sum(a.mean > b.mean for a, b in steps)
    found.claims.append(
        Claim(
            "Xi falls as targets are added, at every k.",
            count_verdict(drops, len(steps)),
            f"Xi(J) > Xi(J+1) at {drops} of {len(steps)} (swarm, J, k) comparisons",
        )
    )
    trends = {
        (f, j): rank_correlation(*_xy(where(points, {"fleet.fast": f, "targets.count": j}), "fleet.k", "theta"))
        for f in fasts
        for j in counts
    }
    rising = sum(r >= TREND for r in trends.values())
    theta_j = [
        (a, b)
        for f in fasts
        for a, b in _matched(points, {"fleet.fast": f}, "targets.count", counts[-1], counts[0], "fleet.k", "theta")
    ]
    more = sum(a.mean > b.mean for a, b in theta_j)
    found.claims.append(
        Claim(
            "Theta rises with k and with J.",
            count_verdict(rising + more, len(trends) + len(theta_j)),
            f"Theta-k rank correlation >= {TREND} in {rising} of {len(trends)} curves (lowest "
            f"{min(trends.values()):.2f}); Theta(J={counts[-1]}) > Theta(J={counts[0]}) "
            f"at {more} of {len(theta_j)} points",
        )
    )
    return found


def _matched(points, fixed, key, a, b, along, metric="xi") -> list[tuple[Estimate, Estimate]]:
    """Pairs (estimate at key=a, estimate at key=b) at each common value of `along`."""
    first = {p[along]: _estimate(p, metric) for p in where(points, {**fixed, key: a})}
    second = {p[along]: _estimate(p, metric) for p in where(points, {**fixed, key: b})}
    return [(first[x], second[x]) for x in sorted(first) if x in second]


def _xy(points: list[dict], x: str, metric: str) -> tuple[list, list[float]]:
    xs, estimates = series(points, x, metric)
    return xs, [e.mean for e in estimates]


def check_memory(points: list[dict]) -> Findings:
    found = Findings(
        table=[
            "| swarm | t_mem* | t_mem within noise | Xi at t_mem* | Xi at t_mem = 0 | Xi at longest "
            "| Theta at t_mem* | Theta at longest |",
            "|---|---|---|---|---|---|---|---|",
        ]
    )
    fasts = sorted({p["fleet.fast"] for p in points})
    fails = helps = degrades = rises = 0
    notes = {"fails": [], "helps": [], "degrades": [], "rises": []}
    for fast in fasts:
        curve = where(points, {"fleet.fast": fast})
        xs, xi = series(curve, "agent.t_mem")
        _, theta = series(curve, "agent.t_mem", "theta")
        opt = optimum(xs, xi)
        at = xs.index(opt.x)
        found.marks[f"{fast}"] = opt.x
        found.table.append(
            f"| {composition(fast)} | {opt.x} | {opt.low}..{opt.high} | {fmt(opt.best)} | {fmt(xi[0])} "
            f"| {fmt(xi[-1])} | {fmt(theta[at])} | {fmt(theta[-1])} |"
        )
        name = composition(fast)
        fails += xi[0].mean < 0.5 * opt.best.mean
        notes["fails"].append(f"{name}: Xi(0)/Xi* = {xi[0].mean / opt.best.mean:.2f}")
        halfway = xi[0].mean + 0.5 * (opt.best.mean - xi[0].mean)
        reach = next(x for x, e in zip(xs, xi, strict=True) if e.mean >= halfway)
        helps += reach <= 5
        notes["helps"].append(f"{name}: half the gain by t_mem = {reach}")
        degrades += exceeds(opt.best, xi[-1])
        notes["degrades"].append(f"{name}: Xi {opt.best.mean:.3f} at {opt.x} -> {xi[-1].mean:.3f} at {xs[-1]}")
        trend = rank_correlation(xs, [e.mean for e in theta])
        rises += trend >= TREND and exceeds(theta[-1], theta[at])
        notes["rises"].append(
            f"{name}: Theta rank correlation {trend:.2f}, {theta[at].mean:.3f} at t_mem* -> {theta[-1].mean:.3f}"
        )
    n = len(fasts)
    found.claims += [
        Claim(
            "Without memory (t_mem = 0) the swarm fails to track: Xi(0) < half of the best Xi.",
            count_verdict(fails, n),
            "; ".join(notes["fails"]),
        ),
        Claim(
            "A little memory helps sharply: half of the gain is reached by t_mem <= 5.",
            count_verdict(helps, n),
            "; ".join(notes["helps"]),
        ),
        Claim(
            "Memory longer than the optimum degrades Xi (beyond noise at the longest t_mem).",
            count_verdict(degrades, n),
            "; ".join(notes["degrades"]),
        ),
        Claim("... while Theta keeps rising with t_mem.", count_verdict(rises, n), "; ".join(notes["rises"])),
    ]
    return found


def check_fast_proportion(points: list[dict]) -> Findings:
    found = Findings()
    line = where(points, {"fleet.k": 12})
    rising = []
    for metric in ("xi", "theta"):
        xs, estimates = series(line, "fleet.fast", metric)
        trend = rank_correlation(xs, [e.mean for e in estimates])
        rising.append((metric, trend, trend >= TREND and exceeds(estimates[-1], estimates[0]), estimates))
    found.claims.append(
        Claim(
            "Xi and Theta rise as BoB-1 replace BoB-0 (k = 12).",
            count_verdict(sum(r[2] for r in rising), 2),
            "; ".join(
                f"{m}: {e[0].mean:.3f} (0 fast) -> {e[-1].mean:.3f} (50 fast), rank correlation {t:.2f}"
                for m, t, _, e in rising
            ),
        )
    )
    comps = sorted({p["fleet.fast"] for p in points if len(where(points, {"fleet.fast": p["fleet.fast"]})) > 1})
    found.table = ["| swarm | k* | k within noise of k* | Xi at k* | Theta at k* |", "|---|---|---|---|---|"]
    stars, theta_star = [], []
    for fast in comps:
        opt, at = _curve_optimum(where(points, {"fleet.fast": fast}), "fleet.k")
        stars.append(opt.x)
        theta_star.append(at["theta_mean"])
        found.marks[f"{fast}"] = opt.x
        found.table.append(
            f"| {composition(fast)} | {opt.x} | {opt.low}..{opt.high} | {fmt(opt.best)} "
            f"| {fmt(_estimate(at, 'theta'))} |"
        )
    trend = rank_correlation(comps, stars)
    found.claims.append(
        Claim(
            "k* falls as fast agents replace slow ones, from about 15 (50 BoB-0) to about 10 (45 BoB-1 + 5 BoB-0).",
            SUPPORTED
            if stars[-1] < stars[0] and trend <= -TREND
            else (PARTLY if stars[-1] < stars[0] else NOT_SUPPORTED),
            ", ".join(f"{f} fast: k* = {k}" for f, k in zip(comps, stars, strict=True))
            + f" (rank correlation {trend:.2f})",
        )
    )
    theta_trend = rank_correlation(comps, theta_star)
    found.claims.append(
        Claim(
            "The optimum engagement ratio (Theta at k*) rises with the number of fast agents.",
            SUPPORTED if theta_trend >= TREND else (PARTLY if theta_star[-1] > theta_star[0] else NOT_SUPPORTED),
            ", ".join(f"{f} fast: {t:.3f}" for f, t in zip(comps, theta_star, strict=True))
            + f" (rank correlation {theta_trend:.2f})",
        )
    )
    return found


def density(point: dict) -> float:
    """Agents per unit area, N / L^2."""
    return point["fleet.agents"] / point["world.arena"] ** 2


def check_density(points: list[dict]) -> Findings:
    found = Findings(
        table=["| swarm | low-phase boundary (Xi = 0.1) | saturation boundary (Xi = 0.9) |", "|---|---|---|"]
    )
    swarms = sorted({(p["fleet.agents"], p["fleet.fast"]) for p in points}, reverse=True)
    bounds = {}
    for agents, fast in swarms:
        curve = sorted(where(points, {"fleet.agents": agents, "fleet.fast": fast}), key=density)
        found_phases = analysis.phases([density(p) for p in curve], [p["xi_mean"] for p in curve])
        bounds[agents, fast] = found_phases
        found.table.append(
            f"| {composition(fast, agents)} | {_boundary(found_phases.low)} | {_boundary(found_phases.high)} |"
        )
    found.marks["phases"] = {f"{a},{f}": (b.low, b.high) for (a, f), b in bounds.items()}
    reference, curve = bounds[swarms[0]], where(points, {"fleet.agents": swarms[0][0], "fleet.fast": swarms[0][1]})
    for low, value, paper in ((True, reference.low, PAPER_LOW_DENSITY), (False, reference.high, PAPER_HIGH_DENSITY)):
        agrees = value is not None and 1 / FACTOR <= value / paper <= FACTOR
        beyond = [p for p in curve if (density(p) < paper if low else density(p) > paper)]
        holds = bool(beyond) and all((p["xi_mean"] < 0.1) if low else (p["xi_mean"] >= 0.9) for p in beyond)
        text = (
            "A low phase: below about 3e-2 agents per unit area the swarm cannot track (Xi < 0.1)."
            if low
            else "A saturated phase: above about 1 agent per unit area the target is tracked constantly (Xi >= 0.9)."
        )
        found.claims.append(
            Claim(
                text,
                SUPPORTED if agrees and holds else (PARTLY if holds or agrees else NOT_SUPPORTED),
                f"{composition(swarms[0][1], swarms[0][0])}: Xi {'< 0.1' if low else '>= 0.9'} at "
                f"{'all' if holds else 'not all'} {len(beyond)} densities {'below' if low else 'above'} {paper:g}; "
                f"detected boundary {_boundary(value)} agents per unit area "
                f"(agreement means within a factor {FACTOR:g})",
            )
        )
    hom = {p["world.arena"]: p for p in where(points, {"fleet.agents": swarms[0][0], "fleet.fast": swarms[0][1]})}
    transition = [a for a, p in hom.items() if 0.1 < p["xi_mean"] < 0.9]
    checks, notes = 0, []
    for agents, fast in swarms[1:]:
        other = {p["world.arena"]: p for p in where(points, {"fleet.agents": agents, "fleet.fast": fast})}
        matched = [a for a in transition if a in other and not exceeds(_estimate(hom[a]), _estimate(other[a]))]
        checks += len(matched)
        notes.append(f"{composition(fast, agents)} matches or exceeds at {len(matched)} of {len(transition)} arenas")
    total = len(transition) * (len(swarms) - 1)
    found.claims.append(
        Claim(
            "In the transition, the smaller swarms with BoB-1 match or exceed the 50 BoB-0 swarm in the same arena.",
            count_verdict(checks, total) if total else NOT_SUPPORTED,
            "; ".join(notes) + f" (transition arenas: 50 BoB-0 with 0.1 < Xi < 0.9, L = {sorted(transition)})",
        )
    )
    return found


def _boundary(value: float | None) -> str:
    return "not bracketed by the grid" if value is None else f"{value:.3g}"


def check_memory_speed(points: list[dict]) -> Findings:
    found = Findings(table=["| v_max | t_mem* | t_mem within noise | Xi at t_mem* |", "|---|---|---|---|"])
    near_sets = []
    for speed in sorted({p["fleet.v_slow"] for p in points}):
        opt, _ = _curve_optimum(where(points, {"fleet.v_slow": speed}), "agent.t_mem")
        near_sets.append(set(opt.near))
        found.marks[f"{speed}"] = opt.x
        found.table.append(f"| {speed} | {opt.x} | {opt.low}..{opt.high} | {fmt(opt.best)} |")
    common = set.intersection(*near_sets)
    found.claims.append(
        Claim(
            "The optimum memory length does not change with the agents' maximum speed.",
            SUPPORTED if common else NOT_SUPPORTED,
            "t_mem* per v_max: "
            + ", ".join(f"{v}: {t}" for v, t in found.marks.items())
            + f"; values within noise of every optimum: {sorted(common) or 'none'}",
        )
    )
    return found


def check_split_k(points: list[dict], paper: tuple[int, int] = (10, 10)) -> Findings:
    xs = [(p["fleet.k"], p["fleet.k_fast"]) for p in points]
    opt = optimum(xs, [_estimate(p) for p in points])
    found = Findings(table=["| | k_s | k_f | Xi |", "|---|---|---|---|"])
    found.table.append(f"| optimum | {opt.x[0]} | {opt.x[1]} | {fmt(opt.best)} |")
    by_x = dict(zip(xs, points, strict=True))
    if paper in by_x:
        found.table.append(f"| paper's optimum | {paper[0]} | {paper[1]} | {fmt(_estimate(by_x[paper]))} |")
    equal = optimum(*zip(*[(x, _estimate(p)) for x, p in by_x.items() if x[0] == x[1]], strict=True))
    found.table.append(f"| best k_s = k_f | {equal.x[0]} | {equal.x[1]} | {fmt(equal.best)} |")
    found.marks["optimum"] = opt.x
    found.claims.append(
        Claim(
            f"The optimum is at k_s = k_f = {paper[0]}.",
            SUPPORTED if opt.x == paper else (PARTLY if paper in opt.near else NOT_SUPPORTED),
            f"optimum (k_s, k_f) = {opt.x}, Xi {fmt(opt.best)}; {paper} "
            + ("is" if paper in opt.near else "is not")
            + f" within noise of it ({len(opt.near)} grid points are)",
        )
    )
    beats = exceeds(opt.best, equal.best)
    found.claims.append(
        Claim(
            "No differentiated strategy (k_s != k_f) beats the best common k.",
            NOT_SUPPORTED if beats else SUPPORTED,
            f"best overall {opt.x}: {fmt(opt.best)}; best with k_s = k_f {equal.x}: {fmt(equal.best)}"
            + (" (beyond noise)" if beats else " (not beyond noise)"),
        )
    )
    return found


CHECKS: dict[str, Callable[[list[dict]], Findings]] = {
    "k-sweep": check_k_sweep,
    "memory": check_memory,
    "fast-proportion": check_fast_proportion,
    "density": check_density,
    "memory-speed": check_memory_speed,
    "split-k": check_split_k,
}

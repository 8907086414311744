"""The confirmatory verdicts as a markdown table and as JSON (the report's summary and forest plot read the JSON)."""

import json
import math
import textwrap
from collections.abc import Sequence
from pathlib import Path

from bob_sim.experiments.claims import Verdict
from bob_sim.experiments.confirmatory.paper import Result, percent
from bob_sim.experiments.statistics import LEVEL

VERDICTS = "verdicts.json"


def deciding_text(result: Result) -> str:
    """The deciding test: its label, its effect with the interval and its threshold."""
    test = result.deciding
    side = "<" if test.upper else ">"
    return f"{test.label}: {percent(test.effect)} ({side} {percent_threshold(test.threshold)})"


def percent_threshold(threshold: float) -> str:
    return f"{100 * (math.exp(threshold) - 1):+.1f}%"


def table(results: Sequence[Result]) -> list[str]:
    header = ["id", "figure", "the paper's claim", "verdict", "deciding test: effect [95% CI] (threshold)", "tests",
              "numbers"]  # fmt: skip
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for r in results:
        lines.append(f"| {r.id} | {r.figure} | {r.statement} | **{r.verdict}** | {deciding_text(r)} | {r.tally} | "
                     f"{r.numbers} |")  # fmt: skip
    return lines


def tallies(results: Sequence[Result]) -> dict[str, int]:
    return {v.value: sum(r.verdict is v for r in results) for v in Verdict}


def records(results: Sequence[Result]) -> list[dict]:
    """Each claim with its verdict and its deciding test (effect, interval, threshold, side), for plots."""
    out = []
    for r in results:
        test = r.deciding
        low, high = test.effect.interval(LEVEL)
        out.append({"id": r.id, "figure": r.figure, "statement": r.statement, "verdict": r.verdict.value,
                    "test": test.label, "effect": test.effect.value, "low": low, "high": high,
                    "threshold": test.threshold, "upper": test.upper, "tally": r.tally,
                    "numbers": r.numbers})  # fmt: skip
    return out


def write(path: Path, results: Sequence[Result], about: dict) -> None:
    """The verdicts as JSON: what produced them (`about`: rows, seed, versions, lost runs) and every claim."""
    path.parent.mkdir(parents=True, exist_ok=True)
    payload = {**about, "tallies": tallies(results), "claims": records(results)}
    path.write_text(json.dumps(payload, indent=1, default=float) + "\n")


def section(results: Sequence[Result], with_lost: Sequence[Result], about: dict) -> str:
    """The report's confirmatory section: what ran, every claim's verdict and tests, and the claims whose verdict
    changes when the lost runs are kept (the secondary estimand)."""
    changed = [(a, b) for a, b in zip(results, with_lost, strict=True) if a.verdict != b.verdict]
    counts = tallies(results)
    lines = [
        "## confirmatory: the paper's claims, pre-registered",
        "",
        textwrap.fill(
            f"The run fixed in [PREREGISTRATION.md](PREREGISTRATION.md), analysed once: {about['runs']:,} runs of "
            f"400,000 steps (`data/confirmatory/`), seed {', '.join(map(str, about['seeds']))}, code version "
            f"{', '.join(about['versions'])}, {about['cpu_s'] / 3600:.1f} core-hours of CPU in the rows. "
            f"{about['lost']} runs were lost (Xi below 3/4 of their configuration's median) and are left out of the "
            "means; the count of each claim's tests that hold, go against it or stay undecided is in the tests "
            "column. Effects are relative (log ratios shown as percentages).",
            120,
        ),
        "",
        *table(results),
        "",
        f"Tally: {', '.join(f'{n} {v}' for v, n in counts.items())}.",
        "",
        textwrap.fill(
            "With the lost runs kept in the means: "
            + (
                "; ".join(f"{a.id} {a.verdict} -> {b.verdict}" for a, b in changed)
                if changed
                else "no verdict changes."
            ),
            120,
        ),
        f"<!-- verdicts: {json.dumps(counts)} -->",
        "",
    ]
    return "\n".join(lines)

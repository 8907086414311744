"""The confirmatory verdicts as a markdown table and as JSON (the report's summary and forest plot read the JSON)."""

import json
import math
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

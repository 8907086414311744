"""REPORT.md: a header (mode, seed, code version, the regenerating command), one section per experiment,
and the full-fidelity cost extrapolated from the measured run times.

Sections are delimited by HTML comments, so regenerating one figure replaces its section and keeps the
others. Each section carries its own mode, steps and replicas, and a machine-readable cost line.
"""

import json
import re
from dataclasses import dataclass
from pathlib import Path

from bob_sim.experiments.claims import Findings
from bob_sim.experiments.figures import EXPERIMENTS, Experiment, Settings

REPORT = "REPORT.md"
BENCH = "full-cost.json"  # written by scripts/bench_reproduce.py into the report directory
SECTION = re.compile(r"<!-- section: (?P<name>[\w-]+) -->\n(?P<body>.*?)(?=<!-- section: |<!-- end -->)", re.S)
COST = re.compile(r"<!-- cost: (?P<json>\{.*?\}) -->")


@dataclass(frozen=True)
class RunInfo:
    """What the header states about the invocation that last wrote the report."""

    mode: str
    seed: int
    version: str
    command: str
    generated: str
    workers: str
    load: float  # the 1-minute load average when the invocation started
    cores: int


@dataclass(frozen=True)
class Timing:
    """How long an experiment took: wall seconds, and core-seconds of simulation over its runs."""

    wall_s: float
    core_s: float
    runs: int
    steps: int
    workers: int


def grid_text(settings: Settings, keys: tuple[str, ...]) -> str:
    values = {k: sorted({p[k] for p in settings.points}) for k in keys}
    return "; ".join(f"{k} in {_list(v)}" for k, v in values.items())


def _list(values: list) -> str:
    if len(values) > 8 and all(isinstance(v, int) for v in values) and values == list(range(values[0], values[-1] + 1)):
        return f"{values[0]}..{values[-1]}"
    return "{" + ", ".join(str(v) for v in values) + "}"


def full_core_seconds(experiment: Experiment, timing: Timing) -> float:
    """Core-seconds the full settings would take at this run's measured cost per step."""
    per_step = timing.core_s / (timing.runs * timing.steps)
    full = experiment.full
    return per_step * len(full.points) * full.replicas * full.steps


def section(experiment: Experiment, mode: str, found: Findings, timing: Timing, seed: int) -> str:
    settings = experiment.settings(mode == "quick")
    fixed = ", ".join(f"{k} = {v}" for k, v in experiment.overrides.items())
    cost = {
        "full_core_s": full_core_seconds(experiment, timing),
        "core_s": timing.core_s,
        "wall_s": timing.wall_s,
        "runs": timing.runs,
        "steps": timing.steps,
        "workers": timing.workers,
    }
    lines = [
        f"## {experiment.name}: {experiment.title}",
        "",
        f"Mode **{mode}**: {len(settings.points)} points x {settings.replicas} replicas, {settings.steps:,} steps per "
        f"run, seed {seed}, scenario `{experiment.scenario}` with {fixed or 'no changes'}. "
        f"Grid: {grid_text(settings, experiment.keys)}.",
        "",
        f"![{experiment.name}](figures/{experiment.name}.png)",
        "",
        f"Points (mean ± standard error over replicas): [figures/{experiment.name}.csv](figures/{experiment.name}.csv)",
        "",
        *found.table,
        "",
        "| claim of the paper | reproduction | numbers |",
        "|---|---|---|",
        *(f"| {c.text} | **{c.verdict}** | {c.numbers} |" for c in found.claims),
        "",
        f"Measured: {timing.wall_s:.0f} s wall (summed over resumed invocations) on {timing.workers} workers, "
        f"{timing.core_s:.0f} core-s of simulation "
        f"over {timing.runs} runs ({1e6 * timing.core_s / (timing.runs * timing.steps):.1f} µs per step). "
        f"The full settings ({len(experiment.full.points)} points x {experiment.full.replicas} replicas x "
        f"{experiment.full.steps:,} steps) would take about {cost['full_core_s'] / 3600:.1f} core-hours.",
        f"<!-- cost: {json.dumps(cost)} -->",
        "",
    ]
    return "\n".join(lines)


def header(info: RunInfo) -> str:
    return "\n".join(
        [
            "# Reproducing Kwa et al., heterogeneous swarms tracking evasive targets",
            "",
            f"Regenerate this report with: `{info.command}`",
            "",
            f"- Mode of the last invocation: **{info.mode}** (each section states its own steps and replicas; "
            "the paper runs 400,000 steps per point)",
            f"- Seed: {info.seed} (replica r of every point uses the run key of (seed, r))",
            f"- Code version: {info.version}",
            f"- Generated: {info.generated} on {info.workers}",
            f"- Load average when started: {info.load:.1f} on {info.cores} cores"
            + (
                "; other work shared the machine, so the measured times are pessimistic"
                if info.load > info.cores / 2
                else ""
            ),
            "- Verdicts: a difference counts when it exceeds two combined standard errors; a trend is a Spearman rank "
            "correlation >= 0.8; a density boundary agrees within a factor of 2. With few replicas and short runs "
            "(quick mode) optima are noisy: the tables give every grid value within noise of each optimum.",
            "",
        ]
    )


def cost_section(sections: dict[str, str], bench: dict | None) -> str:
    costs = {n: json.loads(m["json"]) for n, body in sections.items() if (m := COST.search(body))}
    total = sum(c["full_core_s"] for c in costs.values())
    lines = [
        "## Full-fidelity cost",
        "",
        "Extrapolated from the per-step cost measured in the runs above (one run is one task; tasks are "
        "independent, so wall time is core time divided by the number of Dask workers, as long as there are "
        "more tasks than workers):",
        "",
        "| experiment | full-settings core-hours | wall hours, 2 workers | 8 workers | 32 workers (a core each) |",
        "|---|---|---|---|---|",
        *(
            f"| {n} | {c['full_core_s'] / 3600:.1f} | {c['full_core_s'] / 7200:.1f} | {c['full_core_s'] / 28800:.2f} "
            f"| {c['full_core_s'] / 115200:.2f} |"
            for n, c in costs.items()
        ),
        f"| **all** | {total / 3600:.1f} | {total / 7200:.1f} | {total / 28800:.2f} | {total / 115200:.2f} |",
        "",
        f"The sections above took {sum(c['wall_s'] for c in costs.values()) / 60:.1f} min of wall time in all "
        f"({sum(c['core_s'] for c in costs.values()) / 60:.1f} core-min of simulation).",
        "",
    ]
    if bench:
        lines += [
            f"Measured by `{bench['command']}` (code {bench['version']}, {bench['when']}):",
            "",
            *bench["lines"],
            "",
        ]
    return "\n".join(lines)


def write_report(directory: Path, info: RunInfo, new_sections: dict[str, str]) -> Path:
    """Merge `new_sections` into the report in `directory` (keeping other experiments' sections)."""
    path = directory / REPORT
    sections = {}
    if path.exists():
        sections = {m["name"]: m["body"] for m in SECTION.finditer(path.read_text())}
    sections.update(new_sections)
    ordered = {e.name: sections[e.name] for e in EXPERIMENTS if e.name in sections}
    bench_path = directory / BENCH
    bench = json.loads(bench_path.read_text()) if bench_path.exists() else None
    body = "".join(f"<!-- section: {name} -->\n{text}" for name, text in ordered.items())
    path.write_text(header(info) + body + "<!-- end -->\n\n" + cost_section(ordered, bench))
    return path

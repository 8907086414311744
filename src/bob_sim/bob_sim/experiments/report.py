"""The reproduction report: a header (mode, seed, code version, the regenerating command, the methods), one
section per figure, and the full-fidelity cost extrapolated from the measured run times.

The full and the quick report live side by side in one directory: REPORT.md with figures/ (full mode) and
REPORT-quick.md with figures-quick/ (quick mode). Sections are delimited by HTML comments, so regenerating
one figure replaces its section and keeps the others. Each section carries its own mode, steps and
replicas, and a machine-readable cost line.
"""

import csv
import dataclasses
import json
import os
import re
import textwrap
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

from bob_sim.experiments import summary
from bob_sim.experiments.claims import NEGLIGIBLE, SAME, Claim, Findings, Verdict, table
from bob_sim.experiments.figure import FRESH_FIRST, Figure
from bob_sim.experiments.lost import FLOOR, LOST_SHARE, LostRun
from bob_sim.experiments.projection import FACTORS
from bob_sim.experiments.statistics import DRAWS, LEVEL

BENCH = "full-cost.json"  # written by scripts/bench_reproduce.py into the report directory
SECTION = re.compile(r"<!-- section: (?P<name>[\w-]+) -->\n(?P<body>.*?)(?=<!-- section: |<!-- end -->)", re.S)
COST = re.compile(r"<!-- cost: (?P<json>\{.*?\}) -->")
VERDICTS = re.compile(r"<!-- verdicts: (?P<json>\{.*?\}) -->")


def report_name(mode: str) -> str:
    """The report's file name in its directory: REPORT.md (full) or REPORT-quick.md."""
    return "REPORT.md" if mode == "full" else f"REPORT-{mode}.md"


def figures_name(mode: str) -> str:
    """The directory of the report's PNG and CSV files: figures (full) or figures-quick."""
    return "figures" if mode == "full" else f"figures-{mode}"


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
    """How long a figure took: wall seconds, and core-seconds of simulation over its runs (grid and fresh)."""

    wall_s: float
    core_s: float
    runs: int
    steps: int
    workers: int
    clock: str = "CPU"  # what core_s sums: each run's CPU time, or its wall time (inflated by other load)
    loads: tuple[float, ...] = ()  # the 1-minute load average at the start and end of each invocation that ran runs
    versions: tuple[str, ...] = ()  # the code versions of the rows


def grid_text(figure: Figure, quick: bool) -> str:
    points = figure.settings(quick).grid
    values = {
        key: sorted({p[i] for p in points}, key=lambda v: (v is None, v or 0)) for i, key in enumerate(figure.keys)
    }
    return "; ".join(f"{k} in {_list(v)}" for k, v in values.items())


def _none_last(value: object) -> tuple:
    return (value is None, value or 0)


def _list(values: list) -> str:
    if len(values) > 8 and all(isinstance(v, int) for v in values) and values == list(range(values[0], values[-1] + 1)):
        return f"{values[0]}..{values[-1]}"
    return "{" + ", ".join("none" if v is None else str(v) for v in values) + "}"


def section(
    figure: Figure,
    mode: str,
    found: Findings,
    timing: Timing,
    seed: int,
    held_out: int,
    lost: tuple[Sequence[LostRun], int],
    extra: Mapping[tuple, int] | None = None,
    fresh_extra: Mapping[tuple, int] | None = None,
) -> str:
    """The figure's section of the report; `lost` holds the lost runs and the number of distinct runs they are
    among; `extra` maps the grid points given more replicas (--at) to their count,
    `fresh_extra` the held-out cells given more fresh ones (--at-fresh). Long lists (those points, the lost runs)
    are left to the figure's CSV files; every paragraph is wrapped."""
    settings = figure.settings(mode == "quick")
    pictures = figures_name(mode)
    fixed = ", ".join(f"{k} = {v}" for k, v in figure.fixed.items())
    per_step = timing.core_s / (timing.runs * timing.steps)
    grid_runs, fresh_runs = figure.runs(quick=False)
    runs = grid_runs + fresh_runs
    cost = {"full_core_s": per_step * runs * figure.full.steps, "full_runs": runs, "core_s": timing.core_s,
            "wall_s": timing.wall_s, "runs": timing.runs, "steps": timing.steps, "workers": timing.workers,
            "clock": timing.clock}  # fmt: skip
    fresh = (
        f" The {held_out} held-out cells (the optima chosen on those replicas, and any named cell) ran again on "
        f"{settings.fresh} fresh replicas ({FRESH_FIRST}..{FRESH_FIRST + settings.fresh - 1}), on which they are "
        "valued."
        if held_out
        else ""
    ) + _extra_text(extra or {}, "grid points have more replicas", "--at")
    fresh += _extra_text(fresh_extra or {}, "held-out cells have more fresh replicas", "--at-fresh")
    measured = (
        f"Measured: {timing.wall_s:.0f} s wall (summed over the invocations that ran to their end; one stopped "
        f"midway records none) on {timing.workers} worker{'s' if timing.workers != 1 else ''}, "
        f"{timing.core_s:.0f} core-s of simulation over {timing.runs} runs ({1e6 * per_step:.1f} µs per step, "
        f"{timing.clock} time of the runs{_inflated(timing.clock)}). "
        f"The full settings ({len(figure.full.grid)} points x {figure.full.replicas} replicas, at most "
        f"{fresh_runs // figure.full.fresh} cells x {figure.full.fresh} fresh replicas: {runs:,} runs of "
        f"{figure.full.steps:,} steps) would take about {cost['full_core_s'] / 3600:.1f} core-hours."
        + (
            f" Load average on the machine at the start and end of the invocations that ran it: {min(timing.loads):.1f}"
            f" to {max(timing.loads):.1f} on {os.cpu_count()} cores."
            if timing.loads
            else ""
        )
        + f" Rows from code version {', '.join(timing.versions)}."
    )
    lines = [
        f"## {figure.name}: {figure.title}",
        "",
        wrap(
            f"Mode **{mode}**: {len(settings.grid)} points x {settings.replicas} replicas "
            f"(0..{settings.replicas - 1}), {settings.steps:,} steps per run, seed {seed}, scenario "
            f"`{figure.scenario}` with {fixed or 'no changes'}. Grid: {grid_text(figure, mode == 'quick')}.{fresh}"
        ),
        "",
        f"![{figure.name}]({pictures}/{figure.name}.png)",
        "",
        wrap(
            f"Points (mean, standard error and {LEVEL:.0%} interval over replicas; grid and fresh; each point's "
            f"replicas): [{pictures}/{figure.name}.csv]({pictures}/{figure.name}.csv)"
        ),
        "",
        *found.table,
        "",
        "| claim | verdict | numbers |",
        "|---|---|---|",
        *(f"| {c.text} | **{c.verdict}** | {c.numbers} |" for c in found.claims),
        "",
        *([*found.details, ""] if found.details else []),
        wrap(lost_text(figure, *lost)),
        "",
        wrap(measured),
        f"<!-- cost: {json.dumps(cost)} -->",
        f"<!-- verdicts: {json.dumps({v.value: sum(c.verdict is v for c in found.claims) for v in Verdict})} -->",
        f"<!-- claims: {json.dumps([claim_record(c) for c in found.claims])} -->",
        "",
    ]
    return "\n".join(lines)


def wrap(text: str, width: int = 120) -> str:
    """A paragraph broken into lines of at most `width` characters (markdown renders it as one paragraph)."""
    return textwrap.fill(text, width, break_long_words=False, break_on_hyphens=False)


def claim_record(claim: Claim) -> dict:
    """A claim's verdict and its deciding test (its quantity, 95% interval and label), for the summary's plot."""
    test = claim.deciding
    record = {"text": claim.text, "verdict": claim.verdict.value, "negated": claim.negated}
    if test is not None:
        low, high = test.quantity.interval(LEVEL)
        record |= {"test": test.label, "value": test.quantity.value, "low": low, "high": high}
    return record


def _extra_text(extra: Mapping[tuple, int], what: str, option: str) -> str:
    if not extra:
        return ""
    return (
        f" {len(extra)} {what} (`{option}`; their counts are the CSV's `replicas` column), chosen because tests on "
        f"them were undecided: a second look at chosen points, which the {LEVEL:.0%} rule does not correct for."
    )


def lost_text(figure: Figure, lost: Sequence[LostRun], runs: int) -> str:
    """How many runs were lost, and where they are listed."""
    text = (
        f"Lost runs (Xi below {LOST_SHARE:g} of the median of its point's replicas, at points above Xi = {FLOOR:g}; "
        f"see [LOST-RUNS.md](LOST-RUNS.md)): {len(lost) or 'none'} of {runs:,}"
    )
    return text + (f", listed in `{figure.name}-lost.csv` beside the points." if lost else ".")


def write_lost(path: Path, figure: Figure, lost: Sequence[LostRun]) -> None:
    """The lost runs as CSV: the point's values, the replica, its Xi and its point's median Xi."""
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow([*figure.keys, "replica", "xi", "median_xi"])
        for run in lost:
            writer.writerow([*(run.row[k] for k in figure.keys), run.row["replica"], run.row["xi"], run.median])


def _inflated(clock: str) -> str:
    return "" if clock == "CPU" else ": other load on the machine inflates it, and the extrapolation with it"


def header(info: RunInfo) -> str:
    """How the report was last written: the command, mode, seed, code version and the machine's load."""
    other = "REPORT-quick.md (quick mode)" if info.mode == "full" else "REPORT.md (full fidelity)"
    busy = (
        "; other work shared the machine, so the measured times are pessimistic" if info.load > info.cores / 2 else ""
    )
    return "\n".join(
        [
            "## How this report was made",
            "",
            wrap(
                f"Last written by: `{info.command}`. Each section is regenerated by the same command with its own "
                "`--figure` and `--resume` (over complete rows that only re-analyses them); the rows are in `data/` "
                "([data.md](data.md))."
            ),
            "",
            f"- Mode of the last invocation: **{info.mode}** (each section states its own steps and replicas; "
            f"the paper runs 400,000 steps per point). The other mode's report is {other}.",
            f"- Seed: {info.seed} (replica r of every point uses the run key of (seed, r))",
            f"- Code version: {info.version}",
            f"- Generated: {info.generated} on {info.workers}",
            f"- Load average when started: {info.load:.1f} on {info.cores} cores{busy}",
            f"<!-- run: {json.dumps(dataclasses.asdict(info))} -->",
            "",
            METHODS,
            "",
        ]
    )


TITLE = "# Reproducing Kwa et al., heterogeneous swarms tracking evasive targets\n\n"
RUN = re.compile(r"<!-- run: (?P<json>\{.*?\}) -->")
EXTRA_SECTIONS = ("factorial", "composition")  # written by their own commands, after the figures


def report_order(figures: Sequence[str]) -> list[str]:
    """The order of the report's sections: the confirmatory test, the figures, then the further studies."""
    return ["confirmatory", *figures, *EXTRA_SECTIONS]


_MULTIPLES = ", ".join(f"{f}x" for f in FACTORS[:-1]) + f" or {FACTORS[-1]}x"

METHODS = f"""### How the verdicts are reached

- **Intervals.** Each replica's Xi or Theta is the time average of one independent run. A point's mean has a
  Student-t {LEVEL:.0%} interval over its replicas (n - 1 degrees of freedom); a difference or other linear
  combination of points has Welch-Satterthwaite degrees of freedom. Where an optimum or a phase boundary lies,
  and Theta at the optimum (which moves with it), get percentile intervals from a parametric bootstrap over
  replicas: {DRAWS:,} redraws of every point's mean as mean + SE * t(n - 1), each redraw with its own optimum.
  Each point draws from its own random stream, keyed by its curve and x, so more replicas at one point leave
  every other point's redraws as they were.
  (Resampling 3 replicas with replacement would make a {LEVEL:.0%} interval the range of the three values, which
  holds the mean only 75% of the time.)
- **Choosing and valuing.** Every optimum (k*, the best t_mem, the best split-k cells) is chosen on the grid's
  replicas and valued on fresh replicas numbered from {FRESH_FIRST}, whose random keys no grid run uses. The
  best of many noisy cells is biased upward; the tables give both values, so the bias can be seen.
- **Verdicts.** A claim is a set of tests "quantity > 0". **Supported**: every test's {LEVEL:.0%} interval lies
  above 0 (an intersection-union test: the claim errs at most {1 - LEVEL:.0%} of the time). **Not supported**:
  some test's interval at the family level 1 - {1 - LEVEL:.2f}/m (Bonferroni over the claim's m tests) lies
  below 0, or inside the band of negligible differences (±{NEGLIGIBLE:g} in Xi or Theta). **Undecided**:
  neither; more replicas or longer runs may decide. A claim that two values are the same, or that one
  matches another, states its tolerance (±{SAME:g} for Xi or Theta) and is tested by two one-sided tests.
- **What more replicas would decide.** An undecided claim's numbers end with its check run again as if every
  point had {_MULTIPLES} its replicas, each mean and replica spread kept as measured: the first multiple that
  decides it and how, or "still undecided at {FACTORS[-1]}x" where the measured difference sits at the tolerance
  and no affordable sweep decides it. A planning figure, not a verdict: new replicas move the means, most where
  a lost run sits."""


def glance(counts: dict[str, dict[str, int]]) -> str:
    """A table of how many claims of each section got each verdict."""
    kinds = [v.value for v in Verdict]
    rows = [[name, *(c.get(k, 0) for k in kinds)] for name, c in counts.items()]
    total = ["**all**", *(sum(c.get(k, 0) for c in counts.values()) for k in kinds)]
    return "\n".join(["### Verdicts at a glance", "", *table(["section", *kinds], [*rows, total]), ""]) + "\n"


def cost_section(costs: dict[str, dict], bench: dict | None) -> str:
    total = sum(c["full_core_s"] for c in costs.values())
    runs = sum(c["full_runs"] for c in costs.values())

    def hours(core_s: float) -> Iterable[str]:
        return (f"{core_s / 3600:.1f}", *(f"{core_s / 3600 / w:.2f}" for w in (2, 8, 32)))

    lines = [
        "## Full-fidelity cost",
        "",
        wrap(
            "Extrapolated from the per-step cost measured in the runs above, by each run's CPU time or, where the "
            "rows do not record it, by its wall time, which other load on the machine inflates (one run is one "
            "task; tasks are independent, so wall time is core time divided by the number of Dask workers, as long "
            "as there are more tasks than workers):"
        ),
        "",
        "| figure | full runs, at most | core-hours | wall h, 2 workers | 8 workers | 32 workers | timed by |",
        "|---|---|---|---|---|---|---|",
        *(
            f"| {n} | {c['full_runs']:,} | " + " | ".join(hours(c["full_core_s"])) + f" | {c.get('clock', 'wall')} |"
            for n, c in costs.items()
        ),
        f"| **all** | {runs:,} | " + " | ".join(hours(total)) + " | |",
        "",
        f"The sections above took {sum(c['wall_s'] for c in costs.values()) / 60:.1f} min of wall time in all "
        f"({sum(c['core_s'] for c in costs.values()) / 60:.1f} core-min of simulation over "
        f"{sum(c['runs'] for c in costs.values()):,} runs).",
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


def write_report(directory: Path, info: RunInfo | None, order: list[str], new_sections: dict[str, str]) -> Path:
    """Merge `new_sections` into the mode's report in `directory` (keeping other sections, in `order`), and write
    the summary (full mode) and its forest plot. Without `info` the header keeps the last invocation's."""
    path = directory / report_name(info.mode if info else "full")
    sections, old = {}, ""
    if path.exists():
        old = path.read_text()
        sections = {m["name"]: m["body"] for m in SECTION.finditer(old)}
    if info is None:
        stored = RUN.search(old)
        if stored is None:
            raise ValueError(f"{path} has no record of how it was made: write it with bob-sim reproduce first")
        info = RunInfo(**json.loads(stored["json"]))
    sections.update(new_sections)
    ordered = {name: sections[name] for name in order if name in sections}
    costs = {n: json.loads(m["json"]) for n, body in ordered.items() if (m := COST.search(body))}
    verdicts = {n: json.loads(m["json"]) for n, body in ordered.items() if (m := VERDICTS.search(body))}
    bench_path = directory / BENCH
    bench = json.loads(bench_path.read_text()) if bench_path.exists() else None
    body = "".join(f"<!-- section: {name} -->\n{text}" for name, text in ordered.items())
    path.parent.mkdir(parents=True, exist_ok=True)
    top = ""
    if info.mode == "full":
        pictures = directory / figures_name(info.mode)
        claims = summary.section_claims(ordered)
        confirmatory, same = (_json(pictures / name) for name in (CONFIRMATORY, CONFIRMATORY_EXPLORATORY))
        summary.forest(claims, confirmatory, same, pictures / "forest.png")
        top = summary.summary(claims, confirmatory, same, figures_name(info.mode)) + "\n"
    text = TITLE + top + header(info) + glance(verdicts) + body + "<!-- end -->\n\n" + cost_section(costs, bench)
    path.write_text(text)
    return path


CONFIRMATORY = "confirmatory.json"  # the confirmatory verdicts (bob-sim confirm analyse --report)
CONFIRMATORY_EXPLORATORY = "confirmatory-exploratory.json"  # the same tests on the exploratory rows


def _json(path: Path) -> dict | None:
    return json.loads(path.read_text()) if path.exists() else None

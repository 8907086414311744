"""The report's one-page summary: the paper's claims (confirmatory and exploratory verdicts side by side), the
project's own findings apart, separate tallies, and the headline forest plot of every claim's deciding effect.

It reads what the other parts wrote: each figure section's claims (`<!-- claims: [...] -->`), and the
confirmatory verdicts (`bob-sim confirm analyse --json`) on the confirmatory rows and on the exploratory ones.
"""

import json
import math
import re
import textwrap
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
from matplotlib.ticker import NullLocator

from bob_sim.experiments import plots
from bob_sim.experiments.claims import Verdict

CLAIMS = re.compile(r"<!-- claims: (?P<json>\[.*?\]) -->")
# Each paper claim of the confirmatory test (its id) and the exploratory report's claim it restates.
EXPLORATORY = {
    **{f"P{i + 1}": ("k-sweep", i) for i in range(7)},
    "P8": ("theta-xi", 0), "P9": ("theta-xi", 1),
    **{f"P{10 + i}": ("memory", i) for i in range(4)},
    "P14": ("memory-speed", 0),
    "P15": ("fast-proportion", 0), "P16": ("fast-proportion", 1), "P17": ("fast-proportion", 2),
    **{f"P{18 + i}": ("density", i) for i in range(6)},
    "P24": ("split-k", 0), "P25": ("split-k", 1),
}  # fmt: skip
SHORT = {  # a few words per paper claim, for the plot
    "P1": "an optimum k* exists", "P2": "k* falls with fast agents", "P3": "k* falls as J grows",
    "P4": "fast swarm better at every k", "P5": "Xi falls with J at every k", "P6": "Theta rises with k",
    "P7": "Theta rises with J at every k", "P8": "Theta* the same for every J", "P9": "k* falls as J grows (15 fast)",
    "P10": "no memory: Xi(0) < half the best", "P11": "half the gain by t_mem = 5", "P12": "long memory degrades Xi",
    "P13": "Theta rises with t_mem", "P14": "t_mem* does not change with v_max",
    "P15": "Xi, Theta rise with fast agents",
    "P16": "k* 15 -> 10 with 45 fast", "P17": "Theta* rises with fast agents", "P18": "low phase below 0.03",
    "P19": "low boundary at 0.03", "P20": "saturated above 1", "P21": "saturation boundary at 1",
    "P22": "smaller fast swarms match (arena)", "P23": "smaller fast swarms match (density)",
    "P24": "split-k optimum at (10, 10)", "P25": "no differentiated k beats common k",
}  # fmt: skip
PROJECT = ("sea", "sea-k", "adaptive")  # the sections of the project's own findings
VERDICT_COLOURS = {"supported": "tab:green", "not supported": "tab:red", "undecided": "tab:orange"}


def section_claims(sections: Mapping[str, str]) -> dict[str, list[dict]]:
    """Each section's claims, as its `<!-- claims -->` comment records them."""
    return {name: json.loads(m["json"]) for name, body in sections.items() if (m := CLAIMS.search(body))}


def _tally(verdicts: Sequence[str]) -> str:
    return ", ".join(f"{sum(v == kind.value for v in verdicts)} {kind.value}" for kind in Verdict)


def _pct(log_ratio: float) -> str:
    if math.isinf(log_ratio):
        return "+inf" if log_ratio > 0 else "-100%"
    return f"{100 * (math.exp(log_ratio) - 1):+.1f}%"


def effect_text(record: Mapping) -> str:
    """A confirmatory claim's deciding effect: '+12.3% [+10.1%, +14.6%] (> +2.0%)'."""
    side = "<" if record["upper"] else ">"
    interval = f"[{_pct(record['low'])}, {_pct(record['high'])}]"
    return f"{_pct(record['effect'])} {interval} ({side} {_pct(record['threshold'])})"


def why(record: Mapping) -> str:
    """One line: the test that decides the confirmatory verdict, and how."""
    beyond = record["effect"] < record["threshold"] if record["upper"] else record["effect"] > record["threshold"]
    if record["verdict"] == "supported":
        return f"every test clears its threshold; the closest: {record['test']}"
    if record["verdict"] == "not supported":
        return f"{record['test']}: the effect is on the wrong side of its threshold"
    return f"{record['test']}: the interval straddles the threshold ({'beyond' if beyond else 'short of'} it)"


def paper_table(confirmatory: Mapping | None, same: Mapping | None, claims: Mapping[str, list[dict]]) -> list[str]:
    """The paper's claims: the confirmatory verdict and effect, the same tests on the exploratory rows, and the
    exploratory report's verdict (its own rules)."""
    header = ["", "the paper's claim", "confirmatory verdict", "deciding effect [95% CI] (threshold)",
              "same tests, exploratory rows", "exploratory report", "why (confirmatory)"]  # fmt: skip
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    mine = {c["id"]: c for c in confirmatory["claims"]} if confirmatory else {}
    theirs = {c["id"]: c for c in same["claims"]} if same else {}
    for cid, (figure, index) in EXPLORATORY.items():
        found = claims.get(figure, [])
        report = found[index]["verdict"] if index < len(found) else "-"
        record = mine.get(cid)
        statement = (record or theirs.get(cid) or {}).get("statement", SHORT[cid])
        cells = [f"**{record['verdict']}**", effect_text(record), why(record)] if record else ["not run yet", "", ""]
        lines.append(f"| {cid} | {statement} | {cells[0]} | {cells[1]} | "
                     f"{theirs[cid]['verdict'] if cid in theirs else '-'} | {report} | {cells[2]} |")  # fmt: skip
    return lines


def differences(confirmatory: Mapping | None, same: Mapping | None, claims: Mapping[str, list[dict]]) -> list[str]:
    """Where the confirmatory verdict differs from the exploratory report's, and which change explains it: the
    tests (the same tests on the exploratory rows agree with the confirmatory verdict) or the runs (they do not)."""
    if not confirmatory:
        return []
    theirs = {c["id"]: c["verdict"] for c in same["claims"]} if same else {}
    lines = []
    for record in confirmatory["claims"]:
        figure, index = EXPLORATORY[record["id"]]
        found = claims.get(figure, [])
        report = found[index]["verdict"] if index < len(found) else None
        if report is None or report == record["verdict"]:
            continue
        cause = (
            "the pre-registered tests (on the exploratory rows they give the same verdict)"
            if theirs.get(record["id"]) == record["verdict"]
            else f"the runs (the same tests on the exploratory rows give {theirs.get(record['id'], '-')})"
        )
        lines.append(f"- {record['id']} ({SHORT[record['id']]}): {report} in the exploratory report, "
                     f"{record['verdict']} here; the difference comes from {cause}.")  # fmt: skip
    return lines


def project_table(claims: Mapping[str, list[dict]]) -> list[str]:
    lines = ["| section | the project's claim | verdict | deciding test: quantity [95% CI] (> 0 supports) |",
             "|---|---|---|---|"]  # fmt: skip
    for name in PROJECT:
        for c in claims.get(name, []):
            test = f"{c['test']}: {c['value']:.3g} [{c['low']:.3g}, {c['high']:.3g}]" if "test" in c else ""
            lines.append(f"| {name} | {c['text']} | **{c['verdict']}** | {test} |")
    return lines


def summary(claims: Mapping[str, list[dict]], confirmatory: Mapping | None, same: Mapping | None,
            figures: str, notes: Sequence[str] = ()) -> str:  # fmt: skip
    """The summary section's markdown (the forest plot is figures/forest.png, drawn by `forest`)."""
    paper_verdicts = [c["verdict"] for c in confirmatory["claims"]] if confirmatory else []
    report_verdicts = [claims[f][i]["verdict"] for f, i in EXPLORATORY.values() if i < len(claims.get(f, []))]
    project_verdicts = [c["verdict"] for name in PROJECT for c in claims.get(name, [])]
    status = (
        f"the confirmatory run (seed {', '.join(map(str, confirmatory['seeds']))}, code "
        f"{', '.join(confirmatory['versions'])}, {confirmatory['runs']:,} runs of 400,000 steps, "
        f"{confirmatory['lost']} of them lost and left out of the means): {_tally(paper_verdicts)}"
        if confirmatory
        else "the confirmatory run has not finished; its verdicts are not in yet"
    )
    lines = [
        "## Summary",
        "",
        textwrap.fill(
            "The paper's 25 claims were tested twice: on the exploratory runs of this report (seed 0, looked at "
            "several times as replicas were added), and by a confirmatory run pre-registered before it ran "
            "([PREREGISTRATION.md](PREREGISTRATION.md): new seed, fixed estimands, relative thresholds, one look). "
            "The project's own findings (a sea that is not ideal, adaptive k) are exploratory and counted apart.",
            120,
        ),
        "",
        f"- **The paper's claims**, {status}.",
        f"- The exploratory report's verdicts on the same 25 claims (its own rules): {_tally(report_verdicts)}.",
        f"- **The project's own findings** (exploratory): {_tally(project_verdicts)} of {len(project_verdicts)}.",
        *notes,
        "",
        f"![every claim's deciding effect against its threshold]({figures}/forest.png)",
        "",
        "### The paper's claims",
        "",
        *paper_table(confirmatory, same, claims),
        "",
    ]
    changed = differences(confirmatory, same, claims)
    if changed:
        lines += ["Where the confirmatory and the exploratory verdicts differ:", "", *changed, ""]
    lines += ["### The project's own findings (exploratory)", "", *project_table(claims), ""]
    return "\n".join(lines)


def forest(claims: Mapping[str, list[dict]], confirmatory: Mapping | None, same: Mapping | None, path: Path) -> None:
    """Left: each paper claim's deciding effect, as its margin beyond the threshold (log ratio; > 0 supports the
    claim), confirmatory (filled) and the same test on the exploratory rows (open). Right: each of the project's
    claims' deciding test (its quantity; > 0 supports it)."""
    figure, (paper_ax, project_ax) = plots.canvas(2, "Every claim's deciding test against its threshold (95% CI)",
                                                  width=6.5, height=8.0)  # fmt: skip
    rows = list(EXPLORATORY)
    for offset, source, filled in ((-0.15, confirmatory, True), (0.15, same, False)):
        if not source:
            continue
        found = {c["id"]: c for c in source["claims"]}
        for y, cid in enumerate(rows):
            if cid in found:
                _row(paper_ax, len(rows) - 1 - y + offset, *_margins(found[cid]), found[cid]["verdict"], filled, 2.3)
    paper_ax.set_yticks(range(len(rows)), [f"{cid} {SHORT[cid]}" for cid in reversed(rows)], fontsize=7)
    _symlog(paper_ax, 0.05, (-1.0, -0.2, -0.05, 0.0, 0.05, 0.2, 1.0), (-1.2, 2.5))
    paper_ax.set(xlabel="margin beyond the threshold (log ratio; > 0 supports)",
                 title="the paper's claims: ● confirmatory, ○ exploratory rows")  # fmt: skip
    project = [(name, c) for name in PROJECT for c in claims.get(name, []) if "test" in c]
    for y, (_, c) in enumerate(project):
        _row(project_ax, len(project) - 1 - y, c["value"], c["low"], c["high"], c["verdict"], True)
    project_ax.set_yticks(range(len(project)), [_label(n, c["text"]) for n, c in reversed(project)], fontsize=6)
    _symlog(project_ax, 0.01, (-10.0, -1.0, -0.1, -0.01, 0.0, 0.01, 0.1, 1.0), None)
    project_ax.set(xlabel="the deciding test's quantity (> 0 supports)", title="the project's claims (exploratory)")
    for ax in (paper_ax, project_ax):
        ax.axvline(0, color="black", linewidth=0.8)
        ax.grid(axis="x", alpha=0.3)
        ax.title.set_fontsize(9)
    plots.save(figure, path)


def _symlog(ax, linear: float, ticks: Sequence[float], limits: tuple[float, float] | None) -> None:
    """A symmetric log axis, linear within +-`linear`, with the given ticks written as plain numbers."""
    ax.set_xscale("symlog", linthresh=linear)
    if limits:
        ax.set_xlim(*limits)
    ax.set_xticks(list(ticks), [f"{t:g}" for t in ticks], fontsize=7)
    ax.xaxis.set_minor_locator(NullLocator())


def _margins(record: Mapping) -> tuple[float, float, float]:
    """A confirmatory test as (margin, low, high) beyond its threshold in the claim's direction."""
    values = np.array([record["effect"], record["low"], record["high"]]) - record["threshold"]
    if record["upper"]:
        values = -values[[0, 2, 1]]
    return float(values[0]), float(values[1]), float(values[2])


def _row(ax, y: float, value: float, low: float, high: float, verdict: str, filled: bool, limit: float = 1e6) -> None:
    """One test: its interval and value, a value beyond `limit` (infinite, say) as an arrow head at the limit."""
    colour = VERDICT_COLOURS[verdict]
    beyond = abs(value) > limit
    value, low, high = (float(np.clip(v, -limit, limit)) for v in (value, low, high))
    ax.plot([low, high], [y, y], color=colour, linewidth=1.5)
    marker = (">" if value > 0 else "<") if beyond else "o"
    ax.plot([value], [y], marker=marker, markersize=5, color=colour, markerfacecolor=colour if filled else "white")


def _label(section: str, text: str, width: int = 48) -> str:
    short = text if len(text) <= width else text[: width - 1] + "…"
    return f"{section}: {short}"

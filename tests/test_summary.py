"""The report's summary: the paper's claims with confirmatory and exploratory verdicts side by side, the project's
claims apart, separate tallies, the reason a verdict changed, and the forest plot."""

from pathlib import Path

from bob_sim.experiments import summary

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def _report_claims() -> dict[str, list[dict]]:
    """The exploratory report's claims: each paper claim 'supported' but P6 'not supported' and P17 'undecided'."""
    claims: dict[str, list[dict]] = {}
    for cid, (figure, index) in summary.EXPLORATORY.items():
        verdict = {"P6": "not supported", "P17": "undecided"}.get(cid, "supported")
        found = claims.setdefault(figure, [])
        while len(found) <= index:
            found.append({})
        found[index] = {"text": cid, "verdict": verdict, "test": "t", "value": 0.1, "low": 0.05, "high": 0.15}
    claims["sea"] = [{"text": "Xi falls", "verdict": "supported", "test": "a", "value": 0.2, "low": 0.1, "high": 0.3}]
    claims["adaptive"] = [{"text": "beats", "verdict": "not supported", "test": "b", "value": -0.1, "low": -0.2,
                           "high": -0.05}]  # fmt: skip
    return claims


def _verdicts(changed: dict[str, str]) -> dict:
    records = [{"id": cid, "statement": f"claim {cid}", "verdict": changed.get(cid, "supported"), "test": "x",
                "effect": 0.1, "low": 0.05, "high": 0.2, "threshold": 0.0198, "upper": False}
               for cid in summary.EXPLORATORY]  # fmt: skip
    return {"claims": records, "seeds": [33], "versions": ["0.1.0+gabc"], "runs": 3980, "lost": 12}


def test_the_summary_keeps_the_paper_and_the_project_apart_and_says_why_verdicts_differ(tmp_path: Path) -> None:
    claims = _report_claims()
    confirmatory = _verdicts({"P17": "supported", "P6": "supported"})  # P6 and P17 differ from the report
    same = _verdicts({"P17": "undecided"})  # on the exploratory rows the new tests turn P6, not P17
    text = summary.summary(claims, confirmatory, same, "figures")
    assert "**The paper's claims**, the confirmatory run (seed 33" in text
    assert "25 supported, 0 not supported, 0 undecided" in text
    assert "**The project's own findings** (exploratory): 1 supported, 1 not supported, 0 undecided of 2" in text
    assert "- P6 (Theta rises with k): not supported in the exploratory report, supported here; the difference comes " \
           "from the pre-registered tests" in text  # fmt: skip
    assert "- P17 (Theta* rises with fast agents): undecided in the exploratory report, supported here; the " \
           "difference comes from the runs" in text  # fmt: skip
    paper_rows = [line for line in text.splitlines() if line.startswith("| P")]
    assert len(paper_rows) == 25 and "| sea | Xi falls | **supported** |" in text
    summary.forest(claims, confirmatory, same, tmp_path / "forest.png")
    assert (tmp_path / "forest.png").read_bytes()[:8] == PNG_SIGNATURE


def test_without_a_confirmatory_run_the_summary_says_so() -> None:
    text = summary.summary(_report_claims(), None, None, "figures")
    assert "the confirmatory run has not finished" in text and text.count("not run yet") == 25

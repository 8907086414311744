"""The code version recorded in every result: package version plus the git commit when known."""

import subprocess
from functools import cache
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path


@cache
def code_version() -> str:
    """e.g. '0.1.0+g1a2b3c4' (or '...dirty' with uncommitted changes to the code: data/, where the rows of a
    long run accumulate, and docs/ do not count); the bare version outside git."""
    try:
        base = version("bob_sim")
    except PackageNotFoundError:
        base = "0.0.0"
    here = Path(__file__).resolve().parent
    try:
        commit = _git(here, "rev-parse", "--short=12", "HEAD")
        excluded = (":(exclude,top)docs", ":(exclude,top)data")
        dirty = bool(_git(here, "status", "--porcelain", "--untracked-files=no", "--", ":/", *excluded))
    except (OSError, subprocess.CalledProcessError):
        return base
    return f"{base}+g{commit}{'.dirty' if dirty else ''}"


def _git(where: Path, *args: str) -> str:
    done = subprocess.run(["git", "-C", str(where), *args], capture_output=True, text=True, check=True, timeout=10)
    return done.stdout.strip()

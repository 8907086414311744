"""The documentation site builds strictly, and no page sends a reader outside the repository."""

import os
import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_the_site_builds_with_no_warning(tmp_path: Path) -> None:
    """mkdocs.yml makes a broken link or anchor, a link outside docs/ and a page missing from the nav
    warnings, which --strict turns into a failed build."""
    done = subprocess.run(
        [sys.executable, "-m", "mkdocs", "build", "--strict", "--site-dir", str(tmp_path / "site")],
        cwd=ROOT, env={**os.environ, "NO_MKDOCS_2_WARNING": "1"}, capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    log = done.stdout + done.stderr
    assert done.returncode == 0 and "WARNING" not in log, log
    assert (tmp_path / "site" / "model" / "index.html").exists()


def test_the_strict_build_fails_on_a_broken_link_and_on_a_page_left_out_of_the_nav(tmp_path: Path) -> None:
    """The check above bites: the same configuration refuses a link that leads nowhere and a page that no
    reader can reach from the nav."""
    docs = tmp_path / "docs"
    docs.mkdir()
    (docs / "index.md").write_text("# Home\n\n[the model](model.md)\n")
    (docs / "orphan.md").write_text("# Orphan\n")
    config = (ROOT / "mkdocs.yml").read_text()
    config = config[: config.index("\nnav:")] + "\nnav:\n  - Home: index.md\n"
    (tmp_path / "mkdocs.yml").write_text(config)
    done = subprocess.run(
        [sys.executable, "-m", "mkdocs", "build", "--strict", "--site-dir", str(tmp_path / "site")],
        cwd=tmp_path, env={**os.environ, "NO_MKDOCS_2_WARNING": "1"}, capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    log = done.stdout + done.stderr
    assert done.returncode != 0 and "'model.md'" in log and "orphan.md" in log, log


def test_no_page_sends_a_reader_to_the_shared_folder_beside_the_checkout() -> None:
    pages = [ROOT / "README.md", *sorted((ROOT / "docs").rglob("*.md"))]
    cited = [str(p.relative_to(ROOT)) for p in pages if re.search(r"\.\./shared\b", p.read_text())]
    assert not cited, cited

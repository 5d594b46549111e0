"""The checkout a benchmark measured, for the table it prints (docs put it beside every table)."""

from __future__ import annotations

import subprocess
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent


# `git archive` writes the archived commit into this file (export-subst in .gitattributes); a checkout keeps the
# placeholder. So a `git archive` of another commit, as benchmarks/tick.py --compare takes, still names its commit.
ARCHIVED_COMMIT = Path(__file__).resolve().parent / "archived_commit.txt"


def _archived_commit(repo: Path) -> str:
    try:
        text = (repo / "benchmarks" / ARCHIVED_COMMIT.name).read_text().strip()
    except OSError:
        return "unknown"
    return text if text and not text.startswith("$Format") else "unknown"


def git_commit(repo: Path = REPO) -> str:
    """Short hash of HEAD, "+dirty" when tracked files differ from it; outside a git checkout, the commit a
    `git archive` wrote into benchmarks/archived_commit.txt, else "unknown".

    ``repo``: this checkout by default, or another one (benchmarks/tick.py --compare)."""
    try:
        head = subprocess.run(
            ["git", "-C", str(repo), "rev-parse", "--short", "HEAD"], capture_output=True, text=True, check=True
        )
        dirty = subprocess.run(
            ["git", "-C", str(repo), "status", "--porcelain", "--untracked-files=no"], capture_output=True, text=True
        )
    except (OSError, subprocess.CalledProcessError):
        return _archived_commit(repo)
    return head.stdout.strip() + ("+dirty" if dirty.stdout.strip() else "")

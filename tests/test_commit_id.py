"""The commit a benchmark names: a checkout's HEAD, and a `git archive` of one (benchmarks/tick.py --compare)."""

from __future__ import annotations

import io
import subprocess
import tarfile
from pathlib import Path

from commit_id import REPO, git_commit


def test_a_git_archive_names_the_commit_it_was_made_from(tmp_path: Path) -> None:
    head = subprocess.run(["git", "-C", str(REPO), "rev-parse", "HEAD"], capture_output=True, text=True, check=True)
    archive = subprocess.run(["git", "-C", str(REPO), "archive", "HEAD", "benchmarks"], capture_output=True, check=True)
    with tarfile.open(fileobj=io.BytesIO(archive.stdout)) as tar:
        tar.extractall(tmp_path, filter="data")
    named = git_commit(tmp_path)
    assert named != "unknown" and head.stdout.strip().startswith(named)


def test_a_folder_that_is_neither_is_unknown(tmp_path: Path) -> None:
    assert git_commit(tmp_path) == "unknown"

"""Every relative link and image in README.md and docs/ (docs/history/ too) points at a file that exists."""

from __future__ import annotations

import re
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
LINK = re.compile(r"!?\[[^\]]*\]\(([^)\s]+)(?:\s+\"[^\"]*\")?\)")


def _broken() -> list[str]:
    broken = []
    for doc in [REPO / "README.md", *sorted((REPO / "docs").rglob("*.md"))]:
        for number, line in enumerate(doc.read_text(encoding="utf-8").splitlines(), 1):
            for match in LINK.finditer(line):
                target = match.group(1)
                if re.match(r"[a-z]+:", target) or target.startswith("#"):
                    continue
                if not (doc.parent / target.split("#")[0]).exists():
                    broken.append(f"{doc.relative_to(REPO)}:{number}: {target}")
    return broken


def test_every_relative_link_and_image_resolves() -> None:
    assert _broken() == []


def test_the_main_docs_link_their_history() -> None:
    for name in ("walking", "balance"):
        assert f"(history/{name}.md)" in (REPO / "docs" / f"{name}.md").read_text(encoding="utf-8")

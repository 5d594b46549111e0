"""benchmarks/walk_seeds.py: its settings edits reach the settings the walk loads, and bad ones stop it in one line."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

from robot_idle.app.settings import load_settings

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO / "benchmarks"))

import walk_seeds  # noqa: E402  (beside the benchmarks, not a package)


def test_an_edit_reaches_the_loaded_settings(tmp_path: Path) -> None:
    shipped = load_settings().walk.speed_up_sole_share
    path = walk_seeds.settings_file(["walk.speed_up_sole_share=0.07"], tmp_path)
    assert path is not None
    assert shipped != 0.07
    assert load_settings(path).walk.speed_up_sole_share == 0.07
    # Everything else is the shipped file's.
    assert load_settings(path).walk.fast_period_omega == load_settings().walk.fast_period_omega


def test_no_edit_runs_on_the_shipped_settings(tmp_path: Path) -> None:
    assert walk_seeds.settings_file([], tmp_path) is None


@pytest.mark.parametrize(
    ("edit", "named"),
    [
        ("walk.no_such_key=1", "walk.no_such_key"),
        ("walk.speed_up_sole_share=9", "walk.speed_up_sole_share"),
        ("walk.speed_up_sole_share=fast", "walk.speed_up_sole_share"),
        ("walk.speed_up_sole_share", "KEY=NUMBER"),
    ],
)
def test_a_bad_edit_is_one_line_naming_the_key(tmp_path: Path, edit: str, named: str) -> None:
    with pytest.raises(SystemExit) as exc:
        walk_seeds.settings_file([edit], tmp_path)
    message = str(exc.value)
    assert named in message
    assert "\n" not in message


def test_seed_lists() -> None:
    assert walk_seeds.parse_seeds("0-3,9") == [0, 1, 2, 3, 9]
    assert walk_seeds.parse_seeds("5") == [5]
    with pytest.raises(SystemExit, match="--seeds"):
        walk_seeds.parse_seeds("a-b")

"""The benchmarks' compare children (benchmarks/tick.py and hardware_tick.py ``--compare DIR``) run DIR's
code on DIR's own data: its robots, hardware files and behaviour settings, not those of the checkout the
venv has installed in editable mode (whose import hook maps ``robot_idle.data.*`` to its own folders)."""

from __future__ import annotations

import json
import shutil
import subprocess
from pathlib import Path

import pytest
import tick
from checkout_child import child_env, python_command

REPO = Path(__file__).resolve().parents[1]
DATA = {"robots": "sim", "configs": "configs", "hardware": "hardware"}


@pytest.fixture()
def snapshot(tmp_path: Path) -> Path:
    """Another checkout: the same code (a link, so numba's cached kernels serve it) and a copy of the data."""
    snap = tmp_path / "checkout"
    snap.mkdir()
    (snap / "robot_idle").symlink_to(REPO / "robot_idle", target_is_directory=True)
    shutil.copy(REPO / "pyproject.toml", snap / "pyproject.toml")
    for folder in DATA.values():
        shutil.copytree(REPO / folder, snap / folder, ignore=shutil.ignore_patterns("__pycache__"))
    return snap


def test_a_compare_child_reads_the_other_checkouts_data_packages(snapshot: Path) -> None:
    code = (
        "import json, importlib.resources as r, robot_idle\n"
        "print(json.dumps({'code': robot_idle.__file__, "
        + ", ".join(f"'{name}': str(r.files('robot_idle.data.{name}'))" for name in DATA)
        + "}))"
    )
    out = subprocess.run(
        python_command(snapshot, "-c", code),
        env=child_env(snapshot),
        capture_output=True,
        text=True,
        check=True,
        cwd="/",
    )
    where = json.loads(out.stdout)
    assert where["code"] == str(snapshot / "robot_idle" / "__init__.py")
    for name, folder in DATA.items():
        assert where[name] == str((snapshot / folder).resolve()), name


def test_tick_compare_runs_on_the_other_checkouts_behaviour_settings(snapshot: Path) -> None:
    """A snapshot whose behaviour.yaml runs the loop at 50 Hz: its hold run of 1 s makes 50 ticks, this
    checkout's 100 (with the other checkout's code on this checkout's configs it made 100 as well)."""
    settings = snapshot / "configs" / "behaviour.yaml"
    text = settings.read_text()
    assert "rate_hz: 100.0" in text
    settings.write_text(text.replace("rate_hz: 100.0", "rate_hz: 50.0"))
    assert tick.child(snapshot, "default", "hold", 1.0, 0)["ticks"] == 50
    assert tick.child(None, "default", "hold", 1.0, 0)["ticks"] == 100

"""A command whose optional dependency is not installed says, in one line, which extra brings it and how to
install it from PyPI or from a clone (an editable install takes the extra on the path: pip install -e '.[X]')."""

from __future__ import annotations

import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

# A child interpreter in which importing the blocked package fails as if it were not installed.
_WITHOUT = textwrap.dedent(
    """
    import sys
    from importlib.abc import MetaPathFinder

    blocked = sys.argv[1]

    class Without(MetaPathFinder):
        def find_spec(self, name, path=None, target=None):
            if name == blocked or name.startswith(blocked + "."):
                raise ModuleNotFoundError(f"No module named {name!r}", name=name)
            return None

    sys.meta_path.insert(0, Without())
    from robot_idle.cli import main

    sys.exit(main(sys.argv[2:]))
    """
)


@pytest.mark.parametrize(
    ("blocked", "extra", "args"),
    [
        ("optuna", "tune", ("tune", "--objective", "push", "--trials", "1", "--out", "study")),
        ("rerun", "rerun", ("sim", "--headless", "--seconds", "1", "--rerun", "out.rrd")),
    ],
)
def test_a_missing_extra_is_named_with_its_install_command(
    tmp_path: Path, blocked: str, extra: str, args: tuple[str, ...]
) -> None:
    done = subprocess.run(
        [sys.executable, "-c", _WITHOUT, blocked, *args], cwd=tmp_path, capture_output=True, text=True, timeout=300
    )
    assert done.returncode == 2, done.stderr[-2000:]
    errors = [line for line in done.stderr.splitlines() if "error:" in line]
    assert len(errors) == 1 and "Traceback" not in done.stderr, done.stderr[-2000:]
    assert f"pip install 'robot_idle[{extra}]'" in errors[0] and f"pip install -e '.[{extra}]'" in errors[0], errors


def test_a_missing_vendor_sdk_refuses_the_start_as_status_5(tmp_path: Path) -> None:
    """Without the vendor's SDK nothing can be opened or moved: run's 'start refused' (5), not a failure (1)."""
    hardware = Path(__file__).resolve().parents[1] / "hardware" / "default_dynamixel.yaml"
    args = ("dynamixel_sdk", "run", "--hardware", str(hardware), "--seconds", "1")
    done = subprocess.run(
        [sys.executable, "-c", _WITHOUT, *args], cwd=tmp_path, capture_output=True, text=True, timeout=300
    )
    assert done.returncode == 5, done.stderr[-2000:]
    assert "start refused" in done.stderr and "pip install 'robot_idle[dynamixel]'" in done.stderr, done.stderr[-2000:]
    assert "Traceback" not in done.stderr

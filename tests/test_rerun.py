"""``--rerun FILE.rrd``: a sim (and a run on the emulated bus) streams the robot to a file rerun reads back."""

from __future__ import annotations

import re
import subprocess
import sys
from collections import Counter
from pathlib import Path

import pytest
from bus_support import DYNAMIXEL_FILE, emulator_for, load_for_tests, write_hardware

from robot_idle.cli import main

pytest.importorskip("rerun")

RERUN = Path(sys.executable).with_name("rerun")
CHUNK = re.compile(r"with (\d+) rows .* - (/\S+) - data columns")


def rows_per_entity(rrd: Path) -> Counter[str]:
    """Rows per entity path, from ``rerun rrd print`` (rerun's own reader, not ours)."""
    out = subprocess.run([str(RERUN), "rrd", "print", str(rrd)], capture_output=True, text=True, check=True).stdout
    rows: Counter[str] = Counter()
    for n, path in CHUNK.findall(out):
        rows[path] += int(n)
    return rows


def test_sim_writes_an_rrd_with_the_robot_and_its_balance(tmp_path: Path) -> None:
    rrd = tmp_path / "run.rrd"
    assert main(["sim", "--headless", "--seconds", "2", "--rerun", str(rrd)]) == 0
    assert rrd.stat().st_size > 10_000
    rows = rows_per_entity(rrd)
    ticks = 200
    # Plots: every tick, every joint.
    assert rows["/timing/compute_us"] == ticks
    assert rows["/joints/target/l_knee"] == ticks and rows["/joints/measured/head_pan"] == ticks
    assert rows["/balance/capture_point/x"] == ticks
    # The scene: every second tick.
    for path in (
        "/world/com",
        "/world/capture_point",
        "/world/feet/left",
        "/world/feet/right",
        "/world/support_polygon",
    ):
        assert rows[path] == ticks // 2, path
    bodies = [p for p in rows if re.fullmatch(r"/world/robot/[^/]+", p)]
    assert "/world/robot/pelvis" in bodies and len(bodies) >= 15
    assert all(rows[b] == ticks // 2 for b in bodies)
    # The geoms are logged once (static), under their bodies.
    assert any(re.fullmatch(r"/world/robot/[^/]+/geom\d+", p) for p in rows)


def test_a_path_not_ending_in_rrd_is_refused(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    assert main(["sim", "--headless", "--seconds", "0.1", "--rerun", str(tmp_path / "x.txt")]) == 2
    assert "expected a file ending in .rrd" in capsys.readouterr().err


def test_run_on_the_emulated_bus_streams_the_measured_pose(tmp_path: Path, default_robot) -> None:
    quick = {"startup": {"stance_move_s": 0.3, "max_speed_fraction": 1.0}, "shutdown": {"rest_move_s": 0.3}}
    path = write_hardware(tmp_path, DYNAMIXEL_FILE, **quick)
    hw = load_for_tests(DYNAMIXEL_FILE)
    rrd = tmp_path / "hw.rrd"
    with emulator_for(hw, DYNAMIXEL_FILE, default_robot, q_rad=default_robot.stance_rad) as emulator:
        argv = ["run", "--hardware", str(path), "--port", emulator.port, "--seconds", "0.5", "--imu", "none"]
        assert main([*argv, "--behaviour", "hold", "--rerun", str(rrd)]) == 0
    rows = rows_per_entity(rrd)
    ticks = rows["/timing/compute_us"]
    # 0.5 s at 100 Hz; a loaded machine overruns and skips slots, so fewer ticks, never more.
    assert 10 <= ticks <= 51
    assert rows["/world/robot/pelvis"] == rows["/world/com"] == (ticks + 1) // 2
    assert rows["/joints/measured/l_knee"] == ticks

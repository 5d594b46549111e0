"""``robot-idle plot``: a real record replayed through MuJoCo gives sane balance data, and PNGs."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from robot_idle.app.simulate import SimOptions, run_simulation
from robot_idle.cli import main
from robot_idle.errors import ConfigError
from robot_idle.geometry.side import Side
from robot_idle.simulation.replay import convex_hull, load_record, polygon_margin, replay


@pytest.fixture(scope="module")
def quiet_record(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("plot") / "quiet.npz"
    run_simulation(SimOptions(seconds=3.0, seed=0, record=path))
    return path


def test_margin_sees_a_point_outside() -> None:
    # The measure itself can fail: inside is positive, outside negative, by the right amount.
    square = convex_hull(np.array([[0, 0], [1, 0], [1, 1], [0, 1], [0.5, 0.5]], dtype=float))
    assert len(square) == 4
    assert polygon_margin(square, np.array([0.5, 0.5])) == pytest.approx(0.5)
    assert polygon_margin(square, np.array([1.25, 0.5])) == pytest.approx(-0.25)


def test_quiet_stance_replays_inside_the_support_polygon(quiet_record: Path) -> None:
    record = load_record(quiet_record)
    rep = replay(record)
    standing = rep.t_s > 0.05  # the first tick is before contact forms
    weight = rep.mass_kg * 9.81
    # Contact forces from the replay carry the robot's weight (quiet stance: little vertical acceleration).
    assert np.median(rep.normal_force_n[standing]) == pytest.approx(weight, rel=0.05)
    # Both soles loaded in quiet stance, the CoM and the centre of pressure well inside the polygon.
    assert all(rep.foot_loaded[side][standing].all() for side in Side)
    assert rep.com_margin_m()[standing].min() > 0.01
    assert np.nanmin(rep.cop_margin_m()[standing]) > 0.0
    # Quasi-static: the CoP sits under the CoM and the capture point near it, within millimetres.
    assert np.median(np.linalg.norm(rep.cop_m[standing] - rep.com_m[standing, :2], axis=1)) < 0.005
    assert np.max(np.linalg.norm(rep.capture_point_m[standing] - rep.com_m[standing, :2], axis=1)) < 0.02
    assert len(record.tick_us) == len(record.t_s) and np.all(record.tick_us > 0)


def test_plot_command_writes_the_figures(quiet_record: Path, tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    assert main(["plot", str(quiet_record), "--out", str(tmp_path)]) == 0
    names = sorted(p.name for p in tmp_path.glob("*.png"))
    assert names == ["quiet_balance.png", "quiet_footsteps.png", "quiet_joints.png", "quiet_timing.png"]
    for path in tmp_path.glob("*.png"):
        assert path.stat().st_size > 20_000  # a drawn figure, not an empty canvas
    assert "CoM inside the support polygon on 100 %" in capsys.readouterr().out


def test_an_old_record_is_refused_in_one_line(tmp_path: Path) -> None:
    old = tmp_path / "old.npz"
    np.savez(old, t=np.zeros(2), qpos=np.zeros((2, 3)))
    with pytest.raises(ConfigError, match="qvel.*missing from the record"):
        load_record(old)

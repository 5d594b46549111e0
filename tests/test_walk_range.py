"""``robot-idle walk-range``: the walking range measured on the robot's own simulation, and the cap it sets.

The gait's own range is a fit over the robots it was measured on; the geared test robot (a 2:1 knee, legs 0.54 omega
fast) fell at its top in every direction (docs/walking.md, "Known limits"), and walks its measured one.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from robot_idle.app.alive import AliveBehaviour
from robot_idle.app.simulate import SimOptions, run_simulation
from robot_idle.app.walk_command import ConstantCommand
from robot_idle.app.walk_range import Direction, RangeSearch, measure, write_walk_range
from robot_idle.cli import main
from robot_idle.errors import ConfigError
from robot_idle.pipeline.control.balance_then_walk import BalanceThenWalk
from robot_idle.pipeline.control.footsteps import WalkCommand
from robot_idle.robot.description import WalkRange
from robot_idle.robot.model import RobotModel
from robot_idle.runtime.behaviour import Behaviour

REPO = Path(__file__).resolve().parents[1]


def _default_copy(tmp_path: Path) -> Path:
    folder = tmp_path / "default"
    shutil.copytree(REPO / "sim" / "default", folder, ignore=shutil.ignore_patterns("__pycache__", "__init__.py"))
    return folder / "robot.yaml"


def _walk(robot: Path, command: WalkCommand, seconds: float) -> tuple[bool, BalanceThenWalk]:
    fell, controller, _report = _walk_report(robot, command, seconds)
    return fell, controller


def _walk_report(robot: Path, command: WalkCommand, seconds: float) -> tuple[bool, BalanceThenWalk, dict[str, object]]:
    behaviours: list[Behaviour] = []
    out = run_simulation(
        SimOptions(robot=str(robot), seconds=seconds, walk=ConstantCommand(command, start_s=1.0)),
        on_behaviour=behaviours.append,
    )
    behaviour = behaviours[0]
    assert isinstance(behaviour, AliveBehaviour) and isinstance(behaviour.controller, BalanceThenWalk)
    return out.report.fell, behaviour.controller, out.report.extra


def test_a_measured_walk_range_caps_the_command_below_the_gaits_own(tmp_path: Path) -> None:
    path = _default_copy(tmp_path)
    write_walk_range(path, WalkRange(forward_m_s=0.1, backward_m_s=0.05, sideways_m_s=0.04, turn_rad_s=0.2), "a test")
    fell, controller, extra = _walk_report(path, WalkCommand(5.0), 3.0)
    assert not fell
    # The report says what the commands were clipped to, and that the measured range is in force.
    assert extra["walking_range"] == {
        "forward_m_s": 0.1,
        "backward_m_s": 0.05,
        "sideways_m_s": 0.04,
        "turn_rad_s": 0.2,
        "measured": True,
    }
    walk = controller.walk
    assert walk.walking_range() == pytest.approx((0.1, 0.05, 0.04, 0.2))
    assert walk.gait_range()[0] > 0.29  # the gait's own top, which the measured range is under
    assert walk.command.vx_m_s == pytest.approx(0.1)
    # Written again, the block is replaced, not added: the file loads with the new figures.
    write_walk_range(path, WalkRange(forward_m_s=0.2, backward_m_s=0.1, sideways_m_s=0.08, turn_rad_s=0.4), "again")
    assert path.read_text().count("walk_range:") == 1
    measured = RobotModel.load(path).description.walk_range
    assert measured is not None and measured.forward_m_s == pytest.approx(0.2)


def test_a_range_measured_before_does_not_clip_the_trials_of_a_new_measurement(tmp_path: Path) -> None:
    path = _default_copy(tmp_path)
    write_walk_range(path, WalkRange(forward_m_s=0.05, backward_m_s=0.05, sideways_m_s=0.04, turn_rad_s=0.2), "old")
    result = measure(RangeSearch(robot=str(path), seconds=3.0, seeds=(0,), bisections=1), (Direction.FORWARD,))
    first = result.trials[0]
    # The gait's own top was walked (sim/default: 0.298 m/s), not the 0.05 written before.
    assert first.speed == pytest.approx(result.gait_tops[0]) and first.speed > 0.29
    assert first.walked_command.vx_m_s == pytest.approx(first.speed)
    assert sorted(p.name for p in path.parent.iterdir()) == ["humanoid.xml", "robot.yaml"]  # the trials' copy is gone


def test_a_walk_range_out_of_bounds_is_named(tmp_path: Path) -> None:
    path = _default_copy(tmp_path)
    path.write_text(
        path.read_text() + "walk_range: {forward_m_s: 0.1, backward_m_s: -0.05, sideways_m_s: 0.04, turn_rad_s: 0.2}\n"
    )
    with pytest.raises(ConfigError, match=r"walk_range\.backward_m_s"):
        RobotModel.load(path)


def test_walk_range_finds_a_geared_robot_s_forward_edge_below_its_gait_range_and_it_walks_there(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    folder = tmp_path / "geared"
    shutil.copytree(REPO / "tests" / "data" / "robots" / "geared", folder)
    assert main(["init", str(folder / "robot.xml")]) == 0
    path = folder / "robot.yaml"
    capsys.readouterr()
    args = ["walk-range", "--robot", str(path), "--directions", "forward", "--seeds", "0", "--bisections", "2"]
    assert main([*args, "--seconds", "6", "--write"]) == 0
    out = capsys.readouterr().out
    # Measured at 2957381 and since: the gait's top (0.121 m/s) falls; 0.030 walks (6 s, seed 0).
    assert "fell" in out, out
    measured = RobotModel.load(path).description.walk_range
    assert measured is not None
    fell, controller = _walk(path, WalkCommand(5.0), 6.0)
    top, backward, sideways, turn = controller.walk.gait_range()
    assert 0.0 < measured.forward_m_s < 0.5 * top
    # The directions not measured keep the gait's own range: no cap from them.
    assert (measured.backward_m_s, measured.sideways_m_s, measured.turn_rad_s) == pytest.approx(
        (backward, sideways, turn), abs=1e-4
    )
    # Asked for far more, it walks the measured top, without falling.
    assert controller.walk.command.vx_m_s == pytest.approx(measured.forward_m_s)
    assert not fell

"""The closing step after a recovery (robot_idle/pipeline/control/closing_step.py), in MuJoCo.

sim/default, calm, seed 5 (benchmarks/random_pushes.py's schedule at 0.4-0.8 of the envelope): the first push (225 deg,
1.034 N s at 3.56 s) is caught with a step of the left foot 17 mm back, and the feet stood staggered from then on.
The sixth (225 deg, 1.129 N s, 0.79 x the square stance's envelope, at 30.97 s, in quiet stance) then found the left
foot already where the step that catches it from the square stance puts it, the right foot loaded, and the trigger
without its look-ahead (a step had been taken since the robot last stepped): the step came 0.22 s late and the robot
fell at 31.7 s. With the feet brought back beside each other once the robot has stood settled, the same two pushes
are ridden out.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml

from robot_idle.app.settings import default_settings_path
from robot_idle.app.simulate import SimOptions, SimOutcome, run_simulation
from robot_idle.geometry.pose import Pose
from robot_idle.geometry.side import Side
from robot_idle.pipeline.control.closing_step import (
    ClosingStep,
    ClosingStepScale,
    ClosingStepSettings,
    nominal_place,
)
from robot_idle.simulation.mujoco_backend import Push

# random_pushes.schedule(5, 10, 60.0, (0.4, 0.8), the default envelope): its first and sixth pushes.
PUSHES = (Push(3.5565516059255136, 225.0, 1.0341421317292745), Push(30.969491816757234, 225.0, 1.129234502544294))


def _run(settings_path: Path | None) -> SimOutcome:
    return run_simulation(
        SimOptions(robot="default", seconds=33.0, seed=5, mood="calm", settings_path=settings_path, pushes=PUSHES)
    )


@pytest.mark.usefixtures("kernels_loaded")
def test_a_push_after_a_recovery_meets_the_feet_side_by_side_again() -> None:
    outcome = _run(None)
    assert not outcome.report.fell
    records = outcome.report.extra["balance"]["step_records"]
    closing = [r for r in records if 5.0 < r["lift_s"] < 30.0]
    assert len(closing) == 1  # the one closing step, between the two recoveries
    assert abs(closing[0]["landed_m"][0] - closing[0]["start_m"][0]) > 0.01  # the rear foot came forward


@pytest.mark.usefixtures("kernels_loaded")
def test_with_the_feet_left_staggered_the_same_pushes_fall(tmp_path: Path) -> None:
    """The test above can fail: without the closing step (7995c5a's behaviour) the second push falls."""
    settings = yaml.safe_load(default_settings_path().read_text(encoding="utf-8"))
    settings["balance"].setdefault("closing_step", {})["enabled"] = False
    path = tmp_path / "behaviour.yaml"
    path.write_text(yaml.safe_dump(settings), encoding="utf-8")
    assert _run(path).report.fell


def _feet(left_x: float, right_x: float) -> dict[Side, Pose]:
    return {
        Side.LEFT: Pose(np.array([left_x, 0.046, 0.0]), np.eye(3)),
        Side.RIGHT: Pose(np.array([right_x, -0.046, 0.0]), np.eye(3)),
    }


def test_the_nominal_place_is_beside_the_base_foot_where_it_stands() -> None:
    nominal = _feet(0.0, 0.0)
    place = nominal_place(nominal, Side.RIGHT, _feet(-0.017, 0.02)[Side.RIGHT])
    assert place.pos_m == pytest.approx([0.02, 0.046, 0.0])


def test_the_closing_step_is_due_once_after_a_recovery_settled_long_enough_and_only_if_a_foot_is_off() -> None:
    scale = ClosingStepScale(quiet_s=1.0, shift_s=0.5, off_m=0.0128, lateral_within_m=0.016)
    closing = ClosingStep(ClosingStepSettings(), scale, _feet(0.0, 0.0))
    staggered = _feet(-0.017, 0.0)
    assert closing.due(0.0, True, staggered, Side.RIGHT) is None  # no recovery yet
    closing.recovery_landed()
    assert closing.due(1.0, True, staggered, Side.RIGHT) is None  # settled from now
    assert closing.due(1.5, False, staggered, Side.RIGHT) is None  # disturbed: the clock starts again
    assert closing.due(2.0, True, staggered, Side.RIGHT) is None
    aim = closing.due(3.0, True, staggered, Side.RIGHT)
    assert aim is not None and aim.pos_m[0] == pytest.approx(0.0)
    closing.start(aim)
    closing.recovery_landed()  # the closing step's own touchdown arms nothing
    assert closing.due(10.0, True, staggered, Side.RIGHT) is None
    closing.recovery_landed()  # a recovery that left the feet nearly square: no closing step
    closing.due(20.0, True, _feet(-0.005, 0.0), Side.RIGHT)
    assert closing.due(22.0, True, _feet(-0.005, 0.0), Side.RIGHT) is None
    wide = {Side.LEFT: Pose(np.array([0.0, 0.18, 0.0]), np.eye(3)), Side.RIGHT: _feet(0.0, 0.0)[Side.RIGHT]}
    closing.recovery_landed()  # a sideways recovery that left the stance wide: closing it is no small step
    closing.due(30.0, True, wide, Side.RIGHT)
    assert closing.due(32.0, True, wide, Side.RIGHT) is None

"""No tick-to-tick chatter on a fast, nearly straight arm: a recorded target sequence.

``data/ik_elbow_chatter.npz`` holds 0.6 s of the alive behaviour's IK targets (mood curious)
where a hand target runs out toward the arm's full reach: the elbow straightens at up to
4.6 rad/s. Near full extension a hand error within the tolerance leaves the elbow several
encoder steps undetermined; a solver that stops as soon as the hand is within tolerance then
alternates between one and two iterations per tick, and the elbow's speed between about
1.4 and 2.2 rad/s every tick.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from robot_idle.geometry.pose import Pose
from robot_idle.geometry.side import Side
from robot_idle.pipeline.ik.settings import IKSettings
from robot_idle.pipeline.ik.solver import WholeBodyIK
from robot_idle.pipeline.ik.targets import IKTargets
from robot_idle.robot.model import RobotModel

RECORDING = Path(__file__).parent / "data" / "ik_elbow_chatter.npz"


def zigzag_rad(path: np.ndarray) -> np.ndarray:
    """Per joint, the largest zigzag of a joint path (ticks x joints): the smallest |second
    difference| over three consecutive ticks whose second differences alternate in sign
    (+ - + or - + -). A smooth path, even one that speeds up and slows down, has none."""
    second = np.diff(path, 2, axis=0)
    a, b, c = second[:-2], second[1:-1], second[2:]
    alternating = (a * b < 0.0) & (b * c < 0.0)
    size = np.minimum(np.minimum(np.abs(a), np.abs(b)), np.abs(c))
    return np.where(alternating, size, 0.0).max(axis=0)


def _replay(robot: RobotModel, settings: IKSettings) -> np.ndarray:
    data = np.load(RECORDING)
    assert tuple(data["joint_names"]) == robot.joint_names
    support = Side.LEFT if bool(data["support_left"]) else Side.RIGHT
    ik = WholeBodyIK(robot, settings)
    ik.reset(data["q_start_rad"], support, Pose(data["anchor_pos_m"], data["anchor_rot"]))
    path = [ik.q_rad]
    for k, dt_s in enumerate(data["dt_s"]):
        result = ik.solve(
            IKTargets(
                support=support,
                swing_foot=Pose(data["swing_foot_pos_m"][k], data["swing_foot_rot"][k]),
                pelvis=Pose(data["pelvis_pos_m"][k], data["pelvis_rot"][k]),
                left_hand_m=data["left_hand_m"][k],
                right_hand_m=data["right_hand_m"][k],
                gaze_dir=data["gaze_dir"][k],
            ),
            float(dt_s),
        )
        path.append(result.q_rad)
    return np.asarray(path)


def test_zigzag_measure_sees_alternation_not_acceleration() -> None:
    t = np.linspace(0.0, 1.0, 50)[:, None]
    smooth = np.hstack([np.sin(3 * t), t**3, np.tanh(8 * (t - 0.5))])
    assert np.all(zigzag_rad(smooth) == 0.0)
    zigzag = smooth + 0.001 * (np.arange(50) % 2)[:, None]
    assert np.all(zigzag_rad(zigzag) > 0.0015)


@pytest.mark.parametrize(
    "settings", [IKSettings(), IKSettings(position_tolerance_m=2e-4)], ids=["default", "loose-tolerance"]
)
def test_fast_straightening_elbow_does_not_chatter(default_robot: RobotModel, settings: IKSettings) -> None:
    path = _replay(default_robot, settings)
    elbows = [default_robot.joint_index(n) for n in ("l_elbow", "r_elbow")]
    speed = np.abs(np.diff(path[:, elbows], axis=0)).max() / 0.01
    assert speed > 3.0  # the recording does drive the elbow fast
    # Every joint's path is smooth up to a tenth of an encoder step (the default robot: 0.15 mrad);
    # stopping as soon as the hands were within tolerance, the elbow zigzagged by 5 mrad.
    worst = zigzag_rad(path) / default_robot.encoder_step_rad
    assert worst.max() < 0.1, dict(zip(default_robot.joint_names, np.round(worst, 2)))

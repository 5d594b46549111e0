"""The swing leg's joints along a sole path and their least time at the speed cap (robot_idle/app/swing_reach.py),
and the walk swing time diagnostic that uses them (benchmarks/walk_swing_time.py)."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

from robot_idle.app.swing_reach import SwingLeg, in_frame, least_times_s
from robot_idle.geometry.pose import Pose
from robot_idle.geometry.side import Side
from robot_idle.pipeline.ik.effector_kinematics import EFFECTOR_NAMES, FOOT_OF_SIDE, TrunkKinematics
from robot_idle.robot.model import RobotModel

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "benchmarks"))
from walk_diagnostic import run_walk, walk_parser  # noqa: E402


def _soles_in_pelvis(robot: RobotModel, side: Side, q_path: np.ndarray) -> list[Pose]:
    kin = TrunkKinematics(robot)
    pelvis, foot = EFFECTOR_NAMES.index("pelvis"), EFFECTOR_NAMES.index(FOOT_OF_SIDE[side])
    out = []
    for q in q_path:
        f = kin.update(q)
        out.append(in_frame(Pose(f.pos_m[pelvis], f.rot[pelvis]), Pose(f.pos_m[foot], f.rot[foot])))
    return out


@pytest.mark.parametrize("name", ["default", "tall"])
def test_the_leg_path_puts_the_sole_on_each_pose_and_times_it_by_its_slowest_joint(name: str) -> None:
    robot = RobotModel.load(name)
    side = Side.LEFT
    leg = SwingLeg(robot, side)
    knee = robot.joint_index("l_knee")
    hip = robot.joint_index("l_hip_pitch")
    assert knee in leg.joints and hip in leg.joints and robot.joint_index("r_knee") not in leg.joints
    # The sole lifted by bending knee and hip from the stance: the knee turns twice as far as the hip each step.
    steps = np.linspace(0.0, 1.0, 11)
    q_path = np.tile(np.asarray(robot.stance_rad, dtype=float), (len(steps), 1))
    q_path[:, knee] += 0.6 * steps
    q_path[:, hip] -= 0.3 * steps
    joints = leg.path(_soles_in_pelvis(robot, side, q_path))
    assert leg.miss_m < 1e-6
    np.testing.assert_allclose(joints, q_path[:, leg.joints], atol=1e-5)
    cap = np.asarray(robot.max_speed_rad_s, dtype=float)[leg.joints]
    times = least_times_s(joints, cap)
    slowest = max(0.06 / robot.max_speed_rad_s[knee], 0.03 / robot.max_speed_rad_s[hip])
    np.testing.assert_allclose(times, slowest, rtol=1e-3)


def test_a_pose_beyond_the_leg_is_reported_as_a_miss() -> None:
    robot = RobotModel.load("default")
    leg = SwingLeg(robot, Side.RIGHT)
    rest = _soles_in_pelvis(robot, Side.RIGHT, np.asarray(robot.stance_rad, dtype=float)[None, :])[0]
    far = Pose(rest.pos_m + np.array([0.0, 0.0, -0.1]), rest.rot)  # 10 cm below the sole at rest
    leg.path([rest, far])
    assert leg.miss_m > 0.05


def test_the_swing_time_diagnostic_records_each_swing_from_the_sole_at_rest() -> None:
    from walk_swing_time import Recorder

    args = walk_parser("test", walk="0.15", seconds=3.0).parse_args([])
    rec = Recorder()
    run_walk(args, 3.0, rec, rec.ready, rec.behaviour)
    swings = [s for s in rec.swings if len(s.soles) > 5]
    assert len(swings) >= 3
    for s in swings:
        assert len(s.soles) == len(s.ts) == len(s.heights)
        assert abs(s.heights[0]) < 0.002  # the first pose is the sole on the ground, before it lifts
        assert max(s.heights) > 0.01
        assert np.all(np.diff(s.ts) > 0.0)

"""Property tests: whatever the targets, joint limits and the speed cap hold and nothing is NaN;
a NaN or infinite target is a TargetError that names the effector."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from ik_support import ROBOTS

from robot_idle.errors import TargetError
from robot_idle.geometry.pose import Pose
from robot_idle.geometry.side import Side
from robot_idle.pipeline.ik.settings import IKSettings
from robot_idle.pipeline.ik.solver import WholeBodyIK
from robot_idle.pipeline.ik.targets import IKTargets
from robot_idle.robot.model import RobotModel

_ROBOTS = {name: RobotModel.load(name) for name in ROBOTS}
_SOLVERS = {name: WholeBodyIK(robot, IKSettings()) for name, robot in _ROBOTS.items()}

# Any finite coordinate: near the robot, far away, or absurd (up to the largest float).
coordinate = st.one_of(
    st.floats(-1.0, 1.0),
    st.floats(-1e3, 1e3),
    st.floats(allow_nan=False, allow_infinity=False),
)
position = st.tuples(coordinate, coordinate, coordinate).map(np.array)


@st.composite
def rotation(draw: st.DrawFn) -> np.ndarray:
    quat = np.array(draw(st.tuples(*[st.floats(-1.0, 1.0)] * 4)))
    if np.linalg.norm(quat) < 1e-3:
        quat = np.array([1.0, 0.0, 0.0, 0.0])
    w, x, y, z = quat / np.linalg.norm(quat)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


direction = position.filter(lambda v: bool(np.any(v != 0.0)))


@st.composite
def targets(draw: st.DrawFn) -> IKTargets:
    return IKTargets(
        support=draw(st.sampled_from(list(Side))),
        swing_foot=Pose(draw(position), draw(rotation())),
        pelvis=Pose(draw(position), draw(rotation())),
        left_hand_m=draw(position),
        right_hand_m=draw(position),
        gaze_dir=draw(direction),
        left_hand_rot=draw(st.one_of(st.none(), rotation())),
        right_hand_rot=draw(st.one_of(st.none(), rotation())),
    )


def _start(robot: RobotModel, fractions: list[float]) -> np.ndarray:
    return robot.lower_rad + np.array(fractions[: robot.n_joints]) * (robot.upper_rad - robot.lower_rad)


@settings(max_examples=60, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(
    robot_name=st.sampled_from(ROBOTS),
    start=st.lists(st.floats(0.0, 1.0), min_size=24, max_size=24),
    ticks=st.lists(targets(), min_size=1, max_size=4),
    dt_s=st.floats(1e-4, 0.1),
)
def test_any_targets_keep_joints_inside_limits_and_speed(
    robot_name: str, start: list[float], ticks: list[IKTargets], dt_s: float
) -> None:
    robot = _ROBOTS[robot_name]
    ik = _SOLVERS[robot_name]
    ik.reset(_start(robot, start), Side.LEFT)
    cap = ik.settings.speed_cap_scale * robot.max_speed_rad_s * dt_s
    previous = ik.q_rad
    for tick in ticks:
        result = ik.solve(tick, dt_s)
        q = result.q_rad
        assert q.shape == (robot.n_joints,)
        assert np.all(np.isfinite(q))
        assert np.all(q >= robot.lower_rad) and np.all(q <= robot.upper_rad)
        assert np.all(np.abs(q - previous) <= cap * (1 + 1e-9) + 1e-12)
        for residual in result.residuals.values():
            assert math.isfinite(residual.position_error_m) and math.isfinite(residual.angle_error_rad)
        for pose in result.achieved.values():
            assert np.all(np.isfinite(pose.pos_m)) and np.all(np.isfinite(pose.rot))
        assert set(result.joints_at_limit) <= set(robot.joint_names)
        previous = q


_FIELDS = (
    "swing_foot.pos_m",
    "swing_foot.rot",
    "pelvis.pos_m",
    "pelvis.rot",
    "left_hand_m",
    "right_hand_m",
    "gaze_dir",
    "left_hand_rot",
)
_NAMED = {
    "swing_foot.pos_m": "swing_foot",
    "swing_foot.rot": "swing_foot",
    "pelvis.pos_m": "pelvis",
    "pelvis.rot": "pelvis",
    "left_hand_m": "left_hand",
    "right_hand_m": "right_hand",
    "gaze_dir": "gaze_dir (head)",
    "left_hand_rot": "left_hand_rot",
}


def _good_targets(ik: WholeBodyIK, support: Side) -> dict:
    achieved = ik.achieved
    swing = "right_foot" if support is Side.LEFT else "left_foot"
    return dict(
        support=support,
        swing_foot=achieved[swing],
        pelvis=achieved["pelvis"],
        left_hand_m=achieved["left_hand"].pos_m,
        right_hand_m=achieved["right_hand"].pos_m,
        gaze_dir=achieved["head"].rot[:, 0],
    )


@settings(max_examples=40, deadline=None, derandomize=True)
@given(
    field=st.sampled_from(_FIELDS),
    bad=st.sampled_from([math.nan, math.inf, -math.inf]),
    index=st.integers(0, 8),
    support=st.sampled_from(list(Side)),
)
def test_non_finite_target_names_the_effector_and_changes_nothing(
    field: str, bad: float, index: int, support: Side
) -> None:
    robot = _ROBOTS["default"]
    ik = _SOLVERS["default"]
    ik.reset(robot.stance_rad, support)
    good = _good_targets(ik, support)
    good["left_hand_rot"] = np.eye(3)
    name, _, part = field.partition(".")
    if part:
        pose = good[name]
        arrays = {"pos_m": np.array(pose.pos_m), "rot": np.array(pose.rot)}
        arrays[part].flat[index % arrays[part].size] = bad
        good[name] = Pose(arrays["pos_m"], arrays["rot"])
    else:
        array = np.array(good[name], dtype=float)
        array.flat[index % array.size] = bad
        good[name] = array
    before = ik.q_rad.copy()
    with pytest.raises(TargetError) as raised:
        ik.solve(IKTargets(**good), 0.01)
    message = str(raised.value)
    assert _NAMED[field] in message
    if name == "swing_foot":
        assert ("right_foot" if support is Side.LEFT else "left_foot") in message
    assert np.array_equal(ik.q_rad, before)  # the last good solution is held
    # And the solver carries on with good targets.
    good_again = _good_targets(ik, support)
    assert np.all(np.isfinite(ik.solve(IKTargets(**good_again), 0.01).q_rad))


@pytest.mark.parametrize("dt_s", [0.0, -0.01, math.nan, math.inf])
def test_bad_tick_length_is_a_target_error(dt_s: float) -> None:
    ik = _SOLVERS["default"]
    ik.reset(_ROBOTS["default"].stance_rad)
    with pytest.raises(TargetError, match="dt_s"):
        ik.solve(IKTargets(**_good_targets(ik, Side.LEFT)), dt_s)


def test_zero_gaze_and_non_rotation_are_target_errors() -> None:
    ik = _SOLVERS["default"]
    ik.reset(_ROBOTS["default"].stance_rad)
    good = _good_targets(ik, Side.LEFT)
    with pytest.raises(TargetError, match="gaze_dir"):
        ik.solve(IKTargets(**{**good, "gaze_dir": np.zeros(3)}), 0.01)
    skewed = Pose(good["pelvis"].pos_m, np.diag([1.0, 1.0, -1.0]))  # a reflection, not a rotation
    with pytest.raises(TargetError, match="pelvis rot"):
        ik.solve(IKTargets(**{**good, "pelvis": skewed}), 0.01)
    with pytest.raises(TargetError, match="reset q_rad"):
        ik.reset(np.full(_ROBOTS["default"].n_joints, math.nan))
    with pytest.raises(TargetError, match="support_foot_pose rot"):
        ik.reset(_ROBOTS["default"].stance_rad, Side.LEFT, Pose(np.zeros(3), 2.0 * np.eye(3)))
    with pytest.raises(TargetError, match="shape"):
        Pose(np.zeros(2), np.eye(3))

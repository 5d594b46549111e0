"""The per-tick fast paths of the controller and the loop give what the slow ones gave, bit for bit (numpy's BLAS rounding: tests/rounding_support.py).

Each fast path stands in for a numpy call or a frozen dataclass's constructor on the tick's path; a
trajectory stays the same only if every float and every field does.
"""

from __future__ import annotations

import dataclasses
import itertools

import numpy as np
import pytest
from push_support import states_of_push
from rounding_support import assert_rounds_as_numpy  # beside this file

from robot_idle.app.alive import TickTrace
from robot_idle.geometry import vectors
from robot_idle.geometry.pose import Pose
from robot_idle.geometry.side import Side
from robot_idle.pipeline.control.ankle_strategy import ankle_offset
from robot_idle.pipeline.control.balance import BalanceController
from robot_idle.pipeline.control.blend import Blend
from robot_idle.pipeline.control.output import ControllerOutput, Phase
from robot_idle.pipeline.control.play import play
from robot_idle.pipeline.control.settle_shuffle import ShuffleTargets
from robot_idle.pipeline.control.support import SoleHulls, convex_hull, lateral_axis, sole_corners
from robot_idle.robot.model import RobotModel
from robot_idle.runtime.loop import TickRecord
from robot_idle.simulation.mujoco_backend import Push


def _vectors(n: int, size: int) -> list[np.ndarray]:
    rng = np.random.default_rng(13)
    return [rng.normal(size=size) * 10.0 ** rng.uniform(-4, 1) for _ in range(n)]


@pytest.mark.parametrize("size", [2, 3])
def test_norm_is_numpys_norm_bit_for_bit(size: int) -> None:
    for v in _vectors(5000, size):
        assert_rounds_as_numpy(vectors.norm(v), float(np.linalg.norm(v)), float(np.max(np.abs(v))))
        # a view, as the controller passes
        assert_rounds_as_numpy(vectors.norm(v[:2]), float(np.linalg.norm(v[:2])), float(np.max(np.abs(v[:2]))))


def test_dot2_is_numpys_dot_bit_for_bit() -> None:
    for a, b in zip(_vectors(20000, 2), _vectors(20000, 2)[::-1], strict=True):
        assert_rounds_as_numpy(vectors.dot2(*a.tolist(), *b.tolist()), float(a @ b), float(np.max(np.abs(a * b))))


def _feet(left_xy: tuple[float, float], right_xy: tuple[float, float]) -> dict[Side, Pose]:
    return {
        Side.LEFT: Pose(np.array([left_xy[0], left_xy[1], 0.01]), np.eye(3)),
        Side.RIGHT: Pose(np.array([right_xy[0], right_xy[1], 0.01]), np.eye(3)),
    }


def test_lateral_axis_follows_new_feet_and_matches_the_formula() -> None:
    for left, right in [((0.01, 0.05), (-0.02, -0.05)), ((0.3, 0.1), (0.1, -0.2)), ((0.0, 0.05), (0.0, -0.05))]:
        feet = _feet(left, right)
        axis = lateral_axis(feet)
        d = (feet[Side.LEFT].pos_m - feet[Side.RIGHT].pos_m)[:2]
        assert np.array_equal(axis, d / max(float(np.linalg.norm(d)), 1e-9))
        assert lateral_axis(feet) is axis  # the same feet: not computed again
        assert not axis.flags.writeable  # shared between callers, so nobody may change it
    feet = _feet((0.0, 0.05), (0.0, -0.05))
    first = lateral_axis(feet)
    feet[Side.LEFT] = Pose(np.array([0.05, 0.05, 0.01]), np.eye(3))  # a step: a new Pose
    assert not np.array_equal(lateral_axis(feet), first)


def test_play_matches_its_formula() -> None:
    for held, value in zip(_vectors(2000, 2), _vectors(2000, 2)[::-1], strict=True):
        gap = value - held
        norm = float(np.linalg.norm(gap))
        expected = held.copy() if norm <= 0.5 else held + gap * (1.0 - 0.5 / norm)
        assert_rounds_as_numpy(play(held, value, 0.5), expected, float(np.max(np.abs(value))))


def _same_fields(fast: object, slow: object) -> None:
    assert type(fast) is type(slow)
    names = [f.name for f in dataclasses.fields(slow)]  # type: ignore[arg-type]
    assert vars(fast).keys() == vars(slow).keys() == set(names)
    for name in names:
        assert getattr(fast, name) is getattr(slow, name), name


def test_controller_output_trusted_is_the_constructor() -> None:
    pose = Pose(np.array([0.0, 0.1, 0.0]), np.eye(3))
    com = np.array([0.0, 0.0, 0.3])
    given = dict(
        phase=Phase.SINGLE_SUPPORT,
        support=Side.RIGHT,
        support_pose=pose,
        swing_foot=pose,
        pelvis=pose,
        com_desired_m=com,
        swing_foot_loaded=False,
    )
    _same_fields(ControllerOutput.trusted(**given), ControllerOutput(**given))  # the defaults too
    more = dict(given, free_foot_gain=0.5, hand_swing_m=(0.01, -0.01), gesture_pelvis_gain=0.3, com_feedback_share=0.2)
    _same_fields(ControllerOutput.trusted(**more), ControllerOutput(**more))


def test_with_body_is_replace() -> None:
    pose = Pose(np.array([0.0, 0.1, 0.0]), np.eye(3))
    out = ControllerOutput.trusted(
        Phase.SINGLE_SUPPORT, Side.RIGHT, pose, pose, pose, np.zeros(3), False, 0.5, (0.01, -0.01), 0.7, 0.2
    )
    pelvis, com = Pose(np.array([0.0, 0.0, 0.4]), np.eye(3)), np.array([0.0, 0.0, 0.3])
    _same_fields(
        out.with_body(pelvis, com, 0.3),
        dataclasses.replace(out, pelvis=pelvis, com_desired_m=com, gesture_pelvis_gain=0.3),
    )


def test_blend_hold_is_a_millisecond_move_to_the_point() -> None:
    point = np.array([0.01, -0.02, 0.3])
    point.setflags(write=False)
    held, moved = Blend(np.zeros(3)), Blend(np.zeros(3))
    held.hold(point, 1.0)
    moved.to(point, 1.0, 1e-3, point)
    for t in (1.0, 1.0005, 1.001, 2.0):
        assert held.at(t).tobytes() == moved.at(t).tobytes()
    assert held.start is point  # read-only: taken, not copied


def test_side_other_is_the_other_side() -> None:
    assert Side.LEFT.other is Side.RIGHT and Side.RIGHT.other is Side.LEFT
    assert Side.LEFT.other.other is Side.LEFT


def test_shuffle_targets_trusted_is_the_constructor() -> None:
    args = (np.zeros(3), Pose(np.zeros(3), np.eye(3)), True, 0.25, False, Side.LEFT)
    _same_fields(ShuffleTargets.trusted(*args), ShuffleTargets(*args))


def test_tick_record_and_trace_trusted_are_the_constructors() -> None:
    args = (3, 0.03, object(), np.zeros(2), object(), np.ones(2), 12.5)
    _same_fields(TickRecord.trusted(*args), TickRecord(*args))  # type: ignore[arg-type]
    parts = (object(), object(), object(), object())
    _same_fields(TickTrace.trusted(*parts), TickTrace(*parts))  # type: ignore[arg-type]


def test_pose_taking_freezes_without_copying() -> None:
    pos, rot = np.array([0.1, 0.2, 0.3]), np.eye(3)
    pose = Pose.taking(pos, rot)
    assert pose.pos_m is pos and pose.rot is rot
    assert not pos.flags.writeable and not rot.flags.writeable
    with pytest.raises(ValueError):
        pos[0] = 1.0  # the caller cannot change the pose afterwards by accident


@pytest.fixture(scope="module")
def pushed_states() -> tuple[list, BalanceController]:
    """Real states: quiet stance, a forward push the ankles and a step take, the rebound (sim/default)."""
    states, controller = states_of_push(3.0, Push(1.0, 0.0, 1.0))
    assert controller.steps_taken > 0  # the states cover a step, not only quiet stance
    return states, controller


def _ankle_offset_numpy(
    held: np.ndarray, xi: np.ndarray, com: np.ndarray, gain: float, inside: float, max_m: float, width: float
) -> np.ndarray:
    """The ankle strategy's offset as balance.py computed it on arrays before the kernel (play.py's play then too)."""
    lead = np.asarray(xi[:2]) - np.asarray(com[:2])
    shift = -gain * inside * lead
    norm = vectors.norm(shift)
    if norm > max_m:
        shift *= max_m / norm
    gap = shift - held
    gap_norm = float(np.linalg.norm(gap))
    return held.copy() if gap_norm <= width else held + gap * (1.0 - width / gap_norm)


def test_ankle_offset_kernel_is_the_numpy_version_on_real_states(pushed_states: tuple[list, BalanceController]) -> None:
    states, controller = pushed_states
    max_m = controller.scale.ankle_max_m
    width = controller.settings.ankle.gain * controller.scale.ankle_play_m
    branches = {"bounded": 0, "held": 0, "followed": 0}
    # up to 3x the gain, so the offset also reaches its bound
    for gain, inside, share in itertools.product(
        controller.settings.ankle.gain * np.array([1.0, 3.0]), (0.0, 0.37, 1.0), (0.0, 0.6, 1.0)
    ):
        held = np.zeros(2)
        for state in states:
            xi, com = state.capture_point_m, state.com_m
            expected = _ankle_offset_numpy(held, xi, com, gain, inside, max_m, share * width)
            fast = ankle_offset(*held.tolist(), *xi[:2].tolist(), *com[:2].tolist(), gain, inside, max_m, share * width)
            assert_rounds_as_numpy(fast, expected, max_m)
            shift = -gain * inside * (np.asarray(xi[:2]) - np.asarray(com[:2]))
            branches["bounded"] += vectors.norm(shift) > max_m
            branches["held" if np.array_equal(expected, held) else "followed"] += 1
            held = expected
    assert all(n > 0 for n in branches.values()), branches  # every branch of the kernel was compared


def test_sole_hulls_are_the_hulls_of_the_soles_and_follow_a_new_pose() -> None:
    robot = RobotModel.load("tall")
    hulls = SoleHulls(robot.feet)
    rng = np.random.default_rng(5)
    for side in Side:
        for _ in range(20):
            yaw = rng.uniform(-0.5, 0.5)
            rot = np.array([[np.cos(yaw), -np.sin(yaw), 0.0], [np.sin(yaw), np.cos(yaw), 0.0], [0.0, 0.0, 1.0]])
            pose = Pose(rng.normal(scale=0.1, size=3), rot)  # a new Pose: a step, a shuffle's landing
            hull = hulls.of(side, pose)
            assert np.array_equal(hull, convex_hull(sole_corners(pose, robot.feet[side])))
            assert hulls.of(side, pose) is hull  # the same pose again: not rebuilt

"""The estimator's, the feedback's, the composer's and the loop's per-tick fast paths give what the plain
ones gave, bit for bit (numpy's BLAS rounding: tests/rounding_support.py): a trajectory stays the same only if every float and every field does."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
from rounding_support import assert_rounds_as_numpy  # beside this file

from robot_idle.compiled import kernel
from robot_idle.geometry import vectors
from robot_idle.geometry.side import Side
from robot_idle.pipeline.compose import _GazeBase
from robot_idle.pipeline.control.nominal import NominalBody
from robot_idle.pipeline.control.tipped_state import TippingEstimator, _angle_of_cosine
from robot_idle.robot.model import RobotModel
from robot_idle.runtime.measured import ImuReading, Measured
from robot_idle.runtime.safety import SafetyResult


@kernel()
def _matvec3(m: np.ndarray, v: np.ndarray) -> np.ndarray:
    out = np.empty(3)
    vectors.matvec3_into(m, v, out)
    return out


def _matrices(n: int) -> list[np.ndarray]:
    rng = np.random.default_rng(13)
    return [rng.normal(size=(3, 3)) * 10.0 ** rng.uniform(-4, 1) for _ in range(n)]


def _largest(terms: np.ndarray) -> float:
    return float(np.max(np.abs(terms)))


def test_dot3_is_numpys_dot_bit_for_bit() -> None:
    mats = _matrices(20000)
    for a, b in zip(mats, mats[::-1], strict=True):
        # strided columns, as the estimator's
        assert_rounds_as_numpy(vectors.dot3(a[:, 2], b[:, 2]), float(a[:, 2] @ b[:, 2]), _largest(a[:, 2] * b[:, 2]))
        assert_rounds_as_numpy(vectors.dot3(a[0], b[1]), float(a[0] @ b[1]), _largest(a[0] * b[1]))  # contiguous rows


def test_matvec3_is_numpys_product_bit_for_bit() -> None:
    mats = _matrices(20000)
    for m, v in zip(mats, mats[::-1], strict=True):
        assert_rounds_as_numpy(_matvec3(m, v[1]), m @ v[1], _largest(m * v[1]))


def test_the_soles_angle_is_the_numpy_dot_of_their_normals(default_robot: RobotModel) -> None:
    """The tipping estimator's soles_apart_rad, now from its kernel, against the expression it replaced."""
    estimator = TippingEstimator(default_robot)
    nominal = NominalBody.of(default_robot)
    rng = np.random.default_rng(13)
    stance = np.asarray(default_robot.stance_rad, dtype=float)
    for _ in range(200):
        q = np.clip(stance + 0.2 * rng.normal(size=stance.shape), default_robot.lower_rad, default_robot.upper_rad)
        support = Side.LEFT if rng.uniform() < 0.5 else Side.RIGHT
        pose = nominal.feet[support]
        state = estimator.update(Measured(0.0, q, np.zeros_like(q), None), support, pose)
        kin = estimator.kinematics
        kin.solve(q, support, pose)
        other = kin.sole_pose(support.other).rot
        expected = math.acos(max(-1.0, min(1.0, float(pose.rot[:, 2] @ other[:, 2]))))
        assert_rounds_as_numpy(state.soles_apart_rad, expected, 1.0)
    assert state.soles_apart_rad > 0.0  # the poses tilt the soles apart: not a case of identical normals


def test_the_kernels_angle_of_a_cosine_is_pythons_clamped_acos() -> None:
    rng = np.random.default_rng(13)
    cosines = [*rng.uniform(-1.2, 1.2, 3000), *(1.0 - rng.uniform(0.0, 1e-6, 1000)), math.nan, 1.0, -1.0, math.inf]
    for c in cosines:
        expected = math.acos(max(-1.0, min(1.0, float(c))))
        assert np.float64(_angle_of_cosine(float(c))).tobytes() == np.float64(expected).tobytes()


def test_gaze_base_is_computed_for_each_nominal(default_robot: RobotModel) -> None:
    nominal = NominalBody.of(default_robot)
    base = nominal.gaze_in_pelvis
    expected = (math.atan2(base[1], base[0]), -math.asin(max(-1.0, min(1.0, base[2]))))
    cache = _GazeBase()
    assert cache.angles(nominal) == expected
    turned = dataclasses.replace(nominal, gaze_in_pelvis=np.array([0.0, 1.0, 0.0]))
    assert cache.angles(turned) == (math.pi / 2, -0.0)  # another body: its own angles, not the cached ones
    assert cache.angles(nominal) == expected


def test_trusted_constructors_are_the_dataclass_constructors() -> None:
    q, qd, quat = np.arange(3.0), np.ones(3), np.array([1.0, 0.0, 0.0, 0.0])
    imu = ImuReading.trusted(quat, qd, q)
    assert imu == ImuReading(quat, qd, q)
    assert Measured.trusted(0.5, q, qd, imu) == Measured(0.5, q, qd, imu)
    assert Measured.trusted(0.5, q, qd, None) == Measured(0.5, q, qd, None)
    assert SafetyResult.trusted(q, 2, 1) == SafetyResult(q, 2, 1, False)
    for made in (imu, Measured.trusted(0.5, q, qd, imu), SafetyResult.trusted(q, 2, 1)):
        assert dataclasses.fields(made)  # a real instance of the dataclass, frozen as the constructor's
        field = dataclasses.fields(made)[0].name
        try:
            setattr(made, field, None)
        except dataclasses.FrozenInstanceError:
            continue
        raise AssertionError(f"{type(made).__name__} is not frozen")

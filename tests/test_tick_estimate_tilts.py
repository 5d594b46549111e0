"""The trunk's tilts and heading slip, compiled (estimate_tilts.trunk_tilts, inside the tipping estimator's kernel and
called by the plain estimator), give the Python floats they were computed in before, to the bit: on every tick of
pushed runs of both robots and on random rotations, quaternions and mounts."""

from __future__ import annotations

import math

import numpy as np
import pytest

from robot_idle.app.simulate import SimOptions, run_simulation
from robot_idle.geometry.pose import Pose
from robot_idle.geometry.side import Side
from robot_idle.pipeline.estimate import Estimator
from robot_idle.pipeline.estimate_tilts import NO_IMU, NO_MOUNT, trunk_tilts
from robot_idle.robot.model import RobotModel
from robot_idle.runtime.measured import Measured
from robot_idle.simulation.mujoco_backend import Push


def _tilts_in_python(
    trunk_rot: np.ndarray, quat: np.ndarray | None, mount: np.ndarray
) -> tuple[float, float, float, float]:
    """Estimator.tilts and _heading_slip as they were in Python (the reference): kinematic and sensed tilt, the IMU's
    and the plan's heading."""
    rot = trunk_rot.tolist()
    kin_tilt = math.acos(max(-1.0, min(1.0, rot[2][2])))
    if quat is None:
        return kin_tilt, kin_tilt, 0.0, 0.0
    w, x, y, z = quat.tolist()
    zx, zy, zz = 2 * (x * z - w * y), 2 * (y * z + w * x), w * w - x * x - y * y + z * z
    mx, my, mz = mount[2].tolist()
    tilt = math.acos(max(-1.0, min(1.0, zx * mx + zy * my + zz * mz)))
    fx, fy, fz = mount[0].tolist()
    ax = (1 - 2 * (y * y + z * z)) * fx + 2 * (x * y - w * z) * fy + 2 * (x * z + w * y) * fz
    ay = 2 * (x * y + w * z) * fx + (1 - 2 * (x * x + z * z)) * fy + 2 * (y * z - w * x) * fz
    return kin_tilt, tilt, math.atan2(ay, ax), math.atan2(rot[1][0], rot[0][0])


class _Reference:
    """After every tick: the Python tilts of that tick's reading and posed trunk against the estimated state's."""

    def __init__(self) -> None:
        self.behaviour: object = None
        self.offset: float | None = None
        self.ticks = 0
        self.most_tilt = 0.0

    def on_tick(self, record: object) -> None:
        estimator = self.behaviour.estimator  # type: ignore[attr-defined]
        state = self.behaviour.last.state  # type: ignore[attr-defined]
        imu = record.measured.imu  # type: ignore[attr-defined]
        kin, tilt, imu_heading, plan_heading = _tilts_in_python(
            estimator.kinematics.trunk_rotation(), imu.quat_wxyz, estimator._imu_in_trunk
        )
        if self.offset is None:
            self.offset = plan_heading - imu_heading
        slip = math.remainder(imu_heading + self.offset - plan_heading, 2.0 * math.pi)
        assert (state.kinematic_tilt_rad, state.trunk_tilt_rad, state.heading_slip_rad) == (kin, tilt, slip)
        self.ticks += 1
        self.most_tilt = max(self.most_tilt, tilt)


@pytest.mark.parametrize(("robot_name", "push"), [("default", Push(1.0, 90.0, 1.5)), ("tall", Push(1.0, 0.0, 2.6))])
def test_estimated_tilts_are_the_python_ones(robot_name: str, push: Push) -> None:
    reference = _Reference()
    run_simulation(
        SimOptions(robot=robot_name, seconds=3.0, seed=1, mood="nervous", pushes=(push,)),
        extra_observers=(reference,),
        on_behaviour=lambda behaviour: setattr(reference, "behaviour", behaviour),
    )
    assert reference.ticks == 300 and reference.most_tilt > 0.02  # the push tipped the trunk


def _rotation(rng: np.random.Generator) -> np.ndarray:
    q, r = np.linalg.qr(rng.normal(size=(3, 3)))
    return q * np.sign(np.diag(r))


def test_trunk_tilts_are_the_python_ones_on_random_inputs() -> None:
    rng = np.random.default_rng(5)
    for _ in range(5000):
        trunk, mount = _rotation(rng), _rotation(rng)
        quat = rng.normal(size=4)
        quat /= np.linalg.norm(quat)
        assert trunk_tilts(trunk, quat, mount) == _tilts_in_python(trunk, quat, mount)
        assert trunk_tilts(trunk, NO_IMU, NO_MOUNT) == _tilts_in_python(trunk, None, NO_MOUNT)
    # Entries past +-1 (rounding) clip as before.
    assert trunk_tilts(np.diag([1.0, 1.0, 1.0 + 1e-15]), NO_IMU, NO_MOUNT)[0] == 0.0


def test_plain_estimator_without_an_imu() -> None:
    """The plain estimator's tilts with no IMU: the kinematic tilt twice and no slip, as before."""
    robot = RobotModel.load("default")
    q = np.asarray(robot.stance_rad, dtype=float).copy()
    q[0] += 0.1
    state = Estimator(robot).update(Measured(0.0, q, np.zeros_like(q), None), Side.LEFT, Pose.identity())
    trunk = Estimator(robot)
    trunk.kinematics.solve(q, Side.LEFT, Pose.identity())
    kin = _tilts_in_python(trunk.kinematics.trunk_rotation(), None, NO_MOUNT)[0]
    assert kin > 0.0
    assert (state.kinematic_tilt_rad, state.trunk_tilt_rad, state.heading_slip_rad) == (kin, kin, 0.0)

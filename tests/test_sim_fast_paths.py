"""The simulator's and the run monitor's per-tick fast paths give what the plain ones gave, bit for bit.

A tick's physics steps are one MuJoCo call without a push (the sensors computed in the last only), its reading and its
servo commands one compiled pass each, the monitor's limit check too: a run's trajectory and its report
stay the same only if every step and every count does.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from robot_idle.errors import BackendError
from robot_idle.geometry.side import Side
from robot_idle.robot.model import RobotModel
from robot_idle.robot.transmission import Transmission
from robot_idle.simulation.mujoco_backend import MujocoSim, Push, SimSettings
from robot_idle.simulation.telemetry import _watch_slips, within_bounds


def _state(sim: MujocoSim) -> bytes:
    d = sim.data
    return np.concatenate([[d.time], d.qpos, d.qvel, d.qacc, d.act, d.ctrl, d.sensordata]).tobytes()


def _step_one_by_one(sim: MujocoSim, t_s: float) -> None:
    """The reference: one mj_step at a time until the simulated time reaches ``t_s``."""
    while sim.data.time + 0.5 * sim.model.opt.timestep < t_s:
        mujoco.mj_step(sim.model, sim.data)


def test_a_ticks_steps_in_one_call_are_the_steps_one_by_one(default_robot: RobotModel) -> None:
    batched, single = MujocoSim(default_robot), MujocoSim(default_robot)
    for sim in (batched, single):
        sim.place_in_stance()
    rng = np.random.default_rng(13)
    stance = np.asarray(default_robot.stance_rad, dtype=float)
    dt = 0.01
    for k in range(1, 120):
        # Targets that move, so contacts come and go; the same for both.
        q = stance + 0.05 * rng.normal(size=stance.shape)
        batched.write(q)
        single.write(q)
        batched.step_until(k * dt)
        _step_one_by_one(single, k * dt)
        assert _state(batched) == _state(single), f"tick {k}"
        assert batched.model.opt.disableflags == single.model.opt.disableflags, "the sensors are on again after a tick"
    assert batched.data.time == pytest.approx(119 * dt)


def test_steps_with_a_push_are_still_taken_one_by_one(default_robot: RobotModel) -> None:
    sim = MujocoSim(default_robot)
    sim.place_in_stance()
    sim.schedule_push(Push(0.013, 90.0, 0.5, duration_s=0.005))  # starts and ends between a tick's steps
    sim.step_until(0.01)
    sim.step_until(0.02)
    assert sim.data.time == pytest.approx(0.02)
    assert not np.any(sim.data.xfrc_applied)  # the push ended, its force taken off again
    assert sim.data.qvel[1] > 0.0  # and it pushed the robot sideways (+y at heading 0)


def test_within_bounds_is_numpys_comparison() -> None:
    rng = np.random.default_rng(13)
    lower, upper = -rng.uniform(0.5, 2.0, 20), rng.uniform(0.5, 2.0, 20)
    for _ in range(3000):
        q = rng.uniform(-2.2, 2.2, 20) * (rng.uniform() < 0.5)  # half of them all zeros: inside
        if rng.uniform() < 0.1:
            q[rng.integers(20)] = rng.choice([np.nan, np.inf, -np.inf])
        expected = bool((q >= lower).all() and (q <= upper).all())
        assert within_bounds(q, lower, upper) is expected


def test_foot_force_pair_is_the_dicts(default_robot: RobotModel) -> None:
    sim = MujocoSim(default_robot)
    sim.place_in_stance()
    assert sim.foot_normal_force_pair() == (0.0, 0.0) or sim.data.ncon > 0
    sim.step_until(0.2)
    forces = sim.foot_normal_forces()
    assert sim.foot_normal_force_pair() == (forces[Side.LEFT], forces[Side.RIGHT])
    assert min(forces.values()) > 0.0  # both feet carry the robot: the pair is not the empty case


def test_a_diverged_state_is_refused(default_robot: RobotModel) -> None:
    sim = MujocoSim(default_robot)
    sim.data.qacc[3] = np.nan
    with pytest.raises(BackendError, match="diverged"):
        sim._check_finite()


def test_a_reading_is_the_quantised_state_and_the_imus_sensors(default_robot: RobotModel) -> None:
    sim = MujocoSim(default_robot)
    sim.place_in_stance()
    sim.step_until(0.05)
    r, d = sim.robot, sim.data
    measured = sim.read()
    steps = np.broadcast_to(r.encoder_step_rad, r.n_joints)
    assert measured.q_rad.tobytes() == (np.round(d.qpos[r.qpos_adr] / steps) * steps).tobytes()
    v = sim.settings.velocity_step_rad_s
    assert measured.qd_rad_s.tobytes() == (np.round(d.qvel[r.dof_adr] / v) * v).tobytes()
    assert r.imu_sensor_adr is not None and measured.imu is not None
    qa, ga, aa = r.imu_sensor_adr
    assert measured.imu.quat_wxyz.tobytes() == d.sensordata[qa : qa + 4].tobytes()
    assert measured.imu.gyro_rad_s.tobytes() == d.sensordata[ga : ga + 3].tobytes()
    assert measured.imu.acc_m_s2.tobytes() == d.sensordata[aa : aa + 3].tobytes()
    unquantised = MujocoSim(default_robot, settings=SimSettings(velocity_step_rad_s=0.0))
    unquantised.step_until(0.05)
    assert unquantised.read().qd_rad_s.tobytes() == unquantised.data.qvel[r.dof_adr].tobytes()


def test_a_servo_per_joint_is_the_matrix_product_bit_for_bit() -> None:
    rng = np.random.default_rng(13)
    n = 12
    for trial in range(300):
        columns = rng.permutation(n)
        matrix = np.zeros((n, n))
        matrix[np.arange(n), columns] = rng.choice([1.0, -1.0, 2.5, rng.uniform(-3.0, 3.0)], n)
        offset = rng.uniform(-0.5, 0.5, n) * (trial % 2)
        transmission = Transmission(matrix, offset)
        q = rng.uniform(-2.0, 2.0, n) * (rng.uniform(size=n) < 0.8)  # zeros too: the sign of a zero
        q[rng.integers(n)] = -0.0
        expected = np.asarray(matrix @ q + offset, dtype=float)
        assert transmission.servo_of(q).tobytes() == expected.tobytes()
        ctrl = np.full(n + 2, 7.0)
        index = rng.permutation(n + 2)[:n]
        transmission.servo_into(q, ctrl, index)
        assert ctrl[index].tobytes() == expected.tobytes()
        q[rng.integers(n)] = rng.choice([np.nan, np.inf])  # the product's own spread of a non-finite target
        with np.errstate(invalid="ignore"):
            np.testing.assert_array_equal(transmission.servo_of(q), matrix @ q + offset)
    coupled = Transmission(np.array([[1.0, 0.5], [0.5, -1.0]]), np.zeros(2))  # a differential: the product
    q2 = np.array([0.3, -0.7])
    assert coupled.servo_of(q2).tobytes() == (coupled.matrix @ q2 + coupled.offset).tobytes()


def test_the_slip_watch_is_the_python_one() -> None:
    """_watch_slips against the per-foot Python it replaced: anchor on the first loaded tick, drift from it."""
    rng = np.random.default_rng(13)
    anchors = np.zeros((2, 3))
    reference: list[tuple[float, float] | None] = [None, None]
    slip = expected = 0.0
    for _ in range(3000):
        forces = rng.choice([0.0, 5.0, 50.0, np.nan], 2, p=[0.1, 0.1, 0.75, 0.05])
        positions = [rng.normal(0.0, 0.01, 3), rng.normal(0.0, 0.01, 3)]
        slip = _watch_slips(forces[0], forces[1], 10.0, positions[0], positions[1], anchors, slip)
        for row in range(2):
            if forces[row] >= 10.0:
                x, y = positions[row][:2].tolist()
                anchor = reference[row]
                if anchor is None:
                    reference[row] = (x, y)
                else:
                    dx, dy = x - anchor[0], y - anchor[1]
                    expected = max(expected, math.sqrt(dx * dx + dy * dy))
            else:
                reference[row] = None
        assert slip == expected
    assert slip > 0.0

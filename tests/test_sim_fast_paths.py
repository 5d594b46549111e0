"""The simulator's and the run monitor's per-tick fast paths give what the plain ones gave, bit for bit.

A tick's physics steps are one MuJoCo call without a push, the monitor's limit check is one compiled
pass: a run's trajectory and its report stay the same only if every step and every count does.
"""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from robot_idle.geometry.side import Side
from robot_idle.robot.model import RobotModel
from robot_idle.simulation.mujoco_backend import MujocoSim, Push
from robot_idle.simulation.telemetry import within_bounds


def _state(sim: MujocoSim) -> bytes:
    d = sim.data
    return np.concatenate([[d.time], d.qpos, d.qvel, d.qacc, d.act, d.ctrl]).tobytes()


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

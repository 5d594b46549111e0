"""The simulator's foot loads, read from the solver's constraint forces, against mj_contactForce.

MujocoSim.foot_normal_forces sums each foot's contact normal forces without a MuJoCo call per
contact (the run monitor reads it every tick); it must give the very floats mj_contactForce
gives, for both friction cone types, standing and with a foot in the air.
"""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from robot_idle.geometry.side import Side
from robot_idle.robot.model import RobotModel
from robot_idle.simulation.mujoco_backend import MujocoSim


def _by_mj_contact_force(sim: MujocoSim) -> dict[Side, float]:
    m, d = sim.model, sim.data
    wrench = np.zeros(6)
    forces = {}
    for side in Side:
        body = sim.robot.feet[side].frame.body_id(m)
        total = 0.0
        for i in range(d.ncon):
            geom = d.contact.geom[i]
            if body in (m.geom_bodyid[geom[0]], m.geom_bodyid[geom[1]]):
                mujoco.mj_contactForce(m, d, i, wrench)
                total += abs(float(wrench[0]))
        forces[side] = total
    return forces


@pytest.mark.parametrize("cone", [mujoco.mjtCone.mjCONE_PYRAMIDAL, mujoco.mjtCone.mjCONE_ELLIPTIC])
def test_foot_forces_are_mj_contact_force_sums(default_robot: RobotModel, cone: mujoco.mjtCone) -> None:
    sim = MujocoSim(default_robot)
    sim.model.opt.cone = cone
    sim._pyramidal = cone == mujoco.mjtCone.mjCONE_PYRAMIDAL  # the backend reads the cone type once
    weight = sim.robot_mass_kg * 9.81
    for _ in range(50):  # settle onto the ground
        mujoco.mj_step(sim.model, sim.data)
    standing = sim.foot_normal_forces()
    assert standing == _by_mj_contact_force(sim)
    assert 0.8 * weight < sum(standing.values()) < 1.2 * weight  # the measure sees the robot's weight
    # Lift the right foot off the ground: its load is zero, the left one carries the robot.
    right = sim.robot.feet[Side.RIGHT].frame.body_id(sim.model)
    sim.data.xfrc_applied[right, 2] = 0.8 * weight
    for _ in range(30):
        mujoco.mj_step(sim.model, sim.data)
    lifted = sim.foot_normal_forces()
    assert lifted == _by_mj_contact_force(sim)
    assert lifted[Side.RIGHT] == 0.0 and lifted[Side.LEFT] > 0.0

"""What the strategies before a step do: the ankle and hip strategies with real physics, the VPP trunk law as the law
it is, and the trunk's measured inertia as the hip strategy uses it.

docs/balance.md, "What each strategy adds": the ankle strategy adds up to 0.14 N s on the default robot (backward),
the VPP law steers the ground force at a point above the CoM (a posture law; it does not add envelope); the hip
strategy turns the trunk toward a fall past the soles' edge so the CMP moves beyond the CoP ("The hip strategy")."""

from __future__ import annotations

import numpy as np
import pytest

from robot_idle.app.simulate import SimOptions, run_simulation
from robot_idle.pipeline.control.nominal import NominalBody
from robot_idle.pipeline.control.pendulum import GRAVITY_M_S2
from robot_idle.pipeline.control.trunk_inertia import TrunkInertia
from robot_idle.pipeline.control.trunk_vpp import vpp_force, vpp_trunk_offset, vpp_trunk_torque
from robot_idle.robot.model import RobotModel
from robot_idle.simulation.mujoco_backend import Push

# The default robot backward (6140b56): the default stands to 1.02 N s, with the ankle strategy off to 0.88.
BACKWARD_BEYOND_NO_ANKLE_NS = 0.95


def test_the_ankle_strategy_holds_a_backward_push_the_step_alone_does_not() -> None:
    push = (Push(1.0, 180.0, BACKWARD_BEYOND_NO_ANKLE_NS),)
    with_ankle = run_simulation(SimOptions(robot="default", seconds=4.0, seed=1, mood="calm", pushes=push))
    without = run_simulation(
        SimOptions(robot="default", seconds=4.0, seed=1, mood="calm", pushes=push, strategies=(("ankle", False),))
    )
    assert not with_ankle.report.fell
    assert without.report.fell, "stood without the ankle strategy: the push does not test it"


# Steps off, between the envelope of the ankle strategy alone and that with the hip strategy (0.01 N s bisection,
# docs/balance.md "The hip strategy"): the default robot forward 1.0513 against 1.0863 N s, the tall one backward
# 1.8121 against 1.8738. The trunk's lean toward the fall holds both; without it, or with the VPP law alone as the
# hip strategy was before, the robot falls.
BEYOND_ANKLE = [("default", 0.0, 1.07), ("tall", 180.0, 1.845)]


@pytest.mark.parametrize(("name", "direction_deg", "impulse_ns"), BEYOND_ANKLE)
def test_the_hip_strategy_holds_a_push_the_ankle_strategy_alone_does_not(
    name: str, direction_deg: float, impulse_ns: float
) -> None:
    push = (Push(1.0, direction_deg, impulse_ns),)
    options = dict(robot=name, seconds=4.0, seed=1, mood="calm", pushes=push)
    with_hip = run_simulation(SimOptions(**options, strategies=(("step", False),)))
    without = run_simulation(SimOptions(**options, strategies=(("step", False), ("hip", False))))
    assert not with_hip.report.fell
    assert without.report.fell, "stood without the hip strategy: the push does not test it"


@pytest.mark.parametrize("name", ["default", "tall"])
def test_the_trunk_inertia_the_hip_strategy_counts_on(name: str) -> None:
    """A lean with the hips moving back holds the CoM, and its angular momentum about the CoM is less than the
    trunk's alone about the hips (the legs' share moves against it); the reach is the hip joints' range."""
    robot = RobotModel.load(name)
    trunk = TrunkInertia.of(robot, NominalBody.of(robot))
    for axis in trunk.axes:
        assert 0.0 < axis.inertia_kg_m2 < axis.hip_inertia_kg_m2
        assert axis.pelvis_shift_m_per_rad > 0.0
        assert min(axis.reach_rad) > 0.0
        assert axis.max_acceleration_rad_s2 <= axis.speed_rad_s / axis.lag_s
    hips = [i for i, j in enumerate(robot.joint_names) if "hip_pitch" in j]
    flex = min(robot.stance_rad[i] - robot.lower_rad[i] for i in hips)  # negative pitch flexes the hip forward
    assert trunk.forward.reach_rad[1] == pytest.approx(flex)


COM = np.array([0.0, 0.0, 0.30])
HIP = np.array([0.0, 0.0, 0.24])
MASS_KG = 2.5
VPP_ABOVE_M = 0.1


def test_the_ground_force_points_at_the_pivot_and_carries_the_weight() -> None:
    cop = np.array([0.04, -0.01, 0.0])  # at the toe, a little to the right
    force = vpp_force(COM, cop, VPP_ABOVE_M, MASS_KG)
    pivot = COM + np.array([0.0, 0.0, VPP_ABOVE_M])
    assert force[2] == pytest.approx(MASS_KG * GRAVITY_M_S2)
    assert np.allclose(np.cross(pivot - cop, force), 0.0, atol=1e-12)  # its line passes through the pivot
    # The moment about the CoM is that of a force through a point above it: it turns the body back from the toe,
    # which moves the centroidal moment pivot back toward the CoM (a posture law).
    moment_about_com = np.cross(cop - COM, force)
    assert moment_about_com[1] < 0.0 and force[0] < 0.0


def test_no_trunk_turn_with_the_cop_under_the_hip_and_a_bounded_one_at_the_edge() -> None:
    under = np.array([0.0, 0.0, 0.0])
    assert np.allclose(vpp_trunk_torque(COM, under, HIP, VPP_ABOVE_M, MASS_KG), 0.0)
    edge = np.array([0.05, 0.0, 0.0])
    tau = vpp_trunk_torque(COM, edge, HIP, VPP_ABOVE_M, MASS_KG)
    assert tau[1] < 0.0 and abs(tau[0]) < 1e-12  # pitch only, for a CoP straight ahead
    args = dict(ground_z_m=0.0, hip_m=HIP, vpp_above_com_m=VPP_ABOVE_M, mass_kg=MASS_KG, legs=2, gain=1.0)
    stiff = vpp_trunk_offset(COM, edge[:2], stiffness_nm_rad=(21.0, 21.0), max_rad=0.35, **args)
    assert stiff[1] == pytest.approx(tau[1] / (2 * 21.0))  # a position servo's goal offset: torque / (n kp)
    soft = vpp_trunk_offset(COM, edge[:2], stiffness_nm_rad=(0.01, 0.01), max_rad=0.35, **args)
    assert np.linalg.norm(soft) == pytest.approx(0.35)  # bounded

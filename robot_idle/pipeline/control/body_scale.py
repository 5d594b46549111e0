"""BodyScale: the robot's own sizes and servo figures that every balance length, time and gain scales from.

Nothing in the balance controller names a robot: step limits are fractions of the leg, times are
multiples of the pendulum's time constant or of the servos' lag, margins are fractions of the sole.
This module measures those references once, from the robot description and its MJCF:

- leg length: hip (the topmost joint of a sole's chain) to the sole, vertically, in the stance;
- CoM height over the soles in the stance, and omega = sqrt(g / z0);
- the soles' length and width, and the stance width (sole centre to sole centre);
- the leg servos' lag: a position servo modelled as kp on the error against damping (first order),
  time constant damping / kp, the mean over the leg joints; and their no-load speed (the slowest);
- the hip pitch servos' stiffness (kp), for turning a hip torque into a goal offset;
  (each kp the joint's, through its gear: RobotModel.joint_stiffness_nm_per_rad)
- the leg encoders' step (the coarsest), what the kinematic CoM's resolution scales from.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from robot_idle.geometry.side import Side
from robot_idle.pipeline.control.nominal import NominalBody
from robot_idle.pipeline.control.pendulum import GRAVITY_M_S2
from robot_idle.pipeline.control.stance_kinematics import StanceKinematics
from robot_idle.robot.model import RobotModel


@dataclass(frozen=True)
class BodyScale:
    mass_kg: float
    leg_m: float
    com_height_m: float
    omega_rad_s: float
    sole_length_m: float
    sole_width_m: float
    stance_width_m: float
    servo_lag_s: float
    leg_speed_rad_s: float
    hip_pitch_kp_nm_rad: float
    hip_roll_kp_nm_rad: float
    encoder_step_rad: float

    @property
    def pendulum_time_s(self) -> float:
        """1 / omega: the LIPM's time constant."""
        return 1.0 / self.omega_rad_s

    @staticmethod
    def of(robot: RobotModel, nominal: NominalBody | None = None) -> BodyScale:
        nominal = nominal or NominalBody.of(robot)
        model = robot.model
        stance = StanceKinematics.of(robot, nominal)
        data = stance.data
        ours = stance.joint_index
        legs: list[float] = []
        lags: list[float] = []
        speeds: list[float] = []
        steps: list[float] = []
        hip_axes: list[tuple[np.ndarray, int]] = []
        for side in Side:
            sole_pos, _ = robot.feet[side].frame.pose(data)
            chain = stance.leg_joints(model, side)
            if not chain:
                continue
            top = chain[-1]  # the joint nearest the trunk: the hip
            legs.append(float(data.xanchor[top][2] - sole_pos[2]))
            for j in chain:
                i = ours[j]
                kp = float(robot.joint_stiffness_nm_per_rad[i, i])  # the servo's, through its gear
                if kp > 0:
                    lags.append(float(model.dof_damping[robot.dof_adr[i]]) / kp)
                speeds.append(float(robot.max_speed_rad_s[i]))
                steps.append(float(robot.encoder_step_rad[i]))
                hip_axes.append((data.xaxis[j].copy(), i))
        com_height = float(nominal.com_m[2] - nominal.feet[Side.LEFT].pos_m[2])
        soles = [robot.feet[s] for s in Side]
        width = float(np.linalg.norm((nominal.feet[Side.LEFT].pos_m - nominal.feet[Side.RIGHT].pos_m)[:2]))

        def kp_about(axis: np.ndarray) -> float:
            gains = [float(robot.joint_stiffness_nm_per_rad[i, i]) for a, i in hip_axes if abs(float(a @ axis)) > 0.9]
            return max(gains) if gains else 1.0

        return BodyScale(
            mass_kg=robot.total_mass_kg,
            leg_m=float(np.mean(legs)) if legs else com_height,
            com_height_m=com_height,
            omega_rad_s=math.sqrt(GRAVITY_M_S2 / max(com_height, 1e-3)),
            sole_length_m=min(f.length_m for f in soles),
            sole_width_m=min(f.width_m for f in soles),
            stance_width_m=width,
            servo_lag_s=float(np.mean(lags)) if lags else 0.05,
            leg_speed_rad_s=min(speeds) if speeds else 5.0,
            hip_pitch_kp_nm_rad=kp_about(np.array([0.0, 1.0, 0.0])),
            hip_roll_kp_nm_rad=kp_about(np.array([1.0, 0.0, 0.0])),
            encoder_step_rad=max(steps) if steps else float(np.max(robot.encoder_step_rad)),
        )


def describe(scale: BodyScale) -> str:
    return (
        f"mass {scale.mass_kg:.2f} kg, leg {scale.leg_m:.3f} m, CoM {scale.com_height_m:.3f} m "
        f"(omega {scale.omega_rad_s:.2f} rad/s), sole {scale.sole_length_m:.3f} x {scale.sole_width_m:.3f} m, "
        f"stance width {scale.stance_width_m:.3f} m, servo lag {1000 * scale.servo_lag_s:.0f} ms, "
        f"leg speed {scale.leg_speed_rad_s:.1f} rad/s"
    )

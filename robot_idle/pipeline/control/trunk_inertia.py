"""TrunkInertia: what a turn of the trunk buys in ground force, measured once from the robot's MJCF.

The hip strategy (hip_strategy.py) turns the trunk toward a fall while the hips move the other way, so the
whole-body CoM stays where it is. Its only effect on the CoM is then the centroidal angular momentum it
makes: with L the angular momentum about the CoM, the CoM moves as x'' = omega^2 (x - CMP), the
centroidal moment pivot CMP = CoP + dL/dt / (m g) (along the lean). So a trunk lean accelerated at
alpha moves the CMP beyond the CoP by

    delta = I_eff alpha / (m g)

with I_eff the whole body's angular momentum about its CoM per unit lean rate, the hips moving to hold
the CoM. This module measures, in the stance, for a lean forward (pitch) and sideways (roll):

- the trunk: every body but the legs (the subtrees of the trunk body's children that carry a sole);
- the pelvis shift per radian of lean that holds the CoM: k = m_t h / (m_t + sum f_i m_i), h the height
  of the trunk's CoM over the pelvis frame, each leg body following the pelvis by f_i, its height over
  its sole as a share of the hip's (a leg turning about its ankle);
- I_eff = L / lean rate, from every body's own inertia and its velocity in that motion;
- the hips' reach: for each leg the joint nearest the trunk about that axis, the lean its range leaves
  from the stance each way, and its servo's speed, stall torque and lag (damping / kp);
- the angular acceleration the hips can give the trunk: the servos' summed stall torque over the
  trunk's inertia about the hip axis, and no more than a servo's speed reached within its lag.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import mujoco
import numpy as np

from robot_idle.geometry.side import Side
from robot_idle.pipeline.control.nominal import NominalBody
from robot_idle.pipeline.control.stance_kinematics import StanceKinematics
from robot_idle.robot.model import RobotModel

# The lean axes in the plan frame: a lean forward is a turn about +y, a lean to the left a turn about -x.
_LEAN_TURN_AXIS = (np.array([0.0, 1.0, 0.0]), np.array([-1.0, 0.0, 0.0]))
_LEAN_DIRECTION = (np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0]))


@dataclass(frozen=True)
class LeanAxis:
    """One lean axis (forward, or to the left): what the trunk's turn that way buys and what bounds it."""

    inertia_kg_m2: float  # I_eff: angular momentum about the CoM per rad/s of lean, the CoM held
    hip_inertia_kg_m2: float  # the trunk's inertia about the hip axis (what the hip servos turn)
    pelvis_shift_m_per_rad: float  # k: the pelvis moves back against the lean by this much per rad
    reach_rad: tuple[float, float]  # the lean the hip joints' ranges leave from the stance: (negative, positive)
    speed_rad_s: float  # the slowest of the hip servos about this axis
    stall_torque_nm: float  # theirs, summed over the legs
    lag_s: float  # the slowest of their lags (damping / kp)

    @functools.cached_property  # the hip strategy asks every tick; the fields never change
    def max_acceleration_rad_s2(self) -> float:
        """Torque-bound (all legs' stall torque on the trunk) and servo-bound (full speed within one lag)."""
        return min(self.stall_torque_nm / max(self.hip_inertia_kg_m2, 1e-9), self.speed_rad_s / max(self.lag_s, 1e-3))


@dataclass(frozen=True)
class TrunkInertia:
    mass_kg: float  # the whole robot
    trunk_mass_kg: float
    forward: LeanAxis  # lean toward +x (pitch)
    left: LeanAxis  # lean toward +y (roll about -x)

    @property
    def axes(self) -> tuple[LeanAxis, LeanAxis]:
        return self.forward, self.left

    @staticmethod
    def of(robot: RobotModel, nominal: NominalBody) -> TrunkInertia:
        model = robot.model
        stance = StanceKinematics.of(robot, nominal)
        data = stance.data
        ours = stance.joint_index
        # Each leg: its bodies (the trunk's child subtree that holds the sole), its joints from the trunk down.
        leg_of: dict[int, Side] = {}
        chains: dict[Side, list[int]] = {}
        sole_z: dict[Side, float] = {}
        hip_z: dict[Side, float] = {}
        for side in Side:
            sole_z[side] = float(robot.feet[side].frame.pose(data)[0][2])
            path = stance.leg_bodies[side]
            top = path[-1]
            for b in range(model.nbody):
                a = b
                while a > 0 and a != top:
                    a = int(model.body_parentid[a])
                if a == top:
                    leg_of[b] = side
            joints = stance.joints_on(model, reversed(path))  # from the trunk down
            chains[side] = joints
            hip_z[side] = float(data.xanchor[joints[0]][2]) if joints else float(data.xipos[top][2])
        mass = np.asarray(model.body_mass, dtype=float)
        bodies = range(1, model.nbody)
        trunk_bodies = [b for b in bodies if b not in leg_of]
        total = float(sum(mass[b] for b in bodies))
        com = sum(mass[b] * data.xipos[b] for b in bodies) / total
        pelvis = nominal.pelvis.pos_m
        m_t = float(sum(mass[b] for b in trunk_bodies))
        c_t = sum(mass[b] * data.xipos[b] for b in trunk_bodies) / max(m_t, 1e-9)
        follow = {
            b: min(max((float(data.xipos[b][2]) - sole_z[s]) / max(hip_z[s] - sole_z[s], 1e-6), 0.0), 1.0)
            for b, s in leg_of.items()
        }
        moved = m_t + sum(mass[b] * f for b, f in follow.items())
        leg_m = float(np.mean([hip_z[s] - sole_z[s] for s in Side]))

        def inertia_world(b: int) -> np.ndarray:
            rot = data.ximat[b].reshape(3, 3)
            return rot @ np.diag(model.body_inertia[b]) @ rot.T

        def axis(turn: np.ndarray, direction: np.ndarray) -> LeanAxis:
            h = float((c_t - pelvis)[2])
            k = m_t * h / max(moved, 1e-9)
            # The motion per rad/s of lean: the trunk turns about the pelvis frame and moves back by k; each leg
            # body moves back by f k and turns about its ankle with the leg.
            shift = -k * direction
            leg_turn = np.cross(np.array([0.0, 0.0, 1.0]), shift) / max(leg_m, 1e-6)
            momentum = np.zeros(3)
            for b in bodies:
                r = data.xipos[b]
                if b in leg_of:
                    omega, v = leg_turn, follow[b] * shift
                else:
                    omega, v = turn, np.cross(turn, r - pelvis) + shift
                momentum += inertia_world(b) @ omega + mass[b] * np.cross(r - com, v)
            hips = [chain for chain in (_first_about(chains[s], data, turn, ours) for s in Side) if chain is not None]
            pivot = np.mean([data.xanchor[j] for j, _ in hips], axis=0) if hips else pelvis
            about_hip = 0.0
            for b in trunk_bodies:
                d = data.xipos[b] - pivot
                about_hip += float(turn @ inertia_world(b) @ turn) + mass[b] * float(d @ d - (d @ turn) ** 2)
            low, high = math.inf, math.inf
            speeds, torques, lags = [], [], []
            for j, sign in hips:
                i = ours[j]
                q, lo, hi = float(robot.stance_rad[i]), float(robot.lower_rad[i]), float(robot.upper_rad[i])
                # The trunk turned by +theta over a leg that stays: the joint turns by -theta along its axis.
                room_pos, room_neg = (q - lo, hi - q) if sign > 0 else (hi - q, q - lo)
                high, low = min(high, room_pos), min(low, room_neg)
                speeds.append(float(robot.max_speed_rad_s[i]))
                torques.append(float(robot.servo_models[i].stall_torque_nm))
                kp = float(robot.joint_stiffness_nm_per_rad[i, i])  # the servo's, through its gear
                lags.append(float(model.dof_damping[robot.dof_adr[i]]) / kp if kp > 0 else 0.0)
            return LeanAxis(
                inertia_kg_m2=float(momentum @ turn),
                # Python floats (numpy's float64 scalars round alike and cost ~10x an operation in the hip's tick)
                hip_inertia_kg_m2=float(about_hip),
                pelvis_shift_m_per_rad=float(k),
                reach_rad=(low if hips else 0.0, high if hips else 0.0),
                speed_rad_s=min(speeds) if speeds else 0.0,
                stall_torque_nm=float(sum(torques)),
                lag_s=max(lags) if lags else 0.0,
            )

        return TrunkInertia(
            mass_kg=total,
            trunk_mass_kg=m_t,
            forward=axis(*(_LEAN_TURN_AXIS[0], _LEAN_DIRECTION[0])),
            left=axis(*(_LEAN_TURN_AXIS[1], _LEAN_DIRECTION[1])),
        )


def _first_about(
    chain: list[int], data: mujoco.MjData, turn: np.ndarray, ours: dict[int, int]
) -> tuple[int, float] | None:
    """The joint nearest the trunk whose axis is along ``turn`` (within 25 deg), and the sign of that alignment."""
    for j in chain:
        along = float(np.asarray(data.xaxis[j]) @ turn)
        if abs(along) > 0.9 and j in ours:
            return j, math.copysign(1.0, along)
    return None


def describe(trunk: TrunkInertia) -> str:
    f, s = trunk.forward, trunk.left
    return (
        f"trunk {trunk.trunk_mass_kg:.2f} of {trunk.mass_kg:.2f} kg; I_eff forward {f.inertia_kg_m2:.4f}, sideways "
        f"{s.inertia_kg_m2:.4f} kg m2; pelvis back {f.pelvis_shift_m_per_rad:.3f} / {s.pelvis_shift_m_per_rad:.3f} "
        f"m/rad; reach forward {f.reach_rad[1]:.2f} back {f.reach_rad[0]:.2f} left {s.reach_rad[1]:.2f} right "
        f"{s.reach_rad[0]:.2f} rad; alpha max {f.max_acceleration_rad_s2:.0f} / {s.max_acceleration_rad_s2:.0f} rad/s2"
    )

"""The leg servos' sag under the body's weight, taken out of their goals while walking (a static load feedforward).

A position servo holds a load only by standing off its goal: tau = kp (goal - q). The stance leg's pitch hinges
(ankle, knee, hip) carry the whole body in single support, so they stand off by tau_gravity / kp, and the body lags
what the IK asked for. How much that matters is the robot's own figure kp / (m g z0), the servo's stiffness against
the pendulum's gravity stiffness: 3.5 on sim/default, 2.7 on sim/tall, 2.1 on Pip (STS3215, 2.1 kg), 1.4 on a kid
size robot on MX-28s (3.1 kg). Measured on the last two at 0.15 m/s: the true centre of mass stalled
0.05 m behind the model's within the first steps (the stance leg's servos at their load's offset, or stalled), the
next foothold landed 0.05-0.1 m past the capture point and the robot fell backward, whatever the gait's figures.

Here the goals of the legs' pitch hinges are offset by the static torque the IK's pose needs from them (MuJoCo's
gravity forces of the robot's own model, the weight on the support foot, or shared between the soles by where the
desired centre of mass lies between them while both carry it), through the servos' own kp (and gears). Only the
trunk's attitude is read, from the encoders (the support sole flat): the torque is the model's, not a measured one.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np

from robot_idle.geometry import vectors
from robot_idle.geometry.side import Side
from robot_idle.pipeline.control.body_scale import BodyScale
from robot_idle.pipeline.control.nominal import NominalBody
from robot_idle.pipeline.control.output import ControllerOutput
from robot_idle.pipeline.control.pendulum import GRAVITY_M_S2
from robot_idle.pipeline.control.stance_kinematics import StanceKinematics
from robot_idle.pipeline.control.walk_settings import WalkSettings
from robot_idle.robot.leg_hinges import pitch_hinges
from robot_idle.robot.model import RobotModel


def leg_pitch_stiffness(robot: RobotModel, data: mujoco.MjData) -> tuple[np.ndarray, np.ndarray | None]:
    """The legs' pitch hinges (a mask, the stack's joint order; ``data`` at the stance) and the joints' stiffness
    through the servos, K = S^T diag(kp) S (gears, linkages); None where an actuator has no position gain."""
    model = robot.model
    mask = np.zeros(robot.n_joints, dtype=bool)
    for side in Side:
        mask[pitch_hinges(robot, model, data, side)] = True
    ok = bool(np.all(robot.servo_kp_nm_per_rad > 0))  # every joint held by a position servo
    return mask, (robot.joint_stiffness_nm_per_rad if ok else None)


def stiffness_ratio(robot: RobotModel, body: BodyScale) -> float:
    """The robot's softest leg pitch servo against its pendulum's gravity stiffness m g z0 (inf: none to tell).
    sim/default 3.5, sim/tall 2.7, tests/data/robots/soft_servos 2.1, kid_unlimited 1.4."""
    return _ratio(*leg_pitch_stiffness(robot, _stance(robot)), body)


def _stance(robot: RobotModel) -> mujoco.MjData:
    return StanceKinematics.of(robot, NominalBody.of(robot)).data


def _ratio(mask: np.ndarray, stiffness: np.ndarray | None, body: BodyScale) -> float:
    if stiffness is None or not mask.any() or body.com_height_m <= 0.0:
        return math.inf
    return float(np.min(np.diag(stiffness)[mask])) / (body.mass_kg * GRAVITY_M_S2 * body.com_height_m)


class LoadSag:
    """``offset(q, out) -> rad``: what to add to the IK's joint targets so the loaded servos end where it asked."""

    def __init__(
        self, robot: RobotModel, gain: float, mask: np.ndarray, stiffness: np.ndarray, ramp_s: float = 0.5
    ) -> None:
        self.robot = robot
        self.gain = gain
        self.ramp_s = ramp_s
        self._model = robot.model
        self._data = mujoco.MjData(robot.model)
        self._share = 0.0  # ramps in as the walk starts and out as it ends
        self._mask, self._stiffness = mask, stiffness
        self._pitch_block = stiffness[np.ix_(mask, mask)]  # the pitch hinges' own block, solved every tick
        self._bodies = {side: robot.feet[side].frame.body_id(robot.model) for side in Side}
        # Buffers the tick fills (a walking tick's offset made them afresh: about a third of its cost).
        nv = robot.model.nv
        self._free_qpos, self._free_dof = robot.free_qpos_adr, robot.free_dof_adr
        self._bias, self._tau, self._jac = np.zeros(nv), np.zeros(nv), np.zeros((6, nv))

    @staticmethod
    def needed(robot: RobotModel, settings: WalkSettings) -> LoadSag | None:
        """The offset for a robot whose leg servos are soft for it (a share of walk.load_sag_gain from
        load_sag_stiffness_off down to whole at load_sag_stiffness_full), None for one whose are stiff enough: their
        gait was measured without it."""
        mask, stiffness = leg_pitch_stiffness(robot, _stance(robot))
        ratio = _ratio(mask, stiffness, BodyScale.of(robot))
        off, full = settings.load_sag_stiffness_off, settings.load_sag_stiffness_full
        gain = settings.load_sag_gain * min(1.0, max(0.0, (off - ratio) / max(off - full, 1e-9)))
        return LoadSag(robot, gain, mask, stiffness) if gain > 0.0 and stiffness is not None else None

    def _trunk_attitude(self, q_measured: np.ndarray, support: Side) -> np.ndarray:
        """The trunk's attitude (quaternion, heading-free) with the support sole flat, from the encoders."""
        m, d, r = self._model, self._data, self.robot
        fq = self._free_qpos
        d.qpos[fq + 3 : fq + 7] = [1.0, 0.0, 0.0, 0.0]
        r.set_joint_positions(d, q_measured)
        mujoco.mj_kinematics(m, d)
        _, rot = r.feet[support].frame.pose(d)
        zx, zy, zz = rot[:, 2].tolist()  # the sole's up, in the trunk-level frame: turn it onto the world's up
        # z x (0, 0, 1), each component as np.cross computes it (a1 b2 - a2 b1, ...): the same floats.
        axis = np.array([zy * 1.0 - zz * 0.0, zz * 0.0 - zx * 1.0, zx * 0.0 - zy * 0.0])
        s, c = vectors.norm(axis), zz
        if s < 1e-9:
            return np.array([1.0, 0.0, 0.0, 0.0])
        half = 0.5 * np.arctan2(s, c)
        attitude = np.empty(4)
        attitude[0] = np.cos(half)
        attitude[1:] = np.sin(half) * axis / s
        return attitude

    def _load_torque(self, q: np.ndarray, attitude: np.ndarray, shares: dict[Side, float]) -> np.ndarray:
        m, d, r = self._model, self._data, self.robot
        fq, fd = self._free_qpos, self._free_dof
        d.qvel[:] = 0.0
        d.qpos[fq + 3 : fq + 7] = attitude
        r.set_joint_positions(d, q)
        # Gravity alone (at rest): the recursive Newton-Euler pass with no acceleration, on the pose's kinematics;
        # all of mj_forward (contacts, constraints) cost about 240 us a tick here.
        mujoco.mj_kinematics(m, d)
        mujoco.mj_comPos(m, d)
        mujoco.mj_comVel(m, d)
        bias, tau, jac = self._bias, self._tau, self._jac
        mujoco.mj_rne(m, d, 0, bias)
        tau[:] = 0.0
        for side, share in shares.items():
            if share <= 0.0:
                continue
            pos, _ = r.feet[side].frame.pose(d)
            mujoco.mj_jac(m, d, jac[:3], jac[3:], pos, self._bodies[side])
            wrench = np.linalg.solve(jac[:, fd : fd + 6].T, bias[fd : fd + 6])  # the sole carries it all
            tau += share * (bias - jac.T @ wrench)
        return tau[r.dof_adr]

    def offset(
        self, q_rad: np.ndarray, q_measured: np.ndarray, out: ControllerOutput, walking: bool, dt_s: float
    ) -> np.ndarray:
        step = dt_s / self.ramp_s if self.ramp_s > 0 else 1.0
        self._share = min(1.0, self._share + step) if walking else max(0.0, self._share - step)
        if self._share <= 0.0:
            return np.zeros_like(q_rad)
        support = out.support
        other = support.other
        if out.swing_foot_loaded:
            a = out.support_pose.pos_m[:2]
            b = out.swing_foot.pos_m[:2]
            ab = b - a
            n2 = float(ab @ ab)
            on_other = 0.0 if n2 < 1e-9 else min(max(float((out.com_desired_m[:2] - a) @ ab) / n2, 0.0), 1.0)
        else:
            on_other = 0.0
        attitude = self._trunk_attitude(q_measured, support)
        tau = self._load_torque(q_rad, attitude, {support: 1.0 - on_other, other: on_other})
        # The pitch hinges' own block of the stiffness: a coupled joint (a tendon ankle's pitch and roll) keeps its
        # non-pitch servo at its goal, so only the pitch servos stand off.
        mask = self._mask
        dq = np.zeros_like(q_rad)
        dq[mask] = np.linalg.solve(self._pitch_block, tau[mask])
        return self.gain * self._share * dq

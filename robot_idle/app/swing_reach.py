"""What a swing path asks of the swing leg alone: its joints along the path and the least time they need for it.

The whole-body IK weights the swing foot above the pelvis and caps each joint's step per tick at a share of its
servo's no-load speed. Where a swing path asks the swing leg for more than its cap, the IK meets the swing foot
with the stance leg as well, and the pelvis leaves its goal (benchmarks/walk_stall_phase.py). This module says how
far a path is from what the swing leg can do on its own: the leg's joints that put the sole on each of the path's
poses (the sole relative to the pelvis), and the least time each segment of the path takes with every joint at
most at its cap (benchmarks/walk_swing_time.py).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from robot_idle.geometry.pose import Pose
from robot_idle.geometry.rotations import rotation_log
from robot_idle.geometry.side import Side
from robot_idle.pipeline.ik.effector_kinematics import EFFECTOR_NAMES, FOOT_OF_SIDE, TrunkKinematics
from robot_idle.robot.model import RobotModel

# Orientation against position in the leg's least squares: the IK's default ratio of swing-foot weights
# (3000 per m, 1000 per rad), so one radian counts as a third of a metre.
_ROTATION_M_PER_RAD = 1.0 / 3.0
_DAMPING_M2 = 1e-6  # keeps the step finite with the knee near straight
_ITERATIONS = 8  # per pose, warm-started from the pose before
_FIRST_ITERATIONS = 40  # the path's first pose, from the robot's stance


class SwingLeg:
    """One side's leg: the joints that put its sole at poses given relative to the pelvis."""

    def __init__(self, robot: RobotModel, side: Side) -> None:
        self._kin = TrunkKinematics(robot)
        self._side = side
        self._q0 = np.asarray(robot.stance_rad, dtype=float).copy()
        chains = self._kin.trunk_chains()
        self._row = EFFECTOR_NAMES.index(FOOT_OF_SIDE[side])
        self.joints = np.flatnonzero(chains[self._row])  # the leg's joints, in the robot's joint order
        if not len(self.joints):
            raise ValueError(f"{robot.name}: no joint moves the {side.value} foot relative to the trunk")
        self._lower = np.asarray(robot.lower_rad, dtype=float)[self.joints]
        self._upper = np.asarray(robot.upper_rad, dtype=float)[self.joints]
        frames = self._kin.update(self._q0)
        pelvis = EFFECTOR_NAMES.index("pelvis")
        self._pelvis_rot = frames.rot[pelvis]  # the pelvis frame is fixed on the trunk
        self._pelvis_pos = frames.pos_m[pelvis]
        self.miss_m = 0.0  # the last path's largest distance of the sole from its pose (out of the leg's reach)

    def path(self, soles_in_pelvis: Sequence[Pose]) -> np.ndarray:
        """(len(soles), leg joints): the leg's joints along the sole's path, each pose solved from the one before
        (joint limits kept)."""
        q = self._q0.copy()
        out = np.empty((len(soles_in_pelvis), len(self.joints)))
        self.miss_m = 0.0
        for k, sole in enumerate(soles_in_pelvis):
            want_pos = self._pelvis_rot @ sole.pos_m + self._pelvis_pos
            want_rot = self._pelvis_rot @ sole.rot
            self._solve(q, want_pos, want_rot, _FIRST_ITERATIONS if k == 0 else _ITERATIONS)
            out[k] = q[self.joints]
            miss = float(np.linalg.norm(self._kin.update(q).pos_m[self._row] - want_pos))
            self.miss_m = max(self.miss_m, miss)
        return out

    def _solve(self, q: np.ndarray, want_pos: np.ndarray, want_rot: np.ndarray, n: int) -> None:
        w = np.array([1.0, 1.0, 1.0, _ROTATION_M_PER_RAD, _ROTATION_M_PER_RAD, _ROTATION_M_PER_RAD])
        leg = self.joints
        for _ in range(n):
            frames = self._kin.update(q)
            err = np.concatenate([want_pos - frames.pos_m[self._row], rotation_log(want_rot @ frames.rot[self._row].T)])
            # The sole's motion on the trunk over this leg's joints: the relative Jacobian's swing-leg columns.
            jac = self._kin.relative_jacobians(self._side.other)[self._row][:, leg] * w[:, None]
            dq = jac.T @ np.linalg.solve(jac @ jac.T + _DAMPING_M2 * np.eye(6), err * w)
            q[leg] = np.clip(q[leg] + dq, self._lower, self._upper)


def least_times_s(joint_path: np.ndarray, cap_rad_s: np.ndarray) -> np.ndarray:
    """(len(path) - 1,): each segment's least time with every joint at most at ``cap_rad_s`` (the slowest joint
    for its turn sets it)."""
    steps = np.abs(np.diff(np.asarray(joint_path, dtype=float), axis=0))
    return np.max(steps / np.asarray(cap_rad_s, dtype=float)[None, :], axis=1)


def in_frame(frame: Pose, pose: Pose) -> Pose:
    """``pose`` relative to ``frame`` (both in one frame)."""
    return Pose(frame.rot.T @ (pose.pos_m - frame.pos_m), frame.rot.T @ pose.rot)

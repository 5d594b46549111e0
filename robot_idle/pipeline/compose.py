"""The controller's targets plus the gestures' offsets, as IK targets for the five effectors."""

from __future__ import annotations

import math

import numpy as np

from robot_idle.geometry.pose import Pose
from robot_idle.pipeline.control.nominal import NominalBody
from robot_idle.pipeline.control.output import ControllerOutput
from robot_idle.pipeline.gestures.offsets import GestureOffsets
from robot_idle.pipeline.ik.targets import IKTargets


def rpy_matrix(rpy_rad: np.ndarray) -> np.ndarray:
    """Rotation from roll (x), pitch (y), yaw (z), applied yaw * pitch * roll."""
    r, p, y = (rpy_rad if isinstance(rpy_rad, np.ndarray) else np.asarray(rpy_rad, dtype=float)).tolist()
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


def heading_matrix(rot: np.ndarray) -> np.ndarray:
    """The yaw-only part of ``rot`` (x forward projected on the ground)."""
    yaw = math.atan2(rot[1, 0], rot[0, 0])
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def gaze_direction(yaw_rad: float, pitch_down_rad: float) -> np.ndarray:
    cp = math.cos(pitch_down_rad)
    return np.array([cp * math.cos(yaw_rad), cp * math.sin(yaw_rad), -math.sin(pitch_down_rad)])


def compose_targets(
    out: ControllerOutput,
    offsets: GestureOffsets,
    nominal: NominalBody,
    pelvis_correction_m: np.ndarray,
    free_foot: bool,
) -> IKTargets:
    """IK targets: controller pose + gesture offsets + the feedback's pelvis correction (plan frame)."""
    heading = heading_matrix(out.pelvis.rot)
    pelvis_pos = out.pelvis.pos_m + out.gesture_pelvis_gain * (heading @ offsets.pelvis_pos_m) + pelvis_correction_m
    pelvis_rot = out.pelvis.rot @ rpy_matrix(offsets.pelvis_rpy_rad)
    swing_l, swing_r = (np.array([out.hand_swing_m[i], 0.0, 0.0]) for i in (0, 1))
    left = pelvis_pos + pelvis_rot @ (nominal.left_hand_in_pelvis_m + offsets.left_hand_pos_m + swing_l)
    right = pelvis_pos + pelvis_rot @ (nominal.right_hand_in_pelvis_m + offsets.right_hand_pos_m + swing_r)
    # Gaze: the nominal line of sight turned by the gesture's yaw/pitch, in the pelvis frame.
    base = nominal.gaze_in_pelvis
    base_yaw = math.atan2(base[1], base[0])
    base_pitch = -math.asin(max(-1.0, min(1.0, base[2])))
    gaze = pelvis_rot @ gaze_direction(base_yaw + offsets.head_yaw_rad, base_pitch + offsets.head_pitch_rad)
    swing = out.swing_foot
    if free_foot and not out.swing_foot_loaded:
        swing = Pose(swing.pos_m + out.free_foot_gain * (heading @ offsets.free_foot_pos_m), swing.rot)
    # Every array here is a fresh float64 result of the right shape: freeze them in place and
    # skip the copies and checks Pose and IKTargets make for arrays from outside (every tick).
    for array in (pelvis_pos, pelvis_rot, left, right, gaze):
        array.setflags(write=False)
    return IKTargets.trusted(out.support, swing, Pose._trusted(pelvis_pos, pelvis_rot), left, right, gaze)

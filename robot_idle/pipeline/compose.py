"""The controller's targets plus the gestures' offsets, as IK targets for the five effectors."""

from __future__ import annotations

import math

import numpy as np

from robot_idle.compiled import kernel
from robot_idle.geometry.pose import Pose
from robot_idle.pipeline.control.nominal import NominalBody
from robot_idle.pipeline.control.output import ControllerOutput
from robot_idle.pipeline.gestures.offsets import GestureOffsets
from robot_idle.pipeline.ik.targets import IKTargets


def rpy_matrix(rpy_rad: np.ndarray) -> np.ndarray:
    """Rotation from roll (x), pitch (y), yaw (z), applied yaw * pitch * roll."""
    r, p, y = (rpy_rad if isinstance(rpy_rad, np.ndarray) else np.asarray(rpy_rad, dtype=float)).tolist()
    out = np.empty((3, 3))
    _rpy_into(r, p, y, out)
    return out


@kernel()
def _compose(
    pelvis_pos: np.ndarray,
    pelvis_rot: np.ndarray,
    pelvis_gain: float,
    pelvis_offset: np.ndarray,
    correction: np.ndarray,
    rpy: np.ndarray,
    left_nominal: np.ndarray,
    left_offset: np.ndarray,
    left_swing: float,
    right_nominal: np.ndarray,
    right_offset: np.ndarray,
    right_swing: float,
    gaze_yaw: float,
    gaze_pitch: float,
    swing_pos: np.ndarray,
    foot_gain: float,
    foot_offset: np.ndarray,
    points: np.ndarray,
    rot: np.ndarray,
) -> None:
    """compose_targets' arithmetic: rows of ``points`` the pelvis, the hands, the gaze and the
    swing foot; ``rot`` the pelvis rotation (foot_gain 0: the swing foot as the controller put it)."""
    yaw = math.atan2(pelvis_rot[1, 0], pelvis_rot[0, 0])  # the heading: the yaw-only part of the pelvis
    c, s = math.cos(yaw), math.sin(yaw)
    heading = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    for i in range(3):
        shifted = heading[i, 0] * pelvis_offset[0] + heading[i, 1] * pelvis_offset[1] + heading[i, 2] * pelvis_offset[2]
        points[0, i] = pelvis_pos[i] + pelvis_gain * shifted + correction[i]
    gesture = np.empty((3, 3))
    _rpy_into(rpy[0], rpy[1], rpy[2], gesture)
    for i in range(3):
        for k in range(3):
            rot[i, k] = (
                pelvis_rot[i, 0] * gesture[0, k] + pelvis_rot[i, 1] * gesture[1, k] + pelvis_rot[i, 2] * gesture[2, k]
            )
    local = np.empty(3)
    for row, nominal, offset, swing in (
        (1, left_nominal, left_offset, left_swing),
        (2, right_nominal, right_offset, right_swing),
    ):
        for i in range(3):
            local[i] = nominal[i] + offset[i] + (swing if i == 0 else 0.0)
        for i in range(3):
            points[row, i] = points[0, i] + (rot[i, 0] * local[0] + rot[i, 1] * local[1] + rot[i, 2] * local[2])
    # Gaze: the nominal line of sight turned by the gesture's yaw/pitch, in the pelvis frame.
    cp = math.cos(gaze_pitch)
    local[0], local[1], local[2] = cp * math.cos(gaze_yaw), cp * math.sin(gaze_yaw), -math.sin(gaze_pitch)
    for i in range(3):
        points[3, i] = rot[i, 0] * local[0] + rot[i, 1] * local[1] + rot[i, 2] * local[2]
    for i in range(3):
        moved = heading[i, 0] * foot_offset[0] + heading[i, 1] * foot_offset[1] + heading[i, 2] * foot_offset[2]
        points[4, i] = swing_pos[i] + foot_gain * moved if foot_gain != 0.0 else swing_pos[i]


@kernel(inline="always")
def _rpy_into(r: float, p: float, y: float, out: np.ndarray) -> None:
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    out[0, 0], out[0, 1], out[0, 2] = cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr
    out[1, 0], out[1, 1], out[1, 2] = sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr
    out[2, 0], out[2, 1], out[2, 2] = -sp, cp * sr, cp * cr


class _GazeBase:
    """The nominal line of sight's yaw and pitch in the pelvis frame, for the last NominalBody asked (a body's
    nominal is fixed: computed once, not every tick)."""

    def __init__(self) -> None:
        self._nominal: NominalBody | None = None
        self._angles = (0.0, 0.0)

    def angles(self, nominal: NominalBody) -> tuple[float, float]:
        if nominal is not self._nominal:
            base = nominal.gaze_in_pelvis
            self._angles = (math.atan2(base[1], base[0]), -math.asin(max(-1.0, min(1.0, base[2]))))
            self._nominal = nominal
        return self._angles


_gaze_base = _GazeBase()


def compose_targets(
    out: ControllerOutput,
    offsets: GestureOffsets,
    nominal: NominalBody,
    pelvis_correction_m: np.ndarray,
    free_foot: bool,
) -> IKTargets:
    """IK targets: controller pose + gesture offsets + the feedback's pelvis correction (plan frame).

    One compiled call (_compose): on 3-vectors numpy's per-call cost was most of this stage."""
    base_yaw, base_pitch = _gaze_base.angles(nominal)
    swing = out.swing_foot
    move_foot = free_foot and not out.swing_foot_loaded
    points, rot = np.empty((5, 3)), np.empty((3, 3))
    _compose(
        out.pelvis.pos_m,
        out.pelvis.rot,
        out.gesture_pelvis_gain,
        offsets.pelvis_pos_m,
        pelvis_correction_m,
        offsets.pelvis_rpy_rad,
        nominal.left_hand_in_pelvis_m,
        offsets.left_hand_pos_m,
        out.hand_swing_m[0],
        nominal.right_hand_in_pelvis_m,
        offsets.right_hand_pos_m,
        out.hand_swing_m[1],
        base_yaw + offsets.head_yaw_rad,
        base_pitch + offsets.head_pitch_rad,
        swing.pos_m,
        out.free_foot_gain if move_foot else 0.0,
        offsets.free_foot_pos_m,
        points,
        rot,
    )
    # Fresh float64 results of the right shapes: frozen in place, without the copies and checks
    # Pose and IKTargets make for arrays from outside (every tick).
    points.setflags(write=False)
    rot.setflags(write=False)
    if move_foot:
        swing = Pose._trusted(points[4], swing.rot)
    # Rows by index: cheaper than unpacking the array (its iterator).
    return IKTargets.trusted(out.support, swing, Pose._trusted(points[0], rot), points[1], points[2], points[3])

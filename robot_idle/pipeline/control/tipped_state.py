"""The body state with the support foot's tipping put back in.

The estimator anchors the support sole flat at its plan pose. When a push rolls the robot
onto a sole's edge (the capture point has left the foot), the whole body rotates about that
edge with the joints barely moving: kinematics alone misses it and the capture point comes
out small and late, just when a step is needed. The IMU sees the rotation. Comparing the
IMU's up direction with the kinematic trunk's gives the sole's tilt; rotating the kinematic
centre of mass about the support sole by that tilt gives where the mass really is over the
ground, and its rate the velocity the capture point needs.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from robot_idle.compiled import kernel, view_as
from robot_idle.geometry.pose import Pose
from robot_idle.geometry.side import Side
from robot_idle.geometry.vectors import dot3
from robot_idle.pipeline.control.pendulum import natural_frequency
from robot_idle.pipeline.estimate import FALLEN_TILT_RAD, BodyState, Estimator
from robot_idle.pipeline.estimate_kinematics import SOLE_ROW, place, work_views
from robot_idle.pipeline.estimate_tilts import NO_IMU, NO_MOUNT, trunk_tilts
from robot_idle.robot.model import RobotModel
from robot_idle.robot.tree_kinematics import N_FRAMES, N_ROBOT_JOINTS, _quat_to_mat
from robot_idle.runtime.measured import Measured

_natural_frequency = kernel(inline="always")(natural_frequency)  # the same function, compiled for _tipped
_NO_COM = np.zeros(3)  # the filter's "no last centre of mass" (not read: it does not follow then)
# The fused kernel's fresh output per tick: the centre of mass, the other sole, the pivot (level
# frame), the capture point, the level rotation; each state field is a view of its own part.
_COM, _OTHER, _PIVOT, _CAPTURE, _LEVEL, _OUT_SIZE = 0, 3, 6, 9, 11, 20


@kernel()
def _level_into(x: float, y: float, z: float, out: np.ndarray) -> None:
    """level_rotation of (x, y, z) into ``out`` (3, 3)."""
    n = max(math.sqrt(x * x + y * y + z * z), 1e-12)
    ux, uy, uz = x / n, y / n, z / n
    # The axis u x (0, 0, 1) = (uy, -ux, 0): its length is the sine of the angle to turn, u_z the cosine.
    s = math.sqrt(uy * uy + ux * ux)
    if s < 1e-12:
        out[:, :] = 0.0
        out[0, 0] = out[1, 1] = out[2, 2] = 1.0
        return
    kx, ky = uy / s, -ux / s
    angle = math.atan2(s, uz)
    sn, vc = math.sin(angle), 1.0 - math.cos(angle)
    # I + sin(a) K + (1 - cos(a)) K^2, K the cross-product matrix of the unit axis (kx, ky, 0): K^2 = k k^T - I.
    out[0, 0], out[0, 1], out[0, 2] = 1.0 + vc * (kx * kx - 1.0), vc * (kx * ky), sn * ky
    out[1, 0], out[1, 1], out[1, 2] = vc * (kx * ky), 1.0 + vc * (ky * ky - 1.0), -sn * kx
    out[2, 0], out[2, 1], out[2, 2] = -sn * ky, sn * kx, 1.0 - vc


def level_rotation(up_in_plan: np.ndarray) -> np.ndarray:
    """The smallest rotation taking ``up_in_plan`` to +z: plan frame -> level (gravity-aligned) frame.

    Rodrigues' formula (compiled: the estimator calls it inside its tipping kernel).
    """
    out = np.empty((3, 3))
    _level_into(float(up_in_plan[0]), float(up_in_plan[1]), float(up_in_plan[2]), out)
    return out


@kernel()
def _tip(
    imu_quat: np.ndarray,
    imu_in_trunk: np.ndarray,
    trunk_rot: np.ndarray,
    support_pos: np.ndarray,
    support_rot: np.ndarray,
    corners: np.ndarray,
    com: np.ndarray,
    other_pos: np.ndarray,
    other_rot: np.ndarray,
    level: np.ndarray,
    pivot: np.ndarray,
    level_com: np.ndarray,
    level_other: np.ndarray,
) -> float:
    """The support sole's tilt seen by the IMU (``imu_quat`` empty: none, the sole is level) as
    the rotation ``level``, the pivot it tips about, the centre of mass and the other sole in the
    level frame; returns the other sole's up component (the cosine of its tilt from level)."""
    if imu_quat.shape[0] == 4:
        imu_rot = np.empty((3, 3))
        _quat_to_mat(imu_rot, imu_quat)
        # World up in trunk coordinates (yaw-free: the bottom row of imu_rot @ imu_in_trunk.T), then in the plan frame.
        up_trunk = np.empty(3)
        for k in range(3):
            up_trunk[k] = (
                imu_rot[2, 0] * imu_in_trunk[k, 0]
                + imu_rot[2, 1] * imu_in_trunk[k, 1]
                + imu_rot[2, 2] * imu_in_trunk[k, 2]
            )
        up = np.empty(3)
        for i in range(3):
            up[i] = trunk_rot[i, 0] * up_trunk[0] + trunk_rot[i, 1] * up_trunk[1] + trunk_rot[i, 2] * up_trunk[2]
        _level_into(up[0], up[1], up[2], level)
    else:
        level[:, :] = 0.0
        level[0, 0] = level[1, 1] = level[2, 2] = 1.0
    # The sole tips about its lowest edge, not its centre: the pivot is the corner that the tilt puts lowest
    # (with the sole flat, its centre).
    for i in range(3):
        pivot[i] = support_pos[i]
    if level[2, 2] < 1.0 - 1e-9:
        lowest, lowest_height = -1, 0.0
        for c in range(corners.shape[1]):
            height = 0.0
            for k in range(3):
                offset = (
                    support_rot[k, 0] * corners[0, c]
                    + support_rot[k, 1] * corners[1, c]
                    + support_rot[k, 2] * corners[2, c]
                )
                height += level[2, k] * offset
            if lowest < 0 or height < lowest_height:  # the first lowest
                lowest, lowest_height = c, height
        if lowest_height < 0.0:
            for k in range(3):
                pivot[k] += (
                    support_rot[k, 0] * corners[0, lowest]
                    + support_rot[k, 1] * corners[1, lowest]
                    + support_rot[k, 2] * corners[2, lowest]
                )
    for i in range(3):
        level_com[i] = pivot[i] + (
            level[i, 0] * (com[0] - pivot[0]) + level[i, 1] * (com[1] - pivot[1]) + level[i, 2] * (com[2] - pivot[2])
        )
        level_other[i] = pivot[i] + (
            level[i, 0] * (other_pos[0] - pivot[0])
            + level[i, 1] * (other_pos[1] - pivot[1])
            + level[i, 2] * (other_pos[2] - pivot[2])
        )
    # The other sole's tilt from level: with the body rolled onto an edge it tilts with the support sole;
    # with one foot set down pitched (on its heel) and the other flat, only the support sole's plan is off.
    return level[2, 0] * other_rot[0, 2] + level[2, 1] * other_rot[1, 2] + level[2, 2] * other_rot[2, 2]


@kernel()
def _follow(
    com: np.ndarray,
    last_com: np.ndarray,
    vel: np.ndarray,
    follow: bool,
    alpha: float,
    dt: float,
    omega: float,
    capture: np.ndarray,
) -> None:
    """The centre of mass's velocity, low-passed (``vel`` in place, when ``follow``: a step of ``dt`` from
    ``last_com`` on the same anchor), and the capture point ``com + vel / omega`` over the ground."""
    if follow:
        for i in range(3):
            vel[i] = vel[i] + alpha * ((com[i] - last_com[i]) / dt - vel[i])
    for i in range(2):
        capture[i] = com[i] + vel[i] / omega


@kernel(inline="always")
def _angle_of_cosine(cosine: float) -> float:
    """``math.acos(max(-1.0, min(1.0, cosine)))`` as Python evaluates it (a NaN compares false: 1.0, angle 0)."""
    clamped = cosine if cosine < 1.0 else 1.0
    clamped = clamped if clamped > -1.0 else -1.0
    return math.acos(clamped)


@kernel()
def _tipped(
    floats: np.ndarray,
    ints: np.ndarray,
    q: np.ndarray,
    support_frame: int,
    anchor_pos: np.ndarray,
    anchor_rot: np.ndarray,
    work: np.ndarray,
    other_row: int,
    imu_quat: np.ndarray,
    imu_in_trunk: np.ndarray,
    corners: np.ndarray,
    last_com: np.ndarray,
    vel: np.ndarray,
    follow: bool,
    alpha: float,
    dt: float,
    out: np.ndarray,
) -> tuple[float, float, float, float, float, float, float]:
    """The tipping estimator's tick in one call: ``place`` (estimate_kinematics), ``_tip`` on its
    results, the CoM height's natural frequency, ``_follow``, the trunk's tilts (estimate_tilts); fills
    ``out`` (the _COM... layout) and returns the other sole's tilt from level, omega, the angle between the
    two soles' planes and ``trunk_tilts``' four figures. Each step is the kernel the estimator called
    from Python before, with the same arguments, the cosine between the soles' normals is numpy's dot
    product's (vectors.dot3) and the angles libm's acos as math.acos, so the arithmetic is the same to
    the bit."""
    place(floats, ints, q, support_frame, anchor_pos, anchor_rot, work)
    views = work_views(work, ints[N_ROBOT_JOINTS], ints[N_FRAMES])
    placed_pos, placed_rot, placed_com = views[5], views[6], views[7]
    com, other, pivot = out[_COM : _COM + 3], out[_OTHER : _OTHER + 3], out[_PIVOT : _PIVOT + 3]
    level = view_as(out[_LEVEL : _LEVEL + 9], (3, 3))
    other_up = _tip(
        imu_quat,
        imu_in_trunk,
        placed_rot[0],
        anchor_pos,
        anchor_rot,
        corners,
        placed_com,
        placed_pos[other_row],
        placed_rot[other_row],
        level,
        pivot,
        com,
        other,
    )
    omega = _natural_frequency(com[2] - pivot[2])
    _follow(com, last_com, vel, follow, alpha, dt, omega, out[_CAPTURE : _CAPTURE + 2])
    # The support sole's normal is its plan pose's (the anchor), the other's as posed.
    soles_cos = dot3(anchor_rot[:, 2], placed_rot[other_row][:, 2])
    kin_tilt, tilt, imu_heading, plan_heading = trunk_tilts(placed_rot[0], imu_quat, imu_in_trunk)
    return _angle_of_cosine(other_up), omega, _angle_of_cosine(soles_cos), kin_tilt, tilt, imu_heading, plan_heading


@dataclass(frozen=True)
class TippedBodyState(BodyState):
    """BodyState whose CoM, CoM velocity and capture point are in the level frame.

    ``level_rot`` maps plan-frame vectors about the support sole (``pivot_m``) into the
    gravity-aligned frame; identity while the support sole is flat.
    """

    level_rot: np.ndarray = dataclasses.field(default_factory=lambda: np.eye(3))
    pivot_m: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros(3))
    other_sole_m: np.ndarray = dataclasses.field(
        default_factory=lambda: np.zeros(3)
    )  # the non-support sole, level frame
    other_sole_tilt_rad: float = 0.0  # the non-support sole's tilt from level
    soles_apart_rad: float = 0.0  # the angle between the two soles' planes, from the encoders (0: coplanar)

    def to_plan(self, point_level_m: np.ndarray) -> np.ndarray:
        """A point given in the level frame, expressed in the (tipped) plan frame the IK works in."""
        return self.pivot_m + self.level_rot.T @ (point_level_m - self.pivot_m)

    @property
    def sole_tilt_rad(self) -> float:
        return float(math.acos(max(-1.0, min(1.0, self.level_rot[2, 2]))))


class TippingEstimator(Estimator):
    """An Estimator whose states include the support sole's tilt seen by the IMU."""

    def __init__(self, robot: RobotModel, com_velocity_cutoff_hz: float = 12.0) -> None:
        super().__init__(robot, com_velocity_cutoff_hz)
        self._level_com: np.ndarray | None = None
        self._level_vel = np.zeros(3)
        self._level_t = 0.0
        self._level_support: Side | None = None
        # Each sole's corners about its centre, in the sole's frame (columns): front/back x left/right.
        self._sole_corners = {
            side: np.array(
                [
                    [sx * foot.length_m, sy * foot.width_m, 0.0]
                    for sx, sy in ((0.5, 0.5), (-0.5, 0.5), (-0.5, -0.5), (0.5, -0.5))
                ]
            ).T
            for side, foot in robot.feet.items()
        }
        # What ``_tipped`` takes per support side besides the pose: the other sole's row, the support sole's corners.
        self._per_support = {side: (SOLE_ROW[side.other], self._sole_corners[side]) for side in self._sole_corners}

    def reset(self) -> None:
        super().reset()
        self._level_com = None
        self._level_vel = np.zeros(3)
        self._level_support = None

    def update(self, measured: Measured, support: Side, support_pose: Pose) -> TippedBodyState:
        # The base's own velocity filter is not run: every field it feeds is replaced by the level frame's.
        # One kernel call poses the kinematics, tips them and filters (see _tipped).
        kin = self.kinematics
        imu = measured.imu
        if imu is not None and self._imu_in_trunk is None:
            kin.solve(measured.q_rad, support, support_pose)
            self._mount_imu()
        t = measured.t_s
        # A new support sole re-anchors the kinematics: the CoM estimate jumps by the anchor's
        # error, which is no motion; keep the velocity through that tick.
        same_anchor = self._level_support is support
        self._level_support = support
        last_com = self._level_com
        follow = last_com is not None and t > self._level_t and same_anchor
        dt = t - self._level_t if follow else 1.0
        alpha = 1.0 - math.exp(-2.0 * math.pi * self._cutoff_hz * dt) if follow else 0.0
        out = np.empty(_OUT_SIZE)
        other_row, corners = self._per_support[support]
        other_tilt, omega, soles_apart, kin_tilt, tilt, imu_heading, plan_heading = _tipped(  # type: ignore[call-arg]  # numba's Dispatcher stub takes no varargs
            *kin.place_arguments(measured.q_rad, support, support_pose),
            other_row,
            imu.quat_wxyz if imu is not None else NO_IMU,
            self._imu_in_trunk if self._imu_in_trunk is not None else NO_MOUNT,
            corners,
            last_com if last_com is not None else _NO_COM,
            self._level_vel,
            follow,
            alpha,
            dt,
            out,
        )
        heading_slip = self.heading_slip(imu_heading, plan_heading) if imu is not None else 0.0
        com, other, pivot = out[_COM : _COM + 3], out[_OTHER : _OTHER + 3], out[_PIVOT : _PIVOT + 3]
        self._level_com = com
        self._level_t = t
        # Built directly (what a frozen dataclass's own __init__ ends up doing) rather than through
        # dataclasses.fields and keyword arguments: this runs every tick.
        tipped = object.__new__(TippedBodyState)
        fields = tipped.__dict__  # item by item: less than an update() with keywords
        fields["t_s"] = t
        fields["support"] = support
        fields["com_m"] = com
        fields["com_vel_m_s"] = self._level_vel.copy()
        fields["capture_point_m"] = out[_CAPTURE : _CAPTURE + 2]
        fields["omega_rad_s"] = omega
        fields["trunk_tilt_rad"] = tilt
        fields["kinematic_tilt_rad"] = kin_tilt
        fields["fallen"] = tilt > FALLEN_TILT_RAD
        fields["other_sole_m"] = other
        fields["heading_slip_rad"] = heading_slip
        fields["other_sole_tilt_rad"] = other_tilt
        fields["soles_apart_rad"] = soles_apart
        fields["level_rot"] = out[_LEVEL : _LEVEL + 9].reshape(3, 3)
        fields["pivot_m"] = pivot
        return tipped

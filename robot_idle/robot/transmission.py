"""How the servos reach the joints: the servo matrix and offset, read from the MJCF.

The stack (IK, safety filter, gestures) works on the kinematic joints; the actuators (and the
servos on a bus) are commanded in servo radians, ``servo = M @ q + b``. A servo on its joint
is a diagonal entry (its ``gear``: servo turns per joint turn, 1 for a direct drive); a servo
on a fixed tendon over several joints (two servos driving a differential pair: a waist, a
wrist) is a row with the tendon's coefficients times its gear; a servo on a joint of its own
tied to the kinematic joint by a linear joint equality (a linkage or gear train the MJCF
models with ``<equality><joint joint1= joint2= polycoef=.../>``) is a diagonal entry of the
equality's ratio times its gear, and an offset ``b``. Each listed joint names one actuator,
so M is square; it must be invertible for the joints to be commanded at all.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import mujoco
import numpy as np

from robot_idle.compiled import kernel


@dataclass(frozen=True)
class TendonDrive:
    """An actuator on a fixed tendon: the joints it moves and how much per joint radian."""

    joints: tuple[int, ...]  # MuJoCo joint ids
    coefficients: tuple[float, ...]  # servo radians per joint radian, the gear included


def tendon_drive(model: mujoco.MjModel, aid: int) -> TendonDrive | None:
    """The joints a fixed-tendon actuator moves (None if it is not one)."""
    if int(model.actuator_trntype[aid]) != int(mujoco.mjtTrn.mjTRN_TENDON):
        return None
    tendon = int(model.actuator_trnid[aid, 0])
    start, count = int(model.tendon_adr[tendon]), int(model.tendon_num[tendon])
    joints, coefficients = [], []
    gear = float(model.actuator_gear[aid, 0])
    for w in range(start, start + count):
        if int(model.wrap_type[w]) != int(mujoco.mjtWrap.mjWRAP_JOINT):
            return None  # a spatial tendon: no fixed ratio
        joints.append(int(model.wrap_objid[w]))
        coefficients.append(gear * float(model.wrap_prm[w]))
    return TendonDrive(tuple(joints), tuple(coefficients))


@dataclass(frozen=True)
class JointEquality:
    """An MJCF joint equality: ``joint1 - ref1 = c0 + c1 (joint2 - ref2) + c2 (joint2 - ref2)^2 + ...``."""

    index: int  # the equality's id
    joint1: int
    joint2: int
    polycoef: tuple[float, ...]  # c0..c4

    @property
    def linear(self) -> bool:
        return all(abs(c) < 1e-12 for c in self.polycoef[2:]) and abs(self.polycoef[1]) > 1e-9

    def name(self, model: mujoco.MjModel) -> str:
        named = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_EQUALITY, self.index)
        j1 = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT, self.joint1)
        j2 = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT, self.joint2)
        return f"equality {named!r}" if named else f"the joint equality of {j1!r} and {j2!r}"


def joint_equalities(model: mujoco.MjModel) -> list[JointEquality]:
    """The MJCF's active joint equalities between two joints (one joint alone is a lock, not a coupling)."""
    out = []
    for e in range(model.neq):
        if int(model.eq_type[e]) != int(mujoco.mjtEq.mjEQ_JOINT) or not bool(model.eq_active0[e]):
            continue
        j1, j2 = int(model.eq_obj1id[e]), int(model.eq_obj2id[e])
        if j2 < 0:
            continue
        out.append(JointEquality(e, j1, j2, tuple(float(c) for c in model.eq_data[e, :5])))
    return out


@dataclass(frozen=True)
class Linkage:
    """A servo on a joint of its own that a linear joint equality ties to a kinematic joint:
    ``servo_joint = ratio * joint + offset`` (radians of the servo's joint)."""

    equality: JointEquality
    servo_joint: int
    joint: int
    ratio: float
    offset: float


def linkage_between(model: mujoco.MjModel, servo_joint: int, joint: int) -> Linkage | JointEquality | None:
    """The linkage from ``servo_joint`` to ``joint``; the equality itself when it ties them but is
    not linear (the stack commands servos through a fixed ratio); None when none ties them."""
    for eq in joint_equalities(model):
        if {eq.joint1, eq.joint2} != {servo_joint, joint}:
            continue
        if not eq.linear:
            return eq
        c0, c1 = eq.polycoef[0], eq.polycoef[1]
        ref1, ref2 = float(model.qpos0[model.jnt_qposadr[eq.joint1]]), float(model.qpos0[model.jnt_qposadr[eq.joint2]])
        if eq.joint2 == servo_joint:  # joint = ref1 + c0 + c1 (servo - ref2)
            return Linkage(eq, servo_joint, joint, 1.0 / c1, ref2 - (ref1 + c0) / c1)
        return Linkage(eq, servo_joint, joint, c1, ref1 + c0 - c1 * ref2)  # servo = ref1 + c0 + c1 (joint - ref2)
    return None


def linear_fit(model: mujoco.MjModel, eq: JointEquality) -> tuple[float, float]:
    """(c0, c1) of the straight line nearest the equality's polynomial over joint2's range
    (+-1 rad when unlimited): the linear polycoef a non-linear linkage can be replaced by."""
    j2 = eq.joint2
    lo, hi = (float(model.jnt_range[j2, 0]), float(model.jnt_range[j2, 1])) if model.jnt_limited[j2] else (-1.0, 1.0)
    ref2 = float(model.qpos0[model.jnt_qposadr[j2]])
    x = np.linspace(lo, hi, 101) - ref2
    y = np.polynomial.polynomial.polyval(x, eq.polycoef)
    c1, c0 = np.polyfit(x, y, 1)
    return float(c0), float(c1)


def linked_joint(model: mujoco.MjModel, servo_joint: int, actuated: set[int]) -> int | None:
    """The joint a joint equality ties ``servo_joint`` to, when no actuator drives that one
    itself: the kinematic joint a servo on a joint of its own moves (linear or not)."""
    for eq in joint_equalities(model):
        if servo_joint in (eq.joint1, eq.joint2):
            other = eq.joint2 if eq.joint1 == servo_joint else eq.joint1
            if other not in actuated:
                return other
    return None


def actuator_linkage(model: mujoco.MjModel, aid: int, joint: int) -> Linkage | None:
    """The linear linkage through which actuator ``aid`` (on a joint of its own) drives ``joint``."""
    if int(model.actuator_trntype[aid]) != int(mujoco.mjtTrn.mjTRN_JOINT):
        return None
    servo_joint = int(model.actuator_trnid[aid, 0])
    if servo_joint == joint:
        return None
    found = linkage_between(model, servo_joint, joint)
    return found if isinstance(found, Linkage) else None


def servo_matrix(model: mujoco.MjModel, joint_ids: np.ndarray, actuator_ids: np.ndarray) -> np.ndarray:
    """(n, n): servo radians of each listed joint's actuator per radian of each listed joint.

    Joints outside the list that a tendon moves are ignored here (validate.py refuses them)."""
    n = len(joint_ids)
    column = {int(j): i for i, j in enumerate(joint_ids)}
    matrix = np.zeros((n, n))
    for row, aid in enumerate(actuator_ids):
        gear = float(model.actuator_gear[int(aid), 0])
        drive = tendon_drive(model, int(aid))
        if drive is None:
            linkage = actuator_linkage(model, int(aid), int(joint_ids[row]))
            matrix[row, row] = gear * (linkage.ratio if linkage is not None else 1.0)
            continue
        for j, c in zip(drive.joints, drive.coefficients):
            if j in column:
                matrix[row, column[j]] = c
    return matrix


def servo_offset(model: mujoco.MjModel, joint_ids: np.ndarray, actuator_ids: np.ndarray) -> np.ndarray:
    """(n,): each servo's angle with every listed joint at zero (a linkage's offset, else 0)."""
    offset = np.zeros(len(joint_ids))
    for row, aid in enumerate(actuator_ids):
        linkage = actuator_linkage(model, int(aid), int(joint_ids[row]))
        if linkage is not None:
            offset[row] = float(model.actuator_gear[int(aid), 0]) * linkage.offset
    return offset


def is_position_actuator(model: mujoco.MjModel, aid: int) -> bool:
    """force = kp * (ctrl - q): what a servo holding a commanded angle is modelled as (its ctrl an angle)."""
    kp = float(model.actuator_gainprm[aid, 0])
    return (
        int(model.actuator_gaintype[aid]) == int(mujoco.mjtGain.mjGAIN_FIXED)
        and int(model.actuator_biastype[aid]) == int(mujoco.mjtBias.mjBIAS_AFFINE)
        and kp > 0
        and bool(np.isclose(model.actuator_biasprm[aid, 1], -kp))
        and model.actuator_biasprm[aid, 0] == 0.0
    )


def is_motor(model: mujoco.MjModel, aid: int) -> bool:
    """force = gain * ctrl (a ``<motor>``): its ctrl is a torque, not an angle."""
    return (
        int(model.actuator_gaintype[aid]) == int(mujoco.mjtGain.mjGAIN_FIXED)
        and int(model.actuator_biastype[aid]) == int(mujoco.mjtBias.mjBIAS_NONE)
        and int(model.actuator_dyntype[aid]) == int(mujoco.mjtDyn.mjDYN_NONE)
    )


def motor_torque_range(model: mujoco.MjModel, aid: int) -> tuple[float, float] | None:
    """The torque a motor's ctrlrange allows (gain * ctrl), narrowed by its forcerange; None if neither
    bounds it or it is no motor."""
    if not is_motor(model, aid):
        return None
    ends: list[tuple[float, float]] = []
    if model.actuator_ctrllimited[aid]:
        gain = float(model.actuator_gainprm[aid, 0])
        a, b = sorted((gain * float(model.actuator_ctrlrange[aid, 0]), gain * float(model.actuator_ctrlrange[aid, 1])))
        ends.append((a, b))
    if model.actuator_forcelimited[aid]:
        ends.append((float(model.actuator_forcerange[aid, 0]), float(model.actuator_forcerange[aid, 1])))
    if not ends:
        return None
    return max(e[0] for e in ends), min(e[1] for e in ends)


@dataclass(frozen=True)
class JointBound:
    """One thing that bounds a joint: its own range, its servo's ctrlrange, a linkage's servo joint."""

    label: str  # as a message names it ("the MJCF joint range")
    widen: str  # what to widen in the MJCF to allow more
    lower: float
    upper: float


def joint_bounds(model: mujoco.MjModel, jid: int, aid: int) -> list[JointBound]:
    """What bounds joint ``jid`` driven by actuator ``aid``, each in joint radians.

    A servo on a tendon over several joints bounds their combination, not one joint alone
    (validate.py checks the combination)."""
    bounds = []
    if model.jnt_limited[jid]:
        bounds.append(
            JointBound(
                "the MJCF joint range",
                "the joint's range",
                float(model.jnt_range[jid, 0]),
                float(model.jnt_range[jid, 1]),
            )
        )
    if int(model.actuator_trntype[aid]) != int(mujoco.mjtTrn.mjTRN_JOINT):
        return bounds
    gear = float(model.actuator_gear[aid, 0])
    linkage = actuator_linkage(model, aid, jid)
    ratio, offset = (linkage.ratio, linkage.offset) if linkage is not None else (1.0, 0.0)

    def back(lo: float, hi: float) -> tuple[float, float]:
        ends = sorted(((lo - offset) / ratio, (hi - offset) / ratio))
        return ends[0], ends[1]

    if linkage is not None and model.jnt_limited[linkage.servo_joint]:
        sj = linkage.servo_joint
        name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT, sj)
        bounds.append(
            JointBound(
                f"the range of its servo's joint {name!r} through the linkage",
                f"the range of {name!r}",
                *back(float(model.jnt_range[sj, 0]), float(model.jnt_range[sj, 1])),
            )
        )
    # Only a position actuator's ctrl is an angle: a motor's ctrlrange is a torque, no bound of the joint.
    if model.actuator_ctrllimited[aid] and gear != 0.0 and is_position_actuator(model, aid):
        # The ctrlrange is in servo radians; a gear of g turns the servo g times per joint turn.
        lo, hi = float(model.actuator_ctrlrange[aid, 0]) / gear, float(model.actuator_ctrlrange[aid, 1]) / gear
        label = "the actuator's ctrlrange" + (" through its linkage" if linkage is not None else "")
        bounds.append(JointBound(label, "the actuator's ctrlrange", *back(min(lo, hi), max(lo, hi))))
    return bounds


@dataclass(frozen=True)
class Transmission:
    """Joint radians <-> servo radians: ``servo = matrix @ q + offset``, and back."""

    matrix: np.ndarray
    offset: np.ndarray

    @functools.cached_property
    def identity(self) -> bool:
        # Once (the matrix and offset are fixed): the bus asks it several times a tick.
        n = self.matrix.shape[0]
        return bool(np.allclose(self.matrix, np.eye(n)) and np.allclose(self.offset, 0.0))

    @functools.cached_property
    def _single_columns(self) -> np.ndarray | None:
        """Each servo's one joint, when every row of the matrix has a single nonzero entry (a servo per
        joint, no tendon) and no offset is -0.0; else None. Then ``matrix[i, c] * q[c] + offset[i]`` is
        the matrix product's row for a finite ``q``, to the bit: the row's other terms are exact zeros,
        and adding the offset gives an exact zero its sign whatever order (or fused multiply-add)
        the product summed in."""
        nonzero = self.matrix != 0.0
        negative_zero = (self.offset == 0.0) & np.signbit(self.offset)
        if not (nonzero.sum(axis=1) == 1).all() or negative_zero.any():
            return None
        return np.ascontiguousarray(np.argmax(nonzero, axis=1), dtype=np.int64)

    @functools.cached_property
    def _rows(self) -> np.ndarray:
        return np.arange(self.matrix.shape[0])

    def servo_of(self, q_rad: np.ndarray) -> np.ndarray:
        out = np.empty(self.matrix.shape[0])
        if self._single_entries_into(q_rad, out, self._rows):
            return out
        return np.asarray(self.matrix @ q_rad + self.offset, dtype=float)

    def servo_into(self, q_rad: np.ndarray, out: np.ndarray, index: np.ndarray) -> None:
        """``out[index] = servo_of(q_rad)``, without the intermediate arrays where the matrix allows (the
        simulator sets its actuators' controls this way every tick)."""
        if not self._single_entries_into(q_rad, out, index):
            out[index] = self.servo_of(q_rad)

    def _single_entries_into(self, q_rad: np.ndarray, out: np.ndarray, index: np.ndarray) -> bool:
        """``servo_into`` through ``_single_columns`` when it applies to the matrix and to ``q_rad`` (one finite
        target per joint)."""
        columns = self._single_columns
        if columns is None:
            return False
        q = np.asarray(q_rad, dtype=float)
        return q.shape == columns.shape and bool(_single_entry_into(self.matrix, columns, self.offset, q, out, index))

    def joints_of(self, servo_rad: np.ndarray) -> np.ndarray:
        return np.asarray(np.linalg.solve(self.matrix, np.asarray(servo_rad, dtype=float) - self.offset), dtype=float)

    def servo_velocity_of(self, qd_rad_s: np.ndarray) -> np.ndarray:
        return np.asarray(self.matrix @ qd_rad_s, dtype=float)

    def joint_velocity_of(self, servo_rad_s: np.ndarray) -> np.ndarray:
        return np.asarray(np.linalg.solve(self.matrix, np.asarray(servo_rad_s, dtype=float)), dtype=float)

    def servo_box(self, lower: np.ndarray, upper: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Each servo's least and most angle over the joint box [lower, upper]."""
        ranges = servo_range_of_box(self.matrix, list(range(self.matrix.shape[0])), lower, upper)
        return ranges[:, 0] + self.offset, ranges[:, 1] + self.offset


def joint_speed_caps(matrix: np.ndarray, servo_speed_rad_s: np.ndarray) -> np.ndarray:
    """Per joint, a speed every combination of joint speeds up to it keeps each servo within
    its own speed: servo i moves sum_j |M_ij| * cap_j, so each joint takes the tightest share."""
    caps = np.full(matrix.shape[1], math.inf)
    for i in range(matrix.shape[0]):
        row = np.abs(matrix[i])
        total = float(row.sum())
        if total > 0:
            caps[row > 0] = np.minimum(caps[row > 0], servo_speed_rad_s[i] / total)
    return caps


def joint_steps(matrix: np.ndarray, servo_step_rad: np.ndarray) -> np.ndarray:
    """Per joint, the joint angle one encoder step of its own servo stands for."""
    diagonal_or_largest = np.array(
        [abs(matrix[j, j]) if matrix[j, j] != 0 else float(np.abs(matrix[:, j]).max()) for j in range(matrix.shape[1])]
    )
    return servo_step_rad / np.maximum(diagonal_or_largest, 1e-12)


def servo_range_of_box(matrix: np.ndarray, rows: list[int], lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
    """(len(rows), 2): the least and most each servo in ``rows`` is commanded over the joint box."""
    out = np.zeros((len(rows), 2))
    for k, i in enumerate(rows):
        row = matrix[i]
        out[k, 0] = float(np.sum(np.minimum(row * lower, row * upper)))
        out[k, 1] = float(np.sum(np.maximum(row * lower, row * upper)))
    return out


@kernel()
def _single_entry_into(
    matrix: np.ndarray, columns: np.ndarray, offset: np.ndarray, q: np.ndarray, out: np.ndarray, index: np.ndarray
) -> bool:
    """``out[index[i]] = matrix[i, columns[i]] * q[columns[i]] + offset[i]`` (Transmission._single_columns);
    false, with ``out`` untouched, when ``q`` holds a NaN or an infinity (the product spreads those to other
    rows through the zeros)."""
    for i in range(q.size):
        if not math.isfinite(q[i]):
            return False
    for i in range(columns.size):
        c = columns[i]
        out[index[i]] = matrix[i, c] * q[c] + offset[i]
    return True

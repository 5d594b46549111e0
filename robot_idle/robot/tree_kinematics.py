"""Compiled forward kinematics and relative Jacobians of the robot's tree below the trunk.

Used by the whole-body IK (pipeline/ik) and the estimator's foot-anchored kinematics
(pipeline/estimate_kinematics.py), each with its own frames. The IK evaluates forward kinematics two or three times a tick and Jacobians once or twice.
Through MuJoCo's Python bindings (mj_kinematics, mj_comPos and a dozen mj_jac calls, each with
its argument conversion, then gathers of the frames' rows) that cost more than the arithmetic;
here the same chain of transforms runs as one compiled call (numba, cached on disk).

The forward kinematics follows mj_kinematics step by step (each body: its offset from the
parent, then each joint rotating or sliding it about its anchor; quaternions, normalised, then
matrices), with the trunk at the origin, so its poses equal MuJoCo's to round-off
(tests/test_tree_kinematics.py). The Jacobians are the hinge's axis x lever arm and the axis
(a slide's axis), with the sign of which limb the joint moves: the frame's (+) or the support
foot's (-), which is v_e - v_s(p_e) and w_e - w_s of TrunkKinematics.relative_jacobians.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import mujoco
import numpy as np

from robot_idle.compiled import kernel, view_as
from robot_idle.robot.model import Frame, RobotModel

HINGE, SLIDE, BALL = 0, 1, 2
_KIND = {
    int(mujoco.mjtJoint.mjJNT_HINGE): HINGE,
    int(mujoco.mjtJoint.mjJNT_SLIDE): SLIDE,
    int(mujoco.mjtJoint.mjJNT_BALL): BALL,
}
_MINVAL = 1e-15  # MuJoCo's mjMINVAL


# The tree as compiled calls take it: two flat buffers, floats and integers, unpacked inside by
# ``unpacked`` (views, no copies). numba checks and unboxes each array argument of a call from
# Python (0.25-0.7 us each) and the tree is 16 arrays; the estimator passes the two buffers, the
# IK lays them into its own (pipeline/ik/buffers.py). The integers start with the counts of
# bodies, joints, robot joints and frames (ints[N_BODIES] ...); then the fields in these orders.
N_BODIES, N_JOINTS, N_ROBOT_JOINTS, N_FRAMES = range(4)
_INT_FIELDS = ("parent", "joint_first", "joint_kind", "joint_q", "robot_joint", "frame_body")
_FLOAT_FIELDS = (
    "body_pos",
    "body_quat",
    "body_ipos",
    "body_iquat",
    "mass_share",
    "joint_pos",
    "joint_axis",
    "joint_q0",
    "frame_pos",
    "frame_quat",
)


@dataclass(frozen=True)
class KinematicTree:
    """The trunk's subtree as flat arrays, bodies in MuJoCo's (topological) order, the trunk first.

    ``floats`` and ``ints`` are the packed tree (``unpacked`` reads them); every array field
    but ``robot_joint_slides`` is a view of one of them, made by ``unpacked`` itself, so there is
    one layout. ``joint_q`` is each MJCF joint's index in the robot's joint vector, -1 for a
    joint no servo drives (held at its qpos0, as TrunkKinematics's private MjData held it);
    ``joint_q0`` is qpos0 (a ball joint's quaternion, the first entry of the others).
    """

    floats: np.ndarray
    ints: np.ndarray
    parent: np.ndarray  # (nb,) local index of each body's parent (-1 for the trunk)
    body_pos: np.ndarray  # (nb, 3)
    body_quat: np.ndarray  # (nb, 4)
    body_ipos: np.ndarray  # (nb, 3) centre of mass in the body frame
    body_iquat: np.ndarray  # (nb, 4)
    mass_share: np.ndarray  # (nb,) share of the robot's mass
    joint_first: np.ndarray  # (nb + 1,) the joints of body b are joint_first[b] : joint_first[b + 1]
    joint_kind: np.ndarray  # (nj,) HINGE, SLIDE or BALL
    joint_pos: np.ndarray  # (nj, 3)
    joint_axis: np.ndarray  # (nj, 3)
    joint_q: np.ndarray  # (nj,)
    joint_q0: np.ndarray  # (nj, 4)
    robot_joint: np.ndarray  # (n,) local joint index of each of the robot's joints
    frame_body: np.ndarray  # (nf,) local body of each frame asked for
    frame_pos: np.ndarray  # (nf, 3) in its body's frame
    frame_quat: np.ndarray  # (nf, 4)
    robot_joint_slides: np.ndarray  # (n,) bool

    @classmethod
    def of(cls, robot: RobotModel, frames: Sequence[Frame]) -> KinematicTree:
        model = robot.model
        trunk = robot.trunk_body_id
        bodies = [trunk]
        for body in range(trunk + 1, model.nbody):  # MuJoCo numbers a child after its parent
            if int(model.body_parentid[body]) in bodies:
                bodies.append(body)
        local = {body: i for i, body in enumerate(bodies)}
        robot_index = {int(j): i for i, j in enumerate(robot.joint_ids)}
        joints: list[int] = []
        first = [0]
        for body in bodies:
            if body != trunk:  # the trunk's free joint is the placement, done outside
                start = int(model.body_jntadr[body])
                joints.extend(range(start, start + int(model.body_jntnum[body])) if start >= 0 else [])
            first.append(len(joints))
        kinds = []
        for j in joints:
            kind = _KIND.get(int(model.jnt_type[j]))
            if kind is None:  # a free joint below the trunk: MuJoCo would make it a root of its own
                raise ValueError(f"joint {model.joint(j).name!r}: a free joint inside the robot's tree")
            kinds.append(kind)
        q0 = np.zeros((len(joints), 4))
        for row, j in enumerate(joints):
            adr = int(model.jnt_qposadr[j])
            width = 4 if kinds[row] == BALL else 1
            q0[row, :width] = model.qpos0[adr : adr + width]
        frame_body, frame_pos, frame_quat = [], [], []
        for frame in frames:
            if int(frame.kind) == int(mujoco.mjtObj.mjOBJ_SITE):
                frame_body.append(local[int(model.site_bodyid[frame.id])])
                frame_pos.append(model.site_pos[frame.id])
                frame_quat.append(model.site_quat[frame.id])
            else:
                frame_body.append(local[frame.id])
                frame_pos.append(np.zeros(3))
                frame_quat.append(np.array([1.0, 0.0, 0.0, 0.0]))
        local_joint = {j: row for row, j in enumerate(joints)}
        robot_joint = np.array([local_joint[int(j)] for j in robot.joint_ids], dtype=np.int64)
        share = np.array([model.body_mass[b] for b in bodies], dtype=float)
        fields = {
            "parent": [-1] + [local[int(model.body_parentid[b])] for b in bodies[1:]],
            "body_pos": model.body_pos[bodies],
            "body_quat": model.body_quat[bodies],
            "body_ipos": model.body_ipos[bodies],
            "body_iquat": model.body_iquat[bodies],
            "mass_share": share / share.sum(),
            "joint_first": first,
            "joint_kind": kinds,
            "joint_pos": model.jnt_pos[joints],
            "joint_axis": model.jnt_axis[joints],
            "joint_q": [robot_index.get(j, -1) for j in joints],
            "joint_q0": q0,
            "robot_joint": robot_joint,
            "frame_body": frame_body,
            "frame_pos": np.array(frame_pos, dtype=float).reshape(-1, 3),
            "frame_quat": np.array(frame_quat, dtype=float).reshape(-1, 4),
        }
        counts = [len(bodies), len(joints), len(robot_joint), len(frames)]
        ints = np.concatenate(
            [np.array(counts, dtype=np.int64)] + [np.asarray(fields[k], dtype=np.int64).ravel() for k in _INT_FIELDS]
        )
        floats = np.concatenate([np.asarray(fields[k], dtype=np.float64).ravel() for k in _FLOAT_FIELDS])
        views = dict(zip(TREE_ORDER, unpacked(floats, ints)))
        return cls(
            floats=floats,
            ints=ints,
            robot_joint_slides=np.array([kinds[j] == SLIDE for j in robot_joint], dtype=np.bool_),
            **views,
        )

    def forward(
        self, q: np.ndarray, pos: np.ndarray, rot: np.ndarray, anchor: np.ndarray, axis: np.ndarray
    ) -> np.ndarray:
        """Frames at ``q`` into ``pos`` (nf, 3) / ``rot`` (nf, 3, 3), the robot's joints' anchors and
        axes into ``anchor`` / ``axis`` (n, 3), all in the trunk frame; returns the centre of mass."""
        com = np.empty(3)
        forward_packed(self.floats, self.ints, q, pos, rot, anchor, axis, com)
        return com


# The order of ``unpacked``'s tuple, the order ``_forward`` takes the tree in.
TREE_ORDER = (
    "parent",
    "body_pos",
    "body_quat",
    "body_ipos",
    "body_iquat",
    "mass_share",
    "joint_first",
    "joint_kind",
    "joint_pos",
    "joint_axis",
    "joint_q",
    "joint_q0",
    "robot_joint",
    "frame_body",
    "frame_pos",
    "frame_quat",
)


@kernel(inline="always")
def unpacked(floats: np.ndarray, ints: np.ndarray) -> tuple:
    """The tree's 16 arrays (TREE_ORDER), views of its two packed buffers."""
    nb, nj, n, nf = ints[N_BODIES], ints[N_JOINTS], ints[N_ROBOT_JOINTS], ints[N_FRAMES]
    i = N_FRAMES + 1
    parent = ints[i : i + nb]
    i += nb
    joint_first = ints[i : i + nb + 1]
    i += nb + 1
    joint_kind = ints[i : i + nj]
    i += nj
    joint_q = ints[i : i + nj]
    i += nj
    robot_joint = ints[i : i + n]
    i += n
    frame_body = ints[i : i + nf]
    f = 0
    body_pos = view_as(floats[f : f + 3 * nb], (nb, 3))
    f += 3 * nb
    body_quat = view_as(floats[f : f + 4 * nb], (nb, 4))
    f += 4 * nb
    body_ipos = view_as(floats[f : f + 3 * nb], (nb, 3))
    f += 3 * nb
    body_iquat = view_as(floats[f : f + 4 * nb], (nb, 4))
    f += 4 * nb
    mass_share = floats[f : f + nb]
    f += nb
    joint_pos = view_as(floats[f : f + 3 * nj], (nj, 3))
    f += 3 * nj
    joint_axis = view_as(floats[f : f + 3 * nj], (nj, 3))
    f += 3 * nj
    joint_q0 = view_as(floats[f : f + 4 * nj], (nj, 4))
    f += 4 * nj
    frame_pos = view_as(floats[f : f + 3 * nf], (nf, 3))
    f += 3 * nf
    frame_quat = view_as(floats[f : f + 4 * nf], (nf, 4))
    return (
        parent,
        body_pos,
        body_quat,
        body_ipos,
        body_iquat,
        mass_share,
        joint_first,
        joint_kind,
        joint_pos,
        joint_axis,
        joint_q,
        joint_q0,
        robot_joint,
        frame_body,
        frame_pos,
        frame_quat,
    )


# -- MuJoCo's quaternion conventions (engine_util_spatial.c), operation for operation ----------


@kernel(inline="always")
def _rot_vec_quat(res: np.ndarray, vec: np.ndarray, quat: np.ndarray) -> None:
    if vec[0] == 0 and vec[1] == 0 and vec[2] == 0:
        res[0] = res[1] = res[2] = 0.0
    elif quat[0] == 1 and quat[1] == 0 and quat[2] == 0 and quat[3] == 0:
        res[0], res[1], res[2] = vec[0], vec[1], vec[2]
    else:
        t0 = quat[0] * vec[0] + quat[2] * vec[2] - quat[3] * vec[1]
        t1 = quat[0] * vec[1] + quat[3] * vec[0] - quat[1] * vec[2]
        t2 = quat[0] * vec[2] + quat[1] * vec[1] - quat[2] * vec[0]
        r0 = vec[0] + 2 * (quat[2] * t2 - quat[3] * t1)
        r1 = vec[1] + 2 * (quat[3] * t0 - quat[1] * t2)
        r2 = vec[2] + 2 * (quat[1] * t1 - quat[2] * t0)
        res[0], res[1], res[2] = r0, r1, r2


@kernel(inline="always")
def _mul_quat(res: np.ndarray, qa: np.ndarray, qb: np.ndarray) -> None:
    r0 = qa[0] * qb[0] - qa[1] * qb[1] - qa[2] * qb[2] - qa[3] * qb[3]
    r1 = qa[0] * qb[1] + qa[1] * qb[0] + qa[2] * qb[3] - qa[3] * qb[2]
    r2 = qa[0] * qb[2] - qa[1] * qb[3] + qa[2] * qb[0] + qa[3] * qb[1]
    r3 = qa[0] * qb[3] + qa[1] * qb[2] - qa[2] * qb[1] + qa[3] * qb[0]
    res[0], res[1], res[2], res[3] = r0, r1, r2, r3


@kernel(inline="always")
def _normalize4(quat: np.ndarray) -> None:
    norm = math.sqrt(quat[0] * quat[0] + quat[1] * quat[1] + quat[2] * quat[2] + quat[3] * quat[3])
    if norm < _MINVAL:
        quat[0], quat[1], quat[2], quat[3] = 1.0, 0.0, 0.0, 0.0
    elif abs(norm - 1) > _MINVAL:
        inv = 1 / norm
        quat[0], quat[1], quat[2], quat[3] = quat[0] * inv, quat[1] * inv, quat[2] * inv, quat[3] * inv


@kernel(inline="always")
def _quat_to_mat(res: np.ndarray, quat: np.ndarray) -> None:
    if quat[0] == 1 and quat[1] == 0 and quat[2] == 0 and quat[3] == 0:
        res[:, :] = 0.0
        res[0, 0] = res[1, 1] = res[2, 2] = 1.0
        return
    q00, q01, q02, q03 = quat[0] * quat[0], quat[0] * quat[1], quat[0] * quat[2], quat[0] * quat[3]
    q11, q12, q13 = quat[1] * quat[1], quat[1] * quat[2], quat[1] * quat[3]
    q22, q23, q33 = quat[2] * quat[2], quat[2] * quat[3], quat[3] * quat[3]
    res[0, 0] = q00 + q11 - q22 - q33
    res[1, 1] = q00 - q11 + q22 - q33
    res[2, 2] = q00 - q11 - q22 + q33
    res[0, 1] = 2 * (q12 - q03)
    res[0, 2] = 2 * (q13 + q02)
    res[1, 0] = 2 * (q12 + q03)
    res[1, 2] = 2 * (q23 - q01)
    res[2, 0] = 2 * (q13 - q02)
    res[2, 1] = 2 * (q23 + q01)


@kernel()
def _forward(
    parent: np.ndarray,
    body_pos: np.ndarray,
    body_quat: np.ndarray,
    body_ipos: np.ndarray,
    body_iquat: np.ndarray,
    mass_share: np.ndarray,
    joint_first: np.ndarray,
    joint_kind: np.ndarray,
    joint_pos: np.ndarray,
    joint_axis: np.ndarray,
    joint_q: np.ndarray,
    joint_q0: np.ndarray,
    robot_joint: np.ndarray,
    frame_body: np.ndarray,
    frame_pos: np.ndarray,
    frame_quat: np.ndarray,
    q: np.ndarray,
    pos: np.ndarray,
    rot: np.ndarray,
    anchor: np.ndarray,
    axis: np.ndarray,
    com: np.ndarray,
) -> None:
    n_bodies = parent.shape[0]
    n_joints = joint_kind.shape[0]
    xpos = np.zeros((n_bodies, 3))
    xquat = np.zeros((n_bodies, 4))
    xanchor = np.empty((n_joints, 3))
    xaxis = np.empty((n_joints, 3))
    qloc = np.empty(4)
    vec = np.empty(3)
    xquat[0, 0] = 1.0  # the trunk at the origin, level
    for b in range(1, n_bodies):
        p = parent[b]
        _rot_vec_quat(xpos[b], body_pos[b], xquat[p])
        for i in range(3):
            xpos[b, i] += xpos[p, i]
        _mul_quat(xquat[b], xquat[p], body_quat[b])
        for j in range(joint_first[b], joint_first[b + 1]):
            _rot_vec_quat(xanchor[j], joint_pos[j], xquat[b])
            for i in range(3):
                xanchor[j, i] += xpos[b, i]
            _rot_vec_quat(xaxis[j], joint_axis[j], xquat[b])
            kind = joint_kind[j]
            if kind == SLIDE:
                value = q[joint_q[j]] if joint_q[j] >= 0 else joint_q0[j, 0]
                shift = value - joint_q0[j, 0]
                for i in range(3):
                    xpos[b, i] += xaxis[j, i] * shift
                continue
            if kind == HINGE:
                angle = (q[joint_q[j]] if joint_q[j] >= 0 else joint_q0[j, 0]) - joint_q0[j, 0]
                if angle == 0:
                    qloc[0], qloc[1], qloc[2], qloc[3] = 1.0, 0.0, 0.0, 0.0
                else:
                    s = math.sin(angle * 0.5)
                    qloc[0] = math.cos(angle * 0.5)
                    qloc[1], qloc[2], qloc[3] = joint_axis[j, 0] * s, joint_axis[j, 1] * s, joint_axis[j, 2] * s
            else:  # a ball no servo drives: at its qpos0
                for i in range(4):
                    qloc[i] = joint_q0[j, i]
                _normalize4(qloc)
            _mul_quat(xquat[b], xquat[b], qloc)
            # The rotation is about the anchor, not the body's origin.
            _rot_vec_quat(vec, joint_pos[j], xquat[b])
            for i in range(3):
                xpos[b, i] = xanchor[j, i] - vec[i]
        _normalize4(xquat[b])
    quat = np.empty(4)
    for f in range(frame_body.shape[0]):
        b = frame_body[f]
        _rot_vec_quat(vec, frame_pos[f], xquat[b])
        for i in range(3):
            pos[f, i] = vec[i] + xpos[b, i]
        _mul_quat(quat, xquat[b], frame_quat[f])
        _quat_to_mat(rot[f], quat)
    com[0] = com[1] = com[2] = 0.0
    for b in range(n_bodies):
        _rot_vec_quat(vec, body_ipos[b], xquat[b])
        for i in range(3):
            com[i] += mass_share[b] * (vec[i] + xpos[b, i])
    for k in range(robot_joint.shape[0]):
        j = robot_joint[k]
        for i in range(3):
            anchor[k, i] = xanchor[j, i]
            axis[k, i] = xaxis[j, i]


@kernel()
def relative_jacobian_rows(
    sign: np.ndarray,
    slides: np.ndarray,
    pos: np.ndarray,
    anchor: np.ndarray,
    axis: np.ndarray,
    rows: np.ndarray,
    out: np.ndarray,
) -> None:
    """Rows ``rows`` of the (6 frames * [linear 3; angular 3], n) relative Jacobian into ``out``.

    ``sign`` (6, n): +1 where the joint moves the frame relative to the trunk, -1 where it moves
    the support foot, 0 for neither or both; ``pos`` the frames' positions, ``anchor`` / ``axis``
    the joints' (the trunk frame)."""
    n = anchor.shape[0]
    for r in range(rows.shape[0]):
        frame, part = rows[r] // 6, rows[r] % 6
        for j in range(n):
            s = sign[frame, j]
            if s == 0.0:
                out[r, j] = 0.0
            elif part >= 3:
                out[r, j] = 0.0 if slides[j] else s * axis[j, part - 3]
            elif slides[j]:
                out[r, j] = s * axis[j, part]
            else:
                # (axis x (p - anchor)), component ``part``
                a0, a1, a2 = axis[j, 0], axis[j, 1], axis[j, 2]
                d0, d1, d2 = pos[frame, 0] - anchor[j, 0], pos[frame, 1] - anchor[j, 1], pos[frame, 2] - anchor[j, 2]
                if part == 0:
                    out[r, j] = s * (a1 * d2 - a2 * d1)
                elif part == 1:
                    out[r, j] = s * (a2 * d0 - a0 * d2)
                else:
                    out[r, j] = s * (a0 * d1 - a1 * d0)


@kernel()
def forward_packed(
    floats: np.ndarray,
    ints: np.ndarray,
    q: np.ndarray,
    pos: np.ndarray,
    rot: np.ndarray,
    anchor: np.ndarray,
    axis: np.ndarray,
    com: np.ndarray,
) -> None:
    """``_forward`` on the packed tree (KinematicTree.floats / ints)."""
    tree = unpacked(floats, ints)
    (parent, body_pos, body_quat, body_ipos, body_iquat, mass_share, joint_first, joint_kind) = tree[:8]
    (joint_pos, joint_axis, joint_q, joint_q0, robot_joint, frame_body, frame_pos, frame_quat) = tree[8:]
    _forward(
        parent,
        body_pos,
        body_quat,
        body_ipos,
        body_iquat,
        mass_share,
        joint_first,
        joint_kind,
        joint_pos,
        joint_axis,
        joint_q,
        joint_q0,
        robot_joint,
        frame_body,
        frame_pos,
        frame_quat,
        q,
        pos,
        rot,
        anchor,
        axis,
        com,
    )

"""Forward kinematics and Jacobians of the effector frames with the trunk held at the origin.

The whole-body IK uses the support foot as its base. Rather than moving MuJoCo's floating
base and hoping the support foot stays put, it computes everything relative to the trunk
(the root of the kinematic tree) and places the trunk in the world afterwards so that the
support foot lands exactly on its anchor. The support foot therefore cannot drift.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from typing import NamedTuple

import mujoco
import numpy as np

from robot_idle.geometry.pose import Pose
from robot_idle.geometry.side import Side
from robot_idle.robot.body_kinematics import mass_shares
from robot_idle.robot.model import RobotModel

EFFECTOR_NAMES: tuple[str, ...] = ("left_foot", "right_foot", "pelvis", "left_hand", "right_hand", "head")
FOOT_OF_SIDE: dict[Side, str] = {Side.LEFT: "left_foot", Side.RIGHT: "right_foot"}


class TrunkFrames(NamedTuple):
    """Effector frames relative to the trunk, in EFFECTOR_NAMES order (a tuple: made on every
    forward kinematics, cheaper than a frozen dataclass)."""

    pos_m: np.ndarray  # (6, 3)
    rot: np.ndarray  # (6, 3, 3)
    com_m: np.ndarray  # (3,) the whole robot's centre of mass


@dataclass(frozen=True)
class ReachSpheres:
    """Where targets can possibly be reached.

    ``limb_center`` / ``limb_radius`` (per frame row, in the trunk frame): a frame on a limb
    hanging from the trunk cannot get farther from its limb's first joint than the limb is
    long. ``pelvis_center`` / ``pelvis_radius`` (per support side, in that foot's frame): the
    pelvis cannot get farther from the support ankle than the leg is long.
    """

    limb_center: np.ndarray
    limb_radius: np.ndarray
    pelvis_center: dict[Side, np.ndarray]
    pelvis_radius: dict[Side, float]


class WorldPoses(Mapping[str, Pose]):
    """The effector frames' world poses, keyed by EFFECTOR_NAMES: the arrays at once, the Pose
    objects only when someone reads them (the loop does not; tests and tools do)."""

    __slots__ = ("_poses", "positions", "rotations")

    def __init__(self, rotations: np.ndarray, positions: np.ndarray) -> None:
        rotations.setflags(write=False)  # the Poses are views of these
        positions.setflags(write=False)
        self.rotations = rotations  # (6, 3, 3)
        self.positions = positions  # (6, 3)
        self._poses: dict[str, Pose] | None = None

    def _all(self) -> dict[str, Pose]:
        if self._poses is None:
            # Iterating the arrays makes the row views in C, cheaper than indexing each one.
            self._poses = {
                name: Pose._trusted(p, r) for name, p, r in zip(EFFECTOR_NAMES, self.positions, self.rotations)
            }
        return self._poses

    def __getitem__(self, name: str) -> Pose:
        return self._all()[name]

    def __iter__(self) -> Iterator[str]:
        return iter(EFFECTOR_NAMES)

    def __len__(self) -> int:
        return len(EFFECTOR_NAMES)


class TrunkKinematics:
    """FK and effector Jacobians (joint columns only) in the trunk's frame, on a private MjData."""

    def __init__(self, robot: RobotModel) -> None:
        self.robot = robot
        model = robot.model
        self._model = model
        self._data = mujoco.MjData(model)
        free = robot.free_qpos_adr
        self._data.qpos[free : free + 3] = 0.0
        self._data.qpos[free + 3 : free + 7] = (1.0, 0.0, 0.0, 0.0)
        self._qpos_adr = np.asarray(robot.qpos_adr, dtype=int)
        self._joint_ids = np.asarray(robot.joint_ids, dtype=int)
        self._dof_adr = np.asarray(robot.dof_adr, dtype=np.int64)
        frames = [robot.effector_frames[name] for name in EFFECTOR_NAMES]
        is_site = [int(f.kind) == int(mujoco.mjtObj.mjOBJ_SITE) for f in frames]
        self._site_rows = np.array([i for i, s in enumerate(is_site) if s], dtype=int)
        self._site_ids = np.array([f.id for f, s in zip(frames, is_site) if s], dtype=int)
        self._body_rows = np.array([i for i, s in enumerate(is_site) if not s], dtype=int)
        self._body_ids = np.array([f.id for f, s in zip(frames, is_site) if not s], dtype=int)
        self._jac_calls = [(mujoco.mj_jacSite if s else mujoco.mj_jacBody, f.id) for f, s in zip(frames, is_site)]
        self._jac_buffer = np.zeros((len(frames), 6, model.nv))
        self._support_point_buffer = np.zeros((len(frames), 6, model.nv))
        self._foot_body = {side: robot.effector_frames[FOOT_OF_SIDE[side]].body_id(model) for side in Side}
        self._all_sites = all(is_site)
        self._pos = np.zeros((len(frames), 3))  # fresh arrays on every update (fancy indexing copies)
        self._rot = np.zeros((len(frames), 3, 3))
        self._moving_joints = self._chains([f.body_id(model) for f in frames])
        # The centre of mass is one product with the bodies' mass centres (forward kinematics gives them).
        self._mass_share = mass_shares(robot)

    def _chains(self, frame_bodies: list[int]) -> np.ndarray:
        """(6, n) bool: which of the robot's joints move each frame relative to the trunk."""
        model = self._model
        joint_body = model.jnt_bodyid[self.robot.joint_ids]
        trunk = self.robot.trunk_body_id
        moving = np.zeros((len(frame_bodies), len(joint_body)), dtype=bool)
        for row, body in enumerate(frame_bodies):
            ancestors = set()
            while body > 0 and body != trunk:
                ancestors.add(int(body))
                body = int(model.body_parentid[body])
            moving[row] = [int(b) in ancestors for b in joint_body]
        return moving

    def limb_lengths(self) -> np.ndarray:
        """(6, n): for each frame and each joint of its limb, the length of the limb from that
        joint's axis to the frame (straight segments between consecutive joint anchors, then to
        the frame). Zero for joints outside the limb. Rigid distances: the same in any
        configuration, and an upper bound on the joint's lever arm to the frame."""
        model = self._model
        self.update(np.asarray(self.robot.stance_rad))
        anchors = self._data.xanchor[self._joint_ids]
        joint_body = model.jnt_bodyid[self._joint_ids]

        def depth(body: int) -> int:
            d = 0
            while body > 0:
                body = int(model.body_parentid[body])
                d += 1
            return d

        lengths = np.zeros(self._moving_joints.shape)
        for row in range(len(EFFECTOR_NAMES)):
            chain = sorted(
                np.flatnonzero(self._moving_joints[row]).tolist(),
                key=lambda j: (depth(int(joint_body[j])), int(self._joint_ids[j])),
            )
            points = [anchors[j] for j in chain] + [self._pos[row]]
            segments = [float(np.linalg.norm(b - a)) for a, b in zip(points[:-1], points[1:])]
            for k, j in enumerate(chain):
                lengths[row, j] = sum(segments[k:])
        return lengths

    def reach_spheres(self) -> ReachSpheres:
        """Spheres no target can lie outside of and still be reachable (rigid distances along
        each limb, so valid in every configuration)."""
        lengths = self.limb_lengths()
        frames = self.update(np.asarray(self.robot.stance_rad))
        anchors = self._data.xanchor[self._joint_ids].copy()
        limb_center = np.zeros((len(EFFECTOR_NAMES), 3))
        limb_radius = np.full(len(EFFECTOR_NAMES), np.inf)
        for row in range(len(EFFECTOR_NAMES)):
            if lengths[row].any():
                root = int(np.argmax(lengths[row]))  # the limb's first joint: the longest way to the frame
                limb_center[row] = anchors[root]
                limb_radius[row] = lengths[row, root]
        pelvis_center = {}
        pelvis_radius = {}
        pelvis_row = EFFECTOR_NAMES.index("pelvis")
        for side in Side:
            row = EFFECTOR_NAMES.index(FOOT_OF_SIDE[side])
            chain = np.flatnonzero(lengths[row])
            if not len(chain):
                continue
            last = int(chain[np.argmin(lengths[row, chain])])  # the joint next to the foot
            root = int(chain[np.argmax(lengths[row, chain])])  # the joint next to the trunk
            # The pelvis frame is on the trunk: from the foot-side joint up the leg, then across the trunk.
            radius = (
                lengths[row, root]
                - lengths[row, last]
                + float(np.linalg.norm(frames.pos_m[pelvis_row] - anchors[root]))
            )
            foot_rot, foot_pos = frames.rot[row], frames.pos_m[row]
            pelvis_center[side] = foot_rot.T @ (anchors[last] - foot_pos)  # fixed in the foot's frame
            pelvis_radius[side] = radius
        return ReachSpheres(limb_center, limb_radius, pelvis_center, pelvis_radius)

    def trunk_chains(self) -> np.ndarray:
        """(6, n) bool: the joints between the trunk and each frame (its own limb)."""
        return self._moving_joints

    def moving_joints(self, support: Side) -> np.ndarray:
        """(6, n) bool: the joints that move each frame relative to the support foot.

        A joint on the support leg moves everything else; a joint between the trunk and
        both the frame and the support foot moves neither relative to the other.
        """
        support_row = EFFECTOR_NAMES.index(FOOT_OF_SIDE[support])
        return self._moving_joints ^ self._moving_joints[support_row]

    def update(self, q_rad: np.ndarray) -> TrunkFrames:
        """Frames at ``q_rad``; ``relative_jacobians()`` then refers to this configuration."""
        data = self._data
        data.qpos[self._qpos_adr] = q_rad
        mujoco.mj_kinematics(self._model, data)
        if self._all_sites:
            self._pos = data.site_xpos[self._site_ids]
            self._rot = data.site_xmat[self._site_ids].reshape(-1, 3, 3)
        else:
            self._pos = np.empty((len(EFFECTOR_NAMES), 3))
            self._rot = np.empty((len(EFFECTOR_NAMES), 3, 3))
            if len(self._site_rows):
                self._pos[self._site_rows] = data.site_xpos[self._site_ids]
                self._rot[self._site_rows] = data.site_xmat[self._site_ids].reshape(-1, 3, 3)
            self._pos[self._body_rows] = data.xpos[self._body_ids]
            self._rot[self._body_rows] = data.xmat[self._body_ids].reshape(-1, 3, 3)
        return TrunkFrames(self._pos, self._rot, self._mass_share @ data.xipos)

    def positions(self) -> np.ndarray:
        """(6, 3): the frames' positions in the trunk frame at the last ``update`` (read-only use)."""
        return self._pos

    def joint_anchors(self) -> np.ndarray:
        """(n, 3): each joint's anchor (a point on its axis) in the trunk frame, at the last ``update``."""
        return self._data.xanchor[self._joint_ids]

    def relative_jacobians(self, support: Side) -> np.ndarray:
        """(6, 6, n): Jacobian of each frame's motion relative to the support foot's body,
        [linear; angular] in the trunk frame, joint columns, at the last ``update``.

        The linear part is v_e - v_s(p_e): the frame's velocity minus the velocity of the
        support body's point that coincides with it, so rotating the support foot counts.
        """
        model, data = self._model, self._data
        mujoco.mj_comPos(model, data)  # MuJoCo's Jacobians read cdof and subtree_com
        frame_jac = self._jac_buffer
        support_jac = self._support_point_buffer
        support_body = self._foot_body[support]
        support_row = EFFECTOR_NAMES.index(FOOT_OF_SIDE[support])
        positions = self._pos
        for row, (jac, frame_id) in enumerate(self._jac_calls):
            jac(model, data, frame_jac[row, :3], frame_jac[row, 3:], frame_id)
            if row != support_row:  # the support foot's own row stays zero: it does not move
                mujoco.mj_jac(model, data, support_jac[row, :3], None, positions[row], support_body)
            else:
                support_jac[row, :3] = frame_jac[row, :3]
        support_jac[:, 3:] = frame_jac[support_row, 3:]
        return (frame_jac - support_jac)[:, :, self._dof_adr]

    def task_jacobian(
        self, support: Side, linear: tuple[bool, ...], angular: tuple[bool, ...], rows: np.ndarray
    ) -> np.ndarray:
        """Rows ``rows`` of ``relative_jacobians(support).reshape(-1, n)``, the same numbers,
        computing only what they use (see ``task_jacobian_parts``)."""
        frame_jac, support_jac = self.task_jacobian_parts(support, linear, angular)
        return (frame_jac - support_jac).reshape(-1, frame_jac.shape[2])[rows[:, None], self._dof_adr]

    def task_jacobian_parts(
        self, support: Side, linear: tuple[bool, ...], angular: tuple[bool, ...]
    ) -> tuple[np.ndarray, np.ndarray]:
        """The two (6, 6, nv) Jacobians whose difference, at joint columns ``dof_adr``, is
        ``relative_jacobians(support)``: each frame's, and the support body's at the frame's
        point. Only what the IK's tasks use is computed: frame e's linear part where
        ``linear[e]``, its angular part where ``angular[e]`` (the tasks leave out the support
        foot, the head's position and the orientation of a hand without a rotation target);
        parts left uncomputed hold stale numbers. Buffers owned here, valid until the next call."""
        model, data = self._model, self._data
        mujoco.mj_comPos(model, data)  # MuJoCo's Jacobians read cdof and subtree_com
        frame_jac = self._jac_buffer
        support_jac = self._support_point_buffer
        support_body = self._foot_body[support]
        support_row = EFFECTOR_NAMES.index(FOOT_OF_SIDE[support])
        positions = self._pos
        calls = self._jac_calls
        jac, frame_id = calls[support_row]
        jac(model, data, None, frame_jac[support_row, 3:], frame_id)  # the support foot's rotation only
        for row, (jac, frame_id) in enumerate(calls):
            if row == support_row:
                continue
            if linear[row]:
                jac(model, data, frame_jac[row, :3], frame_jac[row, 3:] if angular[row] else None, frame_id)
                mujoco.mj_jac(model, data, support_jac[row, :3], None, positions[row], support_body)
            elif angular[row]:
                jac(model, data, None, frame_jac[row, 3:], frame_id)
        support_jac[:, 3:] = frame_jac[support_row, 3:]
        return frame_jac, support_jac

    @property
    def dof_adr(self) -> np.ndarray:
        """The robot's joints' columns in MuJoCo's (nv-wide) Jacobians."""
        return self._dof_adr

    def trunk_placement(self, frames: TrunkFrames, support: Side, anchor: Pose) -> tuple[np.ndarray, np.ndarray]:
        """World rotation and position of the trunk that put the support foot on ``anchor``."""
        row = EFFECTOR_NAMES.index(FOOT_OF_SIDE[support])
        rot_wt = anchor.rot @ frames.rot[row].T
        pos_wt = anchor.pos_m - rot_wt @ frames.pos_m[row]
        return rot_wt, pos_wt

    def world_poses(self, frames: TrunkFrames, rot_wt: np.ndarray, pos_wt: np.ndarray) -> WorldPoses:
        return WorldPoses(rot_wt @ frames.rot, frames.pos_m @ rot_wt.T + pos_wt)

    def default_trunk_placement(self) -> tuple[np.ndarray, np.ndarray]:
        """The trunk's world pose in the MJCF (its free joint's qpos0)."""
        free = self.robot.free_qpos_adr
        qpos0 = self._model.qpos0
        rot = np.empty(9)
        mujoco.mju_quat2Mat(rot, qpos0[free + 3 : free + 7])
        return rot.reshape(3, 3), qpos0[free : free + 3].copy()

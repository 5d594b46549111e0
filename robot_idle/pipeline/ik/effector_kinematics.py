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
from robot_idle.robot.model import RobotModel
from robot_idle.robot.tree_kinematics import KinematicTree, relative_jacobian_rows

EFFECTOR_NAMES: tuple[str, ...] = ("left_foot", "right_foot", "pelvis", "left_hand", "right_hand", "head")
FOOT_OF_SIDE: dict[Side, str] = {Side.LEFT: "left_foot", Side.RIGHT: "right_foot"}
_N_FRAMES = len(EFFECTOR_NAMES)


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
    """The effector frames' world poses, keyed by EFFECTOR_NAMES, from a read-only array: from
    ``start`` the positions (6, 3), then the rotations (6, 3, 3). The arrays and the Pose objects are
    views made when someone reads them (the loop does not; tests and tools do)."""

    __slots__ = ("_poses", "_start", "_values")

    def __init__(self, values: np.ndarray, start: int) -> None:
        self._values = values
        self._start = start
        self._poses: dict[str, Pose] | None = None

    @classmethod
    def of(cls, rotations: np.ndarray, positions: np.ndarray) -> WorldPoses:
        """From the (6, 3, 3) rotations and (6, 3) positions (copied)."""
        values = np.concatenate((positions.ravel(), rotations.ravel()))
        values.setflags(write=False)
        return cls(values, 0)

    @property
    def positions(self) -> np.ndarray:
        """(6, 3)"""
        o = self._start
        return self._values[o : o + 3 * _N_FRAMES].reshape(_N_FRAMES, 3)

    @property
    def rotations(self) -> np.ndarray:
        """(6, 3, 3)"""
        o = self._start + 3 * _N_FRAMES
        return self._values[o : o + 9 * _N_FRAMES].reshape(_N_FRAMES, 3, 3)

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
    """FK and effector Jacobians (joint columns only) in the trunk's frame (compiled: tree_kinematics)."""

    def __init__(self, robot: RobotModel) -> None:
        self.robot = robot
        model = robot.model
        self._model = model
        self._joint_ids = np.asarray(robot.joint_ids, dtype=int)
        frames = [robot.effector_frames[name] for name in EFFECTOR_NAMES]
        self._tree = KinematicTree.of(robot, frames)
        self._pos = np.zeros((len(frames), 3))  # fresh arrays on every update: the solver keeps old frames
        self._anchor = np.zeros((robot.n_joints, 3))  # the joints' anchors and axes at the last update
        self._axis = np.zeros((robot.n_joints, 3))
        self._moving_joints = self._chains([f.body_id(model) for f in frames])
        # Per support side, each joint's sign in the relative Jacobians: + where it moves the frame
        # relative to the trunk, - where it moves the support foot, 0 for neither or both.
        self._jacobian_sign = {
            side: self._moving_joints.astype(float)
            - self._moving_joints[EFFECTOR_NAMES.index(FOOT_OF_SIDE[side])].astype(float)
            for side in Side
        }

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
        anchors = self._anchor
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
        anchors = self._anchor.copy()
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
        pos = np.empty((len(EFFECTOR_NAMES), 3))
        rot = np.empty((len(EFFECTOR_NAMES), 3, 3))
        com = self._tree.forward(np.asarray(q_rad, dtype=float), pos, rot, self._anchor, self._axis)
        self._pos = pos
        return TrunkFrames(pos, rot, com)

    def positions(self) -> np.ndarray:
        """(6, 3): the frames' positions in the trunk frame at the last ``update`` (read-only use)."""
        return self._pos

    def joint_anchors(self) -> np.ndarray:
        """(n, 3): each joint's anchor (a point on its axis) in the trunk frame, at the last ``update``."""
        return self._anchor

    def joint_axes(self) -> np.ndarray:
        """(n, 3): each joint's axis in the trunk frame, at the last ``update``."""
        return self._axis

    @property
    def tree(self) -> KinematicTree:
        """The compiled tree (its packed buffers are what the IK's kernel takes)."""
        return self._tree

    def slides(self) -> np.ndarray:
        """(n,) bool: which of the robot's joints slide (the others turn)."""
        return self._tree.robot_joint_slides

    def jacobian_sign(self, support: Side) -> np.ndarray:
        """(6, n): each joint's sign in the relative Jacobians with ``support`` as the base."""
        return self._jacobian_sign[support]

    def relative_jacobians(self, support: Side) -> np.ndarray:
        """(6, 6, n): Jacobian of each frame's motion relative to the support foot's body,
        [linear; angular] in the trunk frame, joint columns, at the last ``update``.

        The linear part is v_e - v_s(p_e): the frame's velocity minus the velocity of the
        support body's point that coincides with it, so rotating the support foot counts.
        """
        rows = np.arange(6 * len(EFFECTOR_NAMES), dtype=np.int64)
        return self.task_jacobian(support, rows).reshape(len(EFFECTOR_NAMES), 6, -1)

    def task_jacobian(self, support: Side, rows: np.ndarray) -> np.ndarray:
        """Rows ``rows`` of ``relative_jacobians(support).reshape(-1, n)``, computing only those."""
        out = np.empty((len(rows), self.robot.n_joints))
        self.fill_task_jacobian(support, rows, out)
        return out

    def fill_task_jacobian(self, support: Side, rows: np.ndarray, out: np.ndarray) -> None:
        """``task_jacobian`` into ``out`` ((len(rows), n))."""
        relative_jacobian_rows(
            self._jacobian_sign[support],
            self._tree.robot_joint_slides,
            self._pos,
            self._anchor,
            self._axis,
            rows,
            out,
        )

    def trunk_placement(self, frames: TrunkFrames, support: Side, anchor: Pose) -> tuple[np.ndarray, np.ndarray]:
        """World rotation and position of the trunk that put the support foot on ``anchor``."""
        row = EFFECTOR_NAMES.index(FOOT_OF_SIDE[support])
        rot_wt = anchor.rot @ frames.rot[row].T
        pos_wt = anchor.pos_m - rot_wt @ frames.pos_m[row]
        return rot_wt, pos_wt

    def world_poses(self, frames: TrunkFrames, rot_wt: np.ndarray, pos_wt: np.ndarray) -> WorldPoses:
        return WorldPoses.of(rot_wt @ frames.rot, frames.pos_m @ rot_wt.T + pos_wt)

    def default_trunk_placement(self) -> tuple[np.ndarray, np.ndarray]:
        """The trunk's world pose in the MJCF (its free joint's qpos0)."""
        free = self.robot.free_qpos_adr
        qpos0 = self._model.qpos0
        rot = np.empty(9)
        mujoco.mju_quat2Mat(rot, qpos0[free + 3 : free + 7])
        return rot.reshape(3, 3), qpos0[free : free + 3].copy()

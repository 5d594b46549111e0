"""WholeBodyIK: joint targets for five end-effectors from the support foot, limits as hard bounds.

Each tick runs a few Levenberg-Marquardt (damped Gauss-Newton) iterations warm-started from
the last tick. Every iteration is a small box-constrained QP over the joint steps, solved exactly
inside the compiled tick (box_qp.py):

    min  sum_e |W_e (J_e dq - e_e)|^2 + dq' D dq + s^2 |q + dq - q_stance|^2
    s.t. max(lower, q_tick - cap) <= q + dq <= min(upper, q_tick + cap)

J_e is the Jacobian of effector e relative to the support foot (from MuJoCo's Jacobians,
in the trunk frame); cap = speed_cap_scale * servo no-load speed * dt; D is diagonal: a
constant damping, Marquardt's adaptive term, and a curvature bound for the arms and neck
(see ``_curvature_bound``). A step is kept only if it lowers the cost.

The support foot is the base: the trunk is placed so that the foot sits exactly on its
anchor, so the foot cannot drift and needs no task of its own. Joint limits and the speed cap
are bounds of the QP, never penalties, so no solution leaves them whatever the targets.
"""

from __future__ import annotations

import math

import numpy as np

from robot_idle.errors import TargetError
from robot_idle.geometry.pose import Pose
from robot_idle.geometry.side import Side
from robot_idle.pipeline.ik import buffers as b
from robot_idle.pipeline.ik.buffers import ik_buffers, pack_layout
from robot_idle.pipeline.ik.effector_kinematics import EFFECTOR_NAMES, FOOT_OF_SIDE, TrunkKinematics, WorldPoses
from robot_idle.pipeline.ik.iteration import (
    BUDGET,
    CURRENT,
    MARQUARDT,
    MARQUARDT_HI,
    MARQUARDT_LO,
    MAX_O,
    MAX_P,
    REFINE,
    REGULARISATION,
    STANCE_W_SQ,
    TOL_O,
    TOL_P,
)
from robot_idle.pipeline.ik.residuals import STALL_FRACTION_OF_TOLERANCE
from robot_idle.pipeline.ik.result import (
    PACKED_AFTER_Q,
    PACKED_COM,
    PACKED_RESIDUALS,
    PACKED_WORLD,
    IKResult,
    Residuals,
)
from robot_idle.pipeline.ik.settings import IKSettings
from robot_idle.pipeline.ik.targets import IKTargets
from robot_idle.pipeline.ik.tasks import HEAD_ROW, ROW, TaskLayout
from robot_idle.pipeline.ik.tick_kernel import AT_BOUND_RAD, UNUSABLE, solve_tick
from robot_idle.pipeline.ik.validation import check_anchor, check_dt, check_joint_vector, check_targets
from robot_idle.robot.model import RobotModel

_IDENTITY = np.eye(3)  # stands in for a hand rotation not asked for (the layout then has no such task)
SIDES = (Side.LEFT, Side.RIGHT)  # the order of the buffers' per-support fields
_EFFECTOR_ROW = {name: row for row, name in enumerate(EFFECTOR_NAMES)}  # the buffers' rows
# A tick whose errors are all below this fraction of the tolerance does nothing; above it,
# it makes at least one step, so slowly moving targets are followed without a dead band.
REFINE_FRACTION = 0.1
# Levenberg-Marquardt damping, a multiple of each joint's own curvature (Marquardt's scaling),
# adapted by Nielsen's rule from the gain ratio (achieved / predicted decrease of the cost).
# Only steps that lower the cost are kept; the damping carries over from tick to tick.
MARQUARDT_MIN = 1e-4
MARQUARDT_MAX = 1e6
# Within tolerance is not yet settled: near a singular limb (an arm close to full reach) an
# effector error inside the tolerance leaves joints several encoder steps undetermined, and a
# tick that stopped there would land one or two iterations short of the solution depending on
# where the error happened to fall, so the joints zigzag from tick to tick. A tick keeps
# iterating (within its budget) until the next step is estimated below this fraction of each
# joint's encoder step: invisible to the servo.
SETTLED_FRACTION_OF_ENCODER_STEP = 0.25
# solve_tick's leading arguments: the three buffers and their index, the layout's two arrays, the support's side and foot row.
_Leading = tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, int, int]


class WholeBodyIK:
    """Whole-body IK from the support foot as base; one ``solve`` per control tick."""

    def __init__(self, robot: RobotModel, settings: IKSettings) -> None:
        self.robot = robot
        self.settings = settings
        self._kin = kin = TrunkKinematics(robot)
        n, n_frames = robot.n_joints, len(EFFECTOR_NAMES)
        # Position tasks: the swing foot, the pelvis, two hands; as many orientations; the gaze.
        self._buffers = buffers = ik_buffers(kin.tree, n, n_frames, 4 + 4 + 1, 4 + 2, 4)
        v = buffers.views
        self._lower, self._upper = v[b.LOWER], v[b.UPPER]
        self._lower[:] = robot.lower_rad
        self._upper[:] = robot.upper_rad
        v[b.AT_LOWER][:] = self._lower + AT_BOUND_RAD
        v[b.AT_UPPER][:] = self._upper - AT_BOUND_RAD
        v[b.SPEED][:] = np.asarray(robot.max_speed_rad_s, dtype=float) * settings.speed_cap_scale
        self._speed_rad_s = v[b.SPEED]
        v[b.STANCE][:] = robot.stance_rad
        self._stance = v[b.STANCE].copy()
        v[b.SETTLED_STEP][:] = SETTLED_FRACTION_OF_ENCODER_STEP * np.asarray(robot.encoder_step_rad, dtype=float)
        limbs = kin.trunk_chains()
        hands = [ROW["left_hand"], ROW["right_hand"]]
        # Curvature bound coefficients (iteration._model_and_qp): weight^2 * limb length per joint.
        hand_weights_sq = (
            np.array([settings.left_hand.position_weight_per_m, settings.right_hand.position_weight_per_m]) ** 2
        )
        v[b.HAND_CURVATURE][:] = hand_weights_sq[:, None] * kin.limb_lengths()[hands]
        v[b.NECK_CURVATURE][:] = settings.head.direction_weight_per_rad**2 * limbs[HEAD_ROW]
        reach = kin.reach_spheres()
        v[b.LIMB_CENTER][:] = reach.limb_center
        v[b.LIMB_RADIUS][:] = reach.limb_radius
        v[b.SLIDES][:] = kin.slides()
        for i, side in enumerate(SIDES):
            v[b.SIGN][i] = kin.jacobian_sign(side)
            v[b.MOVING][i] = kin.moving_joints(side)
            # A support leg without a pelvis reach sphere: radius -1.
            v[b.PELVIS_CENTER][i] = reach.pelvis_center.get(side, np.zeros(3))
            v[b.PELVIS_RADIUS][i] = reach.pelvis_radius.get(side, -1.0)
        params = v[b.PARAMS]
        params[[TOL_P, TOL_O, MAX_P, MAX_O]] = (
            settings.position_tolerance_m,
            settings.orientation_tolerance_rad,
            settings.max_position_error_per_iteration_m,
            settings.max_orientation_error_per_iteration_rad,
        )
        params[[REGULARISATION, STANCE_W_SQ, BUDGET, REFINE, MARQUARDT_LO, MARQUARDT_HI]] = (
            settings.damping_weight_per_rad**2 + settings.stance_weight_per_rad**2,
            settings.stance_weight_per_rad**2,
            settings.iterations_per_tick,
            REFINE_FRACTION,
            MARQUARDT_MIN,
            MARQUARDT_MAX,
        )
        stall = STALL_FRACTION_OF_TOLERANCE
        tol_p, tol_o = settings.position_tolerance_m, settings.orientation_tolerance_rad
        v[b.TOLERANCES][:] = (tol_p, tol_o, stall * tol_p, stall * tol_o)
        # Per support side: its index in the buffers' per-support fields and its foot's frame row.
        self._side = {side: (i, ROW[FOOT_OF_SIDE[side]]) for i, side in enumerate(SIDES)}
        self._buffer_arguments = (buffers.real, buffers.whole, buffers.flag, buffers.index)
        # Per (support, left hand rotation, right hand rotation): the kernel's leading arguments, the
        # buffers, the task layout (buffers.pack_layout) and the support's side and foot row.
        self._leading: dict[tuple[Side, bool, bool], _Leading] = {}
        self._at_limit = v[b.AT_LIMIT]  # read back after a tick
        self._n, self._names = n, robot.joint_names
        self._packed_size = n + PACKED_AFTER_Q
        self.reset(self._stance, Side.LEFT)

    # -- state -------------------------------------------------------------------------
    def reset(self, q_rad: np.ndarray, support: Side = Side.LEFT, support_foot_pose: Pose | None = None) -> None:
        """Warm start at ``q_rad`` (clipped into the limits) with ``support`` as the base.

        The support foot is anchored at ``support_foot_pose``; without one, where the
        MJCF's initial trunk pose puts it.
        """
        q = np.clip(check_joint_vector("reset q_rad", q_rad, self.robot.n_joints), self._lower, self._upper)
        check_anchor(support_foot_pose)
        frames = self._kin.update(q)
        if support_foot_pose is None:
            rot_wt, pos_wt = self._kin.default_trunk_placement()
        else:
            rot_wt, pos_wt = self._kin.trunk_placement(frames, support, support_foot_pose)
        self._world = self._kin.world_poses(frames, rot_wt, pos_wt)
        v = self._buffers.views
        c = int(v[b.STATE][CURRENT])
        v[b.SLOT_Q][c] = q
        v[b.SLOT_POS][c], v[b.SLOT_ROT][c], v[b.SLOT_COM][c] = frames.pos_m, frames.rot, frames.com_m
        v[b.SLOT_ANCHOR][c], v[b.SLOT_AXIS][c] = self._kin.joint_anchors(), self._kin.joint_axes()
        v[b.STATE][MARQUARDT] = MARQUARDT_MIN
        self._hold(support)
        q.setflags(write=False)
        self._q = q

    def _hold(self, support: Side) -> None:
        """``support`` becomes the base, its foot held where the last solution put it."""
        self._support = support
        self._anchor = self._world[FOOT_OF_SIDE[support]]
        v = self._buffers.views
        v[b.ANCHOR_POS][:] = self._anchor.pos_m
        v[b.ANCHOR_ROT][:] = self._anchor.rot

    @property
    def q_rad(self) -> np.ndarray:
        """The last solution (read-only)."""
        return self._q

    @property
    def speed_cap_rad_s(self) -> np.ndarray:
        """Per joint, the fastest the solution may move: the servo's speed times speed_cap_scale."""
        return self._speed_rad_s.copy()

    @property
    def support_anchor(self) -> Pose:
        """Where the support foot is held in the world."""
        return self._anchor

    @property
    def achieved(self) -> dict[str, Pose]:
        """World poses of the effector frames at the last solution."""
        return dict(self._world)

    def _leading_arguments(self, key: tuple[Side, bool, bool]) -> _Leading:
        """The kernel's leading arguments for a (support, left hand rotation, right hand rotation), made once."""
        layout = pack_layout(TaskLayout.build(*key, self.settings, self.robot.present_effectors))
        leading = self._leading[key] = (*self._buffer_arguments, *layout, *self._side[key[0]])
        return leading

    # -- one tick ----------------------------------------------------------------------
    def solve(self, targets: IKTargets, dt_s: float) -> IKResult:
        """One tick: a few iterations from the last solution toward ``targets``.

        A non-finite or malformed target raises TargetError naming the effector, before any
        state changes: the last good solution stays in place.
        """
        support = targets.support
        if not (dt_s.__class__ is float and 0.0 < dt_s < math.inf):  # the loop's: a positive finite float
            try:
                dt_s = check_dt(dt_s)
            except TargetError:
                check_targets(targets, FOOT_OF_SIDE)  # a bad target is named first
                raise
        if support is not self._support:
            # Checked before the new support foot is held (where the last solution put it).
            check_targets(targets, FOOT_OF_SIDE)
            self._hold(support)
        left_rot, right_rot = targets.left_hand_rot, targets.right_hand_rot
        key = (support, left_rot is not None, right_rot is not None)
        leading = self._leading.get(key) or self._leading_arguments(key)
        packed = np.empty(self._packed_size)
        swing, pelvis = targets.swing_foot, targets.pelvis
        arguments = (
            *leading,
            dt_s,
            swing.pos_m,
            pelvis.pos_m,
            targets.left_hand_m,
            targets.right_hand_m,
            targets.gaze_dir,
            swing.rot,
            pelvis.rot,
            _IDENTITY if left_rot is None else left_rot,
            _IDENTITY if right_rot is None else right_rot,
            packed,
        )
        iterations, n_at_limit = solve_tick(*arguments, True)
        if iterations == UNUSABLE:
            # Field by field, for the message; should the checks in Python pass what the
            # compiled one refused (a rotation at the edge of the tolerance), the tick goes on.
            check_targets(targets, FOOT_OF_SIDE)
            iterations, n_at_limit = solve_tick(*arguments, False)
        # Every array of the result is a view of ``packed``, read-only from here on.
        packed.setflags(write=False)
        n = self._n
        self._q = q_out = packed[:n]
        self._world = world = WorldPoses(packed, n + PACKED_WORLD)
        return IKResult.trusted(
            q_out,
            support,
            Residuals(_EFFECTOR_ROW, packed, n + PACKED_RESIDUALS),
            tuple(self._names[i] for i in np.flatnonzero(self._at_limit).tolist()) if n_at_limit else (),
            iterations,
            world,
            packed[n + PACKED_COM : n + PACKED_COM + 3],
        )

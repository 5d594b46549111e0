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

import numpy as np

from robot_idle.geometry.pose import Pose
from robot_idle.geometry.side import Side
from robot_idle.pipeline.ik.effector_kinematics import EFFECTOR_NAMES, FOOT_OF_SIDE, TrunkKinematics, WorldPoses
from robot_idle.pipeline.ik.finish import finish
from robot_idle.pipeline.ik.iteration import (
    BUDGET,
    ITERATIONS,
    MARQUARDT,
    MARQUARDT_HI,
    MARQUARDT_LO,
    MAX_O,
    MAX_P,
    PARAMS_SIZE,
    REFINE,
    REGULARISATION,
    STANCE_W_SQ,
    TOL_O,
    TOL_P,
    Slots,
    iterate,
    layout_arguments,
)
from robot_idle.pipeline.ik.residuals import STALL_FRACTION_OF_TOLERANCE
from robot_idle.pipeline.ik.result import EffectorResidual, IKResult
from robot_idle.pipeline.ik.settings import IKSettings
from robot_idle.pipeline.ik.targets import IKTargets
from robot_idle.pipeline.ik.tasks import HEAD_ROW, ROW, TaskLayout, TickTargets
from robot_idle.pipeline.ik.validation import check_anchor, check_dt, check_joint_vector, check_targets
from robot_idle.robot.model import RobotModel

_NO_CENTRE = np.zeros(3)  # a support leg without a pelvis reach sphere (its radius passed as -1)
# A joint this close to a bound counts as sitting on it (far below one encoder step).
AT_BOUND_RAD = 1e-7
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


class WholeBodyIK:
    """Whole-body IK from the support foot as base; one ``solve`` per control tick."""

    def __init__(self, robot: RobotModel, settings: IKSettings) -> None:
        self.robot = robot
        self.settings = settings
        self._kin = TrunkKinematics(robot)
        self._lower = np.asarray(robot.lower_rad, dtype=float)
        self._upper = np.asarray(robot.upper_rad, dtype=float)
        # Computed once: the same sums _finish made every tick.
        self._at_lower = self._lower + AT_BOUND_RAD
        self._at_upper = self._upper - AT_BOUND_RAD
        self._speed_rad_s = np.asarray(robot.max_speed_rad_s, dtype=float) * settings.speed_cap_scale
        self._stance = np.asarray(robot.stance_rad, dtype=float)
        self._settled_step_rad = SETTLED_FRACTION_OF_ENCODER_STEP * np.asarray(robot.encoder_step_rad, dtype=float)
        self._moving = {side: self._kin.moving_joints(side) for side in Side}
        limbs = self._kin.trunk_chains()
        hands = [ROW["left_hand"], ROW["right_hand"]]
        # Curvature bound coefficients (see _curvature_bound): weight^2 * limb length per joint.
        hand_weights_sq = (
            np.array([settings.left_hand.position_weight_per_m, settings.right_hand.position_weight_per_m]) ** 2
        )
        self._hand_curvature = hand_weights_sq[:, None] * self._kin.limb_lengths()[hands]
        self._neck_curvature = settings.head.direction_weight_per_rad**2 * limbs[HEAD_ROW]
        self._reach = self._kin.reach_spheres()
        self._regularisation = settings.damping_weight_per_rad**2 + settings.stance_weight_per_rad**2
        self._stance_weight_sq = settings.stance_weight_per_rad**2
        self._layouts: dict[tuple[Side, bool, bool], tuple[TaskLayout, tuple]] = {}
        n = robot.n_joints
        self._tree = self._kin.tree_arrays()
        self._slides = self._kin.slides()
        self._sign = {side: self._kin.jacobian_sign(side) for side in Side}
        self._params = np.zeros(PARAMS_SIZE)
        self._params[[TOL_P, TOL_O, MAX_P, MAX_O]] = (
            settings.position_tolerance_m,
            settings.orientation_tolerance_rad,
            settings.max_position_error_per_iteration_m,
            settings.max_orientation_error_per_iteration_rad,
        )
        self._params[[REGULARISATION, STANCE_W_SQ, BUDGET, REFINE, MARQUARDT_LO, MARQUARDT_HI]] = (
            self._regularisation,
            self._stance_weight_sq,
            settings.iterations_per_tick,
            REFINE_FRACTION,
            MARQUARDT_MIN,
            MARQUARDT_MAX,
        )
        # Position tasks: the swing foot, the pelvis, two hands; as many orientations; the gaze.
        self._slots = Slots(n, len(EFFECTOR_NAMES), 4 + 4 + 1)
        n_frames = len(EFFECTOR_NAMES)
        self._errors = np.zeros((n_frames, 2))  # _finish's per-effector buffers (read into Python each tick)
        self._flags = np.zeros((n_frames, 3), dtype=np.bool_)
        self._at_limit = np.zeros(n, dtype=np.bool_)
        stall = STALL_FRACTION_OF_TOLERANCE
        tol_p, tol_o = settings.position_tolerance_m, settings.orientation_tolerance_rad
        self._tolerances = np.array([tol_p, tol_o, stall * tol_p, stall * tol_o])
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
        self._support = support
        self._anchor = self._world[FOOT_OF_SIDE[support]]
        slots = self._slots
        c = slots.current
        slots.q[c] = q
        slots.pos[c], slots.rot[c], slots.com[c] = frames.pos_m, frames.rot, frames.com_m
        slots.anchor[c], slots.axis[c] = self._kin.joint_anchors(), self._kin.joint_axes()
        slots.state[MARQUARDT] = MARQUARDT_MIN
        q.setflags(write=False)
        self._q = q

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

    # -- one tick ----------------------------------------------------------------------
    def solve(self, targets: IKTargets, dt_s: float) -> IKResult:
        """One tick: a few iterations from the last solution toward ``targets``.

        A non-finite or malformed target raises TargetError naming the effector, before any
        state changes: the last good solution stays in place.
        """
        settings = self.settings
        check_targets(targets, FOOT_OF_SIDE)
        dt_s = check_dt(dt_s)
        if targets.support is not self._support:
            # The new support foot stays where the last solution put it.
            self._support = targets.support
            self._anchor = self._world[FOOT_OF_SIDE[targets.support]]
        support = self._support
        key = (support, targets.left_hand_rot is not None, targets.right_hand_rot is not None)
        cached = self._layouts.get(key)
        if cached is None:
            built = TaskLayout.build(*key, settings, self.robot.present_effectors)
            cached = self._layouts[key] = (built, layout_arguments(built))
        layout, layout_args = cached
        support_row = ROW[FOOT_OF_SIDE[support]]
        tick = TickTargets(targets, self._anchor, layout)
        q_tick = self._q
        cap = self._speed_rad_s * dt_s
        slots = self._slots
        np.maximum(self._lower, q_tick - cap, out=slots.low)
        np.minimum(self._upper, q_tick + cap, out=slots.high)
        common = (self._tree, layout_args, self._params, self._stance, self._hand_curvature, self._neck_curvature)
        sign = self._sign[support]
        targets_in_foot = (tick.points_and_directions, tick.rotations)
        iterate(
            *common,
            self._settled_step_rad,
            sign,
            self._slides,
            support_row,
            *targets_in_foot,
            slots.qp_step,
            *slots.configurations,
            slots.first_norms,
            *slots.model,
        )
        return self._finish(q_tick, cap, tick, layout, support_row)

    def _finish(
        self, q_tick: np.ndarray, cap: np.ndarray, tick: TickTargets, layout: TaskLayout, support_row: int
    ) -> IKResult:
        slots = self._slots
        c = slots.current
        q = slots.q[c]
        n_frames = len(EFFECTOR_NAMES)
        world_pos, world_rot = np.empty((n_frames, 3)), np.empty((n_frames, 3, 3))
        com_in_support = np.empty(3)
        errors, flags, at_limit = self._errors, self._flags, self._at_limit
        support = self._support
        reach = self._reach
        anchor = self._anchor
        finish(
            q,
            q_tick,
            cap,
            self._at_lower,
            self._at_upper,
            AT_BOUND_RAD,
            slots.pos[c],
            slots.rot[c],
            slots.com[c],
            support_row,
            anchor.pos_m,
            anchor.rot,
            slots.norms[c],
            slots.first_norms,
            slots.errors[c],
            layout.pos_rows,
            layout.rot_rows,
            HEAD_ROW,
            self._moving[support],
            reach.limb_center,
            reach.limb_radius,
            ROW["pelvis"],
            reach.pelvis_center.get(support, _NO_CENTRE),
            reach.pelvis_radius.get(support, -1.0),
            tick.points_and_directions[:, 1],  # the pelvis target, in the support foot's frame
            self._tolerances,
            world_pos,
            world_rot,
            errors,
            flags,
            at_limit,
            com_in_support,
        )
        residuals = {
            name: EffectorResidual(p, a, within, reachable, saturated)
            for name, (p, a), (within, reachable, saturated) in zip(EFFECTOR_NAMES, errors.tolist(), flags.tolist())
        }
        q_out = q.copy()
        q_out.setflags(write=False)
        world = WorldPoses(world_rot, world_pos)
        self._q = q_out
        self._world = world
        names = self.robot.joint_names
        return IKResult.trusted(
            q_rad=q_out,
            support=support,
            residuals=residuals,
            joints_at_limit=tuple(names[i] for i in np.flatnonzero(at_limit).tolist()) if at_limit.any() else (),
            iterations=int(slots.state[ITERATIONS]),
            achieved=world,
            com_in_support_m=com_in_support,
        )

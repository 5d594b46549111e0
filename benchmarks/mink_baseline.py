"""MinkWholeBodyIK: the same whole-body IK built from mink's tasks, as the baseline.

mink (differential IK on MuJoCo with QP-enforced limits) moves the floating base and
holds the support foot with an equality constraint; the other effectors are weighted
FrameTasks, the head an AxisAlignTask on its line of sight, the stance a PostureTask.
Weights, damping, tolerances, the per-tick speed cap and the iteration budget come from
the same IKSettings as WholeBodyIK, so the two are measured on the same problem.

It lives beside the benchmark, outside the package: only benchmarks/ik.py and the baseline's
test use it, and mink is the optional ``bench`` extra (``pip install -e ".[bench]"``; ``dev``
includes it). The stack itself never loads mink.
"""

from __future__ import annotations

import math

import mink
import mujoco
import numpy as np

from robot_idle.geometry.pose import Pose
from robot_idle.geometry.rotations import direction_error, rotation_log
from robot_idle.geometry.side import Side
from robot_idle.pipeline.ik.effector_kinematics import EFFECTOR_NAMES, FOOT_OF_SIDE, TrunkKinematics
from robot_idle.pipeline.ik.residuals import effector_residuals
from robot_idle.pipeline.ik.result import IKResult
from robot_idle.pipeline.ik.settings import IKSettings
from robot_idle.pipeline.ik.targets import IKTargets
from robot_idle.pipeline.ik.validation import check_anchor, check_dt, check_joint_vector, check_targets
from robot_idle.robot.model import RobotModel

AT_BOUND_RAD = 1e-7
_FRAME_TYPE = {int(mujoco.mjtObj.mjOBJ_SITE): "site", int(mujoco.mjtObj.mjOBJ_BODY): "body"}


class _TickBoxLimit(mink.Limit):
    """Joint limits intersected with the tick's speed cap, as box bounds on the joint steps."""

    def __init__(self, model: mujoco.MjModel, qpos_adr: np.ndarray, dof_adr: np.ndarray) -> None:
        n = len(dof_adr)
        self._qpos_adr = qpos_adr
        self._G = np.zeros((2 * n, model.nv))
        self._G[np.arange(n), dof_adr] = 1.0
        self._G[n + np.arange(n), dof_adr] = -1.0
        self.low = np.zeros(n)
        self.high = np.zeros(n)

    def compute_qp_inequalities(self, configuration: mink.Configuration, dt: float) -> mink.Constraint:
        q = configuration.q[self._qpos_adr]
        # mink's unknown is a velocity; its QP solves for dq = v * dt.
        return mink.Constraint(G=self._G, h=np.concatenate((self.high - q, q - self.low)))


class MinkWholeBodyIK:
    """Whole-body IK on mink; same interface and result as WholeBodyIK."""

    def __init__(self, robot: RobotModel, settings: IKSettings, qp_solver: str = "daqp") -> None:
        self.robot = robot
        self.settings = settings
        self._qp_solver = qp_solver
        model = robot.model
        self._model = model
        self._conf = mink.Configuration(model)
        self._kin = TrunkKinematics(robot)  # for placing the floating base on reset only
        self._qpos_adr = np.asarray(robot.qpos_adr)
        self._lower = np.asarray(robot.lower_rad, dtype=float)
        self._upper = np.asarray(robot.upper_rad, dtype=float)
        self._speed_rad_s = np.asarray(robot.max_speed_rad_s, dtype=float) * settings.speed_cap_scale
        self._frames = {name: robot.effector_frames[name] for name in EFFECTOR_NAMES}

        def frame_task(name: str, position_cost: float, orientation_cost: float) -> mink.FrameTask:
            frame = self._frames[name]
            return mink.FrameTask(frame.name, _FRAME_TYPE[int(frame.kind)], position_cost, orientation_cost)

        self._support_tasks = {side: frame_task(FOOT_OF_SIDE[side], 1.0, 1.0) for side in Side}
        self._swing_tasks = {
            side: frame_task(
                FOOT_OF_SIDE[side.other],
                settings.swing_foot.position_weight_per_m,
                settings.swing_foot.orientation_weight_per_rad,
            )
            for side in Side
        }
        self._pelvis_task = frame_task(
            "pelvis", settings.pelvis.position_weight_per_m, settings.pelvis.orientation_weight_per_rad
        )
        self._hand_tasks = {
            name: frame_task(name, getattr(settings, name).position_weight_per_m, 0.0)
            for name in ("left_hand", "right_hand")
        }
        head = self._frames["head"]
        self._head_task = mink.AxisAlignTask(
            head.name, _FRAME_TYPE[int(head.kind)], axis=(1.0, 0.0, 0.0), cost=settings.head.direction_weight_per_rad
        )
        self._posture_task = mink.PostureTask(model, cost=settings.stance_weight_per_rad)
        stance_q = model.qpos0.copy()
        stance_q[self._qpos_adr] = robot.stance_rad
        self._posture_task.set_target(stance_q)
        self._box = _TickBoxLimit(model, self._qpos_adr, np.asarray(robot.dof_adr))
        self._moving = {side: self._kin.moving_joints(side) for side in Side}
        self.reset(robot.stance_rad, Side.LEFT)

    def reset(self, q_rad: np.ndarray, support: Side = Side.LEFT, support_foot_pose: Pose | None = None) -> None:
        q = np.clip(check_joint_vector("reset q_rad", q_rad, self.robot.n_joints), self._lower, self._upper)
        check_anchor(support_foot_pose)
        frames = self._kin.update(q)
        if support_foot_pose is None:
            rot_wt, pos_wt = self._kin.default_trunk_placement()
        else:
            rot_wt, pos_wt = self._kin.trunk_placement(frames, support, support_foot_pose)
        qpos = self._model.qpos0.copy()
        free = self.robot.free_qpos_adr
        qpos[free : free + 3] = pos_wt
        quat = np.empty(4)
        mujoco.mju_mat2Quat(quat, rot_wt.reshape(9))
        qpos[free + 3 : free + 7] = quat
        qpos[self._qpos_adr] = q
        self._conf.update(qpos)
        self._support = support
        self._anchor = self._world_pose(FOOT_OF_SIDE[support])

    @property
    def q_rad(self) -> np.ndarray:
        return self._conf.q[self._qpos_adr].copy()

    @property
    def support_anchor(self) -> Pose:
        return self._anchor

    def _world_pose(self, name: str) -> Pose:
        pos, rot = self._frames[name].pose(self._conf.data)
        return Pose(pos, rot)

    def _errors(self, targets: IKTargets) -> tuple[dict[str, float], dict[str, float]]:
        data = self._conf.data
        swing = FOOT_OF_SIDE[targets.support.other]
        position = dict.fromkeys(EFFECTOR_NAMES, 0.0)
        angle = dict.fromkeys(EFFECTOR_NAMES, 0.0)
        goals = {
            swing: (targets.swing_foot.pos_m, targets.swing_foot.rot),
            "pelvis": (targets.pelvis.pos_m, targets.pelvis.rot),
            "left_hand": (targets.left_hand_m, None),
            "right_hand": (targets.right_hand_m, None),
            FOOT_OF_SIDE[targets.support]: (self._anchor.pos_m, self._anchor.rot),
        }
        for name, (goal_pos, goal_rot) in goals.items():
            pos, rot = self._frames[name].pose(data)
            position[name] = float(np.linalg.norm(goal_pos - pos))
            if goal_rot is not None:
                angle[name] = float(np.linalg.norm(rotation_log(goal_rot @ rot.T)))
        _, head_rot = self._frames["head"].pose(data)
        angle["head"] = direction_error(
            np.ascontiguousarray(head_rot[:, 0]), _unit(targets.gaze_dir), np.array([0.0, 0.0, 1.0]), np.empty(3)
        )
        return position, angle

    def solve(self, targets: IKTargets, dt_s: float) -> IKResult:
        settings = self.settings
        check_targets(targets, FOOT_OF_SIDE)
        dt_s = check_dt(dt_s)
        if targets.support is not self._support:
            self._support = targets.support
            self._anchor = self._world_pose(FOOT_OF_SIDE[targets.support])
        support = self._support
        support_task = self._support_tasks[support]
        support_task.set_target(
            mink.SE3.from_rotation_and_translation(
                mink.SO3.from_matrix(np.asarray(self._anchor.rot)), np.asarray(self._anchor.pos_m)
            )
        )
        swing_task = self._swing_tasks[support]
        swing_task.set_target(
            mink.SE3.from_rotation_and_translation(
                mink.SO3.from_matrix(np.asarray(targets.swing_foot.rot)), np.asarray(targets.swing_foot.pos_m)
            )
        )
        self._pelvis_task.set_target(
            mink.SE3.from_rotation_and_translation(
                mink.SO3.from_matrix(np.asarray(targets.pelvis.rot)), np.asarray(targets.pelvis.pos_m)
            )
        )
        tasks: list[mink.Task] = [swing_task, self._pelvis_task, self._head_task, self._posture_task]
        for name, pos, rot in (
            ("left_hand", targets.left_hand_m, targets.left_hand_rot),
            ("right_hand", targets.right_hand_m, targets.right_hand_rot),
        ):
            task = self._hand_tasks[name]
            weights = getattr(settings, name)
            task.set_orientation_cost(weights.orientation_weight_per_rad if rot is not None else 0.0)
            task.set_target(
                mink.SE3.from_rotation_and_translation(
                    mink.SO3.from_matrix(np.asarray(rot if rot is not None else np.eye(3))), np.asarray(pos)
                )
            )
            tasks.append(task)
        self._head_task.set_target(_unit(targets.gaze_dir))

        q_tick = self.q_rad
        cap = self._speed_rad_s * dt_s
        self._box.low = np.maximum(self._lower, q_tick - cap)
        self._box.high = np.minimum(self._upper, q_tick + cap)
        tol_p, tol_o = settings.position_tolerance_m, settings.orientation_tolerance_rad
        first_position, first_angle = position, angle = self._errors(targets)
        iterations = 0
        damping = settings.damping_weight_per_rad**2
        while iterations < settings.iterations_per_tick and not (
            max(position.values()) <= tol_p and max(angle.values()) <= tol_o
        ):
            velocity = mink.solve_ik(
                self._conf,
                tasks,
                dt_s,
                self._qp_solver,
                damping=damping,
                limits=[self._box],
                constraints=[support_task],
            )
            self._conf.integrate_inplace(velocity, dt_s)
            iterations += 1
            position, angle = self._errors(targets)

        q = np.clip(self.q_rad, self._box.low, self._box.high)  # integration round-off only
        qpos = self._conf.q.copy()
        qpos[self._qpos_adr] = q
        self._conf.update(qpos)
        at_limit = (q <= self._lower + AT_BOUND_RAD) | (q >= self._upper - AT_BOUND_RAD)
        speed_capped = (np.abs(q - q_tick) >= cap - AT_BOUND_RAD) & ~at_limit
        blocked = self._moving[support] @ (at_limit | speed_capped)
        residuals = effector_residuals(
            position, angle, first_position, first_angle, dict(zip(EFFECTOR_NAMES, blocked.tolist())), tol_p, tol_o
        )
        q.setflags(write=False)
        names = self.robot.joint_names
        frames = self._kin.update(q)
        support_row = EFFECTOR_NAMES.index(FOOT_OF_SIDE[support])
        return IKResult(
            q_rad=q,
            support=support,
            residuals=residuals,
            joints_at_limit=tuple(names[i] for i in np.flatnonzero(at_limit)),
            iterations=iterations,
            achieved={name: self._world_pose(name) for name in EFFECTOR_NAMES},
            com_in_support_m=(frames.com_m - frames.pos_m[support_row]) @ frames.rot[support_row],
        )


def _unit(vector: np.ndarray) -> np.ndarray:
    scaled = vector / np.max(np.abs(vector))
    return scaled / math.sqrt(float(scaled @ scaled))

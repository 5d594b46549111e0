"""Shared pieces of the whole-body IK tests: targets from forward kinematics, well-conditioned samples."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from robot_idle.geometry.pose import Pose
from robot_idle.geometry.side import Side
from robot_idle.pipeline.ik.effector_kinematics import EFFECTOR_NAMES, FOOT_OF_SIDE, TrunkKinematics
from robot_idle.pipeline.ik.settings import IKSettings
from robot_idle.pipeline.ik.solver import WholeBodyIK
from robot_idle.pipeline.ik.targets import IKTargets
from robot_idle.robot.model import RobotModel

ROBOTS = ("default", "tall")
TICK_S = 0.01  # a 100 Hz loop
MM = 1e-3
DEG = np.pi / 180.0


class PoseOracle:
    """Where the effectors are for a joint configuration with the support foot at ``anchor``."""

    def __init__(self, robot: RobotModel) -> None:
        self.robot = robot
        self._ik = WholeBodyIK(robot, IKSettings())
        self._kin = TrunkKinematics(robot)
        self.default_anchor = self._ik.support_anchor

    def poses(self, q_rad: np.ndarray, support: Side, anchor: Pose) -> dict[str, Pose]:
        self._ik.reset(q_rad, support, anchor)
        return self._ik.achieved

    def targets(self, q_rad: np.ndarray, support: Side, anchor: Pose) -> IKTargets:
        poses = self.poses(q_rad, support, anchor)
        return IKTargets(
            support=support,
            swing_foot=poses[FOOT_OF_SIDE[support.other]],
            pelvis=poses["pelvis"],
            left_hand_m=poses["left_hand"].pos_m,
            right_hand_m=poses["right_hand"].pos_m,
            gaze_dir=poses["head"].rot[:, 0],
        )

    def smallest_singular_value(self, q_rad: np.ndarray, support: Side) -> float:
        """Of the stacked task Jacobian (swing foot, pelvis, hand positions, gaze): small near a
        singular configuration (a straight knee or elbow), where no local IK converges in a few ticks."""
        frames = self._kin.update(q_rad)
        jac = self._kin.relative_jacobians(support)
        row = {name: i for i, name in enumerate(EFFECTOR_NAMES)}
        los = frames.rot[row["head"]][:, 0]
        across_sight = np.linalg.svd(np.eye(3) - np.outer(los, los))[0][:, :2]
        rows = [
            jac[row[FOOT_OF_SIDE[support.other]]],
            jac[row["pelvis"]],
            jac[row["left_hand"]][:3],
            jac[row["right_hand"]][:3],
            across_sight.T @ jac[row["head"]][3:],
        ]
        return float(np.linalg.svd(np.vstack(rows), compute_uv=False)[-1])

    def well_conditioned(
        self,
        rng: np.random.Generator,
        support: Side,
        around: np.ndarray | None = None,
        spread_rad: float = 0.5,
        min_singular_value: float = 0.003,
    ) -> np.ndarray:
        """A random configuration inside the limits (5 % margin), away from singularities;
        uniform over the joint ranges, or within ``spread_rad`` of ``around``."""
        robot = self.robot
        span = robot.upper_rad - robot.lower_rad
        low, high = robot.lower_rad + 0.05 * span, robot.upper_rad - 0.05 * span
        while True:
            if around is None:
                q = rng.uniform(low, high)
            else:
                q = np.clip(around + rng.uniform(-spread_rad, spread_rad, robot.n_joints), low, high)
            if self.smallest_singular_value(q, support) >= min_singular_value:
                return q


@dataclass(frozen=True)
class PerturbedCase:
    """A reachable configuration's targets, and a warm start 0.15 rad off it per joint."""

    support: Side
    anchor: Pose
    targets: IKTargets
    start_rad: np.ndarray


def perturbed_case(robot: RobotModel, seed: int) -> PerturbedCase:
    """The round-trip case of ``seed``: support alternates with the seed's parity."""
    rng = np.random.default_rng(seed)
    support = Side.LEFT if seed % 2 == 0 else Side.RIGHT
    oracle = PoseOracle(robot)
    q_true = oracle.well_conditioned(rng, support)
    targets = oracle.targets(q_true, support, oracle.default_anchor)
    start = np.clip(q_true + rng.uniform(-0.15, 0.15, robot.n_joints), robot.lower_rad, robot.upper_rad)
    return PerturbedCase(support, oracle.default_anchor, targets, start)


def worst_errors(result) -> tuple[float, float]:
    """Largest position (m) and angle (rad) residual over all effectors."""
    return (
        max(r.position_error_m for r in result.residuals.values()),
        max(r.angle_error_rad for r in result.residuals.values()),
    )

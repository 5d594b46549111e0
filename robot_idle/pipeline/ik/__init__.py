"""Whole-body inverse kinematics: five end-effectors from the support foot, joint limits as hard bounds.

    from robot_idle.pipeline.ik import IKSettings, IKTargets, Pose, WholeBodyIK

    ik = WholeBodyIK(robot, IKSettings())
    ik.reset(q_measured, Side.LEFT, left_sole_pose)
    result = ik.solve(targets, dt_s)      # result.q_rad: joint targets, always inside the limits

The mink baseline (same interface) is ``MinkWholeBodyIK`` in benchmarks/mink_baseline.py, outside the
package: mink is only the optional ``bench`` extra. See docs/ik.md.
"""

from robot_idle.geometry.pose import Pose
from robot_idle.pipeline.ik.result import EffectorResidual, IKResult
from robot_idle.pipeline.ik.settings import IKSettings
from robot_idle.pipeline.ik.solver import WholeBodyIK
from robot_idle.pipeline.ik.targets import IKTargets

__all__ = ["EffectorResidual", "IKResult", "IKSettings", "IKTargets", "Pose", "WholeBodyIK"]

"""The whole-body IK on a robot without arms and with a one-joint neck: the effector set comes
from the description, and targets for limbs the robot lacks change nothing."""

from __future__ import annotations

import shutil
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from robot_idle.cli import main
from robot_idle.geometry.pose import Pose
from robot_idle.geometry.side import Side
from robot_idle.pipeline.ik.settings import IKSettings
from robot_idle.pipeline.ik.solver import WholeBodyIK
from robot_idle.pipeline.ik.targets import IKTargets
from robot_idle.pipeline.ik.tasks import TaskLayout
from robot_idle.robot.model import RobotModel

ROBOTS = Path(__file__).resolve().parent / "data" / "robots"


@pytest.fixture(scope="module")
def armless(tmp_path_factory: pytest.TempPathFactory) -> RobotModel:
    folder = tmp_path_factory.mktemp("legs_neck")
    shutil.copy(ROBOTS / "legs_neck" / "robot.xml", folder / "robot.xml")
    assert main(["init", str(folder / "robot.xml")]) == 0
    return RobotModel.load(folder / "robot.yaml")


def _targets(ik: WholeBodyIK, yaw_rad: float) -> IKTargets:
    poses = ik.achieved
    pelvis = poses["pelvis"]
    return IKTargets(
        support=Side.LEFT,
        swing_foot=poses["right_foot"],
        pelvis=Pose(pelvis.pos_m + np.array([0.004, -0.003, -0.004]), pelvis.rot),
        left_hand_m=poses["left_hand"].pos_m,
        right_hand_m=poses["right_hand"].pos_m,
        gaze_dir=np.array([np.cos(yaw_rad), np.sin(yaw_rad), 0.0]),
    )


def test_layout_has_only_the_effectors_the_robot_has(armless: RobotModel) -> None:
    assert armless.present_effectors == {"left_foot", "right_foot", "pelvis", "head"}
    layout = TaskLayout.build(Side.LEFT, True, True, IKSettings(), armless.present_effectors)
    assert layout.pos_names == ("right_foot", "pelvis") and layout.rot_names == ("right_foot", "pelvis")
    assert layout.gaze and len(layout.row_weights) == 3 * 2 + 3 * 2 + 3


def test_targets_for_missing_hands_change_nothing(armless: RobotModel) -> None:
    first, second = WholeBodyIK(armless, IKSettings()), WholeBodyIK(armless, IKSettings())
    targets = _targets(first, 0.3)
    far = replace(targets, left_hand_m=targets.left_hand_m + 0.5, right_hand_m=targets.right_hand_m - 0.5)
    for _ in range(40):
        a, b = first.solve(targets, 0.01), second.solve(far, 0.01)
    assert np.array_equal(a.q_rad, b.q_rad)
    assert a.residuals["pelvis"].within_tolerance  # the pelvis moved as asked
    # The one neck joint turns the line of sight toward the target's yaw.
    yaw = a.achieved["head"].rot[:, 0]
    assert np.arctan2(yaw[1], yaw[0]) == pytest.approx(0.3, abs=0.02)


def test_a_robot_without_a_head_stands_alive(armless: RobotModel, tmp_path: Path) -> None:
    """Leaving out the head too: no gaze task, the neck joint held at its stance, still alive."""
    import yaml

    from robot_idle.app.simulate import SimOptions, run_simulation

    data = yaml.safe_load(armless.description_path.read_text())
    del data["effectors"]["head"]
    data["mjcf"] = str(armless.mjcf_path)
    path = tmp_path / "robot.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    headless = RobotModel.load(path)
    assert "head" not in headless.present_effectors
    assert not TaskLayout.build(Side.LEFT, False, False, IKSettings(), headless.present_effectors).gaze
    outcome = run_simulation(SimOptions(robot=str(path), seconds=8.0, mood="curious", record=tmp_path / "run.npz"))
    assert not outcome.report.fell and outcome.report.max_stance_slip_mm < 3.0
    neck = np.load(tmp_path / "run.npz")["q_target"][:, headless.joint_index("neck_yaw")]
    assert float(np.ptp(neck)) < 0.01  # nothing asks the neck to turn

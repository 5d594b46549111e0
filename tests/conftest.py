from __future__ import annotations

from pathlib import Path

import pytest

from robot_idle.robot.model import RobotModel

REPO = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="session")
def default_robot() -> RobotModel:
    return RobotModel.load("default")

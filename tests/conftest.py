from __future__ import annotations

from pathlib import Path

import pytest

from robot_idle.robot.model import RobotModel

REPO = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="session")
def default_robot() -> RobotModel:
    return RobotModel.load("default")


@pytest.fixture(scope="session")
def kernels_loaded(default_robot: RobotModel) -> None:
    """The tick's kernels compiled or loaded in this process (one dry tick), for the tests whose
    emulated robot is coupled to physics: a run's own dry tick is then a few ms, as in a long-lived
    process, so the bring-up does not keep the coupled robot waiting (held up by the emulator's
    start hold, or, put down free, limp until torque on and falling)."""
    from robot_idle.app.settings import load_settings
    from robot_idle.app.simulate import make_behaviour
    from robot_idle.runtime.dry_tick import dry_tick

    behaviour = make_behaviour("alive", default_robot, load_settings(None), 0)
    dry_tick(behaviour, default_robot, 0.01, with_imu=True)

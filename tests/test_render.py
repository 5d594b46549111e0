"""A rendered frame shows the robot (not blank), and a video file is written."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from robot_idle.app.simulate import SimOptions, run_simulation
from robot_idle.robot.model import RobotModel
from robot_idle.simulation.mujoco_backend import MujocoSim
from robot_idle.simulation.render import CameraView, FrameRenderer


def test_frame_is_not_blank_and_shows_the_robot(default_robot: RobotModel) -> None:
    sim = MujocoSim(default_robot)
    renderer = FrameRenderer(sim.model, 160, 120, sim.robot.trunk_body_id)
    frame = renderer.render(sim.data)
    assert frame.shape == (120, 160, 3)
    assert frame.std() > 10.0
    # The torso is blue: some pixels near the centre are clearly bluer than red.
    centre = frame[30:90, 50:110].astype(int)
    assert np.count_nonzero(centre[..., 2] - centre[..., 0] > 40) > 50
    # Moving the camera away changes the picture: it is a render, not a constant.
    far = renderer.render(sim.data, CameraView(distance_m=5.0))
    assert np.abs(far.astype(int) - frame.astype(int)).mean() > 5.0
    renderer.close()


def test_video_is_written(tmp_path: Path) -> None:
    path = tmp_path / "clip.mp4"
    run_simulation(SimOptions(seconds=0.5, video=path))
    import imageio.v2 as imageio

    frames = [frame for frame in imageio.get_reader(str(path))]
    assert len(frames) >= 14 and frames[0].std() > 10.0

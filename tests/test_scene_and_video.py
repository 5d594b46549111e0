"""Scenes say what the robot stands on; videos take a size, a rate and a camera, and time themselves."""

from __future__ import annotations

import shutil
from pathlib import Path

import mujoco
import pytest

from robot_idle.app.simulate import SimOptions, run_simulation
from robot_idle.cli import main
from robot_idle.errors import ModelError, RenderError
from robot_idle.robot.model import RobotModel
from robot_idle.simulation.mujoco_backend import MujocoSim
from robot_idle.simulation.render import VideoSettings
from robot_idle.simulation.scene import FlatGround, MjcfGround, SteppedGround

ROBOTS = Path(__file__).resolve().parent / "data" / "robots"


@pytest.fixture(scope="module")
def own_floor(tmp_path_factory: pytest.TempPathFactory) -> Path:
    folder = tmp_path_factory.mktemp("own_floor")
    shutil.copy(ROBOTS / "own_floor" / "robot.xml", folder / "robot.xml")
    assert main(["init", str(folder / "robot.xml")]) == 0
    return folder / "robot.yaml"


def _planes(model: mujoco.MjModel) -> list[str]:
    return [model.geom(g).name for g in range(model.ngeom) if model.geom_type[g] == mujoco.mjtGeom.mjGEOM_PLANE]


def test_own_floor_kept_when_no_terrain_is_asked_for(own_floor: Path) -> None:
    sim = MujocoSim(RobotModel.load(own_floor), None)
    assert isinstance(sim.scene.terrain, MjcfGround) and _planes(sim.model) == ["ground"]
    assert sim.scene.ground == "the MJCF's own floor 'ground'"


def test_terrain_replaces_the_own_floor(own_floor: Path) -> None:
    sim = MujocoSim(RobotModel.load(own_floor), SteppedGround(seed=2))
    assert _planes(sim.model) == ["floor"]  # the MJCF's plane is gone, the scene's is there
    assert sum(1 for g in range(sim.model.ngeom) if sim.model.geom(g).name.startswith("tile_")) > 10
    assert sim.scene.ground == "uneven (seed 2) (replacing the MJCF's floor 'ground')"


def test_report_names_the_ground_simulated(own_floor: Path) -> None:
    asked = run_simulation(SimOptions(robot=str(own_floor), seconds=0.2, terrain="uneven", behaviour="hold"))
    assert asked.report.extra["terrain"].startswith("uneven") and "replacing" in asked.report.extra["terrain"]
    default = run_simulation(SimOptions(seconds=0.2, behaviour="hold"))
    assert default.report.extra["terrain"] == "flat"


def test_tilted_own_floor_refused_in_one_line(tmp_path: Path, own_floor: Path) -> None:
    xml = (
        (own_floor.parent / "robot.xml")
        .read_text()
        .replace('name="ground" type="plane"', 'name="ground" type="plane" euler="0.1 0 0"')
    )
    (tmp_path / "robot.xml").write_text(xml)
    shutil.copy(own_floor, tmp_path / "robot.yaml")
    with pytest.raises(ModelError, match="not one level plane.*--terrain flat") as exc:
        MujocoSim(RobotModel.load(tmp_path / "robot.yaml"), None)
    assert "\n" not in str(exc.value)
    assert _planes(MujocoSim(RobotModel.load(tmp_path / "robot.yaml"), FlatGround()).model) == ["floor"]


def test_video_size_rate_camera_and_speed(tmp_path: Path, own_floor: Path) -> None:
    path = tmp_path / "clip.mp4"
    settings = VideoSettings(width=160, height=96, fps=10)
    outcome = run_simulation(
        SimOptions(robot=str(own_floor), seconds=1.0, video=path, video_settings=settings, behaviour="hold")
    )
    import imageio.v2 as imageio

    reader = imageio.get_reader(str(path))
    assert reader.count_frames() == 10  # only the frames kept are rendered: 1 s at 10 fps
    assert reader.get_data(0).shape == (96, 160, 3)
    reader.close()
    video = outcome.report.extra["video"]
    assert video["frames"] == 10 and video["resolution"] == "160x96" and video["render_s"] > 0
    assert video["frames_per_s"] == pytest.approx(10 / video["render_s"], rel=0.01)
    assert video["quality"].startswith("shadows,")  # a primitive robot keeps the shadows; the report says so


def test_video_options_refused_in_words(tmp_path: Path, own_floor: Path) -> None:
    with pytest.raises(RenderError, match="WIDTHxHEIGHT"):
        VideoSettings.parse_resolution("640by480")
    with pytest.raises(RenderError, match="up to 1920x1080"):
        VideoSettings(width=4000, height=3000)
    with pytest.raises(RenderError, match="no such camera; choose one of: track"):
        run_simulation(
            SimOptions(
                robot=str(own_floor), seconds=0.1, video=tmp_path / "x.mp4", video_settings=VideoSettings(camera="side")
            )
        )


def test_mjcf_camera_films_from_the_mjcf(tmp_path: Path, own_floor: Path) -> None:
    xml = (
        (own_floor.parent / "robot.xml")
        .read_text()
        .replace(
            '<light name="sun"', '<camera name="side" pos="0 -1.2 0.3" xyaxes="1 0 0 0 0.2 1"/>\n    <light name="sun"'
        )
    )
    (tmp_path / "robot.xml").write_text(xml)
    shutil.copy(own_floor, tmp_path / "robot.yaml")
    path = tmp_path / "side.mp4"
    settings = VideoSettings(width=96, height=64, fps=5, camera="side")
    outcome = run_simulation(
        SimOptions(
            robot=str(tmp_path / "robot.yaml"), seconds=0.4, video=path, video_settings=settings, behaviour="hold"
        )
    )
    assert outcome.report.extra["video"]["camera"] == "side" and outcome.report.extra["video"]["frames"] == 2

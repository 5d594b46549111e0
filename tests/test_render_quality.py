"""A mesh-heavy robot: written by tests/data/robots/make_meshy.py, drafted by init, passed by
check, and filmed without the shadows and multisampling that make software rendering crawl;
a robot of primitives keeps both."""

from __future__ import annotations

import sys
from pathlib import Path

import mujoco
import numpy as np
import pytest

from robot_idle.cli import main
from robot_idle.robot.model import RobotModel
from robot_idle.simulation.mujoco_backend import MujocoSim
from robot_idle.simulation.render import HEAVY_MESH_TRIANGLES, FrameRenderer

sys.path.insert(0, str(Path(__file__).resolve().parent / "data" / "robots"))
from make_meshy import build

TRIANGLES = 3_000  # per part: 25 parts, over the heavy-mesh line, quick to write


@pytest.fixture(scope="module")
def meshy(tmp_path_factory: pytest.TempPathFactory) -> Path:
    mjcf = build(tmp_path_factory.mktemp("meshy"), TRIANGLES)
    assert main(["init", str(mjcf)]) == 0
    assert main(["check", str(mjcf.parent / "robot.yaml")]) == 0
    return mjcf.parent / "robot.yaml"


def test_the_generated_robot_is_a_20_servo_mesh_humanoid(meshy: Path) -> None:
    robot = RobotModel.load(meshy)
    model = robot.model
    assert robot.n_joints == 20 and model.nu == 20
    meshes = [g for g in range(model.ngeom) if int(model.geom_type[g]) == int(mujoco.mjtGeom.mjGEOM_MESH)]
    assert len(meshes) >= 20
    faces = model.mesh_facenum[model.geom_dataid[meshes]]
    assert np.all(faces >= 0.9 * TRIANGLES)
    # The meshes are for the eye: no collision, no mass; the primitives collide, not drawn.
    assert np.all(model.geom_contype[meshes] == 0) and np.all(model.geom_conaffinity[meshes] == 0)
    assert all(model.geom_group[g] == 3 for g in range(model.ngeom) if g not in meshes and model.geom_contype[g])


def test_a_heavy_model_is_filmed_without_shadows_and_multisampling(meshy: Path) -> None:
    sim = MujocoSim(RobotModel.load(meshy))
    samples = int(sim.model.vis.quality.offsamples)
    renderer = FrameRenderer(sim.model, 160, 120, sim.robot.trunk_body_id)
    q = renderer.quality
    assert q.drawn_triangles > HEAVY_MESH_TRIANGLES and not q.shadows and q.multisamples == 0
    assert sim.model.vis.quality.offsamples == samples  # the model keeps its own setting
    frame = renderer.render(sim.data)
    assert frame.std() > 10.0  # the robot is there
    renderer.close()


def test_a_primitive_robot_keeps_shadows_and_multisampling(default_robot: RobotModel) -> None:
    sim = MujocoSim(default_robot)
    renderer = FrameRenderer(sim.model, 160, 120, sim.robot.trunk_body_id)
    assert renderer.quality.shadows and renderer.quality.multisamples == int(sim.model.vis.quality.offsamples) > 0
    renderer.close()

"""Scenes: a robot's MJCF composed with ground, light and sky, in code (MjSpec).

The composed model is what gets simulated; ``ComposedScene.xml`` is its full MJCF, saved
beside a recording so any program reloads exactly the simulated model.
"""

from __future__ import annotations

import abc
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

from robot_idle.errors import ConfigError, ModelError


class Terrain(abc.ABC):
    """Ground the robot stands on; knows its own height so the robot can be placed on it."""

    @abc.abstractmethod
    def add_to(self, spec: mujoco.MjSpec) -> None:
        """Add the ground geoms to the world body."""

    @abc.abstractmethod
    def height_at(self, x_m: float, y_m: float) -> float:
        """Ground height under (x, y)."""


def _add_floor_plane(spec: mujoco.MjSpec) -> None:
    tex = spec.add_texture(
        name="robot_idle_grid",
        type=mujoco.mjtTexture.mjTEXTURE_2D,
        builtin=mujoco.mjtBuiltin.mjBUILTIN_CHECKER,
        width=512,
        height=512,
        rgb1=[0.32, 0.34, 0.37],
        rgb2=[0.26, 0.28, 0.31],
    )
    tex.mark = mujoco.mjtMark.mjMARK_EDGE
    tex.markrgb = [0.4, 0.42, 0.45]
    mat = spec.add_material(name="robot_idle_floor", texrepeat=[10, 10], reflectance=0.0)
    mat.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = "robot_idle_grid"
    spec.worldbody.add_geom(
        name="floor",
        type=mujoco.mjtGeom.mjGEOM_PLANE,
        size=[5, 5, 0.05],
        material="robot_idle_floor",
        contype=1,
        conaffinity=1,
        condim=3,
        friction=[1.0, 0.02, 0.001],
    )


class FlatGround(Terrain):
    """A level floor at z = 0."""

    def add_to(self, spec: mujoco.MjSpec) -> None:
        _add_floor_plane(spec)

    def height_at(self, x_m: float, y_m: float) -> float:
        return 0.0


@dataclass(frozen=True)
class SteppedGround(Terrain):
    """Square tiles of random height (0 to ``max_step_m``) over a level floor.

    The tiles within ``clear_radius_m`` of the origin are level, so the robot starts flat
    and meets the steps when it moves. Same seed, same ground.
    """

    seed: int = 0
    tile_m: float = 0.12
    max_step_m: float = 0.012
    extent_m: float = 1.5
    clear_radius_m: float = 0.2

    def _heights(self) -> tuple[np.ndarray, np.ndarray]:
        rng = np.random.default_rng(self.seed)
        n = int(round(2 * self.extent_m / self.tile_m))
        centres = (np.arange(n) + 0.5) * self.tile_m - self.extent_m
        heights = rng.uniform(0.0, self.max_step_m, size=(n, n))
        heights = np.round(heights / 0.002) * 0.002  # 2 mm steps, like layered boards
        xx, yy = np.meshgrid(centres, centres, indexing="ij")
        clear = np.maximum(np.abs(xx), np.abs(yy)) < self.clear_radius_m + self.tile_m / 2
        heights[clear] = 0.0
        return centres, heights

    def add_to(self, spec: mujoco.MjSpec) -> None:
        _add_floor_plane(spec)
        centres, heights = self._heights()
        half = self.tile_m / 2
        for i, cx in enumerate(centres):
            for j, cy in enumerate(centres):
                h = float(heights[i, j])
                if h <= 0.0:
                    continue
                shade = 0.45 + 20.0 * h
                spec.worldbody.add_geom(
                    name=f"tile_{i}_{j}",
                    type=mujoco.mjtGeom.mjGEOM_BOX,
                    pos=[float(cx), float(cy), h / 2],
                    size=[half, half, h / 2],
                    rgba=[shade * 0.8, shade * 0.75, shade * 0.6, 1.0],
                    contype=1,
                    conaffinity=1,
                    condim=3,
                    friction=[1.0, 0.02, 0.001],
                )

    def height_at(self, x_m: float, y_m: float) -> float:
        centres, heights = self._heights()
        n = len(centres)
        i = int(np.floor((x_m + self.extent_m) / self.tile_m))
        j = int(np.floor((y_m + self.extent_m) / self.tile_m))
        if 0 <= i < n and 0 <= j < n:
            return float(heights[i, j])
        return 0.0


TERRAINS: dict[str, type[Terrain]] = {"flat": FlatGround, "uneven": SteppedGround}


def make_terrain(name: str, seed: int = 0) -> Terrain:
    """A terrain by its CLI name; an unknown name lists the valid ones."""
    try:
        cls = TERRAINS[name]
    except KeyError:
        raise ConfigError("--terrain", name, f"unknown terrain; choose one of: {', '.join(TERRAINS)}") from None
    return cls(seed=seed) if cls is SteppedGround else cls()


@dataclass(frozen=True)
class ComposedScene:
    model: mujoco.MjModel
    xml: str
    terrain: Terrain


def _has_ground(spec: mujoco.MjSpec) -> bool:
    return any(
        int(g.type) == int(mujoco.mjtGeom.mjGEOM_PLANE) or int(g.type) == int(mujoco.mjtGeom.mjGEOM_HFIELD)
        for g in spec.worldbody.geoms
    )


def compose_scene(
    mjcf_path: Path, terrain: Terrain, edit: Callable[[mujoco.MjSpec], None] | None = None
) -> ComposedScene:
    """The robot's MJCF, edited by ``edit`` (the description's frame sites), with ``terrain``
    (unless the MJCF brings its own ground), light and sky."""
    try:
        spec = mujoco.MjSpec.from_file(str(mjcf_path))
    except ValueError as exc:
        raise ModelError(f"{mjcf_path}: MuJoCo cannot load it: {str(exc).strip().splitlines()[0]}") from None
    # Absolute asset folders, so the composed XML reloads from wherever it is saved.
    base = mjcf_path.parent
    spec.meshdir = str((base / spec.meshdir).resolve()) if spec.meshdir else str(base.resolve())
    spec.texturedir = str((base / spec.texturedir).resolve()) if spec.texturedir else str(base.resolve())
    if edit is not None:
        edit(spec)
    if not _has_ground(spec):
        terrain.add_to(spec)
    spec.add_texture(
        name="robot_idle_sky",
        type=mujoco.mjtTexture.mjTEXTURE_SKYBOX,
        builtin=mujoco.mjtBuiltin.mjBUILTIN_GRADIENT,
        width=256,
        height=256,
        rgb1=[0.55, 0.65, 0.78],
        rgb2=[0.1, 0.12, 0.16],
    )
    spec.worldbody.add_light(
        name="robot_idle_key", pos=[0.6, -0.6, 1.8], dir=[-0.3, 0.3, -1.0], diffuse=[0.75, 0.75, 0.72], castshadow=True
    )
    spec.worldbody.add_light(
        name="robot_idle_fill", pos=[-1.0, 1.0, 1.2], dir=[0.5, -0.5, -0.6], diffuse=[0.3, 0.3, 0.33], castshadow=False
    )
    spec.visual.headlight.ambient = [0.25, 0.25, 0.25]
    spec.visual.headlight.diffuse = [0.35, 0.35, 0.35]
    spec.visual.global_.offwidth = max(spec.visual.global_.offwidth, 1280)
    spec.visual.global_.offheight = max(spec.visual.global_.offheight, 720)
    model = spec.compile()
    return ComposedScene(model=model, xml=spec.to_xml(), terrain=terrain)

"""Offscreen rendering: PNG frames and MP4 clips of a simulated robot, camera following the trunk."""

from __future__ import annotations

import os
import warnings
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

from robot_idle.errors import RenderError


@dataclass(frozen=True)
class CameraView:
    """Where the camera looks from, relative to the tracked body (degrees and metres)."""

    azimuth_deg: float = 150.0
    elevation_deg: float = -12.0
    distance_m: float = 0.9
    height_offset_m: float = -0.04


TRACKING_CAMERA = "track"
# The offscreen framebuffer every composed scene asks for (simulation/scene.py): the largest frame.
MAX_WIDTH, MAX_HEIGHT = 1920, 1080


@dataclass(frozen=True)
class VideoSettings:
    """How a run is filmed: frame size, frames per second of simulated time, and the camera
    (``track``: a free camera following the trunk, or the name of a camera in the MJCF)."""

    width: int = 640
    height: int = 480
    fps: int = 30
    camera: str = TRACKING_CAMERA

    def __post_init__(self) -> None:
        if not (16 <= self.width <= MAX_WIDTH and 16 <= self.height <= MAX_HEIGHT):
            raise RenderError(
                f"--resolution {self.width}x{self.height}: give WxH from 16x16 up to {MAX_WIDTH}x{MAX_HEIGHT}"
            )
        if not 1 <= self.fps <= 120:
            raise RenderError(f"--fps {self.fps}: give 1 to 120 frames per second")

    @staticmethod
    def parse_resolution(text: str) -> tuple[int, int]:
        """``WxH`` -> (W, H); anything else is a RenderError saying the form."""
        parts = text.lower().split("x")
        if len(parts) != 2 or not all(p.isdigit() for p in parts):
            raise RenderError(f"--resolution {text!r}: expected WIDTHxHEIGHT, e.g. 640x480")
        return int(parts[0]), int(parts[1])


def shadow_map_size(width: int, height: int) -> int:
    """A shadow map about twice the frame's larger side (512 to 4096 texels).

    Offscreen rendering without a GPU spends most of a frame on the shadow map, whatever the
    frame size: measured on the test robots at 320x240, a 4096 map took 0.09 s a frame, a
    1024 map 0.04 s, for shadows no sharper at that size."""
    side = 2 * max(width, height)
    return int(min(4096, max(512, 1 << (side - 1).bit_length())))


# Rendering without a GPU (Mesa's llvmpipe) pays for every triangle in every pass: a shadow
# adds two passes over the whole scene (the light's depth map, then the lit pass), 4x
# multisampling multiplies the fragment work. Measured at 640x480, CPU per frame (all threads):
# a 740k-triangle mesh robot (tests/data/robots/make_meshy.py) 537 ms with both, 262 ms without
# multisampling, 85 ms without either; the same robot with 73k triangles 134 / 91 / 27 ms; the
# primitive robots 85 ms with both. A video at 30 fps needs under 167 ms a frame, physics
# included, to run at 0.2x real time on one core: above this many drawn mesh triangles it goes
# without shadows and multisampling (benchmarks/render.py measures it).
HEAVY_MESH_TRIANGLES = 50_000


@dataclass(frozen=True)
class RenderQuality:
    """What each offscreen frame pays for: the key light's shadows and multisampling."""

    shadows: bool
    multisamples: int
    drawn_triangles: int

    def describe(self) -> str:
        parts = ["shadows" if self.shadows else "no shadows"]
        parts.append(f"{self.multisamples}x antialiasing" if self.multisamples else "no antialiasing")
        meshes = f" ({self.drawn_triangles} mesh triangles drawn)" if self.drawn_triangles else ""  # none: primitives
        return f"{', '.join(parts)}{meshes}"


def drawn_triangles(model: mujoco.MjModel, option: mujoco.MjvOption) -> int:
    """Triangles of the mesh geoms a frame draws (their group shown, not transparent)."""
    total = 0
    for g in range(model.ngeom):
        if int(model.geom_type[g]) != int(mujoco.mjtGeom.mjGEOM_MESH) or model.geom_rgba[g, 3] <= 0.0:
            continue
        group = int(model.geom_group[g])
        if 0 <= group < len(option.geomgroup) and not option.geomgroup[group]:
            continue
        total += int(model.mesh_facenum[int(model.geom_dataid[g])])
    return total


def headless_quality(model: mujoco.MjModel, option: mujoco.MjvOption) -> RenderQuality:
    """Shadows and the model's multisampling, unless its meshes are too heavy for them."""
    triangles = drawn_triangles(model, option)
    heavy = triangles > HEAVY_MESH_TRIANGLES
    return RenderQuality(not heavy, 0 if heavy else int(model.vis.quality.offsamples), triangles)


def camera_id(model: mujoco.MjModel, name: str) -> int:
    """The MJCF camera named ``name`` (-1 for the tracking camera); an unknown name lists the valid ones."""
    if name == TRACKING_CAMERA:
        return -1
    cid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, name)
    if cid < 0:
        names = [mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_CAMERA, i) for i in range(model.ncam)]
        valid = ", ".join([TRACKING_CAMERA] + [n for n in names if n])
        raise RenderError(f"--camera {name!r}: the model has no such camera; choose one of: {valid}")
    return cid


class FrameRenderer:
    """Renders RGB frames of ``model`` with the camera following ``track_body_id`` (or from the
    MJCF camera ``fixed_camera``)."""

    def __init__(
        self,
        model: mujoco.MjModel,
        width: int = 640,
        height: int = 480,
        track_body_id: int = 1,
        view: CameraView | None = None,
        fixed_camera: int = -1,
        quality: RenderQuality | None = None,
    ) -> None:
        """``quality``: shadows and multisampling (default: ``headless_quality`` of the model)."""
        self._option = mujoco.MjvOption()
        self.quality = quality or headless_quality(model, self._option)
        # The context's multisampling is read from the model when it is made; the model keeps its own.
        samples = int(model.vis.quality.offsamples)
        model.vis.quality.offsamples = self.quality.multisamples
        try:
            with warnings.catch_warnings():
                # GLFW warns (several lines) before failing without a display; the error below says it in one.
                warnings.simplefilter("ignore")
                self._renderer = mujoco.Renderer(model, height=height, width=width)
        except Exception as exc:  # MuJoCo raises several types when no GL context can be made
            backend = os.environ.get("MUJOCO_GL", "default")
            raise RenderError(
                f"offscreen rendering is unavailable (MUJOCO_GL={backend}: {str(exc).strip().splitlines()[0]}); "
                "install EGL (apt-get install libegl1 libgl1-mesa-dri) or set MUJOCO_GL=osmesa with libosmesa6"
            ) from None
        finally:
            model.vis.quality.offsamples = samples
        self._renderer.scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = int(self.quality.shadows)
        self._camera = mujoco.MjvCamera()
        self._fixed = fixed_camera
        self._track = track_body_id
        self.view = view or CameraView()

    def render(self, data: mujoco.MjData, view: CameraView | None = None) -> np.ndarray:
        if self._fixed >= 0:
            self._renderer.update_scene(data, camera=self._fixed, scene_option=self._option)
            return self._renderer.render().copy()
        v = view or self.view
        cam = self._camera
        cam.type = mujoco.mjtCamera.mjCAMERA_FREE
        cam.lookat[:] = data.xpos[self._track] + np.array([0.0, 0.0, v.height_offset_m])
        cam.distance = v.distance_m
        cam.azimuth = v.azimuth_deg
        cam.elevation = v.elevation_deg
        self._renderer.update_scene(data, camera=cam, scene_option=self._option)
        return self._renderer.render().copy()

    def close(self) -> None:
        self._renderer.close()


class VideoWriter:
    """MP4 (H.264) writer via imageio-ffmpeg."""

    def __init__(self, path: Path, fps: int) -> None:
        import imageio.v2 as imageio

        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._writer = imageio.get_writer(
            str(self.path), fps=fps, codec="libx264", quality=7, macro_block_size=8, ffmpeg_log_level="error"
        )

    def add(self, frame: np.ndarray) -> None:
        self._writer.append_data(frame)

    def close(self) -> None:
        self._writer.close()


def save_png(path: Path, frame: np.ndarray) -> None:
    import imageio.v2 as imageio

    Path(path).parent.mkdir(parents=True, exist_ok=True)
    imageio.imwrite(str(path), frame)

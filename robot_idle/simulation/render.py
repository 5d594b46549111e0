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


class FrameRenderer:
    """Renders RGB frames of ``model`` with the camera following ``track_body_id``."""

    def __init__(
        self,
        model: mujoco.MjModel,
        width: int = 640,
        height: int = 480,
        track_body_id: int = 1,
        view: CameraView | None = None,
    ) -> None:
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
        self._camera = mujoco.MjvCamera()
        self._track = track_body_id
        self.view = view or CameraView()
        self._option = mujoco.MjvOption()

    def render(self, data: mujoco.MjData, view: CameraView | None = None) -> np.ndarray:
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

"""robot_idle: small servo humanoids that balance, step and look alive."""

import ctypes.util as _ctypes_util
import os as _os

# MuJoCo picks its OpenGL backend when first imported. A headless machine has no window
# system; EGL renders offscreen without one. Only where libEGL exists: without it MuJoCo
# still simulates (rendering then says what to install). A user's own MUJOCO_GL is respected.
if "MUJOCO_GL" not in _os.environ and not _os.environ.get("DISPLAY") and _ctypes_util.find_library("EGL"):
    _os.environ["MUJOCO_GL"] = "egl"

from robot_idle.errors import RobotIdleError

__all__ = ["RobotIdleError"]
__version__ = "0.1.0"

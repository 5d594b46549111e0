"""Robot description: the YAML that, beside an MJCF, tells the stack what a robot is.

``load_robot("default")`` finds a robot shipped in ``sim/<name>/robot.yaml``;
any other argument is a path to a robot YAML.
"""

from __future__ import annotations

import importlib.resources
import math
from pathlib import Path

import pydantic

from robot_idle.config.loader import StrictModel, load_yaml_model
from robot_idle.errors import ConfigError


class ServoSpec(StrictModel):
    """What one joint's servo can do; bounds the safety filter and the IK's speed cap."""

    stall_torque_nm: float = pydantic.Field(gt=0, le=200)
    no_load_speed_rad_s: float = pydantic.Field(gt=0, le=100)
    resolution_steps_per_rev: int = pydantic.Field(ge=256, le=1_048_576)


class JointSpec(StrictModel):
    servo: str
    actuator: str | None = None
    limits_rad: tuple[float, float] | None = None

    @pydantic.field_validator("limits_rad")
    @classmethod
    def _ordered(cls, v: tuple[float, float] | None) -> tuple[float, float] | None:
        if v is not None and not (math.isfinite(v[0]) and math.isfinite(v[1]) and v[0] < v[1]):
            raise ValueError("limits_rad must be two finite numbers [lower, upper] with lower < upper")
        return v


class FrameRef(StrictModel):
    """A frame of the robot: a site of the MJCF, or a body with an offset in that body's frame
    (``pos_m``; ``quat_wxyz`` where the frame's axes matter: a sole's z up, the gaze's x
    forward), so frames need no edit of the MJCF."""

    site: str | None = None
    body: str | None = None
    pos_m: tuple[float, float, float] = (0.0, 0.0, 0.0)
    quat_wxyz: tuple[float, float, float, float] = (1.0, 0.0, 0.0, 0.0)

    @pydantic.model_validator(mode="after")
    def _exactly_one(self) -> FrameRef:
        if (self.site is None) == (self.body is None):
            raise ValueError("give exactly one of 'site' or 'body'")
        if self.site is not None and (self.pos_m != (0.0, 0.0, 0.0) or self.quat_wxyz != (1.0, 0.0, 0.0, 0.0)):
            raise ValueError("an offset (pos_m, quat_wxyz) goes with 'body'; a site is already a frame")
        if not all(math.isfinite(v) for v in (*self.pos_m, *self.quat_wxyz)):
            raise ValueError("pos_m and quat_wxyz must be finite")
        if not 0.5 < math.sqrt(sum(v * v for v in self.quat_wxyz)) < 2.0:
            raise ValueError("quat_wxyz must be a unit quaternion [w, x, y, z]")
        return self


class Effectors(StrictModel):
    """The whole-body IK's frames. Feet and pelvis every standing robot has; a hand or the
    head left out (or ``null``) says the robot has no such limb: the IK, the gestures and the
    controller then use what exists."""

    left_foot: FrameRef
    right_foot: FrameRef
    pelvis: FrameRef
    left_hand: FrameRef | None = None
    right_hand: FrameRef | None = None
    head: FrameRef | None = None


class FootSpec(FrameRef):
    """A sole: a frame at the centre of the sole's bottom face, z up when the foot is flat,
    x toward the toes."""

    length_m: float = pydantic.Field(gt=0.01, le=0.5)
    width_m: float = pydantic.Field(gt=0.005, le=0.3)


class Feet(StrictModel):
    left: FootSpec
    right: FootSpec


class ImuSensors(StrictModel):
    quat: str
    gyro: str
    acc: str


class ImuSpec(FrameRef):
    """Where the IMU is. With ``sensors`` the MJCF's own sensors are read; without, the
    simulator derives quaternion, gyro and accelerometer readings at the frame."""

    sensors: ImuSensors | None = None


class RobotDescription(StrictModel):
    name: str = pydantic.Field(min_length=1)
    mjcf: str
    trunk_body: str
    servos: dict[str, ServoSpec] = pydantic.Field(min_length=1)
    joints: dict[str, JointSpec] = pydantic.Field(min_length=1)
    effectors: Effectors
    feet: Feet
    imu: ImuSpec
    stance_rad: dict[str, float] = pydantic.Field(default_factory=dict)
    # MJCF joints no servo drives (a sprung toe, a free wheel): declared, so check can name
    # every other joint the description forgot.
    passive_joints: list[str] = pydantic.Field(default_factory=list)

    @pydantic.model_validator(mode="after")
    def _cross_references(self) -> RobotDescription:
        for joint, spec in self.joints.items():
            if spec.servo not in self.servos:
                raise ValueError(
                    f"joint {joint!r} uses servo {spec.servo!r}, which is not under 'servos' "
                    f"(defined: {', '.join(sorted(self.servos))})"
                )
        for joint, value in self.stance_rad.items():
            if joint not in self.joints:
                raise ValueError(f"stance_rad names {joint!r}, which is not under 'joints'")
            if not math.isfinite(value):
                raise ValueError(f"stance_rad.{joint} must be finite")
        return self


def _packaged_robot(name: str) -> Path | None:
    root = importlib.resources.files("robot_idle.data.robots")
    candidate = root / name / "robot.yaml"
    return Path(str(candidate)) if candidate.is_file() else None


def shipped_robot_names() -> list[str]:
    """Names of the robots shipped in sim/ (each a folder holding robot.yaml)."""
    root = importlib.resources.files("robot_idle.data.robots")
    return sorted(p.name for p in root.iterdir() if p.is_dir() and (p / "robot.yaml").is_file())


def resolve_robot_path(name_or_path: str | Path) -> Path:
    """A shipped robot's name, or a path to a robot YAML (or a folder holding robot.yaml)."""
    text = str(name_or_path)
    path = Path(text).expanduser()
    if path.is_dir() and (path / "robot.yaml").is_file():
        return (path / "robot.yaml").resolve()
    if path.is_file():
        return path.resolve()
    if "/" not in text and not text.endswith((".yaml", ".yml")):
        packaged = _packaged_robot(text)
        if packaged is not None:
            return packaged
        raise ConfigError(
            text,
            "",
            f"no such robot; shipped robots: {', '.join(shipped_robot_names())}, or give a path to a robot YAML",
        )
    raise ConfigError(text, "", "file not found")


def load_robot(name_or_path: str | Path) -> tuple[RobotDescription, Path]:
    """The validated description and the absolute path of the file it came from."""
    path = resolve_robot_path(name_or_path)
    return load_yaml_model(path, RobotDescription), path

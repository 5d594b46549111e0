"""Robot description: the YAML that, beside an MJCF, tells the stack what a robot is.

``load_robot("default")`` finds a robot shipped in ``sim/<name>/robot.yaml``;
any other argument is a path to a robot YAML.
"""

from __future__ import annotations

import importlib.resources
import math
from pathlib import Path

import pydantic

from robot_idle.config.loader import StrictModel, read_yaml, validate_model
from robot_idle.errors import ConfigError
from robot_idle.servos.catalogue import UnknownServoModel, catalogue


class JointSpec(StrictModel):
    """A driven joint; the order of ``joints`` is the order of every joint array (and of the bus)."""

    servo: str = pydantic.Field(description="a servo model of the catalogue (robot_idle/servos/models.yaml)")
    actuator: str | None = pydantic.Field(None, description="the MJCF actuator driving it (default: the joint's name)")
    limits_rad: tuple[float, float] | None = pydantic.Field(
        None,
        description="[lower, upper], overrides the MJCF range and must lie inside it; required for an unlimited MJCF joint",
    )

    @pydantic.field_validator("servo")
    @classmethod
    def _in_catalogue(cls, v: str) -> str:
        # Speed, resolution and torque are the catalogue's: the description only names the model.
        try:
            return catalogue().model(v).name
        except UnknownServoModel:
            raise ValueError(
                f"not a servo model of the catalogue; known models: {', '.join(catalogue().names)} "
                "(a new model goes in robot_idle/servos/models.yaml)"
            ) from None

    @pydantic.field_validator("limits_rad")
    @classmethod
    def _ordered(cls, v: tuple[float, float] | None) -> tuple[float, float] | None:
        if v is not None and not (math.isfinite(v[0]) and math.isfinite(v[1]) and v[0] < v[1]):
            raise ValueError("limits_rad must be two finite numbers [lower, upper] with lower < upper")
        return v


class FrameRef(StrictModel):
    """A frame in the MJCF: a site (preferred) or a body."""

    site: str | None = pydantic.Field(None, description="an MJCF site (give this or `body`)")
    body: str | None = pydantic.Field(None, description="an MJCF body (give this or `site`)")

    @pydantic.model_validator(mode="after")
    def _exactly_one(self) -> FrameRef:
        if (self.site is None) == (self.body is None):
            raise ValueError("give exactly one of 'site' or 'body'")
        return self


class Effectors(StrictModel):
    """The IK's frames, each a site or a body; the head frame's +x axis is the line of sight."""

    left_foot: FrameRef
    right_foot: FrameRef
    pelvis: FrameRef
    left_hand: FrameRef
    right_hand: FrameRef
    head: FrameRef


class FootSpec(StrictModel):
    """A sole: the site at the centre of the sole, on its bottom face, z up when flat."""

    site: str = pydantic.Field(description="site at the centre of the sole's bottom face, z up")
    length_m: float = pydantic.Field(gt=0.01, le=0.5, description="sole length (along its x)")
    width_m: float = pydantic.Field(gt=0.005, le=0.3, description="sole width (along its y)")


class Feet(StrictModel):
    left: FootSpec
    right: FootSpec


class ImuSensors(StrictModel):
    """MJCF sensors the simulated IMU reads."""

    quat: str = pydantic.Field(description="a framequat sensor")
    gyro: str = pydantic.Field(description="a gyro sensor")
    acc: str = pydantic.Field(description="an accelerometer sensor")


class ImuSpec(StrictModel):
    """Where the IMU is. With ``sensors`` the MJCF's own sensors are read; without, the
    simulator derives quaternion, gyro and accelerometer readings at ``site`` or ``body``."""

    site: str | None = pydantic.Field(None, description="the site the IMU sits at (give this or `body`)")
    body: str | None = pydantic.Field(None, description="the body the IMU sits on (give this or `site`)")
    sensors: ImuSensors | None = pydantic.Field(
        None, description="without them, readings are derived at the site or body (any MJCF works unmodified)"
    )

    @pydantic.model_validator(mode="after")
    def _located(self) -> ImuSpec:
        if (self.site is None) == (self.body is None):
            raise ValueError("give exactly one of 'site' or 'body' for the IMU")
        return self


class RobotDescription(StrictModel):
    """sim/<robot>/robot.yaml: what a robot is, beside its MJCF."""

    name: str = pydantic.Field(min_length=1, description="the robot's name (shown in reports)")
    mjcf: str = pydantic.Field(
        description="the MJCF, relative to this file; the robot only: scenes add the ground, unless the MJCF brings its own"
    )
    trunk_body: str = pydantic.Field(description="the body with the free joint: the rigid trunk, which carries the IMU")
    joints: dict[str, JointSpec] = pydantic.Field(min_length=1, description="every driven joint, in bus order")
    effectors: Effectors = pydantic.Field(description="the IK's frames")
    feet: Feet = pydantic.Field(description="the soles")
    imu: ImuSpec = pydantic.Field(description="where the IMU sits")
    stance_rad: dict[str, float] = pydantic.Field(
        default_factory=dict,
        description="the nominal stance per joint (others: 0, clamped into the limits); keep knees bent off their limit",
    )

    @pydantic.model_validator(mode="after")
    def _cross_references(self) -> RobotDescription:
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
    data = read_yaml(path)
    if isinstance(data, dict) and "servos" in data:
        # Descriptions used to carry their own servo figures; a second copy of the catalogue's
        # numbers that nothing compared is what this key was, so it is refused with the fix.
        raise ConfigError(
            str(path),
            "servos",
            "servo figures come from the catalogue (robot_idle/servos/models.yaml): delete this section; "
            "each joints.<name>.servo names a catalogue model",
        )
    return validate_model(str(path), data, RobotDescription), path

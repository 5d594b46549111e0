"""Robot description: the YAML that, beside an MJCF, tells the stack what a robot is.

The schema lives here; ``robot/validate.py`` loads a description (``load_robot("default")``
finds a robot shipped in ``sim/<name>/robot.yaml``, any other argument is a path to a robot
YAML) and says everything wrong with it in check's words.
"""

from __future__ import annotations

import importlib.resources
import math
from pathlib import Path

import pydantic

from robot_idle.config.loader import StrictModel
from robot_idle.errors import ConfigError
from robot_idle.robot.mjcf_file import is_mjcf
from robot_idle.servos.catalogue import UnknownServoModel, catalogue


class JointSpec(StrictModel):
    """A driven joint; the order of ``joints`` is the order of every joint array (and of the bus)."""

    servo: str = pydantic.Field(description="a servo model of the catalogue (robot_idle/servos/models.yaml)")
    actuator: str | None = pydantic.Field(
        None,
        description="the MJCF position actuator driving it (default: the joint's name); its gear is the servo-to-joint "
        "ratio, a fixed tendon over two joints makes a differential",
    )
    limits_rad: tuple[float, float] | None = pydantic.Field(
        None,
        description="[lower, upper]; default: the MJCF range narrowed by the actuator's ctrlrange (through its gear); "
        "must lie inside both; required for an unlimited joint whose actuator has no ctrlrange",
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
    """A frame of the robot: a site of the MJCF, or a body with an offset in that body's frame
    (``pos_m``; ``quat_wxyz`` where the frame's axes matter: a sole's z up, the gaze's x
    forward), so frames need no edit of the MJCF."""

    site: str | None = pydantic.Field(None, description="an MJCF site (give this or `body`)")
    body: str | None = pydantic.Field(None, description="an MJCF body (give this or `site`)")
    pos_m: tuple[float, float, float] = pydantic.Field(
        (0.0, 0.0, 0.0), description="with `body`: the frame's position in the body's frame"
    )
    quat_wxyz: tuple[float, float, float, float] = pydantic.Field(
        (1.0, 0.0, 0.0, 0.0), description="with `body`: the frame's orientation in the body's frame [w, x, y, z]"
    )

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
    """The whole-body IK's frames, each a site or a body; the head frame's +x axis is the line of
    sight. Feet and pelvis every standing robot has; a hand or the head left out (or ``null``)
    says the robot has no such limb: the IK, the gestures and the controller then use what exists."""

    left_foot: FrameRef
    right_foot: FrameRef
    pelvis: FrameRef
    left_hand: FrameRef | None = None
    right_hand: FrameRef | None = None
    head: FrameRef | None = None


class FootSpec(FrameRef):
    """A sole: a frame at the centre of the sole's bottom face, z up when the foot is flat,
    x toward the toes."""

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


class ImuSpec(FrameRef):
    """Where the IMU is. With ``sensors`` the MJCF's own sensors are read; without, the
    simulator derives quaternion, gyro and accelerometer readings at the frame."""

    sensors: ImuSensors | None = pydantic.Field(
        None, description="without them, readings are derived at the site or body (any MJCF works unmodified)"
    )


class WalkRange(StrictModel):
    """The walking range measured on the robot's own simulation by ``robot-idle walk-range``: in each direction the
    fastest command it walked without a fall or a loaded sole sliding. A walking command is clipped to the lesser of
    this and the range the gait works out from the robot's dimensions and servos (docs/walking.md, "The walking
    range"): the gait's figure is a fit over the robots it was measured on, this one the robot's own."""

    forward_m_s: float = pydantic.Field(ge=0.0, le=5.0, description="forward")
    backward_m_s: float = pydantic.Field(ge=0.0, le=5.0, description="backward (a speed: not negative)")
    sideways_m_s: float = pydantic.Field(ge=0.0, le=5.0, description="sideways, the lesser of left and right")
    turn_rad_s: float = pydantic.Field(ge=0.0, le=20.0, description="turning, the lesser of left and right")


class RobotDescription(StrictModel):
    """sim/<robot>/robot.yaml: what a robot is, beside its MJCF."""

    name: str = pydantic.Field(min_length=1, description="the robot's name (shown in reports)")
    mjcf: str = pydantic.Field(
        description="the MJCF, relative to this file; scenes add the ground: a level floor plane the MJCF brings itself "
        "is kept unless `--terrain` asks for another (which then replaces it)"
    )
    trunk_body: str = pydantic.Field(description="the body with the free joint: the rigid trunk, which carries the IMU")
    joints: dict[str, JointSpec] = pydantic.Field(min_length=1, description="every driven joint, in bus order")
    effectors: Effectors = pydantic.Field(description="the IK's frames; leave out a hand or the head the robot lacks")
    feet: Feet = pydantic.Field(description="the soles")
    imu: ImuSpec = pydantic.Field(description="where the IMU sits")
    stance_rad: dict[str, float] = pydantic.Field(
        default_factory=dict,
        description="the nominal stance per joint (others: 0, clamped into the limits); keep knees bent off their limit",
    )
    walk_range: WalkRange | None = pydantic.Field(
        None,
        description="the walking range measured on this robot (`robot-idle walk-range --write` fills it in); without "
        "it the gait's own range from the robot's dimensions and servos applies",
    )
    # Declared, so check can name every other joint the description forgot.
    passive_joints: list[str] = pydantic.Field(
        default_factory=list, description="MJCF joints no servo drives (a sprung toe, a free wheel)"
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
    # Read as YAML an MJCF fails on its first tag, which says nothing of why; told by its content (any name).
    if path.suffix.lower() == ".xml" or (path.is_file() and is_mjcf(path)):
        raise ConfigError(
            text,
            "",
            f"an MJCF, not a robot description: robot-idle init {text} drafts the robot.yaml that goes beside it",
        )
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


def retired_servos_section(data: object) -> tuple[str, str] | None:
    """(message, fix) if ``data`` still carries the retired ``servos:`` section, else None.

    Descriptions used to carry their own servo figures; a second copy of the catalogue's
    numbers that nothing compared is what this key was, so it is refused with the fix.
    """
    if isinstance(data, dict) and "servos" in data:
        return (
            "servo figures come from the catalogue (robot_idle/servos/models.yaml)",
            "delete this section; each joints.<name>.servo names a catalogue model",
        )
    return None

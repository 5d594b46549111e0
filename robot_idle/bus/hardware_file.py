"""Hardware file: how a robot description maps onto a real servo bus.

One YAML per physical robot: which description it is, the bus (vendor, protocol, port,
baud), the IMU, each joint's servo (id, model, direction, offset), and the start-up,
shutdown, safety and monitoring settings. ``load_hardware(path)`` validates it all,
including against the servo catalogue and the robot description it names, and raises a
one-line ``ConfigError`` naming file, key, bad value and what is allowed.

Each joint's ``model`` is the servo actually on the bus. It must be the model the robot
description names for that joint, unless the file declares the swap in
``servo_substitutions`` (described model -> fitted model); then the fitted servo's speed
and encoder are the ones every speed cap uses on this robot (``joint_servos``).
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Literal

import numpy as np
import pydantic

from robot_idle.bus.sdk_bauds import SDK_BAUDS
from robot_idle.config.loader import StrictModel, config_errors_from_validation, read_yaml, validate_model
from robot_idle.errors import ConfigError
from robot_idle.robot.description import RobotDescription, resolve_robot_path
from robot_idle.robot.validate import load_robot
from robot_idle.servos.catalogue import Protocol, ServoModel, UnknownServoModel, Vendor, catalogue
from robot_idle.servos.units import JointUnits, encoder_of

if TYPE_CHECKING:
    from robot_idle.robot.model import RobotModel

Direction = Literal[1, -1]
MAX_SERVO_ID = 252  # 253-255 are reserved (broadcast) on both vendors' protocols

# The wire protocols a bus section may name, per vendor.
DYNAMIXEL_PROTOCOLS = {1.0: Protocol.DYNAMIXEL_1, 2.0: Protocol.DYNAMIXEL_2}
if TYPE_CHECKING:
    ProtocolVersion = float  # the typing spec has no float literals; pydantic checks the values below
else:
    ProtocolVersion = Literal[1.0, 2.0]


class BusConfig(StrictModel):
    """The serial bus: one adapter, one vendor, one protocol, one baud rate."""

    vendor: Literal["dynamixel", "feetech"]
    protocol: ProtocolVersion | None = pydantic.Field(
        default=None, description="Dynamixel only: 2.0 (X series) or 1.0 (AX, MX with 1.0 firmware)"
    )
    port: str = pydantic.Field(min_length=1)
    baud_bps: int = pydantic.Field(ge=9600, le=4_500_000)
    return_delay_us: int = pydantic.Field(default=0, ge=0, le=508)
    status_timeout_ms: float = pydantic.Field(
        default=4.0,
        gt=0.0,
        le=100.0,
        description="silence allowed before a status packet or between the replies of one read (the outer "
        "bound: their wire time plus this); a lost reply costs this long on a quiet host",
    )
    status_timeout_max_ms: float = pydantic.Field(
        default=25.0,
        gt=0.0,
        le=100.0,
        description="the silence allowed rises to 1.5x the longest the replies took in the last 10 s, up to "
        "this (a loaded host); at or under status_timeout_ms the margin stays fixed",
    )
    retries: int = pydantic.Field(
        default=1,
        ge=0,
        le=5,
        description="extra attempts for a failed read outside the tick (start-up, monitoring, torque checks); "
        "the per-tick read never waits for one: a servo it missed keeps its last position for that tick",
    )
    fast_sync_read: Literal["auto", "on", "off"] = "auto"
    read_velocity: bool = pydantic.Field(
        default=True, description="read present velocity with the position (else differentiate positions)"
    )
    watchdog_ms: int = pydantic.Field(
        default=100,
        ge=0,
        le=2540,
        description="bus watchdog where the servo has one (Dynamixel X: 20 ms steps); 0 disables it",
    )
    stall_ride_through_ms: int = pydantic.Field(
        default=500,
        ge=0,
        le=10_000,
        description="while the loop stalls, its last goals are re-sent to keep the watchdog fed, for up to "
        "this long after its last tick (then the watchdog stops the servos); 0: only the ticks feed it",
    )


class NoImuConfig(StrictModel):
    kind: Literal["none"]


class WitMotionImuConfig(StrictModel):
    """A WitMotion serial AHRS (WT901 / HWT901B / JY901 class) on its own serial port."""

    kind: Literal["witmotion"]
    port: str = pydantic.Field(min_length=1)
    baud_bps: int = pydantic.Field(default=115200, ge=4800, le=921600)
    mount_rpy_rad: tuple[float, float, float] = (0.0, 0.0, 0.0)
    max_age_s: float = pydantic.Field(default=0.1, gt=0.0, le=2.0, description="stop if no sample for this long")


ImuConfig = Annotated[NoImuConfig | WitMotionImuConfig, pydantic.Field(discriminator="kind")]


class JointBusConfig(StrictModel):
    id: int = pydantic.Field(ge=0, le=MAX_SERVO_ID)
    model: str = pydantic.Field(min_length=1)
    direction: Direction = 1
    offset_rad: float = pydantic.Field(default=0.0, ge=-2 * math.pi, le=2 * math.pi)


class StartupConfig(StrictModel):
    stance_move_s: float = pydantic.Field(default=3.0, gt=0.0, le=60.0, description="minimum-jerk move to the stance")
    max_speed_fraction: float = pydantic.Field(
        default=0.25,
        gt=0.0,
        le=1.0,
        description="the move lasts longer if needed so no joint exceeds this fraction of its servo's speed",
    )


class ShutdownConfig(StrictModel):
    rest_pose: dict[str, float] = pydantic.Field(
        default_factory=dict, description="joint -> rad; joints not named here rest at their stance angle"
    )
    rest_move_s: float = pydantic.Field(default=2.0, gt=0.0, le=60.0)
    torque_off: bool = True


class SafetyConfig(StrictModel):
    max_temperature_c: float = pydantic.Field(default=70.0, gt=0.0, le=120.0)
    derate_temperature_c: float = pydantic.Field(default=60.0, gt=0.0, le=120.0)
    derate_torque_fraction: float = pydantic.Field(default=0.6, gt=0.0, le=1.0)
    min_voltage_v: float = pydantic.Field(gt=0.0, le=30.0)
    max_voltage_v: float = pydantic.Field(gt=0.0, le=30.0)
    voltage_trip_samples: int = pydantic.Field(default=3, ge=1, le=100)
    max_missed_status_in_a_row: int = pydantic.Field(default=5, ge=1, le=1000)
    stop_on_error_bits: bool = pydantic.Field(default=True, description="a servo's hardware-error bits stop the robot")
    fall_tilt_deg: float = pydantic.Field(
        default=45.0, gt=5.0, le=90.0, description="the IMU's tilt from its start-up attitude that counts as a fall"
    )
    fall_confirm_s: float = pydantic.Field(
        default=0.3, ge=0.0, le=5.0, description="how long the tilt must last before the robot is brought down"
    )
    stop_when_fallen: bool = pydantic.Field(default=True, description="a fall stops the run (rest pose, torque policy)")


class MonitoringConfig(StrictModel):
    rate_hz: float = pydantic.Field(
        default=2.0,
        gt=0.0,
        le=100.0,
        description="full passes over every servo's temperature, voltage and error status per second",
    )


class HardwareConfig(StrictModel):
    robot: str = pydantic.Field(min_length=1, description="robot description: shipped name or path")
    servo_substitutions: dict[str, str] = pydantic.Field(
        default_factory=dict,
        description="servo model the robot description names -> the model fitted instead on this robot",
    )
    bus: BusConfig
    imu: ImuConfig = NoImuConfig(kind="none")
    joints: dict[str, JointBusConfig] = pydantic.Field(min_length=1)
    startup: StartupConfig = StartupConfig()
    shutdown: ShutdownConfig = ShutdownConfig()
    safety: SafetyConfig
    monitoring: MonitoringConfig = MonitoringConfig()

    @property
    def vendor(self) -> Vendor:
        return Vendor(self.bus.vendor)

    def servo_model(self, joint: str) -> ServoModel:
        """The catalogue model of a joint's servo (names validated at load)."""
        return catalogue().model(self.joints[joint].model)

    def joint_servos(self) -> dict[str, str]:
        """Joint -> catalogue name of the servo fitted on it (for ``RobotModel``'s fitted_servos)."""
        return {joint: self.servo_model(joint).name for joint in self.joints}

    def summary(self) -> str:
        """One line: bus, servo count by model, IMU."""
        protocol = f" {self.bus.protocol}" if self.bus.protocol is not None else ""
        models = ", ".join(
            f"{count} x {name}" for name, count in Counter(j.model for j in self.joints.values()).items()
        )
        return (
            f"{self.bus.vendor}{protocol} at {self.bus.baud_bps} bps on {self.bus.port}, "
            f"{len(self.joints)} servos ({models}), IMU {self.imu.kind}"
        )


def robot_reference(hardware: HardwareConfig, hardware_path: Path) -> str | Path:
    """The robot description the file names: a path relative to the file, or a shipped name; one that is
    neither is this file's error, at its ``robot`` key."""
    candidate = (hardware_path.parent / hardware.robot).expanduser()
    if candidate.exists():
        return candidate.resolve()
    try:
        resolve_robot_path(hardware.robot)
    except ConfigError as error:
        raise ConfigError(str(hardware_path), "robot", f"bad value {hardware.robot!r}: {error.message}") from None
    return hardware.robot


def _check_bus(file: str, hw: HardwareConfig) -> None:
    bus = hw.bus
    if bus.vendor == "dynamixel" and bus.protocol is None:
        raise ConfigError(
            file, "bus.protocol", "required for dynamixel: 2.0 (X series) or 1.0 (AX, MX with 1.0 firmware)"
        )
    if bus.vendor == "feetech" and bus.protocol is not None:
        raise ConfigError(
            file,
            "bus.protocol",
            f"bad value {bus.protocol}: for dynamixel only; feetech byte order "
            "follows the servo model (STS or SCS); remove the key",
        )
    if bus.fast_sync_read == "on" and not (bus.vendor == "dynamixel" and bus.protocol == 2.0):
        raise ConfigError(file, "bus.fast_sync_read", "bad value 'on': needs dynamixel protocol 2.0; use auto or off")


def _check_safety(file: str, hw: HardwareConfig) -> None:
    s = hw.safety
    if s.derate_temperature_c >= s.max_temperature_c:
        raise ConfigError(
            file,
            "safety.derate_temperature_c",
            f"bad value {s.derate_temperature_c}: must be below max_temperature_c ({s.max_temperature_c})",
        )
    if s.min_voltage_v >= s.max_voltage_v:
        raise ConfigError(
            file,
            "safety.min_voltage_v",
            f"bad value {s.min_voltage_v}: must be below max_voltage_v ({s.max_voltage_v})",
        )


def _check_models(file: str, hw: HardwareConfig) -> None:
    known = catalogue()
    vendor = hw.vendor
    wanted_protocols = (
        {DYNAMIXEL_PROTOCOLS[hw.bus.protocol]}
        if vendor is Vendor.DYNAMIXEL and hw.bus.protocol is not None  # _check_bus required it
        else {Protocol.FEETECH_STS, Protocol.FEETECH_SCS}
    )
    byte_orders: dict[bool, str] = {}
    for joint, spec in hw.joints.items():
        try:
            model = known.model(spec.model)
        except UnknownServoModel:
            same_vendor = [m.name for m in known.models.values() if m.vendor is vendor]
            raise ConfigError(
                file,
                f"joints.{joint}.model",
                f"unknown servo model {spec.model!r}; known {vendor.value} models: {', '.join(same_vendor)}",
            ) from None
        if model.vendor is not vendor or model.protocol not in wanted_protocols:
            fitting = [m.name for m in known.models.values() if m.vendor is vendor and m.protocol in wanted_protocols]
            bus = f"{vendor.value}" + (f" protocol {hw.bus.protocol}" if hw.bus.protocol else "")
            raise ConfigError(
                file,
                f"joints.{joint}.model",
                f"{model.name} does not speak the bus's protocol ({bus}); models that do: {', '.join(fitting)}",
            )
        try:
            model.baud_register_value(hw.bus.baud_bps)
        except UnknownServoModel as exc:
            raise ConfigError(file, "bus.baud_bps", f"bad value {hw.bus.baud_bps}: {exc}") from None
        byte_orders.setdefault(model.big_endian, joint)
    if len(byte_orders) > 1:
        # scservo_sdk keeps the byte order in one module-wide setting: one bus, one order.
        raise ConfigError(
            file,
            "joints",
            f"STS (little-endian, e.g. {byte_orders[False]}) and SCS (big-endian, e.g. {byte_orders[True]}) "
            "servos on one bus are not supported; put them on separate adapters",
        )


def _check_substitution_names(file: str, hw: HardwareConfig) -> None:
    known = catalogue()
    for described, fitted in hw.servo_substitutions.items():
        for name in (described, fitted):
            try:
                known.model(name)
            except UnknownServoModel:
                raise ConfigError(
                    file,
                    f"servo_substitutions.{described}",
                    f"unknown servo model {name!r}; known models: {', '.join(known.names)}",
                ) from None


def _check_baud_opens(file: str, hw: HardwareConfig) -> None:
    """A rate the servos accept (within 3 %) may still be one the vendor's SDK cannot open the port at."""
    bus = hw.bus
    accepted = SDK_BAUDS[hw.vendor]
    if bus.baud_bps not in accepted:
        nearest = min(accepted, key=lambda b: abs(b - bus.baud_bps))
        raise ConfigError(
            file,
            "bus.baud_bps",
            f"bad value {bus.baud_bps}: the {bus.vendor} SDK opens a port only at "
            f"{', '.join(map(str, accepted))} bps (nearest: {nearest})",
        )


def _check_ids(file: str, hw: HardwareConfig) -> None:
    owner: dict[int, str] = {}
    for joint, spec in hw.joints.items():
        if spec.id in owner:
            raise ConfigError(
                file,
                f"joints.{joint}.id",
                f"id {spec.id} is already used by joint {owner[spec.id]}; ids must be unique",
            )
        owner[spec.id] = joint


def robot_mismatches(file: str, hw: HardwareConfig, robot: RobotDescription) -> list[ConfigError]:
    """Every way the file disagrees with the robot description, each as a one-line error."""
    problems: list[ConfigError] = []
    described = list(robot.joints)
    missing = [j for j in described if j not in hw.joints]
    if missing:
        problems.append(
            ConfigError(
                file,
                "joints",
                f"robot {robot.name!r} has joints with no servo here: {', '.join(missing)}; every joint needs an entry",
            )
        )
    for joint in hw.joints:
        if joint not in robot.joints:
            problems.append(
                ConfigError(
                    file,
                    f"joints.{joint}",
                    f"robot {robot.name!r} has no joint {joint!r}; its joints: {', '.join(described)}",
                )
            )
    for joint, value in hw.shutdown.rest_pose.items():
        if joint not in robot.joints:
            problems.append(
                ConfigError(file, f"shutdown.rest_pose.{joint}", f"robot {robot.name!r} has no joint {joint!r}")
            )
        elif not math.isfinite(value):
            problems.append(
                ConfigError(file, f"shutdown.rest_pose.{joint}", f"bad value {value}: must be a finite angle in rad")
            )
    problems.extend(servo_mismatches(file, hw, robot))
    return problems


def servo_mismatches(file: str, hw: HardwareConfig, robot: RobotDescription) -> list[ConfigError]:
    """Joints whose fitted model is neither the description's nor its declared substitute.

    A servo's speed, encoder and torque follow its model, so a silent swap would leave the
    speed caps computed for a servo that is not there; a declared one makes them follow the
    fitted servo.
    """
    known = catalogue()
    substitutions = {known.model(k).name: known.model(v).name for k, v in hw.servo_substitutions.items()}
    used = {spec.servo for spec in robot.joints.values()}
    problems: list[ConfigError] = []
    for described in substitutions:
        if described not in used:
            problems.append(
                ConfigError(
                    file,
                    f"servo_substitutions.{described}",
                    f"robot {robot.name!r} names no {described} on any joint (its servos: {', '.join(sorted(used))}); "
                    "remove the entry",
                )
            )
    for joint, spec in robot.joints.items():
        if joint not in hw.joints:
            continue
        fitted = hw.servo_model(joint).name
        wanted = substitutions.get(spec.servo, spec.servo)
        if fitted == wanted:
            continue
        if spec.servo in substitutions:
            fix = (
                f"servo_substitutions replaces {spec.servo} with {wanted}: fit {wanted} here, "
                f"or correct the substitution"
            )
        else:
            fix = (
                f"fit {spec.servo}, or declare the swap so the speed caps follow the fitted servo: "
                f"servo_substitutions: {{{spec.servo}: {fitted}}}"
            )
        problems.append(
            ConfigError(
                file,
                f"joints.{joint}.model",
                f"{fitted} is not the {spec.servo} robot {robot.name!r} names for this joint "
                f"(joints.{joint}.servo); {fix}",
            )
        )
    return problems


def _check_against_robot(file: str, hw: HardwareConfig, robot: RobotDescription) -> None:
    problems = robot_mismatches(file, hw, robot)
    if problems:
        first = problems[0]
        more = f" (and {len(problems) - 1} more; `robot-idle check` lists them all)" if len(problems) > 1 else ""
        raise ConfigError(first.file, first.key, first.message + more)


def joint_units(
    hw: HardwareConfig, file: str, joint_names: Sequence[str], lower_rad: np.ndarray, upper_rad: np.ndarray
) -> dict[str, JointUnits]:
    """Each joint's radians <-> ticks mapping; its whole range must be reachable on its encoder."""
    units: dict[str, JointUnits] = {}
    for index, joint in enumerate(joint_names):
        spec = hw.joints[joint]
        model = hw.servo_model(joint)
        mapping = JointUnits(
            encoder_of(model), spec.direction, spec.offset_rad, float(lower_rad[index]), float(upper_rad[index])
        )
        if not mapping.limits_fit_encoder():
            low, high = mapping.tick_range_of_limits()
            raise ConfigError(
                file,
                f"joints.{joint}.offset_rad",
                f"with offset {spec.offset_rad:.4f} rad the joint range [{mapping.lower_rad:.3f}, {mapping.upper_rad:.3f}] "
                f"rad needs ticks {low:.0f}..{high:.0f}, outside the servo's {model.min_tick}..{model.max_tick}; "
                "re-run `robot-idle calibrate` or refit the horn so the reference pose sits nearer the servo's centre",
            )
        units[joint] = mapping
    return units


def schema_problems(file: str, data: object) -> list[ConfigError]:
    """Every schema problem of a hardware file (validate_hardware stops at the first), for check to list."""
    if not isinstance(data, dict):
        try:
            validate_model(file, data, HardwareConfig)
        except ConfigError as error:
            return [error]
    try:
        HardwareConfig.model_validate(data)
    except pydantic.ValidationError as exc:
        return config_errors_from_validation(file, exc, HardwareConfig)
    return []


def validate_hardware(file: str, data: object) -> HardwareConfig:
    """Schema and catalogue checks (no robot description needed)."""
    hw = validate_model(file, data, HardwareConfig)
    _check_bus(file, hw)
    _check_safety(file, hw)
    _check_ids(file, hw)
    _check_models(file, hw)
    _check_substitution_names(file, hw)
    _check_baud_opens(file, hw)
    return hw


def load_hardware(path: Path | str, robot: RobotModel | None = None) -> HardwareConfig:
    """Load and fully validate a hardware file against its robot description.

    With ``robot`` (a loaded RobotModel) the file is checked against that robot instead of the
    one it names, joint ranges included (each must fit its servo's encoder with its offset).
    """
    path = Path(path)
    hw = validate_hardware(str(path), read_yaml(path))
    if robot is None:
        description, _ = load_robot(robot_reference(hw, path))
        _check_against_robot(str(path), hw, description)
        return hw
    _check_against_robot(str(path), hw, robot.description)
    # Each joint's servo must reach its range over the joint limits (servo radians: through a
    # gear, linkage or differential that is not the joint's own range).
    joint_units(hw, str(path), robot.joint_names, robot.servo_lower_rad, robot.servo_upper_rad)
    return hw

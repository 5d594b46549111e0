"""MJCF actuators against the servo catalogue: the simulated servo is the one the description names.

Each joint's position actuator stands for the servo its description names
(``joints.<name>.servo``). Its force limit must be that servo's stall torque, its ctrlrange
must pass every angle of the joint's range, and where the catalogue knows the servo's
stiffness its position gain should be near it. Disagreements come back as sentences naming
the actuator, its value, the catalogue's value and the fix: ``RobotModel`` refuses a robot
with an error among them, ``robot-idle check`` lists them all.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from robot_idle.robot.description import JointSpec, RobotDescription
from robot_idle.servos.catalogue import catalogue

# Datasheet stall torques are quoted at the nominal voltage; a battery between full and empty
# moves the real figure by about this much (XM540-W270: 10.0 N m at 11.1 V, 10.6 at 12 V).
# Beyond it the MJCF simulates another servo than the one named: a robot that stands in
# simulation on borrowed torque falls on the real one.
FORCE_TOLERANCE = 0.10
# Identified stiffnesses differ between identifications and with the P gain the servo runs;
# a kp this far off is a different servo or gain, worth a warning rather than a refusal.
STIFFNESS_TOLERANCE = 0.30
# ctrlrange against the joint's range: float noise only (both are usually the same literal).
RANGE_TOLERANCE_RAD = 1e-6


@dataclass(frozen=True)
class ActuatorFinding:
    """One disagreement between an MJCF actuator and the catalogue."""

    joint: str
    actuator: str
    message: str  # one sentence: what the MJCF says, what the catalogue says, the fix
    is_error: bool  # False: a warning (`check` says it; the robot still loads)


def actuator_findings(description: RobotDescription, model: mujoco.MjModel) -> list[ActuatorFinding]:
    """Every disagreement of the description's actuators with the catalogue, in joint order.

    Joints or actuators the MJCF lacks are skipped: naming those is the name check's job.
    """
    findings: list[ActuatorFinding] = []
    for joint, spec in description.joints.items():
        name = spec.actuator or joint
        jid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, joint)
        aid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, name)
        if jid >= 0 and aid >= 0:
            findings.extend(_one_actuator(model, joint, spec, name, jid, aid))
    return findings


def _one_actuator(
    model: mujoco.MjModel, joint: str, spec: JointSpec, name: str, jid: int, aid: int
) -> list[ActuatorFinding]:
    findings: list[ActuatorFinding] = []
    servo = catalogue().model(spec.servo)
    where = f"actuator {name!r} (joint {joint}, servo {servo.name})"

    def say(message: str, is_error: bool = True) -> None:
        findings.append(ActuatorFinding(joint, name, f"{where}: {message}", is_error))

    kp = float(model.actuator_gainprm[aid, 0])
    gear = float(model.actuator_gear[aid, 0])
    is_position = (
        int(model.actuator_gaintype[aid]) == int(mujoco.mjtGain.mjGAIN_FIXED)
        and int(model.actuator_biastype[aid]) == int(mujoco.mjtBias.mjBIAS_AFFINE)
        and kp > 0
        and np.isclose(model.actuator_biasprm[aid, 1], -kp)
        and model.actuator_biasprm[aid, 0] == 0.0
    )
    if not is_position:
        say("is not a position actuator (force = kp * (ctrl - q)); the stack writes joint angles to it: use <position>")
    if gear != 1.0:
        say(f"gear {gear:g}: the stack writes joint angles as ctrl, so the gear must be 1")

    stall = servo.stall_torque_nm
    key, force_range = _force_limit(model, aid, jid)
    if force_range is None:
        say(
            f"has no force limit, but {servo.name} stalls at {stall:g} N m in the catalogue; "
            f'add forcerange="-{stall:g} {stall:g}"'
        )
    else:
        low, high = force_range
        if max(abs(-low - stall), abs(high - stall)) > FORCE_TOLERANCE * stall:
            say(
                f"{key} [{low:g}, {high:g}] N m, but {servo.name} stalls at {stall:g} N m in the catalogue "
                f'(more than {FORCE_TOLERANCE:.0%} apart); set it to "-{stall:g} {stall:g}", or name the '
                f"servo this actuator stands for in joints.{joint}.servo"
            )

    lower, upper = _joint_range(model, jid, spec.limits_rad)
    if bool(model.actuator_ctrllimited[aid]) and lower is not None and upper is not None:
        c_low, c_high = (float(v) for v in model.actuator_ctrlrange[aid])
        if c_low > lower + RANGE_TOLERANCE_RAD or c_high < upper - RANGE_TOLERANCE_RAD:
            say(
                f"ctrlrange [{c_low:g}, {c_high:g}] rad is narrower than the joint's range "
                f"[{lower:g}, {upper:g}] rad; MuJoCo would silently clamp the targets the stack sends: "
                f'set ctrlrange="{lower:g} {upper:g}"'
            )

    stiffness = servo.position_stiffness_nm_per_rad
    if is_position and stiffness is not None and abs(kp - stiffness) > STIFFNESS_TOLERANCE * stiffness:
        say(
            f"kp {kp:g} N m/rad, but {servo.name} holds a position with about {stiffness:g} N m/rad in the "
            f'catalogue (more than {STIFFNESS_TOLERANCE:.0%} apart); set kp="{stiffness:g}" unless the '
            "servo really runs another P gain",
            is_error=False,
        )
    return findings


def _force_limit(model: mujoco.MjModel, aid: int, jid: int) -> tuple[str, tuple[float, float] | None]:
    """What bounds the actuator's torque: its own forcerange, else the joint's actuatorfrcrange."""
    if bool(model.actuator_forcelimited[aid]):
        return "forcerange", (float(model.actuator_forcerange[aid, 0]), float(model.actuator_forcerange[aid, 1]))
    if bool(model.jnt_actfrclimited[jid]):
        return "actuatorfrcrange (on the joint)", (
            float(model.jnt_actfrcrange[jid, 0]),
            float(model.jnt_actfrcrange[jid, 1]),
        )
    return "forcerange", None


def _joint_range(
    model: mujoco.MjModel, jid: int, limits_rad: tuple[float, float] | None
) -> tuple[float | None, float | None]:
    """The range the stack commands: the description's limits, else the MJCF's (None if unlimited)."""
    if limits_rad is not None:
        return limits_rad
    if bool(model.jnt_limited[jid]):
        return float(model.jnt_range[jid, 0]), float(model.jnt_range[jid, 1])
    return None, None

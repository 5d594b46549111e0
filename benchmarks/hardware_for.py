"""A shipped hardware file's bus settings with its joints rebuilt for any robot, for benchmarks.

Ids 1..N in the robot's joint order; each joint on the servo its description names, or on
``fitted`` with the swap declared (``servo_substitutions``), as a builder of that robot would
write it. A servo whose range (through a gear, linkage or differential: servo radians) does
not fit its encoder around the centre tick gets the offset that centres it, as a builder
would fit its horn. So the bus benchmarks measure any robot's bus, not only the default robot's.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml

from robot_idle.robot.model import RobotModel
from robot_idle.servos.catalogue import servo_model
from robot_idle.servos.units import JointUnits, encoder_of


def hardware_for_robot(
    base: Path,
    robot_ref: str,
    out: Path,
    fitted: str | None = None,
    changes: dict[str, Any] | None = None,
    no_imu: bool = False,
) -> Path:
    """Write ``base`` with its joints rebuilt for ``robot_ref`` to ``out``; returns ``out``.

    ``fitted``: the servo model on every joint (default: the description's own; a Feetech file
    keeps its vendor's model). ``changes``: section -> keys merged over the file's sections.
    ``no_imu``: the bus alone (``imu: {kind: none}``).
    """
    data = yaml.safe_load(base.read_text())
    robot = RobotModel.load(robot_ref)
    described = {joint: spec.servo for joint, spec in robot.description.joints.items()}
    if fitted is None and data["bus"]["vendor"] == "feetech":
        fitted = next(iter(data["joints"].values()))["model"]
    data["robot"] = robot_ref
    data["servo_substitutions"] = {
        model: fitted for model in sorted(set(described.values())) if fitted and model != fitted
    }
    data["joints"] = {
        joint: {
            "id": i + 1,
            "model": fitted or servo,
            "direction": 1,
            "offset_rad": _centring_offset(fitted or servo, robot.servo_lower_rad[i], robot.servo_upper_rad[i]),
        }
        for i, (joint, servo) in enumerate(described.items())
    }
    # A rest pose written for the base file's robot keeps only the joints this robot has
    # (the others rest in the stance).
    shutdown = data.get("shutdown", {})
    if "rest_pose" in shutdown:
        shutdown["rest_pose"] = {j: v for j, v in shutdown["rest_pose"].items() if j in described}
    for section, keys in (changes or {}).items():
        data[section] = {**data[section], **keys}
    if no_imu:
        data["imu"] = {"kind": "none"}
    out.write_text(yaml.safe_dump(data, sort_keys=False))
    return out


def _centring_offset(model: str, lower_rad: float, upper_rad: float) -> float:
    """0 where the servo's range fits its encoder as it is, else the offset centring it."""
    encoder = encoder_of(servo_model(model))
    if JointUnits(encoder, 1, 0.0, float(lower_rad), float(upper_rad)).limits_fit_encoder():
        return 0.0
    return round(-0.5 * float(lower_rad + upper_rad), 4)


def robot_reference(robot: str) -> str:
    """A shipped robot's name as it is, a path made absolute (hardware files live elsewhere)."""
    return str(Path(robot).resolve()) if Path(robot).exists() else robot

"""RobotModel: the robot description bound to its compiled MuJoCo model.

It resolves every name of the description to MuJoCo indices once, checks that they
exist (a ModelError names what is missing and in which file), and offers the robot's
joint limits, servo limits, stance and frames as arrays in the stack's joint order.

Servo figures (speed, encoder step) come from the servo catalogue, for the model on each
joint: the description's, or the one a hardware file fits instead (``fitted_servos``); the
transmission (a gear, a differential: robot/transmission.py) then turns them from servo into
joint radians. Every speed cap of the stack (IK, safety filter, bring-up, gestures) reads
``max_speed_rad_s``.
"""

from __future__ import annotations

import types
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

import mujoco
import numpy as np

from robot_idle.errors import ModelError
from robot_idle.geometry.side import Side
from robot_idle.robot.description import FrameRef, RobotDescription, resolve_robot_path
from robot_idle.robot.frames import site_name
from robot_idle.robot.transmission import (
    Transmission,
    actuator_linkage,
    is_position_actuator,
    joint_speed_caps,
    joint_steps,
    servo_matrix,
    servo_offset,
    tendon_drive,
)
from robot_idle.robot.validate import Problem, compile_robot, joint_limits, load_description, model_problems, summary
from robot_idle.servos.catalogue import ServoModel, UnknownServoModel, catalogue


@dataclass(frozen=True)
class Frame:
    """A resolved frame: a site or a body id."""

    kind: mujoco.mjtObj
    id: int
    name: str
    is_site: bool = field(init=False, repr=False, compare=False)  # kind, told once (an enum compare costs a pose's)

    def __post_init__(self) -> None:
        object.__setattr__(self, "is_site", int(self.kind) == int(mujoco.mjtObj.mjOBJ_SITE))

    def pose(self, data: mujoco.MjData) -> tuple[np.ndarray, np.ndarray]:
        """World position (3,) and rotation matrix (3, 3) in ``data``."""
        if self.is_site:
            return data.site_xpos[self.id].copy(), data.site_xmat[self.id].reshape(3, 3).copy()
        return data.xpos[self.id].copy(), data.xmat[self.id].reshape(3, 3).copy()

    def body_id(self, model: mujoco.MjModel) -> int:
        return int(model.site_bodyid[self.id]) if self.is_site else self.id


@dataclass(frozen=True)
class FootGeometry:
    frame: Frame
    length_m: float
    width_m: float


class RobotModel:
    """A robot's MJCF and description, with indices and limits in the stack's joint order."""

    def __init__(
        self,
        description: RobotDescription,
        description_path: Path,
        model: mujoco.MjModel,
        fitted_servos: Mapping[str, str] | None = None,
    ) -> None:
        """``fitted_servos``: joint -> catalogue model actually fitted, where it is not the
        description's (a hardware file's models); the MJCF is still checked against the
        description's servos, which its actuators stand for."""
        self.description = description
        self.description_path = description_path
        self.mjcf_path = (description_path.parent / description.mjcf).resolve()
        self.model = model
        where = str(description_path)
        self.fitted_servos: Mapping[str, str] = types.MappingProxyType(dict(fitted_servos or {}))
        self.servo_models: tuple[ServoModel, ...] = self._servo_models(where)
        # Refuse exactly what `robot-idle check` refuses, naming the first problem (the MJCF's
        # actuators against the description's servos, which they stand for, included).
        problems = model_problems(description, model)
        if problems:
            raise ModelError(summary(where, problems))

        def need(kind: mujoco.mjtObj, name: str, key: str) -> int:
            idx = mujoco.mj_name2id(model, kind, name)
            if idx < 0:
                noun = {
                    mujoco.mjtObj.mjOBJ_JOINT: "joint",
                    mujoco.mjtObj.mjOBJ_ACTUATOR: "actuator",
                    mujoco.mjtObj.mjOBJ_SITE: "site",
                    mujoco.mjtObj.mjOBJ_BODY: "body",
                    mujoco.mjtObj.mjOBJ_SENSOR: "sensor",
                }[kind]
                raise ModelError(f"{where}: {key}: the MJCF {self.mjcf_path.name} has no {noun} named {name!r}")
            return idx

        self.joint_names: tuple[str, ...] = tuple(description.joints)
        n = len(self.joint_names)
        self.joint_ids = np.zeros(n, dtype=int)
        self.qpos_adr = np.zeros(n, dtype=int)
        self.dof_adr = np.zeros(n, dtype=int)
        self.actuator_ids = np.zeros(n, dtype=int)
        lower = np.zeros(n)
        upper = np.zeros(n)
        speed = np.zeros(n)
        resolution = np.zeros(n)
        for i, (name, spec) in enumerate(description.joints.items()):
            jid = need(mujoco.mjtObj.mjOBJ_JOINT, name, f"joints.{name}")
            if int(model.jnt_type[jid]) not in (int(mujoco.mjtJoint.mjJNT_HINGE), int(mujoco.mjtJoint.mjJNT_SLIDE)):
                raise ModelError(
                    f"{where}: joints.{name}: MJCF joint is not a hinge or slide (a servo drives one axis)"
                )
            self.joint_ids[i] = jid
            self.qpos_adr[i] = model.jnt_qposadr[jid]
            self.dof_adr[i] = model.jnt_dofadr[jid]
            actuator = spec.actuator or name
            aid = need(mujoco.mjtObj.mjOBJ_ACTUATOR, actuator, f"joints.{name}.actuator")
            if (
                model.actuator_trnid[aid, 0] != jid
                and tendon_drive(model, aid) is None
                and actuator_linkage(model, aid, jid) is None
            ):
                raise ModelError(
                    f"{where}: joints.{name}.actuator: actuator {actuator!r} does not drive joint {name!r}"
                )
            self.actuator_ids[i] = aid
            limits = joint_limits(model, jid, aid, spec.limits_rad)
            if isinstance(limits, Problem):  # model_problems above has refused this already
                raise ModelError(f"{where}: joints.{name}{limits.key}: {limits.message}")
            lo, hi = limits
            lower[i], upper[i] = lo, hi
            servo = self.servo_models[i]
            speed[i] = servo.no_load_speed_rad_s  # servo radians: made joint radians below
            resolution[i] = servo.rad_per_tick
        # Servo radians per joint radian, servo = M @ q + b: what the actuators are commanded in
        # (the identity for direct drives; gears, linkages and differentials, robot/transmission.py).
        self.servo_matrix = servo_matrix(model, self.joint_ids, self.actuator_ids)
        self.transmission = Transmission(self.servo_matrix, servo_offset(model, self.joint_ids, self.actuator_ids))
        self.one_to_one = self.transmission.identity
        # Each servo's position gain at its shaft (N m/rad) and, through the transmission, the joints' stiffness
        # K = M^T diag(kp) M (a gear of g stiffens its joint g^2 times): the one source of every controller figure
        # that needs a servo's stiffness (its lag, the hips' torque per radian, the legs' load offset).
        self.servo_kp_nm_per_rad = self._servo_kp(model)
        self.joint_stiffness_nm_per_rad = self.servo_matrix.T @ np.diag(self.servo_kp_nm_per_rad) @ self.servo_matrix
        self.servo_kp_nm_per_rad.setflags(write=False)
        self.joint_stiffness_nm_per_rad.setflags(write=False)
        # A linkage's servo turns a joint of its own, which the MJCF's equality ties to the
        # kinematic joint: placed with it so the model starts with the constraint met.
        self._linkages: list[tuple[int, int, float, float]] = []  # (servo joint's qpos, joint index, ratio, offset)
        for i in range(n):
            link = actuator_linkage(model, int(self.actuator_ids[i]), int(self.joint_ids[i]))
            if link is not None:
                self._linkages.append((int(model.jnt_qposadr[link.servo_joint]), i, link.ratio, link.offset))
        # Through a gear of g the joint is g times slower and finer; a differential's joints
        # share their servos' speed.
        speed = joint_speed_caps(self.servo_matrix, speed)
        resolution = joint_steps(self.servo_matrix, resolution)
        self.lower_rad = lower
        self.upper_rad = upper
        # Each servo's least and most angle over the joint limits (servo radians): the range a
        # servo on a bus is ever sent to (bus/joint_space.py).
        self.servo_lower_rad, self.servo_upper_rad = self.transmission.servo_box(lower, upper)
        self.max_speed_rad_s = speed
        self.encoder_step_rad = resolution

        self.trunk_body_id = need(mujoco.mjtObj.mjOBJ_BODY, description.trunk_body, "trunk_body")
        self.free_joint_id = self._free_joint_of(self.trunk_body_id, where)

        def frame(ref: FrameRef, key: str) -> Frame:
            if ref.site is not None:
                return Frame(mujoco.mjtObj.mjOBJ_SITE, need(mujoco.mjtObj.mjOBJ_SITE, ref.site, key), ref.site)
            if ref.body is None:
                raise ModelError(f"{where}: {key}: give a site or a body")
            need(mujoco.mjtObj.mjOBJ_BODY, ref.body, f"{key}.body")
            # A body frame is the site robot/frames.py adds to the compiled model.
            sid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, site_name(key))
            if sid < 0:
                raise ModelError(f"{where}: {key}: the model was compiled without the description's frames")
            return Frame(mujoco.mjtObj.mjOBJ_SITE, sid, ref.body)

        eff = description.effectors
        # A limb the robot lacks keeps a frame on the trunk, so every effector has a pose to
        # report; `present_effectors` says which ones any task may ask something of.
        trunk_frame = Frame(mujoco.mjtObj.mjOBJ_BODY, self.trunk_body_id, description.trunk_body)
        self.effector_frames: dict[str, Frame] = {
            key: trunk_frame if getattr(eff, key) is None else frame(getattr(eff, key), f"effectors.{key}")
            for key in ("left_foot", "right_foot", "pelvis", "left_hand", "right_hand", "head")
        }
        self.present_effectors: frozenset[str] = frozenset(
            key for key in self.effector_frames if getattr(eff, key) is not None
        )
        self.feet: dict[Side, FootGeometry] = {}
        for side in Side:
            spec = getattr(description.feet, side.value)
            self.feet[side] = FootGeometry(frame(spec, f"feet.{side.value}"), spec.length_m, spec.width_m)

        imu = description.imu
        self.imu_frame = frame(imu, "imu")
        self.imu_sensor_adr: tuple[int, int, int] | None = None
        if imu.sensors is not None:
            adr = []
            for key in ("quat", "gyro", "acc"):
                sid = need(mujoco.mjtObj.mjOBJ_SENSOR, getattr(imu.sensors, key), f"imu.sensors.{key}")
                adr.append(int(model.sensor_adr[sid]))
            self.imu_sensor_adr = (adr[0], adr[1], adr[2])

        stance = np.clip(np.zeros(n), lower, upper)
        for name, value in description.stance_rad.items():
            i = self.joint_names.index(name)
            if not lower[i] <= value <= upper[i]:
                raise ModelError(
                    f"{where}: stance_rad.{name}: {value} is outside the joint limits [{lower[i]:.4g}, {upper[i]:.4g}]"
                )
            stance[i] = value
        self.stance_rad = stance

    def _servo_models(self, where: str) -> tuple[ServoModel, ...]:
        """The catalogue model on each joint, in joint order: fitted where given, else described."""
        joints = self.description.joints
        for joint in self.fitted_servos:
            if joint not in joints:
                raise ModelError(
                    f"{where}: fitted servo for {joint!r}, which is not a joint; joints: {', '.join(joints)}"
                )
        models = []
        for joint, spec in joints.items():
            name = self.fitted_servos.get(joint, spec.servo)
            try:
                models.append(catalogue().model(name))
            except UnknownServoModel as exc:
                raise ModelError(f"{where}: joints.{joint}: {exc}") from None
        return tuple(models)

    def _servo_kp(self, model: mujoco.MjModel) -> np.ndarray:
        """(n,): the actuator's kp (0 for one that is no position servo), or, where a hardware file fits another
        servo than the description names, that servo's catalogue stiffness when the catalogue has one (the MJCF's
        actuator models the described servo, the fitted one is what holds the joint)."""
        kp = np.zeros(len(self.actuator_ids))
        for i, aid in enumerate(self.actuator_ids):
            described = self.description.joints[self.joint_names[i]].servo
            refitted = self.fitted_servos.get(self.joint_names[i], described) != described
            stiffness = self.servo_models[i].position_stiffness_nm_per_rad
            if refitted and stiffness is not None:
                kp[i] = stiffness
            elif is_position_actuator(model, int(aid)):
                kp[i] = float(model.actuator_gainprm[int(aid), 0])
        return kp

    def with_model(self, model: mujoco.MjModel) -> RobotModel:
        """The same robot and servos bound to another compiled model (e.g. the MJCF in a scene)."""
        return RobotModel(self.description, self.description_path, model, self.fitted_servos)

    def servo_model(self, joint: str) -> ServoModel:
        """The catalogue model of the servo on ``joint`` (fitted, else described)."""
        return self.servo_models[self.joint_index(joint)]

    def _free_joint_of(self, body_id: int, where: str) -> int:
        m = self.model
        for jid in range(m.njnt):
            if int(m.jnt_type[jid]) == int(mujoco.mjtJoint.mjJNT_FREE) and m.jnt_bodyid[jid] == body_id:
                return jid
        raise ModelError(f"{where}: trunk_body: body {m.body(body_id).name!r} has no free joint (the floating base)")

    @classmethod
    def load(cls, name_or_path: str | Path, fitted_servos: Mapping[str, str] | None = None) -> RobotModel:
        """Load a robot by shipped name or path to its YAML (``fitted_servos``: see ``__init__``)."""
        path = resolve_robot_path(name_or_path)
        description = load_description(path)
        model = compile_robot(path, description)
        if isinstance(model, Problem):
            raise ModelError(summary(str(path), [model]))
        return cls(description, path, model, fitted_servos)

    @property
    def name(self) -> str:
        return self.description.name

    @property
    def n_joints(self) -> int:
        return len(self.joint_names)

    @property
    def total_mass_kg(self) -> float:
        return float(np.sum(self.model.body_mass))

    def joint_index(self, name: str) -> int:
        try:
            return self.joint_names.index(name)
        except ValueError:
            raise ModelError(f"unknown joint {name!r}; joints: {', '.join(self.joint_names)}") from None

    def set_joint_positions(self, data: mujoco.MjData, q_rad: np.ndarray) -> None:
        """The joints at ``q_rad``, and each linkage's servo joint where its equality puts it."""
        data.qpos[self.qpos_adr] = q_rad
        for adr, i, ratio, offset in self._linkages:
            data.qpos[adr] = ratio * float(q_rad[i]) + offset

    def joint_positions(self, data: mujoco.MjData) -> np.ndarray:
        return data.qpos[self.qpos_adr].copy()

    @property
    def free_qpos_adr(self) -> int:
        return int(self.model.jnt_qposadr[self.free_joint_id])

    @property
    def free_dof_adr(self) -> int:
        return int(self.model.jnt_dofadr[self.free_joint_id])

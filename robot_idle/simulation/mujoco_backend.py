"""MuJoCo backend: the default robot (or any robot description) simulated, sensed like hardware.

``read`` returns only what a real robot senses: encoder positions quantised to the servo's
resolution, servo-reported velocities (quantised), and the IMU. Ground truth for reports
and benchmarks comes from ``truth()``, which the control stack never sees.
"""

from __future__ import annotations

import collections
import math
from dataclasses import dataclass, field

import mujoco
import numpy as np

from robot_idle.compiled import kernel
from robot_idle.errors import BackendError
from robot_idle.geometry.side import Side
from robot_idle.robot.frames import add_frame_sites
from robot_idle.robot.model import RobotModel
from robot_idle.runtime.backend import Backend
from robot_idle.runtime.clock import Clock
from robot_idle.runtime.measured import ImuReading, Measured
from robot_idle.simulation.scene import ComposedScene, Terrain, compose_scene

GRAVITY_M_S2 = 9.81
# MuJoCo's flag that skips computing the sensors in a step.
_NO_SENSORS = int(mujoco.mjtDisableBit.mjDSBL_SENSOR)


@kernel()
def _quantised_into(values: np.ndarray, index: np.ndarray, steps: np.ndarray, out: np.ndarray) -> None:
    """out[i] = values[index[i]] in whole ``steps[i]`` (np.round(x / step) * step: round half to even)."""
    for i in range(out.size):
        out[i] = np.rint(values[index[i]] / steps[i]) * steps[i]


@kernel()
def _sensed_into(
    qpos: np.ndarray,
    qvel: np.ndarray,
    sensordata: np.ndarray,
    qpos_adr: np.ndarray,
    dof_adr: np.ndarray,
    encoder_steps: np.ndarray,
    velocity_steps: np.ndarray,
    imu_adr: np.ndarray,
    out: np.ndarray,
) -> None:
    """A tick's reading in one pass, into ``out`` (q, qd, then the IMU's quat, gyro, acc): the encoders in whole steps, the
    servos' velocities in whole steps (as MuJoCo has them when ``velocity_steps`` is empty), and the IMU's
    sensors (quaternion, gyro, accelerometer at ``imu_adr``; left to the caller when it is empty)."""
    n = qpos_adr.size
    _quantised_into(qpos, qpos_adr, encoder_steps, out[:n])
    if velocity_steps.size:
        _quantised_into(qvel, dof_adr, velocity_steps, out[n : 2 * n])
    else:
        for i in range(n):
            out[n + i] = qvel[dof_adr[i]]
    if imu_adr.size:
        w = 2 * n
        for k, count in enumerate((4, 3, 3)):
            for i in range(count):
                out[w + i] = sensordata[imu_adr[k] + i]
            w += count


@kernel()
def _foot_forces(
    geom: np.ndarray,
    efc_address: np.ndarray,
    dim: np.ndarray,
    efc_force: np.ndarray,
    geom_body: np.ndarray,
    left_body: int,
    right_body: int,
    pyramidal: bool,
) -> tuple[float, float]:
    """Each foot's contacts' normal forces, summed in contact order (see MujocoSim.foot_normal_forces)."""
    left = right = 0.0
    for c in range(geom.shape[0]):
        b1, b2 = geom_body[geom[c, 0]], geom_body[geom[c, 1]]
        on_left = b1 == left_body or b2 == left_body
        on_right = b1 == right_body or b2 == right_body
        adr = efc_address[c]
        if not (on_left or on_right) or adr < 0:  # not a foot's, or excluded from the solver (no force)
            continue
        if pyramidal and dim[c] > 1:
            normal = 0.0
            for k in range(adr, adr + 2 * (dim[c] - 1)):
                normal += efc_force[k]
        else:
            normal = efc_force[adr]
        if on_left:
            left += abs(normal)
        if on_right:
            right += abs(normal)
    return left, right


# The weld that holds the trunk still, as a stand does (MujocoSim.hold_trunk); off unless asked for.
STAND_NAME = "robot_idle_stand"


def _add_stand(spec: mujoco.MjSpec, trunk_body: str) -> None:
    """An inactive weld of the trunk to the world. Inactive, it is not in the solver at all: the
    simulation is the same, step for step, as without it."""
    stand = spec.add_equality()
    stand.name = STAND_NAME
    stand.type = mujoco.mjtEq.mjEQ_WELD
    stand.objtype = mujoco.mjtObj.mjOBJ_BODY
    stand.name1 = trunk_body
    stand.active = False


@dataclass(frozen=True)
class SimSettings:
    """How the simulator mimics hardware. Units in the names."""

    command_latency_ticks: int = 1
    velocity_step_rad_s: float = 0.024  # Dynamixel reports velocity in 0.229 rpm units
    imu_gyro_noise_rad_s: float = 0.0
    imu_acc_noise_m_s2: float = 0.0
    imu_quat_noise_rad: float = 0.0
    seed: int = 0


@dataclass(frozen=True)
class Push:
    """A horizontal force on the trunk: ``impulse_ns`` spread over ``duration_s``.

    ``direction_deg`` is relative to the trunk's heading when the push starts (0 = forward,
    90 = the robot's left).
    """

    t_s: float
    direction_deg: float
    impulse_ns: float
    duration_s: float = 0.1

    def __post_init__(self) -> None:
        if not (self.duration_s > 0 and np.isfinite(self.impulse_ns) and np.isfinite(self.t_s)):
            raise BackendError(f"push at t={self.t_s}: duration must be > 0 and impulse finite")


@dataclass(frozen=True)
class SimTruth:
    """Ground truth of one instant (for reports, tests and benchmarks only)."""

    t_s: float
    trunk_pos_m: np.ndarray
    trunk_tilt_rad: float
    trunk_yaw_rad: float
    com_pos_m: np.ndarray
    com_vel_m_s: np.ndarray
    foot_pos_m: dict[Side, np.ndarray]
    foot_normal_force_n: dict[Side, float]


@dataclass
class _ActivePush:
    push: Push
    force_world_n: np.ndarray = field(default_factory=lambda: np.zeros(3))
    started: bool = False


class SimClock(Clock):
    """Simulated time: sleeping steps the physics."""

    def __init__(self, sim: MujocoSim) -> None:
        self._sim = sim

    def now(self) -> float:
        return float(self._sim.data.time)

    def sleep_until(self, t_s: float) -> None:
        self._sim.step_until(t_s)


class MujocoSim(Backend):
    """A robot in a MuJoCo scene, driven through its position actuators."""

    def __init__(self, robot: RobotModel, terrain: Terrain | None = None, settings: SimSettings | None = None) -> None:
        self.settings = settings or SimSettings()

        def edit(spec: mujoco.MjSpec) -> None:
            add_frame_sites(spec, robot.description)
            _add_stand(spec, robot.description.trunk_body)

        self.scene: ComposedScene = compose_scene(robot.mjcf_path, terrain, edit)
        self.model = self.scene.model
        self.data = mujoco.MjData(self.model)
        # Indices re-resolved on the composed model (the scene may add geoms and bodies).
        self.robot = robot.with_model(self.model)
        self._clock = SimClock(self)
        self._rng = np.random.default_rng(self.settings.seed)
        self._pending: collections.deque[np.ndarray] = collections.deque()
        self._pushes: list[_ActivePush] = []
        self._foot_bodies = {side: self.robot.feet[side].frame.body_id(self.model) for side in Side}
        self._trunk = self.robot.trunk_body_id
        self._robot_mass = float(np.sum(self.model.body_mass[self.model.body_rootid == self._trunk]))
        self._geom_body = np.ascontiguousarray(self.model.geom_bodyid, dtype=np.int64)
        self._left_foot_body, self._right_foot_body = self._foot_bodies[Side.LEFT], self._foot_bodies[Side.RIGHT]
        self._pyramidal = int(self.model.opt.cone) == int(mujoco.mjtCone.mjCONE_PYRAMIDAL)
        # The quantisation's steps per joint, and the identity index for a target vector.
        n = self._n_joints = self.robot.n_joints
        self._encoder_steps = np.ascontiguousarray(np.broadcast_to(self.robot.encoder_step_rad, n), dtype=np.float64)
        # No steps: the velocities as MuJoCo has them (a step of 0 would divide by it).
        velocity_step = float(self.settings.velocity_step_rad_s)
        self._velocity_steps = np.full(n if velocity_step > 0 else 0, velocity_step)
        self._joint_index = np.arange(n)
        self._qpos_adr = np.ascontiguousarray(self.robot.qpos_adr, dtype=np.int64)
        self._dof_adr = np.ascontiguousarray(self.robot.dof_adr, dtype=np.int64)
        # The IMU's sensors read with the joints (none: read_imu works it out from its frame).
        adr = self.robot.imu_sensor_adr
        self._imu_adr = np.array(adr if adr is not None else (), dtype=np.int64)
        # Sensors and no noise: the reading is the sensors' values as read copies them (what _read_imu returns then).
        st = self.settings
        noisy = st.imu_gyro_noise_rad_s > 0 or st.imu_acc_noise_m_s2 > 0 or st.imu_quat_noise_rad > 0
        self._imu_as_sensed = adr is not None and not noisy
        self._actuator_ids = np.ascontiguousarray(self.robot.actuator_ids, dtype=np.int64)
        # Views of the simulator's state, valid for the life of ``data`` (MjData allocates them once):
        # the bindings build a fresh view at every attribute read.
        d = self.data
        self._qpos, self._qvel, self._qacc = d.qpos, d.qvel, d.qacc
        self._sensordata, self._ctrl = d.sensordata, d.ctrl
        self._opt = self.model.opt  # the model's options, a view as well
        self._stand = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_EQUALITY, STAND_NAME)
        self.place_in_stance()
        self._check_finite()  # the placed stance: a model that diverges at rest stops here, not in the first tick
        self._load_tick_kernels()

    def _load_tick_kernels(self) -> None:
        """Call each kernel a tick calls from here once, on the stance: numba loads it from its cache (or compiles
        it) at its first call, a few ms each, which would otherwise land in the run's first tick."""
        _quantised_into(self.robot.stance_rad, self._joint_index, self._encoder_steps, np.empty(self._n_joints))
        self.foot_normal_force_pair()

    # -- Backend interface -------------------------------------------------------------
    @property
    def joint_names(self) -> tuple[str, ...]:
        return self.robot.joint_names

    @property
    def clock(self) -> Clock:
        return self._clock

    def read(self) -> Measured:
        n = self._n_joints
        # One buffer, one pass: whole encoder and velocity steps (np.round(x / step) * step), the IMU's sensors.
        sensed = np.empty(2 * n + 10)
        _sensed_into(
            self._qpos,
            self._qvel,
            self._sensordata,
            self._qpos_adr,
            self._dof_adr,
            self._encoder_steps,
            self._velocity_steps,
            self._imu_adr,
            sensed,
        )
        w = 2 * n
        quat, gyro, acc = sensed[w : w + 4], sensed[w + 4 : w + 7], sensed[w + 7 : w + 10]
        imu = ImuReading.trusted(quat, gyro, acc) if self._imu_as_sensed else self._read_imu(quat, gyro, acc)
        return Measured.trusted(float(self.data.time), sensed[:n], sensed[n:w], imu)

    def write(self, q_target_rad: np.ndarray) -> np.ndarray:
        q = np.asarray(q_target_rad, dtype=float)
        n = self._n_joints
        if q.shape != (n,):
            raise BackendError(f"write: expected {n} joint targets, got shape {q.shape}")
        # A servo's goal register holds whole encoder steps.
        sent = np.empty(n)
        _quantised_into(q, self._joint_index, self._encoder_steps, sent)
        pending = self._pending
        pending.append(sent)
        while len(pending) > self.settings.command_latency_ticks:
            self.robot.transmission.servo_into(pending.popleft(), self._ctrl, self._actuator_ids)
        return sent.copy()

    # -- simulation control ------------------------------------------------------------
    @property
    def robot_mass_kg(self) -> float:
        return self._robot_mass

    def place_in_stance(self, q_rad: np.ndarray | None = None) -> None:
        """Reset to the stance (or ``q_rad``) at rest, feet on the ground at whatever base height that needs."""
        m, d, r = self.model, self.data, self.robot
        mujoco.mj_resetData(m, d)
        q = r.stance_rad if q_rad is None else np.asarray(q_rad, dtype=float)
        fq = r.free_qpos_adr
        d.qpos[fq : fq + 3] = [0.0, 0.0, 1.0]
        d.qpos[fq + 3 : fq + 7] = [1.0, 0.0, 0.0, 0.0]
        r.set_joint_positions(d, q)
        mujoco.mj_kinematics(m, d)
        # Level the trunk's heading-free tilt is zero by construction; lift/lower so the lowest
        # sole corner rests on the ground beneath it.
        gap = np.inf
        for side in Side:
            foot = r.feet[side]
            pos, rot = foot.frame.pose(d)
            for sx in (-0.5, 0.5):
                for sy in (-0.5, 0.5):
                    corner = pos + rot @ np.array([sx * foot.length_m, sy * foot.width_m, 0.0])
                    gap = min(gap, corner[2] - self.scene.terrain.height_at(corner[0], corner[1]))
        d.qpos[fq + 2] -= gap
        d.qvel[:] = 0.0
        d.ctrl[r.actuator_ids] = r.transmission.servo_of(q)
        self._pending.clear()
        self._pushes.clear()
        mujoco.mj_forward(m, d)
        self.nominal_trunk_height_m = float(d.xpos[self._trunk][2])

    def hold_trunk(self) -> None:
        """Hold the trunk where it is now, as a stand (or a hand) holds a robot: the free body stays
        put whatever the joints do, its weight carried by the stand. Until ``release_trunk``, or
        ``place_in_stance`` (which puts the robot down free)."""
        d, t = self.data, self._trunk
        # The weld's reference: the world's origin and axes in the trunk's frame (anchor at the world's origin).
        rot = d.xmat[t].reshape(3, 3)
        conjugate = np.zeros(4)
        mujoco.mju_negQuat(conjugate, d.xquat[t])
        data = self.model.eq_data[self._stand]
        data[0:3] = 0.0
        data[3:6] = -rot.T @ d.xpos[t]
        data[6:10] = conjugate
        data[10] = 1.0  # torque scale: the stand holds the attitude as firmly as the position
        d.eq_active[self._stand] = 1

    def release_trunk(self) -> None:
        """Let go of the trunk: from the next step the robot stands (or falls) on its own."""
        self.data.eq_active[self._stand] = 0

    def schedule_push(self, push: Push) -> None:
        self._pushes.append(_ActivePush(push))

    def step_until(self, t_s: float) -> None:
        m, d = self.model, self.data
        timestep = m.opt.timestep
        half = 0.5 * timestep
        if self._pushes:
            # A push's force is set before each step (it starts and ends between a tick's steps).
            while d.time + half < t_s:
                self._apply_pushes()
                mujoco.mj_step(m, d)
                self._check_finite()
            return
        # Without a push the tick's steps are one call: mj_step(m, d, n) is n mj_steps in C, each adding the
        # timestep to d.time, so counting them with the same float additions gives the same steps as
        # stepping until d.time reaches t_s (which stays below, should another integrator count time otherwise).
        t, steps = d.time, 0
        while t + half < t_s:
            t += timestep
            steps += 1
        if steps > 1:
            # The sensors are read after the tick's last step, which computes them as always; the steps before it
            # skip them (nothing in a step reads them back): the accelerometer's pass over the bodies among them,
            # ~5 us a tick on the default robot.
            opt = self._opt
            flags = opt.disableflags
            opt.disableflags = flags | _NO_SENSORS
            try:
                mujoco.mj_step(m, d, steps - 1)
            finally:
                opt.disableflags = flags
        if steps:
            mujoco.mj_step(m, d)
        while d.time + half < t_s:
            mujoco.mj_step(m, d)
        # Checked once a tick: MuJoCo resets a state whose accelerations go bad (mj_checkAcc) unless told not to;
        # what it lets through stays non-finite in the later steps.
        self._check_finite()

    def _check_finite(self) -> None:
        # One reduction instead of isfinite + all: a NaN or inf makes the sum non-finite (so
        # would accelerations near 1e308 that overflow it, which have diverged just as surely).
        if not math.isfinite(float(self._qacc.sum())):
            raise BackendError(f"simulation diverged at t={self.data.time:.3f} s (non-finite accelerations)")

    def _apply_pushes(self) -> None:
        if not self._pushes:
            return
        d, t = self.data, self.data.time
        total = np.zeros(3)
        for active in self._pushes:
            p = active.push
            if p.t_s <= t < p.t_s + p.duration_s:
                if not active.started:
                    yaw = self._trunk_yaw()
                    a = yaw + np.deg2rad(p.direction_deg)
                    active.force_world_n = (p.impulse_ns / p.duration_s) * np.array([np.cos(a), np.sin(a), 0.0])
                    active.started = True
                total += active.force_world_n
        d.xfrc_applied[self._trunk, :3] = total
        self._pushes = [a for a in self._pushes if t < a.push.t_s + a.push.duration_s]
        if not self._pushes:
            d.xfrc_applied[self._trunk, :3] = 0.0

    def _trunk_yaw(self) -> float:
        rot = self.data.xmat[self._trunk].reshape(3, 3)
        return float(np.arctan2(rot[1, 0], rot[0, 0]))

    def _read_imu(self, quat: np.ndarray, gyro: np.ndarray, acc: np.ndarray) -> ImuReading:
        """The IMU's reading in ``quat``, ``gyro``, ``acc``: its sensors' as ``read`` copied them there, else
        worked out from its frame; then the noise the settings ask for."""
        m, d, r, s = self.model, self.data, self.robot, self.settings
        if r.imu_sensor_adr is None:
            frame = r.imu_frame
            _, rot = frame.pose(d)
            mujoco.mju_mat2Quat(quat, rot.flatten())
            vel = np.zeros(6)
            mujoco.mj_objectVelocity(m, d, frame.kind, frame.id, vel, 1)
            gyro[:] = vel[:3]
            mujoco.mj_rnePostConstraint(m, d)
            accel = np.zeros(6)
            mujoco.mj_objectAcceleration(m, d, frame.kind, frame.id, accel, 1)
            acc[:] = accel[3:]
        if s.imu_gyro_noise_rad_s > 0:
            gyro += self._rng.normal(0.0, s.imu_gyro_noise_rad_s, 3)
        if s.imu_acc_noise_m_s2 > 0:
            acc += self._rng.normal(0.0, s.imu_acc_noise_m_s2, 3)
        if s.imu_quat_noise_rad > 0:
            dq = np.zeros(4)
            mujoco.mju_axisAngle2Quat(
                dq, self._rng.normal(size=3) + 1e-12, float(self._rng.normal(0.0, s.imu_quat_noise_rad))
            )
            out = np.zeros(4)
            mujoco.mju_mulQuat(out, quat, dq)
            quat = out
        return ImuReading.trusted(quat, gyro, acc)

    # -- ground truth --------------------------------------------------------------------
    def foot_normal_forces(self) -> dict[Side, float]:
        """Per foot, the sum of its contacts' normal forces (N).

        What mj_contactForce gives as the normal component, read straight from the solver's
        constraint forces: with a pyramidal cone the normal force is the sum of the pyramid's
        2 (dim - 1) edge forces, summed in edge order as MuJoCo's mju_decodePyramid does; with an
        elliptic cone (or a frictionless contact) it is the contact's first constraint force.
        The same floats, without a call per contact.
        """
        left, right = self.foot_normal_force_pair()
        return {Side.LEFT: left, Side.RIGHT: right}

    def foot_normal_force_pair(self) -> tuple[float, float]:
        """``foot_normal_forces`` as (left, right), without the dict (the run monitor reads it every tick)."""
        d = self.data
        if d.ncon == 0:
            return 0.0, 0.0
        contact = d.contact  # the ncon contacts, their fields as long
        left, right = _foot_forces(
            contact.geom,
            contact.efc_address,
            contact.dim,
            d.efc_force,
            self._geom_body,
            self._left_foot_body,
            self._right_foot_body,
            self._pyramidal,
        )
        return left, right

    def truth(self) -> SimTruth:
        d = self.data
        rot = d.xmat[self._trunk].reshape(3, 3)
        tilt = float(np.arccos(np.clip(rot[2, 2], -1.0, 1.0)))
        com = d.subtree_com[self._trunk].copy()
        # subtree_linvel is computed lazily by MuJoCo (only for sensors that need it).
        mujoco.mj_subtreeVel(self.model, d)
        com_vel = d.subtree_linvel[self._trunk].copy()
        feet = {side: self.robot.feet[side].frame.pose(d)[0] for side in Side}
        return SimTruth(
            t_s=float(d.time),
            trunk_pos_m=d.xpos[self._trunk].copy(),
            trunk_tilt_rad=tilt,
            trunk_yaw_rad=self._trunk_yaw(),
            com_pos_m=com,
            com_vel_m_s=com_vel,
            foot_pos_m=feet,
            foot_normal_force_n=self.foot_normal_forces(),
        )

"""System identification of the servos (``robot-idle identify``): excite each joint on the bus,
record goal against present position, fit the simulator's servo model to it.

The robot hangs (its trunk fixed, feet free): each joint in turn gets small steps and a chirp
around its stance angle while the others hold theirs. The same goals then drive a MuJoCo model
of the hung robot (the robot's MJCF, trunk welded, contacts off), and per joint the position
actuator's kp and the joint's damping, armature and friction loss are fitted (least squares on
the tracking error, in log space), with the command latency chosen on the physics step grid.
The fitted values go where the model takes them: per joint attributes in a copy of the MJCF,
and the latency (in control ticks) in a copy of the behaviour settings.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

from robot_idle.errors import ConfigError
from robot_idle.robot.model import RobotModel
from robot_idle.runtime.backend import Backend
from robot_idle.runtime.clock import Clock

PARAMS = ("kp", "damping", "armature", "frictionloss")


@dataclass(frozen=True)
class ServoParams:
    kp: float
    damping: float
    armature: float
    frictionloss: float

    def as_array(self) -> np.ndarray:
        return np.array([self.kp, self.damping, self.armature, self.frictionloss])

    @classmethod
    def of(cls, model: mujoco.MjModel, actuator: int, dof: int) -> ServoParams:
        return cls(
            float(model.actuator_gainprm[actuator, 0]),
            float(model.dof_damping[dof]),
            float(model.dof_armature[dof]),
            float(model.dof_frictionloss[dof]),
        )


@dataclass(frozen=True)
class JointRecord:
    """One joint's excitation as the bus saw it: write and read times (s, from the start), all joints."""

    joint: str
    t_write_s: np.ndarray  # (n,)
    goal_rad: np.ndarray  # (n, joints) as sent
    t_read_s: np.ndarray  # (n,)
    measured_rad: np.ndarray  # (n, joints)


@dataclass(frozen=True)
class JointFit:
    joint: str
    before: ServoParams
    fitted: ServoParams
    latency_before_s: float
    latency_s: float
    rms_before_rad: float
    rms_after_rad: float


def hung_spec(robot: RobotModel) -> mujoco.MjSpec:
    """The robot's MJCF with its trunk welded where it is and no contacts: the robot on its stand."""
    spec = mujoco.MjSpec.from_file(str(robot.mjcf_path))
    weld = spec.add_equality()
    weld.type = mujoco.mjtEq.mjEQ_WELD
    weld.objtype = mujoco.mjtObj.mjOBJ_BODY
    weld.name1 = robot.description.trunk_body
    spec.option.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_CONTACT)
    return spec


def excitation(q0: float, lower: float, upper: float, amplitude_rad: float, dt_s: float) -> np.ndarray:
    """Steps of two sizes both ways, then a 0.5-5 Hz chirp, around ``q0`` inside the limits less a margin.

    Steps show stiffness (gravity sag, overshoot) and latency; the chirp separates inertia
    (armature) from damping, which shape the response differently with frequency.
    """
    a = amplitude_rad
    pieces: list[np.ndarray] = []
    for offset, seconds in ((0.0, 0.4), (a, 0.5), (-a, 0.5), (0.5 * a, 0.4), (-0.5 * a, 0.4), (0.0, 0.4)):
        pieces.append(np.full(round(seconds / dt_s), offset))
    t = np.arange(round(1.6 / dt_s)) * dt_s
    f0, f1, duration = 0.5, 5.0, t[-1] if len(t) else 1.0
    phase = 2 * np.pi * (f0 * t + 0.5 * (f1 - f0) / duration * t**2)
    pieces.append(0.5 * a * np.sin(phase))
    pieces.append(np.zeros(round(0.3 / dt_s)))
    margin = 0.05
    return np.clip(q0 + np.concatenate(pieces), lower + margin, upper - margin)


class RobotTime(Clock):
    """The robot's time from the backend's wall clock: ``scale`` robot seconds per wall second.

    1 on real servos. An emulator whose physics runs slower than real time (``emulate
    --real-time-factor 0.25`` on a busy machine, where real time cannot be kept) has 0.25:
    the excitation is paced and stamped in the physics' time, so the fit sees the servos' true
    dynamics rather than the machine's lag.
    """

    def __init__(self, wall: Clock, scale: float) -> None:
        if not scale > 0:
            raise ConfigError("--time-scale", str(scale), "must be > 0")
        self._wall, self._scale = wall, scale

    def now(self) -> float:
        return self._wall.now() * self._scale

    def sleep_until(self, t_s: float) -> None:
        self._wall.sleep_until(t_s / self._scale)


def record_joint(
    backend: Backend,
    joint: int,
    name: str,
    hold_rad: np.ndarray,
    signal_rad: np.ndarray,
    dt_s: float,
    clock: Clock | None = None,
) -> JointRecord:
    """Drive ``joint`` through ``signal_rad`` at the loop rate, the others at ``hold_rad``; read each tick."""
    clock = clock or backend.clock
    n = len(signal_rad)
    t_write, t_read = np.zeros(n), np.zeros(n)
    goals, measured = np.zeros((n, len(hold_rad))), np.zeros((n, len(hold_rad)))
    t0 = clock.now()
    for k in range(n):
        clock.sleep_until(t0 + k * dt_s)
        m = backend.read()
        t_read[k], measured[k] = clock.now() - t0, m.q_rad
        q = hold_rad.copy()
        q[joint] = signal_rad[k]
        sent = backend.write(q)
        t_write[k], goals[k] = clock.now() - t0, sent
    return JointRecord(name, t_write, goals, t_read, measured)


class HungReplay:
    """The hung robot in MuJoCo, replaying a record with one joint's servo parameters set."""

    def __init__(self, robot: RobotModel, spec: mujoco.MjSpec) -> None:
        self.robot = robot
        self.model = spec.compile()
        self.data = mujoco.MjData(self.model)
        self.bound = RobotModel(robot.description, robot.description_path, self.model)
        self._defaults = (
            self.model.actuator_gainprm.copy(),
            self.model.actuator_biasprm.copy(),
            self.model.dof_damping.copy(),
            self.model.dof_armature.copy(),
            self.model.dof_frictionloss.copy(),
        )

    def ids(self, joint: int) -> tuple[int, int]:
        return int(self.bound.actuator_ids[joint]), int(self.bound.dof_adr[joint])

    def params(self, joint: int) -> ServoParams:
        return ServoParams.of(self.model, *self.ids(joint))

    def set_params(self, joint: int, p: ServoParams) -> None:
        m = self.model
        gain, bias, damping, armature, friction = self._defaults
        m.actuator_gainprm[:], m.actuator_biasprm[:] = gain, bias
        m.dof_damping[:], m.dof_armature[:], m.dof_frictionloss[:] = damping, armature, friction
        a, dof = self.ids(joint)
        m.actuator_gainprm[a, 0] = p.kp
        m.actuator_biasprm[a, 1] = -p.kp
        m.dof_damping[dof], m.dof_armature[dof], m.dof_frictionloss[dof] = p.damping, p.armature, p.frictionloss

    def simulate(self, record: JointRecord, joint: int, p: ServoParams, latency_s: float) -> np.ndarray:
        """The joint's angle at the record's read times, the goals applied ``latency_s`` after their writes."""
        m, d, r = self.model, self.data, self.bound
        self.set_params(joint, p)
        mujoco.mj_resetData(m, d)
        d.qpos[r.qpos_adr] = record.measured_rad[0]
        mujoco.mj_forward(m, d)
        apply_t = record.t_write_s + latency_s
        ctrl = d.ctrl
        ctrl[r.actuator_ids] = record.measured_rad[0]
        out = np.zeros(len(record.t_read_s))
        h = m.opt.timestep
        k_goal = 0
        t_start = record.t_read_s[0]
        for i, t_read in enumerate(record.t_read_s):
            while d.time + t_start + 0.5 * h < t_read:
                now = d.time + t_start
                while k_goal < len(apply_t) and apply_t[k_goal] <= now + 1e-12:
                    ctrl[r.actuator_ids] = record.goal_rad[k_goal]
                    k_goal += 1
                mujoco.mj_step(m, d)
            out[i] = d.qpos[r.qpos_adr[joint]]
        return out


def _rms(a: np.ndarray) -> float:
    return float(np.sqrt(np.mean(a**2)))


def fit_joint(replay: HungReplay, record: JointRecord, joint: int, latency_before_s: float) -> JointFit:
    """Latency on the physics step grid, then kp, damping, armature, friction by least squares in log space."""
    from scipy.optimize import least_squares

    measured = record.measured_rad[:, joint]
    start = replay.params(joint)
    x0 = np.log(np.maximum(start.as_array(), 1e-6))
    h = float(replay.model.opt.timestep)

    def residual(x: np.ndarray, latency: float) -> np.ndarray:
        p = ServoParams(*np.exp(x))
        return replay.simulate(record, joint, p, latency) - measured

    rms_before = _rms(residual(x0, latency_before_s))
    grid = np.arange(0.0, 0.05 + 1e-9, h)
    coarse = [_rms(residual(x0, L)) for L in grid]
    best: tuple[float, np.ndarray, float] | None = None
    centre = int(np.argmin(coarse))
    for i in range(max(0, centre - 2), min(len(grid), centre + 3)):
        sol = least_squares(
            residual, x0, args=(float(grid[i]),), method="trf", x_scale=1.0, diff_step=1e-3, max_nfev=60
        )
        cost = _rms(sol.fun)
        if best is None or cost < best[0]:
            best = (cost, sol.x, float(grid[i]))
    assert best is not None
    # The latency was first placed with the model's values: placed again with the fitted ones
    # (a wrong inertia guess shifts the best delay), refitted where it moved.
    again = int(np.argmin([_rms(residual(best[1], L)) for L in grid]))
    if abs(grid[again] - best[2]) > 1e-9:
        sol = least_squares(residual, best[1], args=(float(grid[again]),), method="trf", diff_step=1e-3, max_nfev=60)
        if _rms(sol.fun) < best[0]:
            best = (_rms(sol.fun), sol.x, float(grid[again]))
    cost, x, latency = best
    return JointFit(record.joint, start, ServoParams(*np.exp(x)), latency_before_s, latency, rms_before, cost)


def write_fitted_mjcf(robot: RobotModel, fits: Sequence[JointFit], path: Path) -> Path:
    """A copy of the robot's MJCF with each fitted joint's values on its joint and actuator."""
    spec = mujoco.MjSpec.from_file(str(robot.mjcf_path))
    for fit in fits:
        spec_joint, actuator = (
            spec.joint(fit.joint),
            spec.actuator(robot.description.joints[fit.joint].actuator or fit.joint),
        )
        if spec_joint is None or actuator is None:
            raise ConfigError(str(robot.mjcf_path), fit.joint, "joint or actuator not found when writing the fit")
        # MuJoCo 3.3+ holds damping as a 3-vector (the linear term first); older ones as a scalar.
        if np.ndim(spec_joint.damping):
            damping = np.array(spec_joint.damping, dtype=float)
            damping[0] = fit.fitted.damping
            spec_joint.damping = damping
        else:
            spec_joint.damping = fit.fitted.damping
        spec_joint.armature = fit.fitted.armature
        spec_joint.frictionloss = fit.fitted.frictionloss
        actuator.gainprm[0] = fit.fitted.kp
        actuator.biasprm[1] = -fit.fitted.kp
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(spec.to_xml(), encoding="utf-8")
    return path


def latency_ticks(fits: Sequence[JointFit], rate_hz: float) -> int:
    """The sim's command latency in control ticks: the median fitted latency, rounded."""
    return int(round(float(np.median([f.latency_s for f in fits])) * rate_hz))


def summary_lines(fits: Sequence[JointFit], rate_hz: float) -> list[str]:
    lines = [
        f"{'joint':<18}{'kp':>14}{'damping':>16}{'armature':>18}{'frictionloss':>18}{'latency ms':>14}"
        f"{'rms mrad before':>17}{'after':>8}"
    ]
    for f in fits:
        cells = "".join(
            f"{getattr(f.before, k):>7.4g}->{getattr(f.fitted, k):<7.4g}".rjust(w)
            for k, w in zip(PARAMS, (14, 16, 18, 18))
        )
        lines.append(
            f"{f.joint:<18}{cells}{1000 * f.latency_before_s:>6.0f}->{1000 * f.latency_s:<6.0f}"
            f"{1000 * f.rms_before_rad:>15.2f}{1000 * f.rms_after_rad:>8.2f}"
        )
    lines.append(f"sim command latency: {latency_ticks(fits, rate_hz)} ticks at {rate_hz:g} Hz")
    return lines


def record_joints(
    backend: Backend,
    robot: RobotModel,
    joints: Sequence[str],
    rate_hz: float,
    amplitude_rad: float = 0.1,
    say: Callable[[str], None] = print,
    time_scale: float = 1.0,
) -> list[JointRecord]:
    """Excite each joint in turn, the others holding where they are; the backend holds the robot (torque on).

    All joints are recorded before any is fitted: the fits take minutes of CPU, and the robot
    should not hang under torque meanwhile (nor an emulator's physics be starved of it).
    """
    dt = 1.0 / rate_hz
    clock = RobotTime(backend.clock, time_scale)
    hold = backend.read().q_rad.copy()
    records = []
    for name in joints:
        j = robot.joint_index(name)
        signal = excitation(float(hold[j]), float(robot.lower_rad[j]), float(robot.upper_rad[j]), amplitude_rad, dt)
        say(f"{name}: exciting for {len(signal) * dt:.1f} s")
        records.append(record_joint(backend, j, name, hold, signal, dt, clock))
    return records


def fit_records(
    robot: RobotModel, records: Sequence[JointRecord], latency_before_s: float, say: Callable[[str], None] = print
) -> list[JointFit]:
    """Fit every recorded joint against the hung robot's MuJoCo model."""
    replay = HungReplay(robot, hung_spec(robot))
    fits = []
    for record in records:
        fit = fit_joint(replay, record, robot.joint_index(record.joint), latency_before_s)
        if not math.isfinite(fit.rms_after_rad):
            raise ConfigError(record.joint, "fit", "the fit diverged (non-finite tracking error)")
        say(
            f"{record.joint}: tracking error {1000 * fit.rms_before_rad:.2f} mrad with the model's values, "
            f"{1000 * fit.rms_after_rad:.2f} mrad fitted"
        )
        fits.append(fit)
    return fits

"""Couple an emulated servo bus to a simulated robot: servos report physics, goals drive it.

A thread steps any ``Backend`` (MuJoCo in practice) in real time. Each step it reads every
linked servo's goal position, converts it to a joint target, writes the targets to the
backend, advances the backend's clock by ``step_s`` (which steps the physics), then puts
the simulated joint angles and velocities into the servos' present-position and
present-velocity registers (and the simulation's time into their realtime tick, where the
model has one, so a host reading it sees the time of the motion, however the wall clock ran). A servo with torque off (or shut down) does not drive its
joint: its target follows the joint's measured angle, so the joint goes slack. With a
``StartHold`` the trunk is held where it starts until the servos have torque and stand the
robot in its stance (emulator/start_hold.py), as a real robot is held at start-up.

Steps that fall behind the wall clock are caught up (run back to back); the stretches in which
the host ran nothing of this process are counted (``CouplingStats.stalls``, emulator/host_stalls.py).

Units follow the hardware file: servo angle = direction * q + offset_rad, measured from
the model's centre tick (the same convention as robot_idle.servos.units), where q is the
angle the servo turns: the joint's own, or with a ``transmission`` (gears, linkages,
differentials: robot/transmission.py) the servo's side of it, ``M @ q + b``.
"""

from __future__ import annotations

import dataclasses
import threading
import time
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from robot_idle.bus.hardware_file import HardwareConfig
from robot_idle.emulator.bus import BusEmulator
from robot_idle.emulator.host_stalls import HostStalls, StallCounter
from robot_idle.emulator.servo import EmulatedServo
from robot_idle.emulator.start_hold import StartHold
from robot_idle.errors import BackendError
from robot_idle.robot.transmission import Transmission
from robot_idle.runtime.backend import Backend
from robot_idle.runtime.measured import Measured


@dataclass(frozen=True)
class JointLink:
    """Which servo moves a joint, and how its angle maps onto the servo's."""

    joint: str
    servo_id: int
    direction: int = 1
    offset_rad: float = 0.0

    def __post_init__(self) -> None:
        if self.direction not in (1, -1):
            raise BackendError(f"joint {self.joint}: direction must be 1 or -1, got {self.direction}")


@dataclass(frozen=True)
class CouplingStats:
    """How the coupled simulation kept up with the wall clock."""

    steps: int
    sim_time_s: float
    late_steps: int  # steps that finished after their wall-clock deadline
    worst_lag_s: float  # largest amount the simulation ran behind real time
    # The host stopped this process (its physics caught up after): emulator/host_stalls.py.
    stalls: HostStalls = dataclasses.field(default_factory=HostStalls)


class SimCoupling:
    """Runs ``backend`` in real time behind the servos of ``bus``.

    ``links``: one per joint driven through the bus; backend joints without a link hold
    the angle they had when the coupling started. ``real_time_factor`` > 1 runs faster
    than real time (tests), < 1 slower. ``hold``: the trunk held from now until the servos stand
    the robot (None: free from the first step, so a robot whose servos are off folds).
    """

    def __init__(
        self,
        bus: BusEmulator,
        backend: Backend,
        links: Sequence[JointLink],
        *,
        step_s: float = 0.002,
        real_time_factor: float = 1.0,
        transmission: Transmission | None = None,
        hold: StartHold | None = None,
    ) -> None:
        if step_s <= 0.0 or real_time_factor <= 0.0:
            raise BackendError("coupling: step_s and real_time_factor must be > 0")
        names = backend.joint_names
        unknown = [link.joint for link in links if link.joint not in names]
        if unknown:
            raise BackendError(f"coupling: joints {unknown} are not in the simulated robot; it has: {', '.join(names)}")
        self._bus = bus
        self._backend = backend
        self._links = tuple(links)
        self._servos: list[EmulatedServo] = [bus.servo(link.servo_id) for link in self._links]
        self._index = np.array([names.index(link.joint) for link in self._links], dtype=int)
        self._direction = np.array([link.direction for link in self._links], dtype=float)
        self._offset = np.array([link.offset_rad for link in self._links], dtype=float)
        self._centre = np.array([s.model.centre_tick for s in self._servos], dtype=float)
        self._rad_per_tick = np.array([s.model.rad_per_tick for s in self._servos], dtype=float)
        # Joints -> the angles their servos turn (None: each servo turns its joint 1:1).
        self._transmission = transmission if transmission is not None and not transmission.identity else None
        self._step_s = step_s
        self._real_time_factor = real_time_factor
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._error: BaseException | None = None
        self._stats_lock = threading.Lock()
        self._stats = CouplingStats(0, 0.0, 0, 0.0)
        self._latest = backend.read()
        self._targets = self._latest.q_rad.astype(float).copy()
        self._hold = hold
        if hold is not None:
            # The stance as the servos turn it, in link order (what the goals are compared with).
            stance = hold.stance_rad if self._transmission is None else self._transmission.servo_of(hold.stance_rad)
            self._hold_stance = stance[self._index]
            hold.joint_names = tuple(link.joint for link in self._links)
            hold.begin()
        with bus.lock:
            for servo in self._servos:
                servo.drive_externally(True)
            self._publish(self._latest)

    # --- unit conversion -----------------------------------------------------------------

    def joint_to_ticks(self, q_rad: np.ndarray) -> np.ndarray:
        """Linked joints' angles (backend order) -> servo ticks (link order), unrounded."""
        servo_rad = self._direction * q_rad[self._index] + self._offset
        return self._centre + servo_rad / self._rad_per_tick

    def ticks_to_joint(self, ticks: np.ndarray) -> np.ndarray:
        """Servo ticks (link order) -> joint angles (link order)."""
        servo_rad = (ticks - self._centre) * self._rad_per_tick
        return self._direction * (servo_rad - self._offset)

    # --- lifecycle -------------------------------------------------------------------------

    def start(self) -> SimCoupling:
        if self._thread is None:
            self._thread = threading.Thread(target=self._run, name="sim-coupling", daemon=True)
            self._thread.start()
        return self

    def stop(self) -> None:
        """Stop stepping; re-raises what the simulation thread died of (e.g. divergence)."""
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=5.0)
        with self._bus.lock:
            for servo in self._servos:
                servo.drive_externally(False)
        if self._error is not None:
            error, self._error = self._error, None
            raise BackendError(f"coupled simulation stopped: {error}") from error

    def __enter__(self) -> SimCoupling:
        return self.start()

    def __exit__(self, *exc: object) -> None:
        self.stop()

    def raise_if_failed(self) -> None:
        """Raise BackendError now if the simulation thread died (e.g. the physics diverged)."""
        error = self._error
        if error is not None:
            raise BackendError(f"coupled simulation stopped: {error}") from error

    @property
    def running(self) -> bool:
        return self._thread is not None and self._thread.is_alive()

    def stats(self) -> CouplingStats:
        with self._stats_lock:
            return self._stats

    @property
    def released_s(self) -> float | None:
        """When (simulated time) the start hold let the robot go; None while held, or without one."""
        return None if self._hold is None else self._hold.released_s

    def latest(self) -> Measured:
        """The last measurement taken from the backend (IMU included), for an IMU emulator."""
        with self._stats_lock:
            return self._latest

    # --- the thread -------------------------------------------------------------------------

    def _run(self) -> None:
        try:
            self._loop()
        except BaseException as error:
            self._error = error

    def _loop(self) -> None:
        clock = self._backend.clock
        sim_start = clock.now()
        wall_start = time.monotonic()
        stalls = StallCounter()
        steps = late = 0
        worst_lag = 0.0
        while not self._stop.is_set():
            self._backend.write(self._gather_targets())
            steps += 1
            clock.sleep_until(sim_start + steps * self._step_s)
            measured = self._backend.read()
            with self._bus.lock:
                self._publish(measured)
            wall_due = wall_start + (measured.t_s - sim_start) / self._real_time_factor
            ahead = wall_due - time.monotonic()
            stalled = stalls.mark(ahead)
            if ahead > 0.0:
                self._stop.wait(ahead)
            else:
                late += 1
                worst_lag = max(worst_lag, -ahead)
            with self._stats_lock:
                self._latest = measured
                self._stats = CouplingStats(steps, measured.t_s - sim_start, late, worst_lag, stalled)

    def _gather_targets(self) -> np.ndarray:
        with self._bus.lock:
            goals = np.array([s.goal_tick() for s in self._servos], dtype=float)
            driven = np.array([s.torque_enabled() for s in self._servos], dtype=bool)
        q_goal = self.ticks_to_joint(goals)
        t = self._transmission
        measured = self._latest.q_rad[self._index] if t is None else t.servo_of(self._latest.q_rad)[self._index]
        if self._hold is not None:
            self._hold.update(self._latest.t_s, driven, q_goal, measured, self._hold_stance)
        if t is None:
            self._targets[self._index] = np.where(driven, q_goal, measured)
            return self._targets
        # Goals are servo angles: the joints follow from all servos together (a differential).
        servo = t.servo_of(self._targets)
        servo[self._index] = np.where(driven, q_goal, measured)
        self._targets = t.joints_of(servo)
        return self._targets

    def _publish(self, measured: Measured) -> None:
        t = self._transmission
        q = measured.q_rad if t is None else t.servo_of(measured.q_rad)
        qd = measured.qd_rad_s if t is None else t.servo_velocity_of(measured.qd_rad_s)
        ticks = self.joint_to_ticks(q)
        velocity_tick_s = self._direction * qd[self._index] / self._rad_per_tick
        for servo, tick, velocity in zip(self._servos, ticks, velocity_tick_s):
            # The realtime tick (where the model has one) counts the simulation's time, not the wall's.
            servo.set_external_state(float(tick), float(velocity), measured.t_s)


def links_from_hardware(hardware: HardwareConfig) -> list[JointLink]:
    """One JointLink per joint of a hardware file (id, direction, offset_rad)."""
    return [JointLink(name, spec.id, spec.direction, spec.offset_rad) for name, spec in hardware.joints.items()]

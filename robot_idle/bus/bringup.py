"""Start-up and shutdown of a real robot: the moves before and after the loop.

Start: ping every servo, read where the joints are, refuse if one sits outside its limits
(a wrong calibration shows here, before anything moves), set each goal to the present
position, torque on, arm the bus watchdog, then move to the stance along a minimum-jerk
path. Shutdown: along a minimum-jerk path to the rest pose with writes only (it works on a
bus that has stopped answering), then torque off if the file says so. Signals (Ctrl-C,
SIGTERM) ask the loop to stop between ticks; a second one cuts the rest move short.
"""

from __future__ import annotations

import signal
import threading
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from robot_idle.bus.servo_bus import ServoBusBackend
from robot_idle.bus.startup import StartupCheck
from robot_idle.errors import BackendError, RobotIdleError
from robot_idle.exit_status import Outcome
from robot_idle.profiles import smootherstep
from robot_idle.runtime.collector import freeze_long_lived

# Minimum-jerk position profile s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5 peaks at 15/8 of the mean speed.
MIN_JERK_PEAK_SPEED_RATIO = 1.875
# A joint found this far outside its limits at start-up is refused, not dragged back.
START_LIMIT_TOLERANCE_RAD = 0.05


class StartRefused(BackendError):
    """The robot is not in a state to be powered: nothing was moved."""


def minimum_jerk(q_from: np.ndarray, q_to: np.ndarray, tau: float) -> np.ndarray:
    """Position at normalised time ``tau`` in [0, 1] of the minimum-jerk path (zero end speeds)."""
    t = min(max(tau, 0.0), 1.0)
    s = smootherstep(t)
    return q_from + s * (q_to - q_from)


def move_duration_s(
    q_from: np.ndarray, q_to: np.ndarray, requested_s: float, max_speed_rad_s: np.ndarray, speed_fraction: float
) -> float:
    """The requested time, or longer if some joint would pass ``speed_fraction`` of its servo's speed."""
    distance = np.abs(np.asarray(q_to) - np.asarray(q_from))
    needed = float(np.max(MIN_JERK_PEAK_SPEED_RATIO * distance / (speed_fraction * np.asarray(max_speed_rad_s))))
    return max(requested_s, needed)


class StopSignals:
    """SIGINT/SIGTERM handlers that ask for a stop instead of raising mid-transaction."""

    def __init__(self) -> None:
        self.count = 0
        self.first: Outcome | None = None
        self._previous: dict[int, object] = {}

    def requested(self) -> bool:
        return self.count > 0

    def urgent(self) -> bool:
        """A second signal: skip what can be skipped and get the torque off."""
        return self.count > 1

    def request(self, outcome: Outcome) -> None:
        self.count += 1
        if self.first is None:
            self.first = outcome

    def _handle(self, signum: int, _frame: object) -> None:
        self.request(Outcome.INTERRUPTED if signum == signal.SIGINT else Outcome.TERMINATED)

    def __enter__(self) -> StopSignals:
        if threading.current_thread() is threading.main_thread():
            for signum in (signal.SIGINT, signal.SIGTERM):
                self._previous[signum] = signal.signal(signum, self._handle)
        return self

    def __exit__(self, *exc: object) -> None:
        for signum, handler in self._previous.items():
            signal.signal(signum, handler)  # type: ignore[arg-type]
        self._previous.clear()


@dataclass(frozen=True)
class StartReport:
    check: StartupCheck
    q_start_rad: np.ndarray
    move_s: float
    watchdog: bool


class Bringup:
    """Owns the moves into and out of the loop for one backend."""

    def __init__(
        self,
        backend: ServoBusBackend,
        stance_rad: np.ndarray,
        max_speed_rad_s: np.ndarray,
        rate_hz: float,
        signals: StopSignals,
        say: Callable[[str], None] = print,
    ) -> None:
        self.backend = backend
        self.stance_rad = np.asarray(stance_rad, dtype=float)
        self.max_speed_rad_s = np.asarray(max_speed_rad_s, dtype=float)
        self.dt_s = 1.0 / rate_hz
        self.signals = signals
        self.say = say
        hw = backend.hardware
        self.rest_rad = self.stance_rad.copy()
        for joint, value in hw.shutdown.rest_pose.items():
            self.rest_rad[backend.joint_names.index(joint)] = value
        self.torque_is_on = False

    def _limits(self) -> tuple[np.ndarray, np.ndarray]:
        return self.backend.joint_lower_rad, self.backend.joint_upper_rad

    def check_rest_pose(self) -> None:
        lower, upper = self._limits()
        outside = [
            f"{j} {q:.3f} rad (limits {lo:.3f}..{hi:.3f})"
            for j, q, lo, hi in zip(self.backend.joint_names, self.rest_rad, lower, upper)
            if not lo <= q <= hi
        ]
        if outside:
            raise StartRefused(
                f"{self.backend.hardware_file}: shutdown.rest_pose is outside the joint limits: {'; '.join(outside)}"
            )

    def start(self) -> StartReport:
        """Connect, check, torque on, move to the stance; stops early if a signal comes."""
        backend = self.backend
        freeze_long_lived()  # a full collection over all of it would stall past the servos' watchdog
        self.check_rest_pose()
        try:
            check = backend.connect()
            q0 = backend.read_positions()
        except StartRefused:
            raise
        except RobotIdleError as exc:
            raise StartRefused(str(exc)) from None  # torque never went on: nothing moved
        self.say(
            f"{len(check.found)} servos answering on {backend.port} at {backend.link.baud_bps} bps; "
            f"reading with {backend.read_mode.describe()}"
        )
        lower, upper = self._limits()
        outside = [
            f"{joint} reads {q:.3f} rad, limits {lo:.3f}..{hi:.3f}"
            for joint, q, lo, hi in zip(backend.joint_names, q0, lower, upper)
            if q < lo - START_LIMIT_TOLERANCE_RAD or q > hi + START_LIMIT_TOLERANCE_RAD
        ]
        if outside:
            raise StartRefused(
                f"{backend.port}: joints outside their limits, torque left off: {'; '.join(outside)}. Move them into "
                "range by hand, or check direction and offset_rad in the hardware file (`robot-idle calibrate`)"
            )
        q_start = np.clip(q0, lower, upper)
        backend.write(q_start)  # goal = where the joint is: torque on does not jump
        backend.torque_on()
        self.torque_is_on = True
        watchdog = backend.arm_watchdog()
        self.say(
            "bus watchdog armed: the servos stop if this program stops talking to them"
            if watchdog
            else "no bus watchdog on these servos (or watchdog_ms is 0)"
        )
        hw = backend.hardware
        move_s = move_duration_s(
            q_start, self.stance_rad, hw.startup.stance_move_s, self.max_speed_rad_s, hw.startup.max_speed_fraction
        )
        self.say(f"moving to the stance over {move_s:.1f} s (Ctrl-C stops smoothly)")
        self._move(q_start, self.stance_rad, move_s, read=True)
        return StartReport(check, q0, move_s, watchdog)

    def rest(self, q_from: np.ndarray | None) -> bool:
        """Smoothly to the rest pose, writes only; False when it could not (port gone, no torque)."""
        backend = self.backend
        if backend.port_lost or not self.torque_is_on or q_from is None:
            return False
        hw = backend.hardware
        backend.link.release()
        move_s = move_duration_s(
            q_from, self.rest_rad, hw.shutdown.rest_move_s, self.max_speed_rad_s, hw.startup.max_speed_fraction
        )
        self.say(f"moving to the rest pose over {move_s:.1f} s")
        return self._move(q_from, self.rest_rad, move_s, read=False)

    def _move(self, q_from: np.ndarray, q_to: np.ndarray, duration_s: float, read: bool) -> bool:
        """Minimum-jerk move at the loop rate; False if cut short by a signal."""
        clock = self.backend.clock
        t0 = clock.now()
        n = max(1, int(np.ceil(duration_s / self.dt_s)))
        for k in range(1, n + 1):
            stop = self.signals.urgent() if not read else self.signals.requested()
            if stop:
                return False
            if read:
                self.backend.read()  # monitoring and missed-status checks run during the move too
            self.backend.write(minimum_jerk(q_from, q_to, k / n))
            clock.sleep_until(t0 + k * self.dt_s)
        return True

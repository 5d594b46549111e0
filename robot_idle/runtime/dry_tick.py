"""One tick of a behaviour before the loop, its output thrown away: the compiled kernels compile here.

numba compiles each kernel at its first call, or loads it from its cache on disk (robot_idle/compiled.py).
Left to the loop, the first tick of a fresh install took 11.7 s; on real servos that tick comes
after torque on, where the watchdog feeder rides through 500 ms of it and then the servos' bus
watchdog stops them. A dry tick on a throwaway copy of the behaviour, before the port is
opened, takes that time while nothing is powered; the loop's own behaviour has never run a tick, so
what it does is the same as without the dry tick.
"""

from __future__ import annotations

import time

import numpy as np

from robot_idle.robot.model import RobotModel
from robot_idle.runtime.behaviour import Behaviour
from robot_idle.runtime.measured import ImuReading, Measured
from robot_idle.runtime.safety import SafetyFilter
from robot_idle.runtime.timing import StageTimer

GRAVITY_M_S2 = 9.81
# A dry tick longer than this compiled something (a cached start takes tens of ms): worth a line.
SAY_COMPILE_AFTER_S = 1.0


# The dry tick's joints sit this fraction of the way from the stance to the middle of their ranges:
# a pose the IK must correct, so its iteration kernels run (from the stance itself it has nothing to do).
OFF_STANCE_FRACTION = 0.05


def standing_still(robot: RobotModel, with_imu: bool) -> Measured:
    """What the sensors would read with the body at rest a little off the stance; the arrays are of
    the kinds the backends make (float64, contiguous, writable), so the kernels compile for the
    types the loop passes them."""
    stance = np.asarray(robot.stance_rad, dtype=np.float64)
    middle = 0.5 * (np.asarray(robot.lower_rad, dtype=np.float64) + np.asarray(robot.upper_rad, dtype=np.float64))
    q = stance + OFF_STANCE_FRACTION * (middle - stance)
    imu = (
        ImuReading(np.array([1.0, 0.0, 0.0, 0.0]), np.zeros(3), np.array([0.0, 0.0, GRAVITY_M_S2]))
        if with_imu
        else None
    )
    return Measured(t_s=0.0, q_rad=q, qd_rad_s=np.zeros_like(q), imu=imu)


def dry_tick(throwaway: Behaviour, robot: RobotModel, dt_s: float, with_imu: bool) -> float:
    """``reset`` and two ``cycle``s of ``throwaway`` (a behaviour built only for this, then dropped)
    on ``robot`` at rest, their targets through a throwaway safety filter (it is compiled too);
    returns the wall seconds it took. Two ticks: the second passes the state the first left, as
    every later tick does."""
    start = time.perf_counter()
    measured = standing_still(robot, with_imu)
    throwaway.reset(measured)
    safety = SafetyFilter(robot.lower_rad, robot.upper_rad, robot.max_speed_rad_s, margin_rad=0.0)
    safety.reset(measured.q_rad)
    timer = StageTimer()
    safety.filter(throwaway.cycle(measured, dt_s, timer), dt_s)
    later = Measured(dt_s, measured.q_rad, measured.qd_rad_s, measured.imu)
    safety.filter(throwaway.cycle(later, dt_s, timer), dt_s)
    return time.perf_counter() - start


def compile_note(seconds: float, before: str) -> str | None:
    """The line to say after a dry tick of ``seconds``, if it was long enough to have compiled; ``before``
    says what it came ahead of ("the servos are powered", "the simulation starts")."""
    if seconds < SAY_COMPILE_AFTER_S:
        return None
    return (
        f"compiled the control stack's kernels in {seconds:.1f} s, before {before} "
        "(once: later starts load them from numba's cache where it can be written)"
    )

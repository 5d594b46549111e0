"""A run on real servos, end to end: hardware file + robot + behaviour + loop + bring-up + outputs.

The behaviour, settings, safety filter and loop are the ones ``robot-idle sim`` uses
(``robot_idle.app.simulate``); only the backend differs. Used by ``robot-idle run``, the bus
benchmark and the tests, so all three run the same code.
"""

from __future__ import annotations

import time
import traceback
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from robot_idle.app.alive import AliveBehaviour
from robot_idle.app.hardware_factory import load_robot_for, make_backend, make_imu
from robot_idle.app.settings import BehaviourSettings, load_settings
from robot_idle.app.simulate import (
    balance_report,
    balance_strategies,
    behaviour_for,
    behaviour_ran,
    make_safety,
    walking_range_report,
    with_strategies,
)
from robot_idle.app.walk_command import stand_still
from robot_idle.bus.bringup import Bringup, Outcome, StartRefused, StopSignals
from robot_idle.bus.hardware_file import HardwareConfig, load_hardware
from robot_idle.bus.latency_timer import check_latency_timer, status_margin_ms
from robot_idle.bus.servo_bus import ServoBusBackend
from robot_idle.bus.stats import BusStats
from robot_idle.bus.telemetry import HardwareMonitor, HardwareRecorder, bus_summary, save_report
from robot_idle.errors import BackendError, BusError, RobotFell, RobotIdleError, ServoFault
from robot_idle.imu.sources import ImuSource, NoImu
from robot_idle.robot.model import RobotModel
from robot_idle.runtime.behaviour import Behaviour
from robot_idle.runtime.dry_tick import compile_note, dry_tick
from robot_idle.runtime.fall_guard import ControllerFallStop, FallGuard
from robot_idle.runtime.loop import Loop, LoopStats, TickObserver
from robot_idle.runtime.safety import SafetyFilter

# Which exception means which ending; checked in order (subclasses first).
OUTCOMES: tuple[tuple[type[BaseException], Outcome], ...] = (
    (StartRefused, Outcome.START_REFUSED),
    (RobotFell, Outcome.FELL),
    (ServoFault, Outcome.SERVO_FAULT),
    (BusError, Outcome.BUS_FAILURE),
    (BackendError, Outcome.DEVICE_FAILURE),
    (KeyboardInterrupt, Outcome.INTERRUPTED),
)


@dataclass(frozen=True)
class HardwareOptions:
    hardware: Path
    port: str | None = None
    seconds: float | None = None
    imu_off: bool = False
    behaviour: str = "alive"
    mood: str | None = None
    moods_dir: Path | None = None  # mood files to use instead of the shipped configs/moods (--moods)
    seed: int = 0
    settings_path: Path | None = None
    record: Path | None = None
    report: Path | None = None
    walk: Callable[[float], Any] | None = None  # a walking command (t -> WalkCommand): the robot walks on it
    strategies: tuple[tuple[str, bool], ...] = ()  # balance.strategies overrides (--step / --no-step)


@dataclass
class HardwareOutcome:
    outcome: Outcome
    message: str
    ticks: int
    seconds: float
    limit_violations: int
    loop_stats: LoopStats | None
    bus_stats: BusStats | None
    rested: bool
    # The controller's steps (aimed against landed) and early fall detection, as in sim's report.
    balance: dict[str, object] | None = None
    outputs: dict[str, Path] = field(default_factory=dict)


@dataclass
class HardwareRun:
    """A run's parts, made from its files before the port opens (the bus is not yet connected)."""

    hardware: HardwareConfig
    robot: RobotModel  # with the file's servos fitted: its speeds are the servos on the bus
    settings: BehaviourSettings
    behaviour: Behaviour
    safety: SafetyFilter
    imu: ImuSource
    backend: ServoBusBackend
    signals: StopSignals
    bringup: Bringup


def assemble(options: HardwareOptions, say: Callable[[str], None] = print) -> HardwareRun:
    """Everything that can be wrong in files is checked here, before the port is opened, and one
    dry tick of the behaviour compiles its kernels."""
    hw = load_hardware(options.hardware)
    robot = load_robot_for(hw, Path(options.hardware))
    settings = with_strategies(load_settings(options.settings_path), options.strategies)

    behaviour = behaviour_for(options, robot, settings, options.walk)
    safety = make_safety(robot, settings)
    imu = make_imu(hw, disabled=options.imu_off)
    # The kernels compile (or load from numba's cache) now, on a copy of the behaviour: in the loop's
    # first tick they would come after torque on, past what the servos' watchdog allows. The copy
    # stands on a command of its own: a walk script counts its time from its first query, the loop's.
    copy = behaviour_for(options, robot, settings, None if options.walk is None else stand_still)
    compile_s = dry_tick(copy, robot, 1.0 / settings.loop.rate_hz, not isinstance(imu, NoImu))
    note = compile_note(compile_s, "the servos are powered")
    if note is not None:
        say(note)
    backend = make_backend(hw, Path(options.hardware), robot, port=options.port, imu=imu, say=say)
    signals = StopSignals()
    bringup = Bringup(backend, robot.stance_rad, robot.max_speed_rad_s, settings.loop.rate_hz, signals, say)
    return HardwareRun(hw, robot, settings, behaviour, safety, imu, backend, signals, bringup)


def _outcome_of(error: BaseException) -> Outcome:
    for kind, outcome in OUTCOMES:
        if isinstance(error, kind):
            return outcome
    return Outcome.FAILED


def run_on_hardware(
    options: HardwareOptions,
    say: Callable[[str], None] = print,
    extra_observers: tuple[TickObserver, ...] = (),
    stop_requested: Callable[[], bool] = lambda: False,
) -> HardwareOutcome:
    """Bring the robot up, run the behaviour, bring it down; never leaves torque in a bad state."""
    parts = assemble(options, say)
    hw, robot, settings, behaviour, safety, imu, backend = (
        parts.hardware,
        parts.robot,
        parts.settings,
        parts.behaviour,
        parts.safety,
        parts.imu,
        parts.backend,
    )
    signals, bringup = parts.signals, parts.bringup
    _announce(backend, say)

    monitor = HardwareMonitor(robot.lower_rad, robot.upper_rad)
    recorder = HardwareRecorder(robot.joint_names) if options.record is not None else None
    observers: list[TickObserver] = [monitor, *([recorder] if recorder else []), *extra_observers]
    if hw.safety.stop_when_fallen and not isinstance(imu, NoImu):
        observers.append(FallGuard(hw.safety.fall_tilt_deg, hw.safety.fall_confirm_s))
        # Only with the IMU, as FallGuard: without it the estimate is kinematic and cannot see a tipping robot.
        if isinstance(behaviour, AliveBehaviour) and behaviour.detects_falls:
            observers.append(ControllerFallStop(behaviour.fall_detected))
            if options.walk is not None:
                say(
                    "controller fall stop: standing only (the walking controller has no early fall detection); the "
                    "IMU tilt guard stays"
                )
        else:
            say(
                "controller fall stop: off (this behaviour's controller has no early fall detection); the IMU tilt guard stays"
            )
    elif hw.safety.stop_when_fallen:
        say("fall detection: off (it needs the IMU)")
    outcome, message, loop, unexpected = Outcome.COMPLETED, "", None, None
    down = BroughtDown(rested=False, error=None, torque_maybe_on=())
    wall0 = time.perf_counter()
    with signals:
        try:
            bringup.start()
            if not signals.requested():
                loop = Loop(backend, behaviour, safety, settings.loop.rate_hz, observers)
                say(
                    f"running {'walk' if options.walk is not None else options.behaviour}"
                    + (f" for {options.seconds:g} s" if options.seconds else "")
                    + " (Ctrl-C stops smoothly)"
                )
                loop.run(options.seconds, stop_requested=lambda: signals.requested() or stop_requested())
            if signals.first is not None:
                outcome, message = signals.first, f"stopped by {signals.first.name.lower()} signal"
        except (RobotIdleError, KeyboardInterrupt, Exception) as exc:
            outcome = _outcome_of(exc)
            message = str(exc) or type(exc).__name__
            if outcome is Outcome.FAILED:
                unexpected = exc
        finally:
            down = _bring_down(bringup, backend, say)
    outcome, message = _with_shutdown(outcome, message, down)
    result = HardwareOutcome(
        outcome=outcome,
        message=message,
        ticks=monitor.ticks,
        seconds=round(monitor.seconds, 3),
        limit_violations=monitor.limit_violations,
        loop_stats=loop.stats if loop is not None else None,
        bus_stats=backend.stats(),
        rested=down.rested,
        balance=balance_report(behaviour),
    )
    _write_outputs(
        options,
        result,
        backend,
        recorder,
        time.perf_counter() - wall0,
        getattr(behaviour, "mood", options.mood),
        balance_strategies(behaviour),
        walking_range_report(behaviour),
    )
    if unexpected is not None:
        say("unexpected error (the robot was brought down first):\n" + "".join(traceback.format_exception(unexpected)))
    return result


def _announce(backend: ServoBusBackend, say: Callable[[str], None]) -> None:
    latency = check_latency_timer(backend.port)
    say(latency.message())
    if latency.latency_ms is not None and not latency.ok:
        # A 16 ms adapter makes a 10 ms wait miss every reply: wait for the adapter instead.
        needed = status_margin_ms(latency.latency_ms)
        if needed > backend.hardware.bus.status_timeout_ms:
            backend.link.set_status_timeout_ms(needed)
            say(f"{backend.port}: waiting {needed:.0f} ms per status packet until the latency timer is fixed")
    say(backend.imu_source.describe())


@dataclass(frozen=True)
class BroughtDown:
    """How the shutdown went: rested or not, what stopped it, who may still hold torque."""

    rested: bool
    #: What cut the rest move short, if anything did (a signal's early stop is not an error).
    error: BaseException | None
    #: "id (joint)" of every servo whose torque may still be on (the port vanished with it on, or it did not answer).
    torque_maybe_on: tuple[str, ...]


def _bring_down(bringup: Bringup, backend: ServoBusBackend, say: Callable[[str], None]) -> BroughtDown:
    """Rest pose, then torque policy; a failure here is said, never raised over the first one."""
    rested = False
    error: BaseException | None = None
    try:
        rested = bringup.rest(backend.last_sent_rad)
    except (RobotIdleError, OSError) as exc:
        error = exc
        say(f"could not finish the rest move: {exc}")
    try:
        backend.close()
    except (RobotIdleError, OSError) as exc:
        say(f"could not close the bus cleanly: {exc}")
    holding: tuple[str, ...] = ()
    if backend.port_lost:
        say(f"{backend.port}: the port is gone; servos keep their last goal (or stop on their watchdog)")
        if bringup.torque_is_on:
            holding = tuple(f"{ch.servo_id} ({ch.joint})" for ch in backend.channels)
    elif bringup.torque_is_on:
        if not backend.hardware.shutdown.torque_off:
            say("torque left on (shutdown.torque_off is false)")
        elif backend.torque_unconfirmed:
            # Silent servos heard neither the broadcast nor the retries, as far as anyone knows: they may hold on.
            holding = tuple(f"{ch.servo_id} ({ch.joint})" for ch in backend.torque_unconfirmed)
            say(f"torque off, but not confirmed on servo(s) {', '.join(holding)}")
        else:
            say("torque off")
    return BroughtDown(rested, error, holding)


def _with_shutdown(outcome: Outcome, message: str, down: BroughtDown) -> tuple[Outcome, str]:
    """The run's ending once the shutdown is known: a run that ended well but could not rest,
    or left torque on, did not end well; an earlier failure keeps its status, and the note."""
    notes = []
    if down.error is not None:
        notes.append(f"the move to the rest pose failed: {down.error}")
    if down.torque_maybe_on:
        notes.append(
            f"torque may still be on in servos {', '.join(down.torque_maybe_on)}: hold the robot, then cut the "
            "servos' power or run `robot-idle torque-off` once the adapter is back"
        )
    if not notes:
        return outcome, message
    if outcome is Outcome.COMPLETED:
        outcome = _outcome_of(down.error) if down.error is not None else Outcome.BUS_FAILURE
    return outcome, "; ".join([message, *notes] if message else notes)


def _write_outputs(
    options: HardwareOptions,
    result: HardwareOutcome,
    backend: ServoBusBackend,
    recorder: HardwareRecorder | None,
    wall_s: float,
    mood: str | None,
    strategies: dict[str, bool] | None,
    walking_range: dict[str, object] | None,
) -> None:
    if recorder is not None and options.record is not None:
        result.outputs["record"] = recorder.save(options.record, str(options.hardware))
    if options.report is None:
        return
    stats = result.loop_stats
    report = {
        "robot": backend.hardware.robot,
        "hardware": str(options.hardware),
        "port": backend.port,
        "outcome": result.outcome.name.lower(),
        "exit_status": int(result.outcome),
        "message": result.message,
        "seconds": result.seconds,
        "wall_s": round(wall_s, 3),
        "ticks": result.ticks,
        "limit_violations": result.limit_violations,
        "nan_events": stats.non_finite_events if stats else None,
        "overruns": stats.overruns if stats else None,
        "skipped_slots": stats.skipped_slots if stats else None,
        "tick_us": stats.tick_us.as_dict() if stats else None,
        "period_us": stats.period_us.as_dict() if stats else None,
        "waited_fraction": round(stats.waited_fraction, 4) if stats else None,
        "cpu_us_per_tick": round(stats.process_cpu_s / stats.ticks * 1e6, 1) if stats and stats.ticks else None,
        "stage_us": {name: p.as_dict() for name, p in stats.stage_us.items()} if stats else None,
        "rested": result.rested,
        "imu": backend.imu_source.describe(),
        "behaviour": behaviour_ran(options.behaviour, options.walk),
        "mood": mood,  # the mood in force at the end (a live edit may have changed it)
        "strategies": strategies,
        "balance": result.balance,
        "walking_range": walking_range,
        "bus": bus_summary(result.bus_stats, result.ticks) if result.bus_stats else None,
    }
    result.outputs["report"] = save_report(options.report, report)

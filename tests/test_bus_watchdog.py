"""The servos' bus watchdog through a stalled loop: fed while the loop stalls a few hundred ms
(the servos keep their goals and torque, the loop skips the slots it missed), left to stop
the servos when the loop does not come back, re-armed after a stall nothing could cover.

The emulated Dynamixel X servos run their own watchdog (the shipped 100 ms) on wall time in
the emulator's thread; the loop, the safety filter and the backend are the real ones.
"""

from __future__ import annotations

import os
import subprocess
import threading
import time

import pytest
from bus_support import (
    DYNAMIXEL_FILE,
    HoldAndAct,
    at_tick,
    connected_backend,
    emulator_for,
    from_tick,
    servo_channels,
    with_changes,
)

from robot_idle.app.settings import load_settings
from robot_idle.app.simulate import make_safety
from robot_idle.errors import BusError
from robot_idle.runtime.loop import Loop

RATE_HZ = 100.0
STALL_TICK = 20
TICKS = 60


def _goal_writes(emulator, goal_address: int):
    return [w for w in emulator.write_log() if w.address == goal_address]


def _run_with_stall(robot, hardware, stall_s: float, on_stall_end=None):
    emulator = emulator_for(hardware, DYNAMIXEL_FILE, robot, q_rad=robot.stance_rad)
    with emulator, connected_backend(emulator, hardware, DYNAMIXEL_FILE, robot) as backend:
        backend.write(robot.stance_rad)
        backend.torque_on()
        assert backend.arm_watchdog()

        def stall() -> None:  # one tick blocks (a slow stage, a blocking call)
            time.sleep(stall_s)
            if on_stall_end is not None:
                on_stall_end(emulator)

        behaviour = HoldAndAct(robot, at_tick(STALL_TICK, stall))
        loop = Loop(backend, behaviour, make_safety(robot, load_settings()), RATE_HZ)
        # By ticks, not time: on a busy host slots are skipped, and the stall must come.
        stats = loop.run(None, stop_requested=lambda: behaviour.ticks >= TICKS)
        snapshots = [emulator.servo(ch.servo_id).snapshot() for ch in backend.channels]
        goals = _goal_writes(emulator, backend.registers.goal.address)
        bus = backend.stats()
    return stats, bus, snapshots, goals


def test_a_300_ms_stall_of_the_loop_keeps_the_watchdog_fed_and_skips_slots(default_robot) -> None:
    hardware = with_changes(DYNAMIXEL_FILE)  # the shipped 100 ms watchdog, 500 ms ride-through
    fired_at_stall_end: list[bool] = []

    def look(emulator) -> None:
        fired_at_stall_end.extend(s.snapshot().watchdog_fired for s in emulator.servos)

    stats, bus, snapshots, goals = _run_with_stall(default_robot, hardware, 0.3, look)
    assert fired_at_stall_end and not any(fired_at_stall_end)  # fed through the stall
    assert all(s.torque_enabled and not s.watchdog_fired for s in snapshots)
    assert all(w.accepted for w in goals)  # no goal refused by a fired watchdog
    assert bus.watchdog_feeds >= 3  # 300 ms of silence, a feed every 30 ms of it
    # (No claim on re-arms over the whole run: a busy host freezing this process past 70 ms
    # between two ticks, which no thread of it can cover, is re-armed by the next tick.)
    # The stall skipped the slots it ran into (29 or more of 30) rather than queueing them.
    assert stats.ticks == TICKS and stats.overruns >= 1 and stats.skipped_slots >= 29


def test_without_the_feeder_the_same_stall_fires_the_watchdog(default_robot) -> None:
    """The measure above can fail: the ticks alone leave the servos quiet for 300 ms."""
    hardware = with_changes(DYNAMIXEL_FILE, bus={"stall_ride_through_ms": 0})
    fired_at_stall_end: list[bool] = []

    def look(emulator) -> None:
        fired_at_stall_end.extend(s.snapshot().watchdog_fired for s in emulator.servos)

    _, bus, snapshots, _ = _run_with_stall(default_robot, hardware, 0.3, look)
    assert fired_at_stall_end and all(fired_at_stall_end)
    assert bus.watchdog_feeds == 0 and bus.watchdog_rearms >= 1  # the next tick re-armed it
    assert all(s.torque_enabled and not s.watchdog_fired for s in snapshots)


@pytest.mark.parametrize("ride_through_ms", [200])
def test_a_loop_that_does_not_come_back_is_left_to_the_watchdog(default_robot, ride_through_ms) -> None:
    """Past the ride-through the feeder stops: a hung loop stops the servos as the watchdog means to."""
    hardware = with_changes(DYNAMIXEL_FILE, bus={"stall_ride_through_ms": ride_through_ms})
    fired_at_stall_end: list[bool] = []

    def look(emulator) -> None:
        fired_at_stall_end.extend(s.snapshot().watchdog_fired for s in emulator.servos)

    stall_s = (ride_through_ms + 3 * hardware.bus.watchdog_ms) / 1000.0
    _, bus, _, _ = _run_with_stall(default_robot, hardware, stall_s, look)
    assert fired_at_stall_end and all(fired_at_stall_end)
    assert bus.watchdog_feeds >= 1 and bus.watchdog_rearms >= 1


def test_a_frozen_process_is_re_armed_by_the_feeder_that_wakes_first(default_robot) -> None:
    """The whole process stops past the watchdog (a host or VM pause: SIGSTOP here, from outside),
    the servos' watchdog may fire, and the feeder is the first to talk after it: it re-arms before it
    re-sends, so the loop's next goals are taken. (A feed alone would reset the quiet the loop's
    ``keep`` looks at, and servos whose watchdog fired would refuse every goal after it without a word;
    the emulator's fires only where its own thread wakes first, so the re-arm is what is checked.)"""
    hardware = with_changes(DYNAMIXEL_FILE)  # the shipped 100 ms watchdog, 500 ms ride-through
    freeze_s = 3 * hardware.bus.watchdog_ms / 1000.0
    emulator = emulator_for(hardware, DYNAMIXEL_FILE, default_robot, q_rad=default_robot.stance_rad)
    with emulator, connected_backend(emulator, hardware, DYNAMIXEL_FILE, default_robot) as backend:
        backend.write(default_robot.stance_rad)
        backend.torque_on()
        assert backend.arm_watchdog()
        backend.write(default_robot.stance_rad)  # the loop's last traffic before it sleeps
        pauser = subprocess.Popen(
            ["sh", "-c", f"sleep 0.05; kill -STOP {os.getpid()}; sleep {freeze_s}; kill -CONT {os.getpid()}"]
        )
        # Silent past the freeze, within the ride-through: after it, only the feeder talks.
        time.sleep(0.05 + freeze_s + 0.1)
        assert pauser.wait(timeout=10) == 0
        fired_before_the_loop = [s.snapshot().watchdog_fired for s in emulator.servos]
        moved = default_robot.stance_rad.copy()
        moved[default_robot.joint_index("head_pan")] += 0.05
        backend.write(moved)
        backend.read()
        goals = _goal_writes(emulator, backend.registers.goal.address)
        bus = backend.stats()
    assert not any(fired_before_the_loop)  # the feeder re-armed it
    assert bus.watchdog_rearms >= 1 and bus.watchdog_feeds >= 1
    assert bus.watchdog_lapses >= 1  # the servos did stop: 300 ms quiet against 100 ms
    assert goals[-1].accepted  # the loop's goal after the freeze was taken
    assert any("process froze" in w for w in bus.warnings)


def test_a_register_write_after_a_stall_past_the_watchdog_is_taken(default_robot) -> None:
    """Writes outside the ticks (identify's output limits, start-up and shutdown settings) keep the
    watchdog too: a servo whose watchdog fired in the quiet before refuses goal PWM writes."""
    hardware = with_changes(DYNAMIXEL_FILE, bus={"stall_ride_through_ms": 0})  # no feeder: the quiet fires it
    emulator = emulator_for(hardware, DYNAMIXEL_FILE, default_robot, q_rad=default_robot.stance_rad)
    with emulator, connected_backend(emulator, hardware, DYNAMIXEL_FILE, default_robot) as backend:
        backend.write(default_robot.stance_rad)
        backend.torque_on()
        assert backend.arm_watchdog()
        time.sleep(3 * hardware.bus.watchdog_ms / 1000.0)
        knee = backend.channels[default_robot.joint_index("l_knee")]
        pwm = knee.model.register("goal_pwm")
        backend.write_value(knee.servo_id, pwm, 400)  # refused (a BusError) if the watchdog was left fired
        assert backend.read_value(knee.servo_id, pwm) == 400
        assert backend.stats().watchdog_lapses >= 1


def test_a_run_of_register_transactions_with_one_servo_keeps_the_others_fed(default_robot) -> None:
    """Register reads and writes outside the ticks go to one servo each (identify's output limits: three
    a servo, one servo after another): the others hear none of them. A run of them longer than the
    watchdog, the host busy throughout, fired the last servo's watchdog: it refused its write (sent
    again after a re-arm, so written twice) and a lapse was counted. The others now hear the last goals."""
    # No feeder: the transactions' own keep must feed. A long watchdog: a late wake-up of a loaded host
    # between the transactions stays far inside it.
    hardware = with_changes(DYNAMIXEL_FILE, bus={"watchdog_ms": 400, "stall_ride_through_ms": 0})
    emulator = emulator_for(hardware, DYNAMIXEL_FILE, default_robot, q_rad=default_robot.stance_rad)
    with emulator, connected_backend(emulator, hardware, DYNAMIXEL_FILE, default_robot) as backend:
        backend.write(default_robot.stance_rad)
        backend.torque_on()
        assert backend.arm_watchdog()
        knee = backend.channels[default_robot.joint_index("l_knee")]
        head = backend.channels[default_robot.joint_index("head_tilt")]
        position = knee.model.register("present_position")
        watchdog_s = hardware.bus.watchdog_ms / 1000.0
        end = time.monotonic() + 3 * watchdog_s
        while time.monotonic() < end:
            backend.read_value(knee.servo_id, position)
            time.sleep(0.05 * watchdog_s)  # the host busy between them
        backend.write_value(head.servo_id, head.model.register("goal_pwm"), 400)
        assert [v for _t, v in emulator.logged_values(head.servo_id, "goal_pwm")] == [400]
        assert backend.stats().watchdog_lapses == 0


def test_a_write_refused_by_a_watchdog_that_fired_after_the_keep_is_sent_again(default_robot) -> None:
    """A stall between the last keep and a register write (the host's check saw no quiet yet) fires the
    watchdog and the servo refuses the write: its watchdog register reads fired, so it is re-armed and
    the write sent again; a refusal for another reason stays a one-line error."""
    # A long watchdog: the keep before the write must not re-arm it on its own (a busy host's gap of 70 ms
    # would, with the shipped 100 ms), so the refusal is what brings the re-arm.
    hardware = with_changes(DYNAMIXEL_FILE, bus={"watchdog_ms": 2000})
    emulator = emulator_for(hardware, DYNAMIXEL_FILE, default_robot, q_rad=default_robot.stance_rad)
    with emulator, connected_backend(emulator, hardware, DYNAMIXEL_FILE, default_robot) as backend:
        backend.write(default_robot.stance_rad)
        backend.torque_on()
        assert backend.arm_watchdog()
        knee = backend.channels[default_robot.joint_index("l_knee")]
        pwm = knee.model.register("goal_pwm")
        # A read answered: the arming Sync Writes before it (no reply of their own) have been handled.
        assert backend.read_value(knee.servo_id, knee.model.register("bus_watchdog")) == 100
        with emulator.lock:
            emulator.servo(knee.servo_id).set_value("bus_watchdog", 0xFF)  # fired, as the servo's own clock says
        backend.write_value(knee.servo_id, pwm, 400)
        assert backend.read_value(knee.servo_id, pwm) == 400
        assert any("between two writes" in w for w in backend.stats().warnings)
        delay = knee.model.register("return_delay_time")
        with pytest.raises(BusError, match=r"l_knee.*refused return_delay_time = 0"):
            backend.write_value(knee.servo_id, delay, 0)  # EEPROM, locked while the torque is on


# A long watchdog for the two tests below: the host's own looks at its clock must see less quiet
# than their 70 % (a busy host's gap of 70 ms would re-arm the shipped 100 ms by itself, hiding what
# is tested), and the servos more than the whole of it.
LONG_WATCHDOG_MS = 2000


class TakesTheBus:
    """The tick is slow (``stage_s``) and, as it ends, another transaction takes the bus for
    ``bus_held_s``: the loop's goal write waits behind it."""

    def __init__(self, backend, stage_s: float, bus_held_s: float) -> None:
        self.backend, self.stage_s, self.bus_held_s = backend, stage_s, bus_held_s
        self.resumed_s: float | None = None

    def __call__(self) -> None:
        time.sleep(self.stage_s)
        taken = threading.Event()

        def hold() -> None:
            with self.backend.transactions.lock:
                taken.set()
                time.sleep(self.bus_held_s)
            self.resumed_s = time.monotonic()

        threading.Thread(target=hold, daemon=True).start()
        taken.wait()


def _for_a_watchdog_time_after(behaviour, since) -> bool:
    """Stop once a whole check period (one watchdog time) and a half have passed since ``since()``."""
    t = since()
    return t is not None and time.monotonic() - t > 1.5 * LONG_WATCHDOG_MS / 1000.0


def test_a_stall_between_the_keep_and_the_goal_write_that_fires_the_watchdog_is_found_and_re_armed(
    default_robot,
) -> None:
    """The goals go by Sync Write, which has no reply. A tick half a watchdog time slow, then its goal
    write held 0.6 of one behind another transaction, leaves the servos 1.1 watchdog times without a
    packet, while each of the host's own looks at its clock saw at most about 0.6 of quiet (under the
    0.7 that re-arms): the servos' watchdog fires and they refuse every goal after it, which the host
    cannot hear. Reading their watchdog registers (once a watchdog time) finds it: re-armed, the
    goals sent again, one warning naming the servos. (The feeder is off here: it would have fed the
    servos through the slow tick.)"""
    hardware = with_changes(DYNAMIXEL_FILE, bus={"stall_ride_through_ms": 0, "watchdog_ms": LONG_WATCHDOG_MS})
    robot = default_robot
    emulator = emulator_for(hardware, DYNAMIXEL_FILE, robot, q_rad=robot.stance_rad)
    with emulator, connected_backend(emulator, hardware, DYNAMIXEL_FILE, robot) as backend:
        backend.write(robot.stance_rad)
        backend.torque_on()
        assert backend.arm_watchdog()
        watchdog_s = LONG_WATCHDOG_MS / 1000.0
        taker = TakesTheBus(backend, stage_s=0.5 * watchdog_s, bus_held_s=0.6 * watchdog_s)
        behaviour = HoldAndAct(robot, at_tick(STALL_TICK, taker))
        loop = Loop(backend, behaviour, make_safety(robot, load_settings()), RATE_HZ)
        loop.run(None, stop_requested=lambda: _for_a_watchdog_time_after(behaviour, lambda: taker.resumed_s))
        snapshots = [emulator.servo(ch.servo_id).snapshot() for ch in backend.channels]
        goals = _goal_writes(emulator, backend.registers.goal.address)
        bus = backend.stats()
    assert any(not w.accepted for w in goals)  # the stall fired it: goals were refused
    assert all(w.accepted for w in goals[-len(snapshots) :])  # the last Sync Write was taken by every servo
    assert all(s.torque_enabled and not s.watchdog_fired for s in snapshots)
    assert bus.watchdog_lapses >= 1 and bus.watchdog_rearms >= 1
    assert any("bus watchdog had fired" in w for w in bus.warnings)


class CableDropout:
    """From ``STALL_TICK`` for ``out_s`` one servo hears nothing (its cable drops out): it does not
    answer either, and its watchdog runs down on its own clock."""

    def __init__(self, emulator, servo_id: int, out_s: float) -> None:
        self.emulator, self.servo_id, self.out_s = emulator, servo_id, out_s
        self.out_since_s: float | None = None
        self.back_s: float | None = None

    def __call__(self, tick: int) -> None:
        if tick == STALL_TICK:
            self.emulator.faults.silence(self.servo_id)
            self.out_since_s = time.monotonic()
        elif self.back_s is None and self.out_since_s is not None and time.monotonic() - self.out_since_s > self.out_s:
            self.emulator.faults.unsilence(self.servo_id)
            self.back_s = time.monotonic()


def test_a_servo_whose_watchdog_fired_while_it_heard_nothing_is_found_and_re_armed(default_robot) -> None:
    """The knee's cable drops out for 1.25 watchdog times while the host keeps talking: the knee's
    watchdog fires on its own clock, the host saw no quiet of its own, and once the cable is back the
    knee answers reads and refuses every goal. The watchdog check names it and re-arms it. (The miss
    limit is raised so the dropout does not stop the robot: that stop is tested elsewhere.)"""
    hardware = with_changes(
        DYNAMIXEL_FILE, bus={"watchdog_ms": LONG_WATCHDOG_MS}, safety={"max_missed_status_in_a_row": 1000}
    )
    robot = default_robot
    knee = servo_channels(hardware, DYNAMIXEL_FILE, robot)[robot.joint_index("l_knee")]
    emulator = emulator_for(hardware, DYNAMIXEL_FILE, robot, q_rad=robot.stance_rad)
    with emulator, connected_backend(emulator, hardware, DYNAMIXEL_FILE, robot) as backend:
        backend.write(robot.stance_rad)
        backend.torque_on()
        assert backend.arm_watchdog()
        dropout = CableDropout(emulator, knee.servo_id, out_s=1.25 * LONG_WATCHDOG_MS / 1000.0)
        behaviour = HoldAndAct(robot, dropout)
        loop = Loop(backend, behaviour, make_safety(robot, load_settings()), RATE_HZ)
        loop.run(None, stop_requested=lambda: _for_a_watchdog_time_after(behaviour, lambda: dropout.back_s))
        knee_state = emulator.servo(knee.servo_id).snapshot()
        knee_goals = [w for w in _goal_writes(emulator, backend.registers.goal.address) if w.servo_id == knee.servo_id]
        bus = backend.stats()
    assert any(not w.accepted for w in knee_goals)  # it fired: goals were refused after the dropout
    assert knee_goals[-1].accepted and knee_state.torque_enabled and not knee_state.watchdog_fired
    assert bus.watchdog_lapses >= 1
    assert any("bus watchdog had fired" in w and "l_knee" in w for w in bus.warnings)


def test_a_servo_whose_watchdog_keeps_firing_after_re_arming_stops_the_robot_naming_it(default_robot) -> None:
    """Re-arming that does not hold (found fired at three checks running) is a servo that does not hear
    the host: a one-line error naming it, not a run on goals it refuses."""
    hardware = with_changes(DYNAMIXEL_FILE)
    robot = default_robot
    knee = servo_channels(hardware, DYNAMIXEL_FILE, robot)[robot.joint_index("l_knee")]
    emulator = emulator_for(hardware, DYNAMIXEL_FILE, robot, q_rad=robot.stance_rad)
    with emulator, connected_backend(emulator, hardware, DYNAMIXEL_FILE, robot) as backend:
        backend.write(robot.stance_rad)
        backend.torque_on()
        assert backend.arm_watchdog()

        def fire() -> None:  # as a servo that never hears the goals would have it, however often re-armed
            with emulator.lock:
                emulator.servo(knee.servo_id).set_value("bus_watchdog", 0xFF)

        behaviour = HoldAndAct(robot, from_tick(STALL_TICK, fire))
        loop = Loop(backend, behaviour, make_safety(robot, load_settings()), RATE_HZ)
        with pytest.raises(BusError, match=r"servo 4 \(l_knee.*fired at 3 checks in a row") as stopped:
            loop.run(None, stop_requested=lambda: False)
    assert "\n" not in str(stopped.value)

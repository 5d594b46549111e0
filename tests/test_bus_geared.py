"""A geared, linked and differential robot on a real bus: `run` (in its own process, as a user runs
it) through the Dynamixel SDK and a pty to the emulated servos coupled to MuJoCo. The robot stands,
and on the wire every servo goal is the transmission's image of the joint targets (2:1 knees, elbows
and neck tilt through their linkages, the waist's two servos pitch + yaw and pitch - yaw), never
outside its servo's range, and never a joint outside its limits. A run in which the host stopped
everything for longer than the servos' bus watchdog (bus_support.host_spoiled_run) is judged on the
wire and the limits, not on its stance, and says so in a warning."""

from __future__ import annotations

import math
import shutil
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest
from bus_support import (
    DYNAMIXEL_FILE,
    TEST_STATUS_TIMEOUT_MS,
    connected_backend,
    coupled_rig,
    emulator_for,
    host_spoiled_run,
    run_in_own_process,
    servo_channels,
    torque_off_at,
)

from robot_idle.app.hardware_factory import load_robot_for
from robot_idle.bus.bringup import Outcome
from robot_idle.bus.hardware_file import load_hardware
from robot_idle.cli import main
from robot_idle.emulator.start_hold import StartHold
from robot_idle.robot.model import RobotModel
from robot_idle.simulation.mujoco_backend import MujocoSim

pytestmark = pytest.mark.serial  # physics that must keep up with the wall clock: run alone (pyproject markers)

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "benchmarks"))
from hardware_for import hardware_for_robot  # noqa: E402

SECONDS = 10.0


@pytest.fixture(scope="module")
def geared(tmp_path_factory: pytest.TempPathFactory) -> Path:
    folder = tmp_path_factory.mktemp("geared")
    shutil.copy(REPO / "tests" / "data" / "robots" / "geared" / "robot.xml", folder / "robot.xml")
    assert main(["init", str(folder / "robot.xml")]) == 0
    return folder / "robot.yaml"


def _hardware(tmp_path: Path, geared: Path, **changes: dict) -> Path:
    base = {"bus": {"status_timeout_ms": TEST_STATUS_TIMEOUT_MS}, **changes}
    return hardware_for_robot(DYNAMIXEL_FILE, str(geared), tmp_path / "hardware.yaml", changes=base)


def test_a_geared_robot_has_a_hardware_file(tmp_path: Path, geared: Path) -> None:
    """Accepted, with each servo's range the transmission's image of the joint limits."""
    path = _hardware(tmp_path, geared)
    robot = RobotModel.load(geared)
    assert load_hardware(path, robot=robot)
    knee, tilt = robot.joint_index("knee_l"), robot.joint_index("neck_tilt")
    assert (robot.servo_lower_rad[knee], robot.servo_upper_rad[knee]) == pytest.approx((0.0, 4.4))
    assert (robot.servo_lower_rad[tilt], robot.servo_upper_rad[tilt]) == pytest.approx((-1.1, 1.5))
    assert main(["check", str(geared), "--hardware", str(path)]) == 0


def _goal_frames(log, channels) -> list[np.ndarray]:  # type: ignore[no-untyped-def]
    """Each Sync Write of goals as one vector of servo angles (servo radians), in joint order."""
    by_id = {ch.servo_id: ch for ch in channels}
    frames, current = [], {}
    for entry in log:
        ch = by_id[entry.servo_id]
        ticks = entry.register_value(ch.model, "goal_position")
        if ticks is None:
            continue
        low, high = ch.units.allowed_ticks()
        assert low <= ticks <= high, (ch.joint, ticks, low, high)  # never outside the servo's range
        if entry.servo_id in current:
            frames.append(current)
            current = {}
        current[entry.servo_id] = ch.units.ticks_to_rad(ticks)
    frames.append(current)
    return [np.array([f[ch.servo_id] for ch in channels]) for f in frames if len(f) == len(channels)]


def _ticks_frames(frames: list[np.ndarray], expected: np.ndarray, step: np.ndarray) -> list[np.ndarray]:
    """The wire frames that carried each tick's goals, in order. Between them only the watchdog's
    re-sends of the last goals may stand (the feeder's through a stalled tick, the check's after a
    re-arm), and those repeat the previous frame byte for byte.

    A tick's frame carries its goals exactly: the loop records the targets it sent, whole ticks, so
    their servo angles (``expected``) match to rounding, and half a tick (``step``) tells them from
    any other frame. A whole tick would not: with the goals moving a tick per tick, a re-send of tick
    k's goals passed for tick k + 1's frame, and the real one after it then matched neither tick
    k + 2 nor the frame before it."""
    matched: list[np.ndarray] = []
    previous = None
    for frame in frames:
        if len(matched) == len(expected):
            break
        if np.all(np.abs(frame - expected[len(matched)]) <= 0.5 * step):
            matched.append(frame)
        else:
            assert previous is not None and np.array_equal(frame, previous), (len(matched), frame, previous)
        previous = frame
    return matched


def test_a_re_send_after_a_re_arm_is_told_from_the_next_tick_s_goals(tmp_path: Path, geared: Path) -> None:
    """The knee's goal (a 2:1 gear) moves 1, 1 and 2 ticks a tick; the neck's watchdog fired (a stall
    the host did not see) when tick 1's goals go out, so the host's check re-arms it and re-sends them. On the wire: tick 0,
    tick 1, tick 1 again, tick 2, tick 3. The re-send is one tick from tick 2's goals, and the match
    must not take it for them; and a frame that is neither a tick's goals nor a re-send still fails it."""
    staged = _hardware(tmp_path, geared, bus={"status_timeout_ms": TEST_STATUS_TIMEOUT_MS, "watchdog_ms": 2000})
    hw = load_hardware(staged, robot=RobotModel.load(geared))
    robot = load_robot_for(hw, staged)
    t = robot.transmission
    channels = servo_channels(hw, staged, robot)
    knee, tilt = robot.joint_index("knee_l"), robot.joint_index("neck_tilt")
    step = np.array([ch.model.rad_per_tick for ch in channels])
    stance = t.servo_of(robot.stance_rad)
    targets = [t.joints_of(stance + np.where(np.arange(len(step)) == knee, n * step, 0.0)) for n in (0, 1, 2, 4)]
    with (
        emulator_for(hw, staged, robot, q_rad=robot.stance_rad) as bus,
        connected_backend(bus, hw, staged, robot) as backend,
    ):
        sent = [backend.write(targets[0])]
        backend.torque_on()
        assert backend.arm_watchdog()
        neck = channels[tilt]
        assert backend.read_value(neck.servo_id, neck.model.register("bus_watchdog")) == 100  # armed, heard
        with bus.lock:
            bus.servo(neck.servo_id).set_value("bus_watchdog", 0xFF)  # fired, as the servo's own clock says
        sent += [backend.write(q) for q in targets[1:]]
        backend.read_value(neck.servo_id, neck.model.register("bus_watchdog"))  # answered: the writes were handled
        log = bus.write_log()
        assert any("bus watchdog had fired" in w for w in backend.stats().warnings)  # re-armed, re-sent
    frames = _goal_frames(log, channels)
    expected = np.array([t.servo_of(q) for q in sent])
    assert len(frames) == len(expected) + 1  # the four ticks and the re-send
    assert np.array_equal(frames[2], frames[1])
    assert np.array(_ticks_frames(frames, expected, step)) == pytest.approx(expected, abs=1e-9)
    # Still refused: an older tick's goals, a tick's goals one tick off in another servo, a tick skipped.
    off = frames[1] + np.where(np.arange(len(step)) == robot.joint_index("hip_yaw_l"), step, 0.0)
    for wrong in (frames[:2] + [frames[0]] + frames[3:], frames[:2] + [off] + frames[3:], frames[:2] + frames[4:]):
        with pytest.raises(AssertionError):
            _ticks_frames(wrong, expected, step)


def test_run_stands_and_the_wire_carries_the_gear_mapping(tmp_path: Path, geared: Path) -> None:
    staged = _hardware(tmp_path, geared)
    hw = load_hardware(staged, robot=RobotModel.load(geared))
    robot = load_robot_for(hw, staged)
    sim = MujocoSim(robot)
    with coupled_rig(hw, staged, sim, StartHold.for_sim(sim)) as (bus, coupling, imu, world):
        path = _hardware(
            tmp_path,
            geared,
            imu={"kind": "witmotion", "port": imu.device_path, "max_age_s": 0.5},
            startup={"stance_move_s": 1.0},
            shutdown={"rest_move_s": 0.5},
        )
        record = tmp_path / "run.npz"
        said, status, report = run_in_own_process(
            path, bus.port, tmp_path / "r.json", "--seconds", str(SECONDS), "--record", str(record)
        )
        coupling.raise_if_failed()
        log = bus.write_log()
        off = torque_off_at(bus)
    truth = sim.truth()

    assert status == report["exit_status"] and status in (Outcome.COMPLETED, Outcome.FELL), said
    assert report["ticks"] > 0 and report["limit_violations"] == 0, said
    excuse = host_spoiled_run(report, coupling, hw)
    if excuse is not None:  # the host spoiled the run: the stance is not judged, and it says so
        warnings.warn(f"stance not judged: {excuse}", stacklevel=1)
    else:
        assert status == Outcome.COMPLETED, said
        assert report["seconds"] >= SECONDS - 0.5
        assert world.max_rad(until_wall_s=off) < math.radians(20.0)  # stood the whole run
        assert truth.trunk_pos_m[2] > 0.8 * sim.nominal_trunk_height_m

    channels = servo_channels(hw, path, robot)
    frames = _goal_frames(log, channels)
    t = robot.transmission
    for servo in frames:  # every goal the servos got puts every joint inside its limits
        q = t.joints_of(servo)
        assert np.all(q >= robot.lower_rad - 1e-9) and np.all(q <= robot.upper_rad + 1e-9)
    # The loop's targets as sent, in joint space, against the goals on the wire: the same ticks
    # as the gear mapping of each target (a servo's tick, 0.0015 rad, is the scale: see _ticks_frames).
    sent = np.load(record)["q_sent"]
    step = np.array([ch.model.rad_per_tick for ch in channels])
    expected = np.array([t.servo_of(q) for q in sent])
    first = next(i for i, f in enumerate(frames) if np.all(np.abs(f - expected[0]) <= 0.5 * step))
    wire = np.array(_ticks_frames(frames[first:], expected, step))
    assert wire.shape == expected.shape
    knee, pitch, yaw = (robot.joint_index(n) for n in ("knee_l", "waist_pitch", "waist_yaw"))
    assert wire[:, knee] == pytest.approx(2.0 * sent[:, knee], abs=step[knee])  # 2:1 knee
    assert wire[:, pitch] == pytest.approx(sent[:, pitch] + sent[:, yaw], abs=step[pitch])  # waist_a
    assert wire[:, yaw] == pytest.approx(sent[:, pitch] - sent[:, yaw], abs=step[yaw])  # waist_b
    tilt = robot.joint_index("neck_tilt")
    assert wire[:, tilt] == pytest.approx(2.0 * sent[:, tilt] - 0.1, abs=step[tilt])  # the neck's linkage
    assert float(np.ptp(sent[:, tilt])) > 0.05  # and the head moved through it

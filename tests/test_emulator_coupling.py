"""The emulated bus coupled to MuJoCo: the real SDK reads simulated joints and its goals move them."""

from __future__ import annotations

import math
import os
import subprocess
from collections.abc import Iterator
from pathlib import Path

import dynamixel_sdk as dxl
import numpy as np
import pytest
from bus_support import patient_sdks, wait_until

from robot_idle.bus.hardware_file import load_hardware
from robot_idle.emulator import BusEmulator
from robot_idle.emulator.coupling import JointLink, SimCoupling, links_from_hardware
from robot_idle.emulator.servo import EmulatedServo
from robot_idle.emulator.start_hold import StartHold
from robot_idle.errors import BackendError
from robot_idle.robot.model import RobotModel
from robot_idle.servos.units import EncoderSpec, JointUnits
from robot_idle.simulation.mujoco_backend import MujocoSim

pytestmark = pytest.mark.serial  # physics that must keep up with the wall clock: run alone (pyproject markers)

GOAL, PRESENT, TORQUE = 116, 132, 64
REPO_HARDWARE = Path(__file__).resolve().parents[1] / "hardware" / "default_dynamixel.yaml"


@pytest.fixture(autouse=True)
def patient_sdk(monkeypatch: pytest.MonkeyPatch) -> None:
    patient_sdks(monkeypatch, dxl)


@pytest.fixture
def coupled() -> Iterator[tuple[BusEmulator, MujocoSim, SimCoupling, list[JointLink]]]:
    hardware = load_hardware(REPO_HARDWARE)
    links = links_from_hardware(hardware)
    servos = [
        EmulatedServo(hardware.servo_model(link.joint), link.servo_id, baud_bps=hardware.bus.baud_bps) for link in links
    ]
    sim = MujocoSim(RobotModel.load("default"))
    with BusEmulator(servos) as bus:
        coupling = SimCoupling(bus, sim, links)
        with coupling:
            yield bus, sim, coupling, links


def sync_read_positions(port, ph, ids: list[int]) -> dict[int, int]:
    reader = dxl.GroupSyncRead(port, ph, PRESENT, 4)
    for servo_id in ids:
        reader.addParam(servo_id)
    assert reader.fastSyncRead() == dxl.COMM_SUCCESS
    return {servo_id: reader.getData(servo_id, PRESENT, 4) for servo_id in ids}


def test_servos_report_the_simulated_stance_and_goals_move_the_joints(coupled) -> None:
    bus, sim, coupling, links = coupled
    port = dxl.PortHandler(bus.port)
    assert port.openPort() and port.setBaudRate(1_000_000)
    ph = dxl.PacketHandler(2.0)
    try:
        ids = [link.servo_id for link in links]
        ticks = sync_read_positions(port, ph, ids)
        stance = sim.robot.stance_rad
        expected = coupling.joint_to_ticks(stance)
        got = np.array([ticks[i] for i in ids], dtype=float)
        assert np.max(np.abs(got - expected)) <= 30  # the stance, give or take settling

        for servo_id in ids:
            assert ph.write1ByteTxRx(port, servo_id, TORQUE, 1) == (dxl.COMM_SUCCESS, 0)
        head = next(link for link in links if link.joint == "head_pan")
        target_tick = ticks[head.servo_id] + 400  # about +0.6 rad of head pan
        assert ph.write4ByteTxRx(port, head.servo_id, GOAL, target_tick) == (dxl.COMM_SUCCESS, 0)
        head_index = sim.joint_names.index("head_pan")
        target_rad = float(coupling.ticks_to_joint(np.array([target_tick], dtype=float))[links.index(head)])

        wait_until(lambda: abs(coupling.latest().q_rad[head_index] - target_rad) < 0.05, timeout_s=10.0, poll_s=0.02)
        wait_until(
            lambda: abs(sync_read_positions(port, ph, [head.servo_id])[head.servo_id] - target_tick) < 35,
            timeout_s=10.0,
            poll_s=0.02,
        )
        assert coupling.stats().steps > 0 and coupling.running
    finally:
        port.closePort()


def test_unknown_joint_is_named() -> None:
    sim = MujocoSim(RobotModel.load("default"))
    with BusEmulator.with_models({1: "XL430-W250"}) as bus, pytest.raises(BackendError, match="tail"):
        SimCoupling(bus, sim, [JointLink("tail", 1)])


def test_unit_convention_matches_the_hardware_backends() -> None:
    sim = MujocoSim(RobotModel.load("default"))
    links = [JointLink("l_knee", 1, direction=-1, offset_rad=0.3), JointLink("head_pan", 2, 1, -0.2)]
    with BusEmulator.with_models({1: "XM430-W350", 2: "XL330-M288"}) as bus:
        coupling = SimCoupling(bus, sim, links)
        q = np.zeros(len(sim.joint_names))
        q[sim.joint_names.index("l_knee")] = 0.5
        q[sim.joint_names.index("head_pan")] = -0.4
        ticks = coupling.joint_to_ticks(q)
        for link, tick in zip(links, ticks):
            model = bus.servo(link.servo_id).model
            encoder = EncoderSpec(1.0 / model.rad_per_tick, model.centre_tick, 0, model.max_tick, None)
            units = JointUnits(encoder, link.direction, link.offset_rad, -3.0, 3.0)
            assert tick == pytest.approx(units.rad_to_ticks_exact(q[sim.joint_names.index(link.joint)]))
        assert coupling.ticks_to_joint(ticks) == pytest.approx([0.5, -0.4])


def _tilt_rad(coupling: SimCoupling) -> float:
    _w, x, y, _z = coupling.latest().imu.quat_wxyz
    return math.acos(max(-1.0, min(1.0, 1.0 - 2.0 * (x * x + y * y))))


@pytest.mark.parametrize("held", [True, False], ids=["held", "free"])
def test_the_start_hold_keeps_the_robot_up_until_its_servos_stand_it(held: bool) -> None:
    """Servos off, the free robot folds to the floor; the held one stays up on its stand (the IMU
    reads gravity, not a fall) until every servo has torque in the stance, and then stands alone."""
    hardware = load_hardware(REPO_HARDWARE)
    links = links_from_hardware(hardware)
    servos = [
        EmulatedServo(hardware.servo_model(link.joint), link.servo_id, baud_bps=hardware.bus.baud_bps) for link in links
    ]
    sim = MujocoSim(RobotModel.load("default"))
    hold = StartHold.for_sim(sim) if held else None
    with BusEmulator(servos) as bus, SimCoupling(bus, sim, links, hold=hold) as coupling:
        wait_until(lambda: coupling.stats().sim_time_s >= 2.0, timeout_s=60.0, poll_s=0.05)
        if not held:
            assert _tilt_rad(coupling) > math.radians(60.0)  # lying: what every run met before the hold
            return
        assert _tilt_rad(coupling) < 0.02 and coupling.released_s is None
        assert coupling.latest().imu.acc_m_s2[2] == pytest.approx(9.81, abs=0.3)  # carried, not falling
        port = dxl.PortHandler(bus.port)
        assert port.openPort() and port.setBaudRate(1_000_000)
        ph = dxl.PacketHandler(2.0)
        try:
            ids = [link.servo_id for link in links]
            for servo_id in ids[:-1]:
                assert ph.write1ByteTxRx(port, servo_id, TORQUE, 1) == (dxl.COMM_SUCCESS, 0)
            t_most = coupling.stats().sim_time_s
            wait_until(lambda: coupling.stats().sim_time_s >= t_most + 0.5, timeout_s=30.0, poll_s=0.02)
            assert coupling.released_s is None  # one servo still off: still held
            assert ph.write1ByteTxRx(port, ids[-1], TORQUE, 1) == (dxl.COMM_SUCCESS, 0)  # goal := the stance it holds
            wait_until(lambda: coupling.released_s is not None, timeout_s=30.0, poll_s=0.02)
            released = coupling.released_s
            assert released is not None
            wait_until(lambda: coupling.stats().sim_time_s >= released + 2.0, timeout_s=60.0, poll_s=0.05)
            assert _tilt_rad(coupling) < 0.1  # stands on its own servos
        finally:
            port.closePort()


def test_a_start_hold_that_cannot_let_go_says_which_joint_keeps_it() -> None:
    """Every servo on, one goal away from the stance: the robot stays held, and the hold says so once, naming the
    joint, rather than leave a run measuring a robot that hangs on its stand."""
    hardware = load_hardware(REPO_HARDWARE)
    links = links_from_hardware(hardware)
    servos = [
        EmulatedServo(hardware.servo_model(link.joint), link.servo_id, baud_bps=hardware.bus.baud_bps) for link in links
    ]
    sim = MujocoSim(RobotModel.load("default"))
    said: list[str] = []
    hold = StartHold.for_sim(sim, on_stuck=said.append)
    with BusEmulator(servos) as bus, SimCoupling(bus, sim, links, hold=hold) as coupling:
        port = dxl.PortHandler(bus.port)
        assert port.openPort() and port.setBaudRate(1_000_000)
        ph = dxl.PacketHandler(2.0)
        try:
            first = links[0].servo_id
            assert ph.write1ByteTxRx(port, first, TORQUE, 1) == (dxl.COMM_SUCCESS, 0)  # goal := where it is
            present, result, _ = ph.read4ByteTxRx(port, first, PRESENT)
            assert result == dxl.COMM_SUCCESS
            assert ph.write4ByteTxRx(port, first, GOAL, present + 200) == (dxl.COMM_SUCCESS, 0)  # 0.3 rad off
            for link in links[1:]:
                assert ph.write1ByteTxRx(port, link.servo_id, TORQUE, 1) == (dxl.COMM_SUCCESS, 0)
            wait_until(lambda: bool(said), timeout_s=60.0, poll_s=0.05)
            assert len(said) == 1 and links[0].joint in said[0] and "stays held" in said[0]
            assert coupling.released_s is None
            t_said = coupling.stats().sim_time_s
            wait_until(lambda: coupling.stats().sim_time_s >= t_said + 0.5, timeout_s=30.0, poll_s=0.02)
            assert len(said) == 1  # once
        finally:
            port.closePort()


def test_a_stop_of_the_whole_process_is_counted_as_a_host_stall() -> None:
    """The host stops this process (emulator, physics) for 0.3 s (SIGSTOP from outside): the coupling counts
    one stall of about that long, and its physics catches up after, as a real robot's world runs on."""
    hardware = load_hardware(REPO_HARDWARE)
    links = links_from_hardware(hardware)
    servos = [
        EmulatedServo(hardware.servo_model(link.joint), link.servo_id, baud_bps=hardware.bus.baud_bps) for link in links
    ]
    sim = MujocoSim(RobotModel.load("default"))
    with BusEmulator(servos) as bus, SimCoupling(bus, sim, links) as coupling:
        wait_until(lambda: coupling.stats().steps > 50, timeout_s=30.0, poll_s=0.02)
        subprocess.run(["sh", "-c", f"kill -STOP {os.getpid()}; sleep 0.3; kill -CONT {os.getpid()}"], check=True)
        stopped = coupling.stats().sim_time_s
        wait_until(lambda: coupling.stats().sim_time_s > stopped + 0.5, timeout_s=30.0, poll_s=0.02)
        stalls = coupling.stats().stalls
    assert stalls.count >= 1 and stalls.worst_s >= 0.25, stalls

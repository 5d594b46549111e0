"""``robot-idle identify`` through the coupled emulator: a MuJoCo robot whose servos differ on purpose
from the shipped model's stands in for the real one; the fit recovers its values."""

from __future__ import annotations

import contextlib
import os
import shutil
import subprocess
import threading
from collections.abc import Callable, Iterator
from pathlib import Path

import mujoco
import numpy as np
import pytest
import yaml
from bus_support import DYNAMIXEL_FILE, emulator_for, load_for_tests, patient_sdks, write_hardware

from robot_idle.app.identify import (
    AMPLITUDE_RAD,
    MIN_TORQUE_SHARE,
    PARAMS,
    SCALE_WARNING,
    HungReplay,
    JointRecord,
    ServoParams,
    excitation,
    fit_joint,
    hung_spec,
)
from robot_idle.cli import main
from robot_idle.emulator.coupling import SimCoupling, links_from_hardware
from robot_idle.robot.model import RobotModel
from robot_idle.simulation.mujoco_backend import MujocoSim, SimSettings

pytestmark = pytest.mark.serial  # physics that must keep up with the wall clock: run alone (pyproject markers)

pytest.importorskip("scipy")
dynamixel_sdk = pytest.importorskip("dynamixel_sdk")

SHIPPED = Path(__file__).resolve().parents[1] / "sim" / "default"
# The "real" servos: every class value off by a known factor.
FACTORS = {"kp": 1.3, "damping": 0.7, "armature": 1.4, "frictionloss": 2.0}
# The emulated physics at a quarter of real time: a shared machine cannot promise real time, and
# a lagging coupling (bursts of catch-up steps) would show the fit the machine's load, not the servos.
TIME_SCALE = 0.25
COUPLING_LATENCY_STEPS = 5  # 5 x 2 ms coupling steps between a goal reaching the servo and the physics


def _real_robot(tmp_path: Path) -> tuple[RobotModel, dict[str, dict[str, float]]]:
    """A copy of the default robot, hung, with its servo classes changed by FACTORS."""
    folder = tmp_path / "real"
    shutil.copytree(SHIPPED, folder)
    xml = folder / "humanoid.xml"
    text = xml.read_text(encoding="utf-8")
    classes = {"xm430": (21.1, 1.08, 0.045, 0.03), "xl430": (8.0, 0.6, 0.015, 0.03)}
    real = {}
    for name, (kp, damping, armature, friction) in classes.items():
        new = {
            "kp": kp * FACTORS["kp"],
            "damping": damping * FACTORS["damping"],
            "armature": armature * FACTORS["armature"],
            "frictionloss": friction * FACTORS["frictionloss"],
        }
        old_joint = f'<joint damping="{damping}" armature="{armature}" frictionloss="{friction}"/>'
        assert old_joint in text
        text = text.replace(
            old_joint,
            f'<joint damping="{new["damping"]:.6g}" armature="{new["armature"]:.6g}" frictionloss="{new["frictionloss"]:.6g}"/>',
        )
        old_kp = f'<position kp="{kp}"'
        assert old_kp in text
        text = text.replace(old_kp, f'<position kp="{new["kp"]:.6g}"')
        real[name] = new
    xml.write_text(text, encoding="utf-8")
    robot = RobotModel.load(folder / "robot.yaml")
    # On its stand: trunk welded, no contacts (as the fit's own model).
    xml.write_text(hung_spec(robot).to_xml(), encoding="utf-8")
    return RobotModel.load(folder / "robot.yaml"), real


def test_the_fit_recovers_servo_values_from_a_quantised_record(default_robot: RobotModel) -> None:
    """The fit alone, on a record with consistent time: the hung model with known, changed values
    drives the excitation, its angles quantised to encoder steps as the servos report them, the
    goals taking effect 12.3 ms after their writes (off the 2 ms physics grid)."""
    replay = HungReplay(default_robot, hung_spec(default_robot))
    dt = 0.01
    for name in ("l_knee", "head_tilt"):
        j = default_robot.joint_index(name)
        hold = default_robot.stance_rad.copy()
        signal = excitation(hold[j], default_robot.lower_rad[j], default_robot.upper_rad[j], AMPLITUDE_RAD, dt)
        goals = np.tile(hold, (len(signal), 1))
        goals[:, j] = signal
        t = np.arange(len(signal)) * dt
        true = ServoParams(*(replay.params(j).as_array() * [FACTORS[k] for k in PARAMS]))
        driven = JointRecord(name, t + 0.0005, goals, t, np.tile(hold, (len(t), 1)))
        q = replay.simulate(driven, j, true, 0.0123)
        measured = np.tile(hold, (len(t), 1))
        measured[:, j] = np.round(q / default_robot.encoder_step_rad[j]) * default_robot.encoder_step_rad[j]
        fit = fit_joint(replay, JointRecord(name, t + 0.0005, goals, t, measured), j, 0.01)
        assert fit.fitted.as_array() == pytest.approx(true.as_array(), rel=0.10), name
        assert fit.latency_s == pytest.approx(0.0123, rel=0.10)
        assert fit.rms_after_rad < 0.5 * fit.rms_before_rad


@contextlib.contextmanager
def _freeze_once(started: Callable[[], bool], after_s: float, freeze_s: float) -> Iterator[None]:
    """Once ``started()`` holds, ``after_s`` later, this process stopped for ``freeze_s`` (SIGSTOP from outside)."""
    done = threading.Event()

    def watch() -> None:
        while not done.wait(0.05):
            if started():
                done.wait(after_s)
                pid = os.getpid()
                subprocess.run(["sh", "-c", f"kill -STOP {pid}; sleep {freeze_s}; kill -CONT {pid}"], check=True)
                return

    watcher = threading.Thread(target=watch, daemon=True)
    watcher.start()
    try:
        yield
    finally:
        done.set()
        watcher.join(timeout=5 + freeze_s)


def test_identify_recovers_the_emulated_servos(tmp_path: Path, default_robot: RobotModel, monkeypatch, capsys) -> None:
    # The emulator, the coupled physics and the SDK share this process and two busy cores: the SDK's
    # own status timeout is made patient, as in the other emulator tests.
    patient_sdks(monkeypatch, dynamixel_sdk)
    real_robot, real = _real_robot(tmp_path)
    quick = {"startup": {"stance_move_s": 0.5, "max_speed_fraction": 1.0}, "shutdown": {"rest_move_s": 0.3}}
    hardware = write_hardware(tmp_path, DYNAMIXEL_FILE, **quick)
    hw = load_for_tests(DYNAMIXEL_FILE)
    sim = MujocoSim(real_robot, settings=SimSettings(command_latency_ticks=COUPLING_LATENCY_STEPS))
    out = tmp_path / "fit"
    # One joint of each servo class, each carrying a link's weight: the four values are then seen
    # absolutely, not only as ratios (a head's yaw, light and unloaded, shows ratios only; identify
    # reports that as the scale's uncertainty).
    joints = {"l_knee": "xm430", "head_tilt": "xl430"}
    ids = {name: hw.joints[name].id for name in joints}
    # The host freezes this whole process (emulator, physics and SDK alike) for three watchdog times
    # two seconds into the knee's excitation, as a paused VM or a swapping host does: the servos' watchdog
    # fires, the feeder or the loop re-arms it, and identify drops that record and excites the knee again.
    with (
        emulator_for(hw, DYNAMIXEL_FILE, default_robot, q_rad=sim.robot.joint_positions(sim.data)) as bus,
        SimCoupling(bus, sim, links_from_hardware(hw), real_time_factor=TIME_SCALE) as coupling,
        _freeze_once(lambda: bool(bus.logged_values(ids["l_knee"], "goal_pwm")), 2.0, 0.3),
    ):
        argv = ["identify", "--hardware", str(hardware), "--port", bus.port, "--joints", ",".join(joints)]
        argv += ["--time-scale", str(TIME_SCALE)]
        assert main([*argv, "--out", str(out)]) == 0
        coupling.raise_if_failed()
        pwm = {name: [v for _t, v in bus.logged_values(i, "goal_pwm")] for name, i in ids.items()}
        hip = [v for _t, v in bus.logged_values(hw.joints["l_hip_roll"].id, "goal_pwm")]
        goals = bus.logged_values(ids["l_knee"], "goal_position")
        first_low = bus.logged_values(ids["l_knee"], "goal_pwm")[0][0]
    said = capsys.readouterr().out
    assert "l_knee: the host stalled past the servos' bus watchdog (they paused); this record is dropped" in said
    # The robot hung with its servos' output held low: every servo's goal PWM written below its
    # 885 ceiling before the excitation (the knee's to what its steps need, with margin; a holding
    # hip's to the floor share) and the factory value written back after.
    ceiling = 885
    for name, values in {**pwm, "l_hip_roll": hip}.items():
        assert len(values) == 2 and values[0] < ceiling and values[1] == ceiling, (name, values)
    assert hip[0] == round(MIN_TORQUE_SHARE * ceiling)
    assert pwm["l_knee"][0] < 0.8 * ceiling
    assert sum(t < first_low for t, _v in goals) < sum(t > first_low for t, _v in goals)
    fitted = yaml.safe_load((out / "identified.yaml").read_text(encoding="utf-8"))
    for joint, servo_class in joints.items():
        for key in PARAMS:
            assert fitted[joint][key] == pytest.approx(real[servo_class][key], rel=0.10), (joint, key)
        # The goal reaches the physics 10 ms (5 coupling steps) after the servo's clock (its realtime tick,
        # on the simulation's time) stamped the read that followed the write.
        assert fitted[joint]["latency_s"] == pytest.approx(0.010, rel=0.10), joint
        assert fitted[joint]["scale_uncertainty"] < SCALE_WARNING, joint
        assert fitted[joint]["rms_after_rad"] < 0.5 * fitted[joint]["rms_before_rad"]
    # The fitted values are where the simulator takes them: on the joints and actuators of the MJCF copy.
    model = mujoco.MjModel.from_xml_path(str(out / "humanoid.xml"))
    knee = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, "l_knee")
    actuator = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, "l_knee")
    assert model.dof_damping[model.jnt_dofadr[knee]] == pytest.approx(fitted["l_knee"]["damping"], rel=1e-4)
    assert model.actuator_gainprm[actuator, 0] == pytest.approx(fitted["l_knee"]["kp"], rel=1e-4)
    assert np.isclose(model.actuator_biasprm[actuator, 1], -fitted["l_knee"]["kp"], rtol=1e-4)
    behaviour = yaml.safe_load((out / "behaviour.yaml").read_text(encoding="utf-8"))
    assert behaviour["sim"]["command_latency_ticks"] == 1  # ~10 ms at 100 Hz

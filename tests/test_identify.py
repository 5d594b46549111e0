"""``robot-idle identify`` through the coupled emulator: a MuJoCo robot whose servos differ on purpose
from the shipped model's stands in for the real one; the fit recovers its values."""

from __future__ import annotations

import shutil
from pathlib import Path

import mujoco
import numpy as np
import pytest
import yaml
from bus_support import DYNAMIXEL_FILE, emulator_for, load_for_tests, write_hardware

from robot_idle.app.identify import PARAMS, HungReplay, JointRecord, ServoParams, excitation, fit_joint, hung_spec
from robot_idle.cli import main
from robot_idle.emulator.coupling import SimCoupling, links_from_hardware
from robot_idle.robot.model import RobotModel
from robot_idle.simulation.mujoco_backend import MujocoSim, SimSettings

pytest.importorskip("scipy")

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
    drives the excitation, its angles quantised to encoder steps as the servos report them."""
    replay = HungReplay(default_robot, hung_spec(default_robot))
    dt = 0.01
    for name in ("l_knee", "head_pan"):
        j = default_robot.joint_index(name)
        hold = default_robot.stance_rad.copy()
        signal = excitation(hold[j], default_robot.lower_rad[j], default_robot.upper_rad[j], 0.1, dt)
        goals = np.tile(hold, (len(signal), 1))
        goals[:, j] = signal
        t = np.arange(len(signal)) * dt
        true = ServoParams(*(replay.params(j).as_array() * [FACTORS[k] for k in PARAMS]))
        driven = JointRecord(name, t + 0.0005, goals, t, np.tile(hold, (len(t), 1)))
        q = replay.simulate(driven, j, true, 0.012)
        measured = np.tile(hold, (len(t), 1))
        measured[:, j] = np.round(q / default_robot.encoder_step_rad[j]) * default_robot.encoder_step_rad[j]
        fit = fit_joint(replay, JointRecord(name, t + 0.0005, goals, t, measured), j, 0.01)
        assert fit.fitted.as_array() == pytest.approx(true.as_array(), rel=0.10), name
        assert fit.latency_s == pytest.approx(0.012, abs=0.0021)
        assert fit.rms_after_rad < 0.5 * fit.rms_before_rad


def test_identify_recovers_the_emulated_servos(tmp_path: Path, default_robot: RobotModel) -> None:
    real_robot, real = _real_robot(tmp_path)
    quick = {"startup": {"stance_move_s": 0.5, "max_speed_fraction": 1.0}, "shutdown": {"rest_move_s": 0.3}}
    hardware = write_hardware(tmp_path, DYNAMIXEL_FILE, **quick)
    hw = load_for_tests(DYNAMIXEL_FILE)
    sim = MujocoSim(real_robot, settings=SimSettings(command_latency_ticks=COUPLING_LATENCY_STEPS))
    out = tmp_path / "fit"
    joints = {"l_knee": "xm430", "head_pan": "xl430"}
    with (
        emulator_for(hw, DYNAMIXEL_FILE, default_robot, q_rad=sim.robot.joint_positions(sim.data)) as bus,
        SimCoupling(bus, sim, links_from_hardware(hw), real_time_factor=TIME_SCALE) as coupling,
    ):
        argv = ["identify", "--hardware", str(hardware), "--port", bus.port, "--joints", ",".join(joints)]
        argv += ["--time-scale", str(TIME_SCALE)]
        assert main([*argv, "--out", str(out)]) == 0
        coupling.raise_if_failed()
    fitted = yaml.safe_load((out / "identified.yaml").read_text(encoding="utf-8"))
    for joint, servo_class in joints.items():
        # 10 % holds for a record with consistent time (test_the_fit_recovers_...); through the pty and a
        # coupling that lags on a loaded machine (bursts of catch-up steps), 20 % for the stiffness and
        # inertia terms. Friction loss (a deadband of about one encoder step) came out 0.5-66 % off in
        # runs here: only that it moved from the model's value toward the emulated one is asserted.
        for key in ("kp", "damping", "armature"):
            assert fitted[joint][key] == pytest.approx(real[servo_class][key], rel=0.20), (joint, key)
        assert fitted[joint]["frictionloss"] > 1.3 * 0.03, joint
        # The goal reaches the physics 10 ms after the coupling takes it; the bus adds its delay, and the
        # positions read are up to a read's duration older than their stamps, which takes some off.
        assert 0.004 <= fitted[joint]["latency_s"] <= 0.02
        assert fitted[joint]["rms_after_rad"] < 0.5 * fitted[joint]["rms_before_rad"]
    # The fitted values are where the simulator takes them: on the joints and actuators of the MJCF copy.
    model = mujoco.MjModel.from_xml_path(str(out / "humanoid.xml"))
    knee = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, "l_knee")
    actuator = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, "l_knee")
    assert model.dof_damping[model.jnt_dofadr[knee]] == pytest.approx(fitted["l_knee"]["damping"], rel=1e-4)
    assert model.actuator_gainprm[actuator, 0] == pytest.approx(fitted["l_knee"]["kp"], rel=1e-4)
    assert np.isclose(model.actuator_biasprm[actuator, 1], -fitted["l_knee"]["kp"], rtol=1e-4)
    behaviour = yaml.safe_load((out / "behaviour.yaml").read_text(encoding="utf-8"))
    assert behaviour["sim"]["command_latency_ticks"] == 1  # ~10-20 ms at 100 Hz

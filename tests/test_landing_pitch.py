"""The swing sole led toe down through its descent on legs slow for their pendulum (landing_pitch.py), in MuJoCo.

On sim/tall at 0.25 m/s (seed 0, main 28ce7e7) the hip and knee servos trailed the ankle's and the sole came down
toe up by 4.0 degrees (median), heel first, and the robot turned about that heel in yaw as the sole rolled flat: 5.8
mm of slip (median) per loaded phase. Led toe down, it comes down within about 2 degrees of level (measured 1.8
median, 3.0 mm per phase). sim/default's leg servos are fast enough: no lead, its gait is as before.
"""

from __future__ import annotations

import math

import numpy as np

from robot_idle.app.simulate import SimOptions, run_simulation
from robot_idle.app.walk_command import ConstantCommand
from robot_idle.geometry.side import Side
from robot_idle.pipeline.control.footsteps import WalkCommand
from robot_idle.pipeline.control.landing_pitch import descent_share, landing_pitch_rad, pitched_down
from robot_idle.runtime.loop import TickRecord
from robot_idle.simulation.gait_probe import LOADED_FRACTION
from robot_idle.simulation.mujoco_backend import MujocoSim

UNLOADED_BEFORE_TICKS = 5  # a landing: loaded after at least this many ticks in the air (not a stance re-loading)


class _Landings:
    """Each sole's true pitch (degrees, + toe down) at the first loaded tick of each landing."""

    def __init__(self) -> None:
        self.sim: MujocoSim | None = None
        self.behaviour: object | None = None
        self.pitches: list[tuple[float, float]] = []  # (t, pitch deg)
        self._up: dict[Side, int] = {side: 0 for side in Side}

    def ready(self, sim: MujocoSim) -> None:
        self.sim = sim

    def got(self, behaviour: object) -> None:
        self.behaviour = behaviour

    def on_tick(self, tick: TickRecord) -> None:
        sim = self.sim
        assert sim is not None
        truth = sim.truth()
        loaded = LOADED_FRACTION * sim.robot_mass_kg * 9.81
        for side in Side:
            if truth.foot_normal_force_n[side] < loaded:
                self._up[side] += 1
                continue
            if self._up[side] >= UNLOADED_BEFORE_TICKS:
                rot = sim.robot.feet[side].frame.pose(sim.data)[1]
                self.pitches.append((truth.t_s, math.degrees(math.asin(max(-1.0, min(1.0, -float(rot[2, 0])))))))
            self._up[side] = 0


def _walk(robot: str, vx: float, seconds: float, seed: int) -> tuple[bool, _Landings]:
    watch = _Landings()
    out = run_simulation(
        SimOptions(robot=robot, seconds=seconds, seed=seed, walk=ConstantCommand(WalkCommand(vx), start_s=1.0)),
        extra_observers=(watch,),
        on_sim_ready=watch.ready,
        on_behaviour=watch.got,
    )
    return out.report.fell, watch


def test_the_lead_is_the_setting_times_the_forward_shape_and_the_servos_shortfall() -> None:
    assert landing_pitch_rad(0.16, 1.0, 1.0) == 0.0  # legs fast enough: none
    assert landing_pitch_rad(0.16, 0.0, 0.5) == 0.0  # below the forward swing shape: none
    assert math.isclose(landing_pitch_rad(0.16, 1.0, 0.614), 0.16 * 0.386)
    assert landing_pitch_rad(0.16, 2.0, -1.0) == 0.16  # shares clamped to 0..1
    assert descent_share(0.5, 0.75) == 0.0 and descent_share(1.0, 0.75) == 1.0
    assert 0.0 < descent_share(0.85, 0.75) < 1.0
    eye = np.eye(3)
    from robot_idle.geometry.pose import Pose

    goal = Pose(np.zeros(3), eye)
    assert pitched_down(goal, 0.0) is goal
    down = pitched_down(goal, 0.1).rot
    assert math.isclose(-down[2, 0], math.sin(0.1))  # the toe (x axis) points down


def test_slow_legs_set_the_sole_down_nearly_level_walking_0_25_m_s() -> None:
    fell, landings = _walk("tall", 0.25, 6.5, seed=0)
    assert not fell
    controller = getattr(getattr(landings.behaviour, "controller", None), "walk", None)
    assert controller is not None and 0.05 < controller.landing_toe_down_rad() < 0.08  # 0.062 rad at 0.25 m/s
    steady = [p for t, p in landings.pitches if t > 3.5]
    # About one landing a step (0.36-0.37 s) in the 3 s after 3.5 s: 8 at f07d72c's steps, each then counted twice
    # as the sole came down, lifted again and landed (16); with the stance yaw hold (58aa161) it lands once (9).
    assert len(steady) >= 7
    # Without the lead: -4.0 degrees (median, toe up; seed 0, 28ce7e7). With it: -1.8.
    assert np.median(steady) > -3.0


def test_slow_legs_walk_a_seed_that_fell_without_the_lead() -> None:
    # sim/tall at 0.25 m/s, seed 2, fell at 7.65 s without the lead (main 28ce7e7: the stance sole rolled onto its
    # heel step by step and the body stalled behind it). Over seeds 0-15 the falls are as many with the lead (2 of
    # 16) as without it: this is one seed, a floor, not the fall rate (docs/walking.md).
    fell, _landings = _walk("tall", 0.25, 10.0, seed=2)
    assert not fell


def test_fast_legs_get_no_lead() -> None:
    _fell, landings = _walk("default", 0.3, 1.5, seed=0)
    controller = getattr(getattr(landings.behaviour, "controller", None), "walk", None)
    assert controller is not None and controller.landing_toe_down_rad() == 0.0

"""The sideways two-step recovery on the tall robot, inside the band where it fell (MuJoCo, as configs/behaviour.yaml
ships it). At 90 deg, 3.2 and 3.3 N s fell after two steps at 50658af: the rebound off the wide first step rolled the
body onto that sole's outer edge, the roll lifted the loaded foot, and the second step put that foot in under the
returning body (docs/history/balance.md, Sideways on the tall robot). Regression floors, not the benchmark (benchmarks/push.py).
"""

from __future__ import annotations

import numpy as np
import pytest
from push_support import calm_push

from robot_idle.app.simulate import SimOptions, run_simulation
from robot_idle.geometry.side import Side
from robot_idle.robot.model import RobotModel
from robot_idle.runtime.loop import TickRecord
from robot_idle.simulation.mujoco_backend import MujocoSim, Push

ROBOT = "tall"
DIRECTION_DEG = 90.0
STOOD_AFTER_S = 3.0  # the soles hold from here on (the push at 1 s)
SLIP_LIMIT_MM = 2.0  # measured 1.5 (3.2 N s) and 1.3 mm (3.3 N s) at 514d1c2
SLIP_AFTER_LIMIT_MM = 3.0  # the figure


class _Feet:
    def __init__(self) -> None:
        self.sim: MujocoSim | None = None
        self.after: list[dict[Side, np.ndarray]] = []

    def on_tick(self, tick: TickRecord) -> None:
        assert self.sim is not None
        truth = self.sim.truth()
        if truth.t_s >= STOOD_AFTER_S:
            self.after.append({side: p[:2].copy() for side, p in truth.foot_pos_m.items()})


@pytest.mark.parametrize("impulse_ns", [3.2, 3.3])
def test_a_sideways_push_in_the_two_step_band_is_caught(impulse_ns: float) -> None:
    feet = _Feet()
    outcome = run_simulation(
        SimOptions(robot=ROBOT, seconds=4.0, seed=1, mood="calm", pushes=(Push(1.0, DIRECTION_DEG, impulse_ns),)),
        extra_observers=(feet,),
        on_sim_ready=lambda sim: setattr(feet, "sim", sim),
    )
    r = outcome.report
    assert not r.fell and r.extra["balance"]["fall_detected_s"] is None, f"fell at {impulse_ns} N s"
    assert r.limit_violations == 0 and r.nan_events == 0
    truth = outcome.sim.truth()
    assert float(np.linalg.norm(truth.com_vel_m_s[:2])) < 0.02 and truth.trunk_tilt_rad < 0.15, "not standing still"
    steps = r.extra["balance"]["step_records"]
    # The free (right) foot goes first, out against the push, and really travels.
    assert steps and steps[0]["swing"] == "right"
    assert float(np.array(steps[0]["landed_m"])[1] - np.array(steps[0]["start_m"])[1]) < -0.015
    # The soles end side by side, not one on the other (the simulator has no leg self-collision).
    end = feet.after[-1]
    sole_width = RobotModel.load(ROBOT).feet[Side.LEFT].width_m
    assert abs(float(end[Side.LEFT][1] - end[Side.RIGHT][1])) > sole_width
    slip = max(float(np.linalg.norm(f[s] - feet.after[0][s])) for f in feet.after for s in f)
    assert 1000.0 * slip < SLIP_LIMIT_MM


@pytest.mark.parametrize("direction_deg", [90.0, 270.0])
def test_the_soles_hold_after_a_two_step_recovery_at_the_envelope(direction_deg: float) -> None:
    """3.4 N s, the sideways envelope: two steps, then the soles hold. At 698041e they slid 3.3 (90 deg) and 4.0 mm
    (270 deg): the second step's swing foot, placed for the pelvis command and not the body, ran past its aim and was
    pulled back, and the wide sole slid under the turned-round swing leg. 2.35 and 1.9 mm at 514d1c2, with the swing
    target taken from the measured body and the second step's weight shift stopped at the body (docs/balance.md).
    Kept at the issue's 3 mm: this figure moves by a millimetre with a push 0.001 N s stronger."""
    outcome, watch = calm_push(ROBOT, direction_deg, 3.4)
    r = outcome.report
    assert not r.fell and r.extra["balance"]["fall_detected_s"] is None
    assert len(r.extra["balance"]["step_records"]) == 2
    assert 1000.0 * watch.slip_m < SLIP_AFTER_LIMIT_MM

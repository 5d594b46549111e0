"""A forward step's swing foot clears the ground while the body tips over the stance toe (MuJoCo, the default robot).

Pushed forward just past where it stood before (1.175 N s, 0.1 s trunk push, calm), the body tips about 0.25 rad
over the stance sole's front corner during the swing and the lagging swing leg followed it, toe down: the toe struck
the ground mid-swing (up to 30 N), the foot stopped short, and the drag turned the stance 0.3 rad on its corner
(docs/history/balance.md, "Forward and forward-diagonal edges"). ``step.toe_lead`` pitches the swing sole toe up beyond level
against that tilt. Ground truth: the swing sole's contact force and the stance sole's yaw."""

from __future__ import annotations

import math

import numpy as np

from robot_idle.app.simulate import SimOptions, run_simulation
from robot_idle.pipeline.control.balance import BalanceController
from robot_idle.pipeline.control.stepping import StepPhase
from robot_idle.runtime.loop import TickRecord
from robot_idle.simulation.mujoco_backend import MujocoSim, Push

FORWARD_NS = 1.175
MID_SWING_FROM = 0.3  # of the swing: the lift-off's own contact has ended
LANDING_S = 0.03  # and before the landing, which the controller records a tick or two after the sole is down
LOADED_N = 2.0
MAX_STANCE_TURN_RAD = 0.1  # 0.32 rad with the toe stubbed, 0.04 without


class _Swing:
    def __init__(self) -> None:
        self.sim: MujocoSim | None = None
        self.behaviour = None
        self.rows: list[tuple[float, bool, float, float]] = []  # t, swinging, swing sole load, stance sole yaw

    def on_tick(self, tick: TickRecord) -> None:
        assert self.sim is not None and self.behaviour is not None
        controller = self.behaviour.controller
        assert isinstance(controller, BalanceController)
        status = controller.machine.status
        truth = self.sim.truth()
        _, rot = self.sim.robot.feet[status.stance].frame.pose(self.sim.data)
        yaw = math.atan2(float(rot[1, 0]), float(rot[0, 0]))
        swinging = status.phase is StepPhase.SWING
        self.rows.append((truth.t_s, swinging, float(truth.foot_normal_force_n[status.stance.other]), yaw))


def test_the_swing_toe_does_not_strike_the_ground_in_a_forward_step() -> None:
    trace = _Swing()
    outcome = run_simulation(
        SimOptions(robot="default", seconds=4.0, seed=1, mood="calm", pushes=(Push(1.0, 0.0, FORWARD_NS),)),
        extra_observers=(trace,),
        on_sim_ready=lambda sim: setattr(trace, "sim", sim),
        on_behaviour=lambda behaviour: setattr(trace, "behaviour", behaviour),
    )
    report = outcome.report
    steps = report.extra["balance"]["step_records"]
    assert len(steps) >= 1
    first = steps[0]
    lift, touchdown = float(first["lift_s"]), float(first["touchdown_s"])
    mid = [r for r in trace.rows if r[1] and lift + MID_SWING_FROM * (touchdown - lift) <= r[0] < touchdown - LANDING_S]
    assert mid, "no swing recorded"
    load = max(r[2] for r in mid)
    assert load < LOADED_N, f"the swing sole carried {load:.1f} N mid-swing (its toe struck the ground)"
    yaw0 = next(r[3] for r in trace.rows if r[0] >= lift)
    turn = max(abs(r[3] - yaw0) for r in trace.rows if lift <= r[0] <= touchdown)
    assert turn < MAX_STANCE_TURN_RAD, f"the stance sole turned {turn:.2f} rad during the swing"
    # The step went forward in the world (the truth, not the controller's record).
    assert float(np.array(first["landed_m"])[0] - np.array(first["start_m"])[0]) > 0.05

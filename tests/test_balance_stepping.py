"""The balance behaviour in MuJoCo: a corrective step where standing still falls, none where it is not needed."""

from __future__ import annotations

import numpy as np

from robot_idle.app.simulate import SimOptions, run_simulation
from robot_idle.pipeline.control.balance import BalanceController
from robot_idle.pipeline.control.output import Phase
from robot_idle.pipeline.control.stepping import StepPhase
from robot_idle.runtime.loop import TickRecord
from robot_idle.simulation.mujoco_backend import Push

# Measured on the default robot (0.1 s trunk push, backward): hold and alive fall from about
# 0.8 N s; balance survives 0.85 with one step (and falls from about 0.9).
BACKWARD_DEG = 180.0
BEYOND_HOLD_NS = 0.85
# Measured after the step (0.85 N s back): 4.3-10.9 mm over gesture seeds 0-5, depending on the
# gesture phase when the push lands; 15.2 mm before the gated descent. The touchdown still rolls
# the robot about a heel corner, so this is a regression bound, not the 2 mm quiet stance holds.
STEP_SLIP_LIMIT_MM = 12.0


class _Phases:
    """Records the balance controller's phase and output each tick."""

    def __init__(self) -> None:
        self.sim = None
        self.behaviour = None
        self.phases: list[StepPhase] = []
        self.single_support: list[bool] = []
        self.swing_lift_m: list[float] = []

    def on_tick(self, tick: TickRecord) -> None:
        controller = self.behaviour.controller
        assert isinstance(controller, BalanceController)
        out = self.behaviour.last.controller
        self.phases.append(controller.phase)
        self.single_support.append(out.phase is Phase.SINGLE_SUPPORT)
        self.swing_lift_m.append(float(out.swing_foot.pos_m[2]))


def _run(seconds: float, pushes: tuple[Push, ...], mood: str | None = None, seed: int = 1) -> tuple:
    import robot_idle.app.simulate as simulate

    trace = _Phases()
    original = simulate.make_behaviour

    def capture(*args, **kwargs):  # keep a handle on the behaviour the run builds
        behaviour = original(*args, **kwargs)
        trace.behaviour = behaviour
        return behaviour

    simulate.make_behaviour = capture
    try:
        outcome = run_simulation(
            SimOptions(seconds=seconds, behaviour="alive", seed=seed, mood=mood, pushes=pushes),
            extra_observers=(trace,),
        )
    finally:
        simulate.make_behaviour = original
    return outcome, trace


def test_hold_and_no_step_fall_where_the_default_steps_and_stands() -> None:
    push = (Push(1.0, BACKWARD_DEG, BEYOND_HOLD_NS),)
    out = run_simulation(SimOptions(seconds=4.0, behaviour="hold", seed=1, pushes=push))
    assert out.report.fell, f"hold was expected to fall at {BEYOND_HOLD_NS} N s"
    no_step = run_simulation(SimOptions(seconds=4.0, seed=1, pushes=push, strategies=(("step", False),)))
    assert no_step.report.fell and no_step.report.extra["balance"]["steps"] == 0, "--no-step stepped or stood"
    outcome, trace = _run(4.0, push)
    r = outcome.report
    assert not r.fell
    assert r.limit_violations == 0 and r.nan_events == 0
    controller = trace.behaviour.controller
    assert 1 <= controller.steps_taken <= 2
    # A real step: single support with the foot off the ground, then weight transfer.
    assert any(trace.single_support)
    assert max(trace.swing_lift_m) > 0.01
    assert StepPhase.TRANSFER in trace.phases
    # Back to quiet double stance: the last second is all STAND, the body at rest.
    last_s = int(1.0 / 0.01)
    assert all(p is StepPhase.STAND for p in trace.phases[-last_s:])
    truth = outcome.sim.truth()
    assert np.linalg.norm(truth.com_vel_m_s[:2]) < 0.02
    assert truth.trunk_tilt_rad < 0.1
    # The swing foot moved backward: the landed stance is staggered.
    feet = controller.feet
    assert min(f.pos_m[0] for f in feet.values()) < -0.02
    # No loaded sole slides far (it was 15 mm when the foot came down while still travelling).
    assert r.max_stance_slip_mm < STEP_SLIP_LIMIT_MM


def test_no_step_in_quiet_stance_with_gestures() -> None:
    outcome, trace = _run(20.0, (), mood="nervous", seed=4)
    assert not outcome.report.fell
    assert trace.behaviour.controller.steps_taken == 0
    assert not any(trace.single_support)
    assert outcome.report.max_stance_slip_mm < 2.0
    assert outcome.report.limit_violations == 0


def test_no_step_under_a_small_push() -> None:
    for direction in (0.0, 90.0, 180.0):
        outcome, trace = _run(3.0, (Push(1.0, direction, 0.5),))
        assert not outcome.report.fell
        assert trace.behaviour.controller.steps_taken == 0, f"stepped under a small push at {direction} deg"

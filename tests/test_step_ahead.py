"""The step straight ahead's own gain and toe lead are gated to pushes straight ahead (MuJoCo, the default robot).

``step.ahead_step_gain`` / ``ahead_toe_lead`` apply where the capture point at lift-off is ahead of the stance toe and,
seen from between the feet, within the stance sole's diagonal of straight ahead; a forward-diagonal push keeps
``step_gain`` and ``toe_lead``, which its one-step edge needs (docs/history/balance.md, "The step straight ahead"). Recorded
from the controller at each lift-off of a real recovery, and checked against the landed step in the world."""

from __future__ import annotations

import numpy as np
import pytest

from robot_idle.app.simulate import SimOptions, run_simulation
from robot_idle.pipeline.control.balance import BalanceController
from robot_idle.pipeline.control.stepping import StepPhase
from robot_idle.runtime.loop import TickRecord
from robot_idle.simulation.mujoco_backend import Push


class _Lifts:
    def __init__(self) -> None:
        self.behaviour = None
        self.ahead: list[bool] = []  # the gate at each lift-off
        self._swinging = False

    def on_tick(self, tick: TickRecord) -> None:
        assert self.behaviour is not None
        controller = self.behaviour.controller
        assert isinstance(controller, BalanceController)
        swinging = controller.machine.status.phase is StepPhase.SWING
        if swinging and not self._swinging:
            self.ahead.append(controller.stepping_ahead)
        self._swinging = swinging


# Inside the stepping envelope, beyond what the stance rides out without a step.
@pytest.mark.parametrize(("direction", "impulse", "ahead"), [(0.0, 1.1, True), (45.0, 1.5, False), (315.0, 1.5, False)])
def test_only_a_push_straight_ahead_takes_the_step_ahead(direction: float, impulse: float, ahead: bool) -> None:
    lifts = _Lifts()
    outcome = run_simulation(
        SimOptions(robot="default", seconds=3.0, seed=1, mood="calm", pushes=(Push(1.0, direction, impulse),)),
        extra_observers=(lifts,),
        on_behaviour=lambda behaviour: setattr(lifts, "behaviour", behaviour),
    )
    assert not outcome.report.fell
    assert lifts.ahead, "no step taken"
    assert lifts.ahead[0] is ahead
    first = outcome.report.extra["balance"]["step_records"][0]
    travel = np.array(first["landed_m"]) - np.array(first["start_m"])
    assert float(travel[0]) > 0.03  # a forward step in both cases

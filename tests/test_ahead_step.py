"""The step straight ahead's longer reach and its stand on the new stance (``step.ahead_max_forward_legs`` and
``step.ahead_transfer_pendulum_times`` in balance.py).

Pushed straight forward at 1.22 N s (1.21 x hold's 1.0092), the default robot fell on seeds 1-4 at 0bc94ae: its step
landed on the 0.45-leg limit with the capture point past the new toe, or the next step lifted while the body still
rocked on the new foot and stepped it back under the rebound (docs/balance.md, "The forward edge"). With the step
straight ahead reaching 0.55 leg and the robot standing 6 / omega on the new stance before another step, all four
stand. Real MuJoCo; the same survival test as benchmarks/push.py (no fall, quiet 3 s after the push)."""

from __future__ import annotations

import numpy as np
import pytest

from robot_idle.app.simulate import SimOptions, run_simulation
from robot_idle.pipeline.control.balance import BalanceController
from robot_idle.simulation.mujoco_backend import Push

PUSH_AT_S = 1.0


class _Controller:
    def __init__(self) -> None:
        self.controller: BalanceController | None = None


@pytest.mark.parametrize("seed", [1, 2, 3, 4])
def test_a_forward_push_past_the_old_edge_stands(seed: int) -> None:
    seen = _Controller()

    def keep(behaviour: object) -> None:
        controller = getattr(behaviour, "controller", None)
        assert isinstance(controller, BalanceController)
        seen.controller = controller

    outcome = run_simulation(
        SimOptions(
            robot="default", seconds=PUSH_AT_S + 3.0, seed=seed, mood="calm", pushes=(Push(PUSH_AT_S, 0.0, 1.22),)
        ),
        on_behaviour=keep,
    )
    assert not outcome.report.fell
    truth = outcome.sim.truth()
    assert float(np.linalg.norm(truth.com_vel_m_s[:2])) < 0.02 and truth.trunk_tilt_rad < 0.15  # back to quiet stance
    controller = seen.controller
    assert controller is not None and controller.steps, "no step taken"
    first = controller.steps[0]
    assert float((first.landed_m - first.start_m)[0]) > 0.5 * controller.scale.max_forward_m  # a step forward

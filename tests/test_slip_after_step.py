"""After a diagonal recovery step on sim/tall, the soles hold once the weight has settled.

Pushed diagonally forward (3.3 N s, 0.1 s, calm), the tall robot steps and stands staggered; as the
weight settles, 1.5-1.7 s after the push, a foot set down pitched (on its heel) became the IK's base and
its own tilt was taken for the body rolling onto the soles' edges: the untip term sent the CoM half a
sole length toward the soles' middle in one tick, and the foot it came onto slid 9.5-9.9 mm (eea02c9).
The untip now counts the smaller of the two loaded soles' tilts and comes in with it, not at a threshold.
"""

from __future__ import annotations

import numpy as np
import pytest

from robot_idle.app.simulate import SimOptions, run_simulation
from robot_idle.geometry.side import Side
from robot_idle.runtime.loop import TickRecord
from robot_idle.simulation.mujoco_backend import MujocoSim, Push

PUSH_AT_S = 1.0
SETTLED_AFTER_S = 1.5  # as benchmarks/push.py's "slip after"
LOAD_FRACTION = 0.15


class _SlipAfter:
    """Ground truth: how far a loaded sole moves, from SETTLED_AFTER_S after the push on."""

    def __init__(self) -> None:
        self.sim: MujocoSim | None = None
        self.anchors: dict[Side, np.ndarray] = {}
        self.slip_m = 0.0

    def on_tick(self, tick: TickRecord) -> None:
        if self.sim is None or tick.t_s < PUSH_AT_S + SETTLED_AFTER_S:
            return
        truth = self.sim.truth()
        for side in Side:
            xy = truth.foot_pos_m[side][:2]
            if truth.foot_normal_force_n[side] < LOAD_FRACTION * self.sim.robot_mass_kg * 9.81:
                self.anchors.pop(side, None)
            elif side not in self.anchors:
                self.anchors[side] = xy.copy()
            else:
                self.slip_m = max(self.slip_m, float(np.linalg.norm(xy - self.anchors[side])))


@pytest.mark.parametrize("direction_deg", [45.0, 315.0])
def test_soles_hold_after_a_diagonal_step(direction_deg: float) -> None:
    watch = _SlipAfter()
    outcome = run_simulation(
        SimOptions(robot="tall", seconds=4.0, seed=1, mood="calm", pushes=(Push(PUSH_AT_S, direction_deg, 3.3),)),
        extra_observers=(watch,),
        on_sim_ready=lambda sim: setattr(watch, "sim", sim),
    )
    balance = outcome.report.extra["balance"]
    assert not outcome.report.fell and balance["steps"] >= 1
    assert 1000.0 * watch.slip_m < 3.0  # 9.5 (45 deg) and 9.9 mm (315 deg) at eea02c9

"""The step straight ahead's stance lean (robot_idle/pipeline/control/ahead_step.py), with real MuJoCo pushes.

Pushed straight forward just past 1.2 x hold's 1.0092 N s, the default robot fell on each of these seeds without the
lean (``step.ahead_stance_lean: 0``, the code before it): the stance sole rolled over its toe during the step straight
ahead, and the capture point ran past the new toe, or the body rocked back sideways over the hanging rear foot. With
the lean they stand. sim/tall at 2.70 N s forward (1.19 x its hold) stands on seeds 1-3 with the lean ramped in over
the swing and fell on all three with it on from lift-off (its swing toe struck the ground half way). The same
survival test as benchmarks/push.py: no fall, quiet 3 s after the push."""

from __future__ import annotations

import numpy as np
import pytest

from robot_idle.app.simulate import SimOptions, run_simulation
from robot_idle.pipeline.control.ahead_step import lean_share
from robot_idle.pipeline.control.balance_settings import StepSettings
from robot_idle.simulation.mujoco_backend import Push

PUSH_AT_S = 1.0


def _stands(robot: str, impulse_ns: float, seed: int) -> bool:
    outcome = run_simulation(
        SimOptions(
            robot=robot, seconds=PUSH_AT_S + 3.0, seed=seed, mood="calm", pushes=(Push(PUSH_AT_S, 0.0, impulse_ns),)
        )
    )
    truth = outcome.sim.truth()
    quiet = float(np.linalg.norm(truth.com_vel_m_s[:2])) < 0.02 and truth.trunk_tilt_rad < 0.15
    return not outcome.report.fell and quiet


@pytest.mark.parametrize(("impulse_ns", "seed"), [(1.23, 1), (1.20, 2), (1.21, 3), (1.21, 4)])
def test_the_default_robot_stands_a_forward_push_past_1_2_x_hold(impulse_ns: float, seed: int) -> None:
    assert _stands("default", impulse_ns, seed)


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_the_tall_robot_keeps_its_forward_edge_with_the_lean(seed: int) -> None:
    assert _stands("tall", 2.70, seed)


def test_the_lean_ramps_in_over_the_swing() -> None:
    s = StepSettings()
    assert lean_share(0.0, s) == 0.0
    assert lean_share(s.ahead_stance_lean_from, s) == 0.0
    assert lean_share(0.5 * (s.ahead_stance_lean_from + s.ahead_stance_lean_full), s) == pytest.approx(
        0.5 * s.ahead_stance_lean
    )
    assert lean_share(s.ahead_stance_lean_full, s) == pytest.approx(s.ahead_stance_lean)
    assert lean_share(1.0, s) == pytest.approx(s.ahead_stance_lean)
    step = StepSettings(ahead_stance_lean_from=0.3, ahead_stance_lean_full=0.3)
    assert lean_share(0.29, step) == 0.0 and lean_share(0.3, step) == step.ahead_stance_lean

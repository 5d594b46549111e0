"""The recovery each sideways push gets follows N-step capturability, with physics (MuJoCo).

The shipped robots' hip roll turns a leg 0.35 rad inward, short of the crossing step's 0.97 (default robot): no
step the legs allow captures a capture point past the stance sole's outer edge (LIPM), and the free foot goes out
as a counterweight (the sideways two-step, out first). The same robot with hip rolls that reach 1.1 rad inward has
a crossing step, whose one-step region reaches 15 mm past that edge: a push inside it crosses the free foot over
the stance foot, one step. The old rule (past the outer edge: the two-step) never crosses; on that robot it rode
1.45 N s out without a step."""

from __future__ import annotations

from pathlib import Path

import pytest
from robot_variants import widened_hip_roll  # beside the tests

from robot_idle.app.simulate import SimOptions, run_simulation
from robot_idle.simulation.mujoco_backend import Push

PUSH_AT_S = 1.0


def _push(robot: str, direction_deg: float, impulse_ns: float) -> tuple[bool, dict]:
    outcome = run_simulation(
        SimOptions(
            robot=robot,
            seconds=PUSH_AT_S + 2.0,
            seed=1,
            mood="calm",
            pushes=(Push(PUSH_AT_S, direction_deg, impulse_ns),),
        )
    )
    return outcome.report.fell, dict(outcome.report.extra["balance"])


def _outward_mm(step: dict, direction_deg: float) -> float:
    """How far the swing sole landed past where it started, toward the push (90 deg: +y, 270: -y)."""
    sign = 1.0 if direction_deg < 180.0 else -1.0
    return 1000.0 * sign * (float(step["landed_m"][1]) - float(step["start_m"][1]))


@pytest.fixture(scope="module")
def crossing_robot(tmp_path_factory: pytest.TempPathFactory) -> str:
    return str(widened_hip_roll(Path(tmp_path_factory.mktemp("robot")), 1.1))


@pytest.mark.parametrize("direction_deg", [90.0, 270.0])
def test_inside_the_crossing_steps_region_the_free_foot_crosses(crossing_robot: str, direction_deg: float) -> None:
    fell, balance = _push(crossing_robot, direction_deg, 1.45)
    steps = balance["step_records"]
    assert len(steps) == 1 and not fell
    # The free foot started on its own side, a stance width (92 mm) from the stance foot, and landed past the stance
    # sole, the soles' centres at least the step in's width (74 mm) apart.
    assert _outward_mm(steps[0], direction_deg) > 92.0 + 74.0 - 10.0
    assert steps[0]["recovery"] == "crossover"
    assert balance["step_reach"]["crossover_m"] is not None
    first = balance["recoveries"][0]
    assert first["recovery"] == "crossover" and first["captures"]


def test_beyond_every_steps_region_the_free_foot_goes_out_first() -> None:
    fell, balance = _push("default", 90.0, 1.58)
    steps = balance["step_records"]
    assert steps and steps[0]["step_in"] and not fell
    assert _outward_mm(steps[0], 90.0) < -100.0  # out, away from the push: the counterweight
    assert steps[0]["recovery"] == "out_then_in"
    assert balance["step_reach"]["crossover_m"] is None
    first = balance["recoveries"][0]
    assert first["recovery"] == "out_then_in" and first["beyond_lipm"] and not first["captures"]


def test_the_second_step_of_a_sideways_two_step_keeps_its_recovery() -> None:
    """sim/tall at 90 deg, 3.25 N s (seed 2, tests/test_second_step.py): out, then in; the second step belongs to the
    same recovery (it was labelled ``in_place``, a new choice made once the weight was on the first foot, and counted
    as a second recovery)."""
    outcome = run_simulation(
        SimOptions(robot="tall", seconds=PUSH_AT_S + 2.0, seed=2, mood="calm", pushes=(Push(PUSH_AT_S, 90.0, 3.25),))
    )
    balance = outcome.report.extra["balance"]
    steps = balance["step_records"]
    assert len(steps) == 2 and not outcome.report.fell
    assert [s["recovery"] for s in steps] == ["out_then_in", "out_then_in"]
    assert len(balance["recoveries"]) == 1 and balance["recovery_counts"] == {"out_then_in": 1}

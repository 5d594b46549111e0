"""The trigger in a recovery's rebound (balance.trigger.rebound_outside_soles), in MuJoCo.

Pushed back and to its right (225 deg) at 1.4768 N s, the default robot's bisected envelope, it steps back and in with
its left foot and rocks on that heel (the sole tipped 0.2-0.3 rad) with the right foot 10 mm in the air. The capture
point read there passes the two soles' hull by 1-3 mm while the rocking brings it back in (the simulator's true capture
point is inside). Stepping on that, the right foot swung while the body rocked down onto it: it met the floor 40 of
its 90 mm on and the robot slid or fell (seed 2: fell). With the rebound's own bar, 0.2 sole widths out, the robot
rides the rock out on its one step and stands with its soles still.
"""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml
from push_support import SlipAfter

from robot_idle.app.settings import default_settings_path
from robot_idle.app.simulate import SimOptions, SimOutcome, run_simulation
from robot_idle.geometry.side import Side
from robot_idle.pipeline.control.balance_settings import BalanceScale, BalanceSettings
from robot_idle.pipeline.control.body_scale import BodyScale
from robot_idle.pipeline.control.stepping import StepMachine
from robot_idle.robot.model import RobotModel
from robot_idle.simulation.mujoco_backend import Push

PUSH_AT_S = 1.0
PUSH_DEG = 225.0  # back and to the right: the step back and in, then the rocking on its heel
PUSH_NS = 1.4768  # the default robot's bisected envelope in this direction (docs/balance.md)
SEED = 2
SLIP_AFTER_LIMIT_MM = 3.0  # the figure


def _push(settings_path: Path | None) -> tuple[SimOutcome, SlipAfter]:
    watch = SlipAfter(PUSH_AT_S)
    outcome = run_simulation(
        SimOptions(
            robot="default",
            seconds=4.0,
            seed=SEED,
            mood="calm",
            settings_path=settings_path,
            pushes=(Push(PUSH_AT_S, PUSH_DEG, PUSH_NS),),
        ),
        extra_observers=(watch,),
        on_sim_ready=lambda sim: setattr(watch, "sim", sim),
    )
    return outcome, watch


@pytest.mark.usefixtures("kernels_loaded")
def test_the_rocking_after_a_step_is_ridden_out_on_that_step() -> None:
    outcome, watch = _push(None)
    assert not outcome.report.fell
    assert outcome.report.extra["balance"]["steps"] == 1
    assert 1000.0 * watch.slip_m < SLIP_AFTER_LIMIT_MM


@pytest.mark.usefixtures("kernels_loaded")
def test_with_the_push_onsets_bar_in_the_rebound_the_same_push_falls(tmp_path: Path) -> None:
    """The test above can fail: with the rebound's bar at the onset's (0) a second step is taken and it falls."""
    settings = yaml.safe_load(default_settings_path().read_text(encoding="utf-8"))
    settings["balance"]["trigger"]["rebound_outside_soles"] = settings["balance"]["trigger"]["outside_support_soles"]
    path = tmp_path / "behaviour.yaml"
    path.write_text(yaml.safe_dump(settings), encoding="utf-8")
    outcome, _watch = _push(path)
    assert outcome.report.fell


@pytest.mark.usefixtures("kernels_loaded")
def test_the_bar_alone_does_not_stand_it_without_the_base_kept_off_the_foot_in_the_air(tmp_path: Path) -> None:
    """Both are needed here: with step.airborne_foot off (the rebound's bar kept) the same push falls too."""
    settings = yaml.safe_load(default_settings_path().read_text(encoding="utf-8"))
    settings["balance"]["step"]["airborne_foot"] = False
    path = tmp_path / "behaviour.yaml"
    path.write_text(yaml.safe_dump(settings), encoding="utf-8")
    outcome, _watch = _push(path)
    assert outcome.report.fell


def test_the_rebound_bar_is_in_sole_widths_and_holds_only_until_the_robot_stood_settled() -> None:
    body = BodyScale.of(RobotModel.load("default"))
    scale = BalanceScale.of(BalanceSettings(), body)
    assert scale.trigger_outside_for_m(False) == pytest.approx(scale.trigger_outside_m)
    assert scale.trigger_outside_for_m(True) == pytest.approx(0.2 * body.sole_width_m)
    machine = StepMachine(settle_s=0.4, max_steps=4)
    assert not machine.in_rebound(0.0)  # no step yet
    machine.start_step(1.0, Side.LEFT)
    machine.lift(1.1)
    machine.touch_down(1.3)
    machine.stand(1.5)
    assert machine.in_rebound(1.6)  # a step taken, not yet quiet for settle_s
    machine.note_disturbed(1.7)  # still rocking
    assert machine.in_rebound(2.0)
    assert not machine.in_rebound(2.2)  # quiet since 1.7: stood settled
    machine.note_disturbed(2.3)  # a new push
    assert not machine.in_rebound(2.4)  # an onset again, not the rebound

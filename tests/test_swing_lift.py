"""The swing sole reaches its clearance and lands where it is aimed, in MuJoCo, measured from the simulator's true
sole poses (benchmarks/step_truth.py): a step back on the default robot, whose fast swing saturates the leg servos.
Without the lift lead (robot_idle/pipeline/control/swing_lift.py, step.lift_lead_gain 0) the sole rose 1.6 of the
20 mm asked and landed 27 mm short of its aim; with it 8-10 mm and within 9 mm (docs/balance.md, "Timing against
the servos")."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest
import yaml
from conftest import REPO

from robot_idle.app.settings import default_settings_path, load_settings
from robot_idle.app.simulate import SimOptions, run_simulation
from robot_idle.pipeline.control.balance_settings import BalanceScale
from robot_idle.pipeline.control.body_scale import BodyScale
from robot_idle.pipeline.control.pendulum import GRAVITY_M_S2
from robot_idle.simulation.mujoco_backend import MujocoSim, Push

sys.path.insert(0, str(REPO / "benchmarks"))
from step_truth import LandedStep, SoleTrack, measure_steps

PUSH_DEG = 180.0  # backward: one step back
PUSH_NS = 0.95  # inside the default robot's envelope that way (1.02 N s)
MIN_LIFT_SHARE = 0.3  # of the clearance asked
MAX_LANDED_ERROR_MM = 15.0


def _first_step(settings_path: Path | None) -> tuple[bool, LandedStep]:
    """Whether the robot fell, and its first step measured from the true sole track."""
    track = SoleTrack()

    def ready(sim: MujocoSim) -> None:
        track.sim = sim

    outcome = run_simulation(
        SimOptions(
            robot="default",
            seconds=3.0,
            seed=1,
            mood="calm",
            settings_path=settings_path,
            pushes=(Push(1.0, PUSH_DEG, PUSH_NS),),
        ),
        extra_observers=(track,),
        on_sim_ready=ready,
    )
    records = list((outcome.report.extra.get("balance") or {}).get("step_records") or [])
    assert records, "the push is stepped"
    scale = BalanceScale.of(load_settings(settings_path).balance, BodyScale.of(outcome.sim.robot))
    t_s, pos_m, force_n = track.arrays()
    weight = outcome.sim.robot_mass_kg * GRAVITY_M_S2
    steps = measure_steps(records, t_s, pos_m, force_n, weight, PUSH_DEG, scale.lift_m, scale.counterweight_lift_m)
    return outcome.report.fell, steps[0]


@pytest.mark.usefixtures("kernels_loaded")
def test_a_step_back_lifts_its_sole_and_lands_where_aimed() -> None:
    fell, first = _first_step(None)
    assert not fell
    assert not first.dragged
    assert first.lift_mm >= MIN_LIFT_SHARE * first.aimed_lift_mm, first
    assert first.error_mm <= MAX_LANDED_ERROR_MM, first


@pytest.mark.usefixtures("kernels_loaded")
def test_without_the_lift_lead_the_sole_stays_below_that_share(tmp_path: Path) -> None:
    """The measure above can fail: with step.lift_lead_gain 0 the saturated leg servos hold the sole down."""
    settings = yaml.safe_load(default_settings_path().read_text(encoding="utf-8"))
    settings["balance"]["step"]["lift_lead_gain"] = 0.0
    path = tmp_path / "behaviour.yaml"
    path.write_text(yaml.safe_dump(settings), encoding="utf-8")
    _fell, first = _first_step(path)
    assert first.lift_mm < MIN_LIFT_SHARE * first.aimed_lift_mm, first

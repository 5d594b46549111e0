"""Ground truth shared by the push-recovery tests: the stance slip after a recovery, as benchmarks/push.py
measures its "slip after" column."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from robot_idle.app.simulate import SimOptions, SimOutcome, run_simulation
from robot_idle.geometry.side import Side
from robot_idle.pipeline.control.balance import BalanceController
from robot_idle.runtime.loop import TickRecord
from robot_idle.simulation.mujoco_backend import MujocoSim, Push

SETTLED_AFTER_S = 1.5  # after the push: as benchmarks/push.py's "slip after"
LOAD_FRACTION = 0.15  # of the weight: a sole carrying less may move


class SlipAfter:
    """How far a loaded sole moves (ground truth), from ``SETTLED_AFTER_S`` after the push at ``push_at_s`` on."""

    def __init__(self, push_at_s: float) -> None:
        self.sim: MujocoSim | None = None
        self.from_s = push_at_s + SETTLED_AFTER_S
        self.anchors: dict[Side, np.ndarray] = {}
        self.slip_m = 0.0

    def on_tick(self, tick: TickRecord) -> None:
        if self.sim is None or tick.t_s < self.from_s:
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


def calm_push(
    robot: str,
    direction_deg: float,
    impulse_ns: float,
    seed: int = 1,
    push_at_s: float = 1.0,
    seconds: float = 4.0,
    settings_path: Path | None = None,
) -> tuple[SimOutcome, SlipAfter]:
    """A calm run of ``robot`` with one 0.1 s trunk push (as benchmarks/push.py's), watched for the slip after it."""
    watch = SlipAfter(push_at_s)
    outcome = run_simulation(
        SimOptions(
            robot=robot,
            seconds=seconds,
            seed=seed,
            mood="calm",
            settings_path=settings_path,
            pushes=(Push(push_at_s, direction_deg, impulse_ns),),
        ),
        extra_observers=(watch,),
        on_sim_ready=lambda sim: setattr(watch, "sim", sim),
    )
    return outcome, watch


class _States:
    """Every tick's estimated body state, read after the tick from the behaviour's last output."""

    def __init__(self) -> None:
        self.behaviour: object = None
        self.states: list = []

    def on_tick(self, record: object) -> None:
        last = getattr(self.behaviour, "last", None)
        if last is not None:
            self.states.append(last.state)


def states_of_push(seconds: float, push: Push, robot: str = "default") -> tuple[list, BalanceController]:
    """Real estimated states of a calm run of ``robot`` (seed 1) with one push, and its balance controller."""
    trace = _States()
    run_simulation(
        SimOptions(robot=robot, seconds=seconds, seed=1, mood="calm", pushes=(push,)),
        extra_observers=(trace,),
        on_behaviour=lambda behaviour: setattr(trace, "behaviour", behaviour),
    )
    controller = trace.behaviour.controller  # type: ignore[attr-defined]
    if not isinstance(controller, BalanceController):
        raise TypeError(f"the default behaviour's controller is {type(controller).__name__}, not BalanceController")
    return trace.states, controller

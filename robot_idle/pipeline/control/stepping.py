"""The corrective-step state machine: which phase the feet are in, and when it changes.

    STAND --(capture point outside the soles, step can help)--> SHIFT
    SHIFT --(swing foot unloaded, or shift time up)-----------> SWING
    SWING --(swing time up: touchdown)------------------------> TRANSFER
    SWING --(touchdown, a second step planned)----------------> SHIFT (the landed foot is the stance)
    TRANSFER --(transfer time up)-----------------------------> STAND

A step can follow a step (capture point still outside the new stance) up to ``max_steps``
in a row; the count resets once the robot has stood quietly for ``settle_s``. The machine
only keeps time and phase; the controller supplies the geometry-based decisions.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass

from robot_idle.geometry.side import Side


class StepPhase(enum.Enum):
    STAND = "stand"
    SHIFT = "shift"  # double support, weight moving onto the stance foot
    SWING = "swing"  # single support
    TRANSFER = "transfer"  # double support after touchdown, weight moving to the new stance


_STAND = StepPhase.STAND  # as a global: asked every tick (robot_idle/geometry/side.py says why)


@dataclass(frozen=True)
class StepStatus:
    phase: StepPhase
    stance: Side  # the foot that carries the step (meaningful outside STAND)
    phase_start_s: float
    steps_taken: int  # steps since the robot last stood settled

    def elapsed_s(self, t_s: float) -> float:
        return t_s - self.phase_start_s


class StepMachine:
    def __init__(self, settle_s: float, max_steps: int) -> None:
        self.settle_s = settle_s
        self.max_steps = max_steps
        self.status = StepStatus(StepPhase.STAND, Side.LEFT, 0.0, 0)
        self._quiet_since_s = 0.0
        self.total_steps = 0

    def reset(self, t_s: float) -> None:
        self.status = StepStatus(StepPhase.STAND, Side.LEFT, t_s, 0)
        self._quiet_since_s = t_s

    def _enter(self, phase: StepPhase, t_s: float, stance: Side | None = None, steps: int | None = None) -> StepStatus:
        s = self.status
        self.status = StepStatus(
            phase, stance if stance is not None else s.stance, t_s, s.steps_taken if steps is None else steps
        )
        return self.status

    def may_step(self, t_s: float) -> bool:
        s = self.status
        if s.phase is not _STAND:
            return False
        if t_s - self._quiet_since_s >= self.settle_s:
            return True
        return s.steps_taken < self.max_steps

    def start_step(self, t_s: float, stance: Side) -> StepStatus:
        steps = 0 if self.settled(t_s) else self.status.steps_taken
        return self._enter(StepPhase.SHIFT, t_s, stance, steps)

    def lift(self, t_s: float) -> StepStatus:
        return self._enter(StepPhase.SWING, t_s)

    def touch_down(self, t_s: float, count: bool = True) -> StepStatus:
        """Both feet down: TRANSFER (``count=False``: a planned step that was not taken)."""
        if count:
            self.total_steps += 1
        return self._enter(StepPhase.TRANSFER, t_s, steps=self.status.steps_taken + int(count))

    def stand(self, t_s: float) -> StepStatus:
        self._quiet_since_s = t_s
        return self._enter(StepPhase.STAND, t_s)

    def settled(self, t_s: float) -> bool:
        """Standing, quiet for ``settle_s``: no step under way nor just taken, the capture point still."""
        return self.status.phase is StepPhase.STAND and t_s - self._quiet_since_s >= self.settle_s

    def note_disturbed(self, t_s: float) -> None:
        """Standing but not quiet (capture point moving): the settle clock restarts."""
        self._quiet_since_s = t_s

"""The coupled robot held up until its servos stand it, as a real robot is at start-up.

A real robot is not put down limp: it hangs on a stand, or someone holds it, until its servos
take torque and the start-up move has it standing, and only then is it let go. Servos with
torque off do not drive their joints, so a coupled simulation left free from its first step
folds to the floor before the host has even pinged the bus, and every run against it starts
with a robot lying down. ``StartHold`` holds the simulated trunk where it starts (the weld of
``MujocoSim.hold_trunk``) and lets it go on the first step at which every linked servo has
torque on and both its goal and its measured angle are within ``tolerance_rad`` of the stance:
the bus has commanded the stance and the joints stand in it, so the feet carry the weight the
moment the stand stops carrying it. It holds once: a robot the host later lets fall stays down.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING, Protocol

import numpy as np

from robot_idle.errors import BackendError

if TYPE_CHECKING:
    from robot_idle.simulation.mujoco_backend import MujocoSim  # MuJoCo only when simulating

# Joints within this of the stance stand in it: about 20 encoder steps of a 4096-step servo, 2 of a
# 1024-step one, and well under what a joint sags while its servo takes the weight (the release is a
# step, not a drop).
DEFAULT_TOLERANCE_RAD = 0.03
# Torque on this long and still not standing: said once (a clamped limit, a calibration offset), or
# the run would measure a robot hanging on its stand and look like one standing.
STUCK_AFTER_S = 2.0


class Stand(Protocol):
    """What holds the simulated trunk (MujocoSim)."""

    def hold_trunk(self) -> None: ...

    def release_trunk(self) -> None: ...


class StartHold:
    """Holds ``stand``'s trunk from ``begin`` until the servos stand the robot in ``stance_rad``.

    ``stance_rad``: the stance, in the backend's joint order (the robot description's, which the
    host's start-up move goes to). ``on_release(t_s)`` is called in the simulation's thread at the
    release, with the simulated time (e.g. to schedule a push on the standing robot).
    """

    def __init__(
        self,
        stand: Stand,
        stance_rad: np.ndarray,
        *,
        tolerance_rad: float = DEFAULT_TOLERANCE_RAD,
        on_release: Callable[[float], None] | None = None,
        on_stuck: Callable[[str], None] | None = None,
    ) -> None:
        if not tolerance_rad > 0.0:
            raise BackendError(f"start hold: tolerance_rad must be > 0, got {tolerance_rad}")
        self.stance_rad = np.asarray(stance_rad, dtype=float).copy()
        self.tolerance_rad = tolerance_rad
        self._stand = stand
        self._on_release = on_release
        self._on_stuck = on_stuck
        self._held = False
        self._torque_since_s: float | None = None
        self._said_stuck = False
        self.joint_names: tuple[str, ...] = ()  # in update's order, to name a joint that keeps it held
        self.released_s: float | None = None

    @classmethod
    def for_sim(
        cls,
        sim: MujocoSim,
        *,
        tolerance_rad: float = DEFAULT_TOLERANCE_RAD,
        on_release: Callable[[float], None] | None = None,
        on_stuck: Callable[[str], None] | None = None,
    ) -> StartHold:
        """``sim``'s trunk held until the servos stand it in its robot's stance."""
        return cls(sim, sim.robot.stance_rad, tolerance_rad=tolerance_rad, on_release=on_release, on_stuck=on_stuck)

    def begin(self) -> None:
        """Hold the trunk where it is now."""
        if self.released_s is None:
            self._stand.hold_trunk()
            self._held = True

    def update(
        self, t_s: float, torque_on: np.ndarray, goal_rad: np.ndarray, measured_rad: np.ndarray, stance_rad: np.ndarray
    ) -> bool:
        """One simulation step's check (linked servos' angles, all in one order); True the step it lets go."""
        if not self._held:
            return False
        tol = self.tolerance_rad
        standing = (
            bool(np.all(torque_on))
            and float(np.max(np.abs(goal_rad - stance_rad), initial=0.0)) <= tol
            and float(np.max(np.abs(measured_rad - stance_rad), initial=0.0)) <= tol
        )
        if not standing:
            self._note_stuck(t_s, torque_on, goal_rad, measured_rad, stance_rad)
            return False
        self._stand.release_trunk()
        self._held = False
        self.released_s = t_s
        if self._on_release is not None:
            self._on_release(t_s)
        return True

    def _note_stuck(
        self, t_s: float, torque_on: np.ndarray, goal_rad: np.ndarray, measured_rad: np.ndarray, stance_rad: np.ndarray
    ) -> None:
        if not bool(np.all(torque_on)):
            self._torque_since_s = None
            return
        if self._torque_since_s is None:
            self._torque_since_s = t_s
        if self._said_stuck or self._on_stuck is None or t_s - self._torque_since_s < STUCK_AFTER_S:
            return
        self._said_stuck = True
        error = np.maximum(np.abs(goal_rad - stance_rad), np.abs(measured_rad - stance_rad))
        worst = int(np.argmax(error))
        name = self.joint_names[worst] if worst < len(self.joint_names) else f"#{worst}"
        self._on_stuck(
            f"start hold: every servo has had torque for {t_s - self._torque_since_s:.1f} s but joint {name} is "
            f"{float(error[worst]):.3f} rad from the stance (tolerance {self.tolerance_rad} rad): the robot stays held"
        )

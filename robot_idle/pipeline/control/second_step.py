"""The sideways two-step's second step: the stance leg bends while the loaded foot swings in.

In a sideways two-step the free foot goes out first (the counterweight) and lands wide; the body's rebound then
rolls it onto that new stance sole, and the foot that was loaded steps in under it. Traced on sim/tall (270 deg,
3.30 N s, seed 1, commit 28ce7e7): the counterweight lands with the trunk rolling back at about 2.5 rad/s, and the
roll carries on over the new stance sole. The trunk leans 0.33 rad that way and the sole rolls 0.19 rad onto its
outer edge. The swing foot is asked 40 mm below the ground, but it hangs 25 mm up (the lean lifts that side of the
body), so it lands only when the body rolls back, at 0.4 m/s with 118 N. The soles then rock edge to edge, and the
base sole comes down turning on a corner: 5.5 mm of slip after the recovery.

With the stance leg bent while the foot swings, the hanging foot is nearer the ground when the body rolls back, and
it lands softer (270 deg, 3.25 N s, seed 3: 55 N at 0.13 m/s against 113 N at 0.32 m/s). On the 78 sideways pushes
swept at 2.80-3.39 N s (90 and 270 deg, seeds 1-3), 3 slip 3 mm or more after the recovery (max 3.22 mm), against
13 (max 6.17 mm) with the leg straight (docs/balance.md). The pelvis goes down at the pendulum's pace, as the
counterweight's crouch does, and comes back up in the transfer after touchdown. A deeper crouch (0.3 leg) left a
push at 3.39 N s still rocking 3 s after it.
"""

from __future__ import annotations

from robot_idle.pipeline.control.stepping import StepPhase


class SecondStep:
    """Knows whether the step under way is the second of a sideways two-step, and how far the pelvis then goes down."""

    def __init__(self, crouch_m: float) -> None:
        self._crouch_m = crouch_m
        self._next = False  # the first step has landed; the loaded foot is the next to swing

    def first_landed(self) -> None:
        """The two-step's first foot is down: the next swing is the second step."""
        self._next = True

    def over(self) -> None:
        """A step landed that was not the first of a two-step, or a new recovery began."""
        self._next = False

    def crouch_m(self, phase: StepPhase) -> float:
        """How far down the pelvis goes now: ``crouch_m`` while the second step swings, else 0."""
        return self._crouch_m if self._next and phase is StepPhase.SWING else 0.0

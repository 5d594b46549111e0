"""Which sole is really on the ground: the IK's base sole lifted off while the other carries the weight.

The estimator anchors the base sole flat at its plan pose, so kinematics alone always has it on the
ground; the CoM offset (the stance's base rule) and a shuffle's plan (its support foot) say nothing of
a sole that has lifted. A push onto a foot a shuffle has freed (a few millimetres up, from the servos'
lag) lands the body on that foot and lifts the base sole; the IK then kept the lifted sole as its base
and moved the loaded one (traced on sim/default, nervous: the base sole 13 mm up for 0.55 s, then the
fall). The IMU sees the body turn about the loaded sole: in the IMU-tipped level frame the other sole
then lies below the base sole's lowest corner (where the tipped estimate pivots), by about the lift.
"""

from __future__ import annotations

from robot_idle.pipeline.control.tipped_state import TippedBodyState
from robot_idle.pipeline.estimate import BodyState


def other_sole_below_m(state: BodyState) -> float:
    """How far the other sole lies below the base sole's lowest corner in the level frame (0 without the IMU's
    tipping, which is what shows it)."""
    if not isinstance(state, TippedBodyState):
        return 0.0
    return float(state.pivot_m[2] - state.other_sole_m[2])


def base_lifted(state: BodyState, lifted_m: float) -> bool:
    """The base sole is off the ground and the other foot carries the body: the other sole lies more than
    ``lifted_m`` below it."""
    return other_sole_below_m(state) > lifted_m

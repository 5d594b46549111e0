"""Per-effector residuals from errors measured at the start and the end of a tick.

The own solver builds its residuals inline (it has the errors as lists already); this is the
same rule for the mink baseline, which measures its errors in the world.
"""

from __future__ import annotations

from collections.abc import Mapping

from robot_idle.pipeline.ik.effector_kinematics import EFFECTOR_NAMES
from robot_idle.pipeline.ik.result import EffectorResidual

# An effector off target whose error fell by less than this fraction of its tolerance over
# the tick has settled on its best approximation (reachable=False).
STALL_FRACTION_OF_TOLERANCE = 0.1


def effector_residuals(
    position_m: Mapping[str, float],
    angle_rad: Mapping[str, float],
    first_position_m: Mapping[str, float],
    first_angle_rad: Mapping[str, float],
    blocked: Mapping[str, bool],
    position_tolerance_m: float,
    orientation_tolerance_rad: float,
) -> dict[str, EffectorResidual]:
    """Residuals of every effector; ``first_*`` are the errors of this tick's targets before any step,
    ``blocked`` says whether a joint moving the effector sits at a limit or on the speed cap."""
    stall_p = STALL_FRACTION_OF_TOLERANCE * position_tolerance_m
    stall_o = STALL_FRACTION_OF_TOLERANCE * orientation_tolerance_rad
    residuals = {}
    for name in EFFECTOR_NAMES:
        p, a = position_m[name], angle_rad[name]
        within = p <= position_tolerance_m and a <= orientation_tolerance_rad
        progressing = first_position_m[name] - p > stall_p or first_angle_rad[name] - a > stall_o
        residuals[name] = EffectorResidual(
            position_error_m=p,
            angle_error_rad=a,
            within_tolerance=within,
            reachable=within or progressing,
            saturated=not within and blocked[name],
        )
    return residuals

"""After a recovery: one unhurried step that brings the feet back to the stance's own spacing.

A corrective step lands where the capture point needed it, not where the stance stands best. Left there, the feet
stay staggered for as long as the robot stands (a shuffle's new place stays near where the feet stand), and the
next push meets a stance the push table never measured: sim/default, calm, a 225 deg step left the left foot 17 mm
behind the right, and 27 s later a 225 deg push of 0.79 x the square stance's envelope fell. From the square stance
the same push is caught by a 25-30 mm step of the left foot back; from the staggered one that foot already stood
where such a step would put it (its aim within the descent's tolerance of where it stood), the right foot was
loaded, and the trigger, which drops its look-ahead once a recovery has taken a step until the next step starts,
started the step 0.22 s late with the trunk 0.29 rad back. A person brings the feet together once recovered; so does
this: once the robot has stood settled for a while after a recovery, the foot that is not the IK's base steps to the
nominal place beside the base foot, if it is off it by more than a tolerance and not much wider or narrower than
it (closing a stance a sideways recovery left wide takes the whole weight far over one foot). One closing step per
recovery; it counts as a step, so the trigger's look-ahead stays as it was (a look-ahead taken back after a settled
stance cost random-push falls, docs/balance.md).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pydantic

from robot_idle.config.loader import StrictModel
from robot_idle.geometry.pose import Pose
from robot_idle.geometry.side import Side


class ClosingStepSettings(StrictModel):
    """configs/behaviour.yaml ``balance.closing_step:``."""

    enabled: bool = pydantic.Field(
        True,
        description="after a recovery, once the robot has stood settled, the foot off the stance's own spacing steps "
        "back to it (docs/balance.md): a staggered stance meets the next push with a smaller support polygon",
    )
    quiet_pendulum_times: float = pydantic.Field(
        15.0,
        ge=0.0,
        le=200.0,
        description="the robot stands settled (the capture point well inside the soles) this long (in 1/omega) first",
    )
    shift_pendulum_times: float = pydantic.Field(
        4.0, gt=0.0, le=50.0, description="the weight glides onto the base foot over this long (in 1/omega) first"
    )
    off_soles: float = pydantic.Field(
        0.2,
        ge=0.0,
        le=2.0,
        description="and only if the foot stands this far (in sole widths) from its nominal place beside the other",
    )
    lateral_within_soles: float = pydantic.Field(
        0.25,
        ge=0.0,
        le=2.0,
        description="but no more than this (in sole widths) wider or narrower than it: a stance a sideways recovery "
        "left wide takes the whole weight far over one foot to close, which fell (sim/default nervous, 0.54 x)",
    )


@dataclass(frozen=True)
class ClosingStepScale:
    """The settings in one robot's seconds and metres."""

    quiet_s: float
    shift_s: float
    off_m: float
    lateral_within_m: float

    @staticmethod
    def of(settings: ClosingStepSettings, omega_rad_s: float, sole_width_m: float) -> ClosingStepScale:
        return ClosingStepScale(
            settings.quiet_pendulum_times / omega_rad_s,
            settings.shift_pendulum_times / omega_rad_s,
            settings.off_soles * sole_width_m,
            settings.lateral_within_soles * sole_width_m,
        )


def nominal_place(nominal_feet: dict[Side, Pose], base: Side, base_pose: Pose) -> Pose:
    """Where the other foot stands in the nominal stance, seen from the base foot where it stands now."""
    other = base.other
    rel = nominal_feet[base].rot.T @ (nominal_feet[other].pos_m - nominal_feet[base].pos_m)
    pos = base_pose.pos_m + base_pose.rot @ rel
    pos[2] = base_pose.pos_m[2]
    return Pose(pos, base_pose.rot @ nominal_feet[base].rot.T @ nominal_feet[other].rot)


class ClosingStep:
    """Armed by a recovery's touchdown; due once settled long enough with a foot off its place; the step's aim."""

    def __init__(self, settings: ClosingStepSettings, scale: ClosingStepScale, nominal_feet: dict[Side, Pose]) -> None:
        self.settings = settings
        self.scale = scale
        self.nominal_feet = nominal_feet
        self.armed = False
        self.target: Pose | None = None  # the closing step under way aims here (None: no closing step)
        self._quiet_since_s: float | None = None

    def recovery_landed(self) -> None:
        """A recovery's step came down: the stance may be staggered (not for the closing step's own touchdown)."""
        if self.target is None:
            self.armed = True
        self.target = None
        self._quiet_since_s = None

    def due(self, t_s: float, settled: bool, feet: dict[Side, Pose], base: Side) -> Pose | None:
        """The closing step's aim if it should start now (``settled``: standing quiet, no shuffle under way)."""
        if not (self.settings.enabled and self.armed):
            return None
        if not settled:
            self._quiet_since_s = None
            return None
        if self._quiet_since_s is None:
            self._quiet_since_s = t_s
        if t_s - self._quiet_since_s < self.scale.quiet_s:
            return None
        self.armed = False
        aim = nominal_place(self.nominal_feet, base, feet[base])
        off = feet[base].rot.T @ (feet[base.other].pos_m - aim.pos_m)  # in the base sole's frame: x ahead, y left
        if float(np.hypot(off[0], off[1])) < self.scale.off_m or abs(float(off[1])) > self.scale.lateral_within_m:
            return None
        return aim

    def start(self, aim: Pose) -> None:
        self.target = aim

    def cancel(self) -> None:
        """A push took over (or the step is done): no closing aim any more."""
        self.target = None

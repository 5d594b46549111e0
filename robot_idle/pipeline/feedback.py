"""Feedback from the IK to the controller (the paper's ankle-torque-like correction).

Gestures move arms, head and trunk; the IK may fall short of a target or hit a limit.
Both move the centre of mass away from where the controller wants it. This stage
takes the whole-body CoM of what the IK actually achieved (the IK's own kinematics at its
solution: no second forward kinematics), compares it with the
controller's desired CoM (plus the weight shift the gestures asked for on purpose), and
integrates the horizontal gap into a pelvis correction for the next tick, so the CoM
returns over the feet: the kinematic equivalent of an ankle torque. The correction is
bounded, and leaks away when the gap closes.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np
import pydantic

from robot_idle.compiled import kernel
from robot_idle.config.loader import StrictModel
from robot_idle.geometry.vectors import matvec3_into
from robot_idle.pipeline.control.output import ControllerOutput
from robot_idle.pipeline.ik.result import EffectorResidual, IKResult


class FeedbackSettings(StrictModel):
    """configs/behaviour.yaml ``feedback:``."""

    gain_per_s: float = pydantic.Field(4.0, ge=0, le=100, description="integral gain on the CoM gap")
    max_correction_soles: float = pydantic.Field(
        0.234375, ge=0, le=2.0, description="bound on the pelvis correction, in sole widths"
    )
    leak_per_s: float = pydantic.Field(0.2, ge=0, le=100, description="how fast an unneeded correction decays")


# A tick's fresh state array (_integrate fills it): the pelvis correction (3,), the CoM gap (2,),
# the correction scaled by the controller's share (3,), what the next tick's targets take.
_CORRECTION, _GAP, _SHARED, _STATE_SIZE = 0, 3, 5, 8


class FeedbackState:
    """One update's outcome. Views of its read-only state array, and the pelvis error read from the IK's
    residuals, made when read (the loop reads none)."""

    __slots__ = ("_residuals", "_values")

    def __init__(self, values: np.ndarray, residuals: Mapping[str, EffectorResidual]) -> None:
        self._values = values  # (_STATE_SIZE,), read-only
        self._residuals = residuals

    @property
    def pelvis_correction_m(self) -> np.ndarray:
        """(3,), plan frame, z always 0"""
        return self._values[_CORRECTION : _CORRECTION + 3]

    @property
    def com_gap_m(self) -> np.ndarray:
        """(2,) desired - achieved CoM, ground plane"""
        return self._values[_GAP : _GAP + 2]

    @property
    def ik_pelvis_error_m(self) -> float:
        residuals = self._residuals
        return float(residuals["pelvis"].position_error_m) if "pelvis" in residuals else 0.0


@kernel()
def _integrate(
    support_pos: np.ndarray,
    support_rot: np.ndarray,
    com_in_support: np.ndarray,
    desired: np.ndarray,
    shift_gain: float,
    gesture_pelvis: np.ndarray,
    corr: np.ndarray,
    share: float,
    gain_dt: float,
    leak_dt: float,
    max_correction: float,
    values: np.ndarray,
) -> None:
    """The gap = desired + shift - achieved over the ground, the shift ``shift_gain * gesture_pelvis`` (as numpy
    scales the array), the achieved CoM ``support_pos + support_rot @ com_in_support`` (numpy's rounding:
    vectors.matvec3_into); ``corr`` integrates the gap, leaks, and is
    scaled back onto the bound when its horizontal length passes it (in place). Into ``values`` (_STATE_SIZE):
    the correction, the gap, ``share`` times the correction."""
    turned = np.empty(3)
    matvec3_into(support_rot, com_in_support, turned)
    gap = values[_GAP : _GAP + 2]
    for i in range(2):
        gap[i] = (desired[i] + shift_gain * gesture_pelvis[i]) - (support_pos[i] + turned[i])
    for i in range(2):
        corr[i] += gain_dt * gap[i] - leak_dt * corr[i]
    norm = math.sqrt(corr[0] * corr[0] + corr[1] * corr[1])
    if norm > max_correction:
        scale = max_correction / norm
        corr[0] *= scale
        corr[1] *= scale
    for i in range(3):
        values[_CORRECTION + i] = corr[i]
        values[_SHARED + i] = share * corr[i]


class CoMFeedback:
    def __init__(self, sole_width_m: float, settings: FeedbackSettings | None = None) -> None:
        self.sole_width_m = sole_width_m  # the correction's bound scales from it
        self.settings = settings or FeedbackSettings()
        self.reset()
        self.state = FeedbackState(_resting_values(), {})

    def reset(self) -> None:
        self._correction = np.zeros(3)
        self._shared = _resting_values()[_SHARED : _SHARED + 3]

    @property
    def pelvis_correction_m(self) -> np.ndarray:
        """The correction times the controller's share, as of the last update (read-only)."""
        return self._shared

    def update(
        self, out: ControllerOutput, gesture_pelvis_m: np.ndarray, result: IKResult, dt_s: float
    ) -> FeedbackState:
        """``gesture_pelvis_m``: the gestures' pelvis offset; the controller's ``gesture_pelvis_gain`` share of it is
        the weight shift asked for on purpose."""
        s = self.settings
        # The support sole on the controller's pose, as for its desired CoM.
        support = out.support_pose
        # A controller that owns its CoM (walking) turns the feedback down: no integration, the stored
        # correction fades out of use with the share and back in when it returns.
        share = float(min(max(out.com_feedback_share, 0.0), 1.0))  # a float: one compiled _integrate
        values = np.empty(_STATE_SIZE)
        # The scalar factors multiplied in the order the array expression did, so the same floats.
        _integrate(
            support.pos_m,
            support.rot,
            result.com_in_support_m,
            out.com_desired_m,
            out.gesture_pelvis_gain,
            gesture_pelvis_m,
            self._correction,
            share,
            share * s.gain_per_s * dt_s,
            s.leak_per_s * dt_s,
            s.max_correction_soles * self.sole_width_m,
            values,
        )
        values.setflags(write=False)
        self._shared = values[_SHARED : _SHARED + 3]
        self.state = state = FeedbackState(values, result.residuals)
        return state


def _resting_values() -> np.ndarray:
    """A state array with no correction and no gap."""
    values = np.zeros(_STATE_SIZE)
    values.setflags(write=False)
    return values

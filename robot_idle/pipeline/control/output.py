"""ControllerOutput: what the base controller asks of the body each tick (plan frame)."""

from __future__ import annotations

import enum
from dataclasses import dataclass

import numpy as np

from robot_idle.geometry.pose import Pose
from robot_idle.geometry.side import Side


class Phase(enum.Enum):
    DOUBLE_SUPPORT = "double_support"
    SINGLE_SUPPORT = "single_support"


@dataclass(frozen=True)
class ControllerOutput:
    phase: Phase
    support: Side
    support_pose: Pose  # where the support sole is (the IK's base)
    swing_foot: Pose  # target of the other sole; in double support, where it stands
    pelvis: Pose
    com_desired_m: np.ndarray
    swing_foot_loaded: bool  # True while the other foot still carries weight (it must not move)
    # Share (0..1) of the gestures' free-foot offset that applies: above 0 only for a foot freed for a
    # settling shuffle (never a loaded foot, nor a step's swing, which is on its way somewhere).
    free_foot_gain: float = 0.0
    # Forward (x) offsets of the left and right hand in the pelvis frame that the controller asks for (a walking
    # gait's arm swing); added to the gestures' hand offsets.
    hand_swing_m: tuple[float, float] = (0.0, 0.0)
    # Share (0..1) of the gestures' pelvis offset (sway, weight shifts) that applies: less as the capture
    # point nears the soles' edge, none during a corrective step.
    gesture_pelvis_gain: float = 1.0
    # Share (0..1) of the IK's CoM feedback (pipeline/feedback.py) in force: a walking gait carries its centre of
    # mass on its own pendulum model, and an integrator on the IK's CoM gap (which a swinging, speed-capped leg
    # keeps nonzero every step) would push the body off it.
    com_feedback_share: float = 1.0

    @classmethod
    def trusted(
        cls,
        phase: Phase,
        support: Side,
        support_pose: Pose,
        swing_foot: Pose,
        pelvis: Pose,
        com_desired_m: np.ndarray,
        swing_foot_loaded: bool,
        free_foot_gain: float = 0.0,
        hand_swing_m: tuple[float, float] = (0.0, 0.0),
        gesture_pelvis_gain: float = 1.0,
        com_feedback_share: float = 1.0,
    ) -> ControllerOutput:
        """The same output as the constructor's (it converts nothing), without a frozen dataclass's per-field
        ``object.__setattr__``: a controller makes two of these every tick. Same fields, same defaults."""
        out = object.__new__(cls)
        fields = out.__dict__  # item by item: less than an update() with keywords
        fields["phase"] = phase
        fields["support"] = support
        fields["support_pose"] = support_pose
        fields["swing_foot"] = swing_foot
        fields["pelvis"] = pelvis
        fields["com_desired_m"] = com_desired_m
        fields["swing_foot_loaded"] = swing_foot_loaded
        fields["free_foot_gain"] = free_foot_gain
        fields["hand_swing_m"] = hand_swing_m
        fields["gesture_pelvis_gain"] = gesture_pelvis_gain
        fields["com_feedback_share"] = com_feedback_share
        return out

    def with_body(self, pelvis: Pose, com_desired_m: np.ndarray, gesture_pelvis_gain: float) -> ControllerOutput:
        """This output with another pelvis, desired CoM and gestures' pelvis share (what the balance strategies on
        top of a stance change), the rest the same: the fields' dict copied whole, not passed one by one."""
        out = object.__new__(ControllerOutput)
        fields = out.__dict__
        fields.update(self.__dict__)
        fields["pelvis"] = pelvis
        fields["com_desired_m"] = com_desired_m
        fields["gesture_pelvis_gain"] = gesture_pelvis_gain
        return out

"""IKTargets: what one tick asks of the whole-body IK, in the world frame."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from robot_idle.geometry.pose import Pose, frozen_array
from robot_idle.geometry.side import Side


@dataclass(frozen=True)
class IKTargets:
    """Five end-effector targets; the support foot is the base and is not a target.

    ``swing_foot`` is the foot that is not ``support``; in double support it is simply
    the pose where that foot stands. Hand orientations are optional: ``None`` leaves the
    hand's orientation free (a 3-joint arm can only place its hand).
    """

    support: Side
    swing_foot: Pose
    pelvis: Pose
    left_hand_m: np.ndarray
    right_hand_m: np.ndarray
    gaze_dir: np.ndarray  # line of sight of the head, any non-zero length
    left_hand_rot: np.ndarray | None = field(default=None)
    right_hand_rot: np.ndarray | None = field(default=None)

    @classmethod
    def trusted(
        cls,
        support: Side,
        swing_foot: Pose,
        pelvis: Pose,
        left_hand_m: np.ndarray,
        right_hand_m: np.ndarray,
        gaze_dir: np.ndarray,
    ) -> IKTargets:
        """Targets from read-only float64 (3,) arrays, taken as they are (no copies, no shape checks).

        For a caller that built them itself every tick (compose_targets); the IK still checks
        that they are finite. Anything else goes through the constructor."""
        targets = object.__new__(cls)
        fields = targets.__dict__  # item by item: less than an update() with keywords
        fields["support"] = support
        fields["swing_foot"] = swing_foot
        fields["pelvis"] = pelvis
        fields["left_hand_m"] = left_hand_m
        fields["right_hand_m"] = right_hand_m
        fields["gaze_dir"] = gaze_dir
        fields["left_hand_rot"] = None
        fields["right_hand_rot"] = None
        return targets

    def __post_init__(self) -> None:
        object.__setattr__(self, "left_hand_m", frozen_array(self.left_hand_m, (3,), "left_hand_m"))
        object.__setattr__(self, "right_hand_m", frozen_array(self.right_hand_m, (3,), "right_hand_m"))
        object.__setattr__(self, "gaze_dir", frozen_array(self.gaze_dir, (3,), "gaze_dir"))
        for name in ("left_hand_rot", "right_hand_rot"):
            value = getattr(self, name)
            if value is not None:
                object.__setattr__(self, name, frozen_array(value, (3, 3), name))

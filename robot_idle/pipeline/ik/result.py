"""IKResult: the joint targets of one tick and what the feedback stage needs to know about them."""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from robot_idle.geometry.pose import Pose
from robot_idle.geometry.side import Side
from robot_idle.pipeline.ik.effector_kinematics import EFFECTOR_NAMES

# A solve's one fresh result array (the compiled tick fills it; the IKResult's arrays are views of
# it, so no one writes it again): the solution's n joints, then at these offsets past them the CoM
# in the support foot's frame (3), per effector (EFFECTOR_NAMES order) a residual row of
# RESIDUAL_COLUMNS (position error, angle error, then within, reachable, saturated as 1.0 / 0.0),
# then the effectors' world positions (6, 3) and rotations (6, 3, 3) (WorldPoses).
RESIDUAL_COLUMNS = 5
PACKED_COM = 0
PACKED_RESIDUALS = 3
PACKED_WORLD = PACKED_RESIDUALS + RESIDUAL_COLUMNS * len(EFFECTOR_NAMES)
PACKED_AFTER_Q = PACKED_WORLD + 12 * len(EFFECTOR_NAMES)


class EffectorResidual(NamedTuple):
    """How far one effector ended from its target after this tick's solve.

    ``reachable`` is False when the effector is outside tolerance and either its target lies
    beyond the limb's reach (farther than the limb is long) or the solver has settled on a best
    approximation (blocked by joint limits, or outweighed by a stronger task): this tick's
    iterations no longer brought it closer. ``saturated`` is
    True when a joint that moves the effector sits at a joint limit or had its step cut by
    the servo speed cap this tick (it lags; given time it may still get there).

    A named tuple: six are made every tick, at about half a frozen dataclass's cost.
    """

    position_error_m: float  # 0 for the head (it has a gaze target only)
    angle_error_rad: float  # 0 for a hand without an orientation target
    within_tolerance: bool
    reachable: bool
    saturated: bool


class Residuals(Mapping[str, EffectorResidual]):
    """Each effector's EffectorResidual, keyed by name (``rows``' order), made when read from its row
    of a read-only result array (see PACKED_RESIDUALS): the loop reads one effector (the pelvis, for
    the feedback)."""

    __slots__ = ("_rows", "_start", "_values")

    def __init__(self, rows: Mapping[str, int], values: np.ndarray, start: int) -> None:
        self._rows = rows  # name -> row, RESIDUAL_COLUMNS values each from ``start``
        self._values = values
        self._start = start

    def __getitem__(self, name: str) -> EffectorResidual:
        o = self._start + RESIDUAL_COLUMNS * self._rows[name]
        position, angle, within, reachable, saturated = self._values[o : o + RESIDUAL_COLUMNS].tolist()
        return EffectorResidual(position, angle, within != 0.0, reachable != 0.0, saturated != 0.0)

    def __contains__(self, name: object) -> bool:
        return name in self._rows

    def __iter__(self) -> Iterator[str]:
        return iter(self._rows)

    def __len__(self) -> int:
        return len(self._rows)

    def __repr__(self) -> str:
        return repr(dict(self.items()))


@dataclass(frozen=True)
class IKResult:
    """One tick's solution. ``q_rad`` is in RobotModel.joint_names order, always inside limits."""

    q_rad: np.ndarray
    support: Side
    residuals: Mapping[
        str, EffectorResidual
    ]  # keyed by effector: left_foot, right_foot, pelvis, left_hand, right_hand, head
    joints_at_limit: tuple[str, ...]
    iterations: int
    achieved: Mapping[str, Pose]  # world poses of the effector frames at q_rad, support foot anchored
    # (3,) the robot's centre of mass at q_rad in the support foot's frame (place it on any anchor)
    com_in_support_m: np.ndarray

    @classmethod
    def trusted(
        cls,
        q_rad: np.ndarray,
        support: Side,
        residuals: Mapping[str, EffectorResidual],
        joints_at_limit: tuple[str, ...],
        iterations: int,
        achieved: Mapping[str, Pose],
        com_in_support_m: np.ndarray,
    ) -> IKResult:
        """The solver's own result, every field already what it should be: straight into the
        instance, without the frozen dataclass's seven object.__setattr__ calls (every tick)."""
        result = object.__new__(cls)
        fields = result.__dict__  # item by item: less than an update() with keywords
        fields["q_rad"] = q_rad
        fields["support"] = support
        fields["residuals"] = residuals
        fields["joints_at_limit"] = joints_at_limit
        fields["iterations"] = iterations
        fields["achieved"] = achieved
        fields["com_in_support_m"] = com_in_support_m
        return result

    @property
    def all_within_tolerance(self) -> bool:
        return all(r.within_tolerance for r in self.residuals.values())

"""The stance sole's turn taken back by its hip (robot_idle/pipeline/control/stance_yaw_hold.py)."""

from __future__ import annotations

import math

from robot_idle.geometry.side import Side
from robot_idle.pipeline.control.stance_yaw_hold import StanceYawHold

DT = 0.01


def test_a_sole_turning_turns_the_pelvis_goal_the_other_way() -> None:
    hold = StanceYawHold(leak_s=0.0, max_rad=0.5)
    hold.update(Side.LEFT, 0.02, DT, 10.0)  # the support's first tick: its heading slip is the anchor
    for _ in range(20):
        offset = hold.update(Side.LEFT, 0.02 + 0.03, DT, 10.0)  # the sole has turned 0.03 rad since
    assert math.isclose(offset, -20 * 10.0 * DT * 0.03)


def test_a_new_support_foot_takes_its_landing_yaw_as_its_anchor() -> None:
    hold = StanceYawHold(leak_s=0.0, max_rad=0.5)
    hold.update(Side.LEFT, 0.0, DT, 10.0)
    held = hold.update(Side.LEFT, 0.01, DT, 10.0)
    # The right foot landed turned by 0.05 rad from its record: not a turn on the ground, the offset stays.
    assert hold.update(Side.RIGHT, 0.05, DT, 10.0) == held
    assert hold.update(Side.RIGHT, 0.05, DT, 10.0) == held


def test_the_offset_is_bounded_relaxes_and_is_zero_without_gain() -> None:
    hold = StanceYawHold(leak_s=0.1, max_rad=0.05)
    hold.update(Side.LEFT, 0.0, DT, 100.0)
    assert hold.update(Side.LEFT, 0.2, DT, 100.0) == -0.05
    for _ in range(100):
        relaxed = hold.update(Side.LEFT, 0.2, DT, 0.0)
    assert -1e-5 < relaxed < 0.0
    off = StanceYawHold(leak_s=0.1, max_rad=0.05)
    assert all(off.update(Side.LEFT, 0.1 * k, DT, 0.0) == 0.0 for k in range(10))

"""After a diagonal recovery step on sim/tall, the soles hold once the weight has settled.

Pushed diagonally forward (3.3 N s, 0.1 s, calm), the tall robot steps and stands staggered; as the
weight settles, 1.5-1.7 s after the push, a foot set down pitched (on its heel) became the IK's base and
its own tilt was taken for the body rolling onto the soles' edges: the untip term sent the CoM half a
sole length toward the soles' middle in one tick, and the foot it came onto slid 9.5-9.9 mm (eea02c9).
The untip now counts the smaller of the two loaded soles' tilts and comes in with it, not at a threshold.
"""

from __future__ import annotations

import pytest
from push_support import calm_push

PUSH_AT_S = 1.0


@pytest.mark.parametrize("direction_deg", [45.0, 315.0])
def test_soles_hold_after_a_diagonal_step(direction_deg: float) -> None:
    outcome, watch = calm_push("tall", direction_deg, 3.3, push_at_s=PUSH_AT_S)
    balance = outcome.report.extra["balance"]
    assert not outcome.report.fell and balance["steps"] >= 1
    assert 1000.0 * watch.slip_m < 3.0  # 9.5 (45 deg) and 9.9 mm (315 deg) at eea02c9

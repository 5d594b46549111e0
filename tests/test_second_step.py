"""The sideways two-step on sim/tall: the soles hold after the second step (MuJoCo, calm, as shipped).

Pushed sideways near the envelope (3.3985 N s), the tall robot puts its free foot out wide, the rebound rolls it
onto that sole, and the loaded foot steps in. The second foot landed as the body rolled back off the wide sole's
outer edge, the soles rocked edge to edge and the wide one came down turning on a corner: 4.77 and 6.17 mm of slip
after the recovery on these two pushes at 28ce7e7. robot_idle/pipeline/control/second_step.py bends the stance leg
while the second foot swings in, and it lands from lower and softer (2.10 and 1.79 mm).
"""

from __future__ import annotations

import pytest
from push_support import calm_push

PUSH_AT_S = 1.0
SLIP_AFTER_LIMIT_MM = 3.0  # the figure
MIN_TRAVEL_MM = 15.0  # and its "the recovery steps in the record"


@pytest.mark.parametrize(("direction_deg", "impulse_ns", "seed"), [(90.0, 3.25, 2), (270.0, 3.35, 2)])
def test_soles_hold_after_the_sideways_two_step(direction_deg: float, impulse_ns: float, seed: int) -> None:
    outcome, watch = calm_push("tall", direction_deg, impulse_ns, seed=seed, push_at_s=PUSH_AT_S)
    balance = outcome.report.extra["balance"]
    assert not outcome.report.fell
    records = balance["step_records"]
    # The two-step: the free foot out first, then the loaded one, each travelling a real step.
    assert balance["steps"] == 2 and records[0]["swing"] != records[1]["swing"]
    assert all(r["travel_mm"] >= MIN_TRAVEL_MM for r in records)
    assert 1000.0 * watch.slip_m < SLIP_AFTER_LIMIT_MM

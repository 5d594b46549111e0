"""After a backward recovery step on sim/tall, the soles hold once the rocking has set them down.

Pushed from the front inside the envelope (2.05 and 2.10 N s at 180 deg, calm), the tall robot steps back and rocks
over its new stance: the old stance foot is thrown up and comes down 16 mm forward and 10 mm out, the stepped foot is
lifted and comes down 33 mm from its record. The plan then had the feet 10-15 mm from where they were, the legs
squeezed the soles (3-5 N each way) and they crept 3.13 and 3.03 mm in the 1.5-3 s after the push (0bc94ae).
robot_idle/pipeline/control/recovered_stance.py has the plan follow the encoders once both soles are down.
"""

from __future__ import annotations

import pytest
from push_support import calm_push

PUSH_AT_S = 1.0


@pytest.mark.parametrize(("impulse_ns", "seed"), [(2.05, 1), (2.10, 3)])
def test_soles_hold_after_a_backward_step_and_its_rocking(impulse_ns: float, seed: int) -> None:
    outcome, watch = calm_push("tall", 180.0, impulse_ns, seed=seed, push_at_s=PUSH_AT_S)
    balance = outcome.report.extra["balance"]
    assert not outcome.report.fell and balance["steps"] == 1
    assert 1000.0 * watch.slip_m < 2.0  # 3.13 and 3.03 mm at 0bc94ae; 0.63 and 0.64 with the plan following

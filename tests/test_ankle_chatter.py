"""No tick-to-tick chatter of the leg targets in quiet stance (the ankle strategy's lead).

The ankle strategy leans the pelvis against the capture point's lead over the CoM, v / omega, with v the
kinematic CoM differenced from the encoders. Whenever the CoM crosses one encoder step in a tick, that
reads as a velocity spike (a step per tick), and applied at once the offset zigzagged the hip- and
ankle-pitch targets: p99 second difference 19.9 mrad on sim/default, calm, 8 s at 5e7d4a3, against 3.1 with
the ankle strategy off (a gaze saccade of the head: acceleration, not chatter). The offset now goes through a
play of the encoders' resolution while the stance is quiet (control/play.py).
"""

from __future__ import annotations

import numpy as np
import pytest

from robot_idle.app.chatter_measure import measure_chatter, second_difference_p99_rad
from robot_idle.app.simulate import SimOptions
from robot_idle.pipeline.control.play import play


def test_the_measure_sees_a_zigzag_not_a_quick_smooth_move() -> None:
    t = np.linspace(0.0, 1.0, 101)[:, None]
    smooth = np.hstack([0.3 * np.sin(3 * t), 0.2 * np.tanh(5 * (t - 0.5))])
    assert np.all(second_difference_p99_rad(smooth) < 1e-3)
    zigzag = smooth + 0.004 * (np.arange(101) % 2)[:, None]
    assert np.all(second_difference_p99_rad(zigzag) > 0.0075)  # 2 x 0.004, less the smooth part


def test_play_holds_within_its_width_and_follows_beyond_it() -> None:
    held = np.zeros(2)
    rng = np.random.default_rng(0)
    for _ in range(200):  # noise inside the play never moves the output
        held = play(held, rng.uniform(-0.7, 0.7, 2) * 0.001 / np.sqrt(2), 0.001)
    assert np.all(held == 0.0)
    outs = []
    for k in range(1, 30):  # a ramp many times the play: followed every tick, the play's width behind
        held = play(held, np.array([0.002 * k, 0.0]), 0.001)
        outs.append(held[0])
    assert outs[-1] == pytest.approx(0.002 * 29 - 0.001)
    assert np.allclose(np.diff(outs[1:]), 0.002)


# The old code's p99 (mrad, worst joint, calm, seed 0, 8 s): 19.9 on sim/default and on sim/tall
# (benchmarks/chatter.py on eea02c9), 3.1 with the ankle strategy off. The floor is a third of it.
@pytest.mark.parametrize("robot", ["default", "tall"])
def test_quiet_stance_targets_do_not_chatter(robot: str) -> None:
    chatter = measure_chatter(SimOptions(robot=robot, seconds=6.0, seed=0, mood="calm"))
    assert not chatter.fell
    legs = [v for name, v in chatter.per_joint_p99_rad.items() if "hip" in name or "ankle" in name or "knee" in name]
    assert legs and 1000.0 * max(legs) < 19.9 / 3.0, chatter

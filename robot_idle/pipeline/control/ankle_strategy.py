"""The ankle strategy's pelvis offset, one compiled kernel a tick (balance.py's ``_finish``).

Capture-point feedback through the ankles: the pelvis leans against the capture point's lead over the CoM
(v / omega), ``-gain * inside * (xi - com)``, bounded in length, and passed through a play (play.py) so an
encoder step read as a velocity spike does not zigzag the targets while the stance is quiet. ``inside`` is how
deep the capture point lies in the loaded soles (0 at their edge: there more ankle torque would tip the foot).

Compiled because it is a dozen float operations that cost less than the numpy calls they were written with
(two norms, five small-array operations, a copy). The same floats as that numpy version: every product and sum
in the same order, the norms as numpy's (``vectors.dot2``'s fused multiply-add, then sqrt); tested against it
(tests/test_tick_fast_paths.py).
"""

from __future__ import annotations

import math

from robot_idle.compiled import kernel
from robot_idle.geometry.vectors import dot2
from robot_idle.pipeline.control.play import play_xy


@kernel()
def ankle_offset(
    held_x: float,
    held_y: float,
    xi_x: float,
    xi_y: float,
    com_x: float,
    com_y: float,
    gain: float,
    inside: float,
    max_m: float,
    play_half_width_m: float,
) -> tuple[float, float]:
    """The new held offset (m, plan x and y): the shift ``-gain * inside * (xi - com)``, scaled down to ``max_m``
    if longer, then through the play (``play.play_xy(held, shift, play_half_width_m)``)."""
    k = -gain * inside
    shift_x = k * (xi_x - com_x)
    shift_y = k * (xi_y - com_y)
    norm = math.sqrt(dot2(shift_x, shift_y, shift_x, shift_y))
    if norm > max_m:
        scale = max_m / norm
        shift_x *= scale
        shift_y *= scale
    return play_xy(held_x, held_y, shift_x, shift_y, play_half_width_m)

"""A play (backlash) operator in the plane: what a signal must move before its output moves.

Used where a quantised measurement is turned into a target at once (the ankle strategy's pelvis offset,
from the CoM velocity differenced from the joint encoders): a measurement that jumps back and forth by
less than the play never reaches the target, one that moves many times the play is followed at once.
"""

from __future__ import annotations

import math

import numpy as np

from robot_idle.compiled import kernel
from robot_idle.geometry.vectors import dot2


def play(held: np.ndarray, value: np.ndarray, half_width: float) -> np.ndarray:
    """The output stays at ``held`` while ``value`` moves within ``half_width`` of it, and is dragged along
    at that distance once it moves farther: no lag beyond ``half_width`` for a signal much larger."""
    return np.array(play_xy(float(held[0]), float(held[1]), float(value[0]), float(value[1]), half_width))


@kernel()
def play_xy(held_x: float, held_y: float, value_x: float, value_y: float, half_width: float) -> tuple[float, float]:
    """``play`` on plane points given as floats (compiled kernels call it). The gap's length is numpy's norm of
    it (``dot2``'s fused multiply-add, then sqrt), so the same floats as on arrays."""
    gap_x = value_x - held_x
    gap_y = value_y - held_y
    norm = math.sqrt(dot2(gap_x, gap_y, gap_x, gap_y))
    if norm <= half_width:
        return held_x, held_y
    follow = 1.0 - half_width / norm
    return held_x + gap_x * follow, held_y + gap_y * follow

"""A play (backlash) operator in the plane: what a signal must move before its output moves.

Used where a quantised measurement is turned into a target at once (the ankle strategy's pelvis offset,
from the CoM velocity differenced from the joint encoders): a measurement that jumps back and forth by
less than the play never reaches the target, one that moves many times the play is followed at once.
"""

from __future__ import annotations

import numpy as np

from robot_idle.geometry import vectors


def play(held: np.ndarray, value: np.ndarray, half_width: float) -> np.ndarray:
    """The output stays at ``held`` while ``value`` moves within ``half_width`` of it, and is dragged along
    at that distance once it moves farther: no lag beyond ``half_width`` for a signal much larger."""
    gap = np.asarray(value, dtype=float) - held
    norm = vectors.norm(gap)
    if norm <= half_width:
        return np.array(held, dtype=float)
    return held + gap * (1.0 - half_width / norm)

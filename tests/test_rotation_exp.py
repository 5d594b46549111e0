"""rotation_exp is the inverse of rotation_log (MuJoCo's conversions), and a rotation."""

from __future__ import annotations

import numpy as np

from robot_idle.geometry.rotations import is_rotation, rotation_exp, rotation_log


def test_rotation_exp_inverts_rotation_log() -> None:
    rng = np.random.default_rng(7)
    for _ in range(200):
        axis = rng.normal(size=3)
        vec = axis / np.linalg.norm(axis) * rng.uniform(0.0, 3.0)  # angles below pi: the log is unique there
        rot = rotation_exp(vec)
        assert is_rotation(rot)
        assert np.allclose(rotation_log(rot), vec, atol=1e-9)


def test_rotation_exp_of_no_turn_is_the_identity() -> None:
    assert np.array_equal(rotation_exp(np.zeros(3)), np.eye(3))


def test_rotation_exp_turns_about_its_axis() -> None:
    rot = rotation_exp(np.array([0.0, 0.0, 0.5 * np.pi]))  # a quarter turn about z takes x to y
    assert np.allclose(rot @ np.array([1.0, 0.0, 0.0]), [0.0, 1.0, 0.0], atol=1e-12)

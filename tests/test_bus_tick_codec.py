"""The tick's conversions over all servos at once (bus/tick_codec.py) give bit for bit what the
per-joint definitions give (``JointUnits``, ``Register.from_raw`` / ``to_raw``), for every
catalogue model, both directions, offsets that put a joint's range across a full-turn encoder's
seam, readings anywhere in the register and goals far past the limits."""

from __future__ import annotations

import math

import numpy as np
import pytest

from robot_idle.bus.tick_codec import JointTicks, RegisterCodec
from robot_idle.servos.catalogue import catalogue
from robot_idle.servos.units import JointUnits, encoder_of

MODELS = list(catalogue().models.values())


def _joints(model, rng: np.random.Generator, n: int = 24) -> list[JointUnits]:
    joints = []
    for _ in range(n):
        lower = rng.uniform(-2.0, 0.0)
        upper = lower + rng.uniform(0.2, 2.5)
        offset = rng.uniform(-math.pi, math.pi) if rng.random() < 0.5 else 0.0
        joints.append(JointUnits(encoder_of(model), int(rng.choice([1, -1])), offset, lower, upper))
    return joints


@pytest.mark.parametrize("model", MODELS, ids=lambda m: m.name)
def test_ticks_and_radians_match_the_per_joint_mapping_exactly(model) -> None:
    rng = np.random.default_rng(model.model_number)
    joints = _joints(model, rng)
    codec = JointTicks(joints, [model.velocity_unit_rad_s] * len(joints))
    for _ in range(50):
        ticks = rng.integers(model.min_tick, model.max_tick + 1, len(joints))
        expected = [u.ticks_to_rad(int(t)) for u, t in zip(joints, ticks)]
        assert codec.to_rad(ticks).tolist() == expected
        q = rng.uniform(-4.0, 4.0, len(joints)) * rng.choice([1.0, 1e3, 1e300], len(joints))
        assert codec.to_ticks(q).tolist() == [u.rad_to_ticks(float(x)) for u, x in zip(joints, q)]
        raw = rng.integers(-2000, 2000, len(joints))
        velocity = [u.velocity_to_rad_s(int(r) * model.velocity_unit_rad_s) for u, r in zip(joints, raw)]
        assert codec.velocity_to_rad_s(raw).tolist() == velocity


@pytest.mark.parametrize("model", MODELS, ids=lambda m: m.name)
@pytest.mark.parametrize("name", ["present_position", "present_velocity", "goal_position"])
def test_register_bytes_match_the_per_register_encoding_exactly(model, name: str) -> None:
    if not model.has(name):
        pytest.skip(f"{model.name} has no {name}")
    register = model.register(name)
    order = "big" if model.big_endian else "little"
    codec = RegisterCodec(register, model.big_endian)
    rng = np.random.default_rng(register.address + model.model_number)
    size = register.size_bytes
    raw = rng.integers(0, 256, (40, size + 3), dtype=np.uint8)  # the register 2 bytes into each row
    expected = [register.from_raw(int.from_bytes(bytes(row[2 : 2 + size]), order)) for row in raw]
    assert codec.decode(raw, 2).tolist() == expected
    values = rng.integers(-(1 << (8 * size)), 1 << (8 * size), 40)
    encoded = b"".join(register.to_raw(int(v)).to_bytes(size, order) for v in values)
    assert codec.encode(values) == encoded

"""Radians <-> ticks for every catalogue model: in memory, and on the wire through the real SDKs."""

from __future__ import annotations

import math

import numpy as np
import pytest

from robot_idle.emulator import BusEmulator
from robot_idle.servos.catalogue import Protocol, Vendor, catalogue
from robot_idle.servos.units import JointUnits, encoder_of, offset_for_reference

MODELS = list(catalogue().models.values())


def _units(model, direction: int, offset: float, lower: float = -1.2, upper: float = 1.2) -> JointUnits:
    return JointUnits(encoder_of(model), direction, offset, lower, upper)


@pytest.mark.parametrize("model", MODELS, ids=lambda m: m.name)
@pytest.mark.parametrize("direction", [1, -1])
def test_round_trip_within_half_a_tick(model, direction: int) -> None:
    units = _units(model, direction, offset=0.3 * direction)
    rng = np.random.default_rng(model.model_number)
    low, high = units.allowed_ticks()
    for q in rng.uniform(units.lower_rad, units.upper_rad, 200):
        ticks = units.rad_to_ticks(q)
        assert model.min_tick <= ticks <= model.max_tick
        error = abs(units.ticks_to_rad(ticks) - q)
        if low <= round(units.rad_to_ticks_exact(q)) <= high:
            assert error <= 0.5 * model.rad_per_tick + 1e-12
        else:
            # Within half a tick of a limit the nearest tick lies past it: rad_to_ticks rounds
            # inwards instead, so the angle sent is inside the limits and under a tick away.
            assert error < model.rad_per_tick
            assert units.lower_rad <= units.ticks_to_rad(ticks) <= units.upper_rad


@pytest.mark.parametrize("model", MODELS, ids=lambda m: m.name)
def test_targets_beyond_limits_are_clamped_to_the_limits(model) -> None:
    units = _units(model, 1, 0.0, lower=-0.5, upper=0.7)
    assert units.ticks_to_rad(units.rad_to_ticks(5.0)) == pytest.approx(0.7, abs=model.rad_per_tick)
    assert units.ticks_to_rad(units.rad_to_ticks(-5.0)) == pytest.approx(-0.5, abs=model.rad_per_tick)


def test_full_turn_encoder_unwraps_across_the_seam() -> None:
    model = catalogue().model("XM430-W350")
    # A joint calibrated so that its range straddles the encoder's 4095 -> 0 seam.
    units = JointUnits(encoder_of(model), 1, offset_rad=math.pi - 0.05, lower_rad=-0.3, upper_rad=0.3)
    readings = [4080, 4095, 0, 10]
    angles = [units.ticks_to_rad(t) for t in readings]
    assert all(b > a for a, b in zip(angles, angles[1:])), angles
    assert max(abs(a) for a in angles) < 0.3
    assert not units.limits_fit_encoder()  # such a calibration is refused when the backend is built


@pytest.mark.parametrize("model", MODELS, ids=lambda m: m.name)
@pytest.mark.parametrize("direction", [1, -1])
def test_calibration_offset_makes_the_reading_the_reference(model, direction: int) -> None:
    encoder = encoder_of(model)
    for ticks in (0, 17, model.centre_tick, model.max_tick - 3, model.max_tick):
        reference = 0.4
        offset = offset_for_reference(encoder, direction, reference, ticks)
        if encoder.full_turn_ticks is not None:
            assert -math.pi < offset <= math.pi
        units = JointUnits(encoder, direction, offset, -1.0, 1.0)
        assert units.ticks_to_rad(ticks) == pytest.approx(reference, abs=1e-9)


def _link_for(model, port: str):
    if model.vendor is Vendor.DYNAMIXEL:
        from robot_idle.bus.dynamixel import DynamixelLink

        return DynamixelLink(port, 1_000_000, 6.0, 2.0 if model.protocol is Protocol.DYNAMIXEL_2 else 1.0)
    from robot_idle.bus.feetech import FeetechLink

    return FeetechLink(port, 1_000_000, 6.0, model.big_endian)


@pytest.mark.parametrize("model", MODELS, ids=lambda m: m.name)
def test_round_trip_on_the_wire_through_the_real_sdk(model) -> None:
    """Goal written in radians, read back by the emulated servo and by the host, in radians."""
    with BusEmulator.with_models({3: model}, baud_bps=1_000_000) as emulator:
        link = _link_for(model, emulator.port)
        link.open()
        try:
            assert link.ping(3) == model.model_number
            units = _units(model, -1, 0.2)
            goal = model.register("goal_position")
            for q in (-1.0, -0.31, 0.0, 0.77, 1.1):
                ticks = units.rad_to_ticks(q)
                link.write(3, goal.address, link.encode(goal, ticks))
                assert emulator.servo(3).goal_tick() == ticks
                echoed = link.decode(goal, link.read(3, goal.address, goal.size_bytes).data)
                assert units.ticks_to_rad(echoed) == pytest.approx(q, abs=0.5 * model.rad_per_tick)
            # Present position: set on the emulated shaft, read through the SDK.
            present = model.register("present_position")
            emulator.servo(3).set_external_state(units.rad_to_ticks_exact(0.5), 0.0)
            emulator.servo(3).drive_externally()
            raw = link.decode(present, link.read(3, present.address, present.size_bytes).data)
            assert units.ticks_to_rad(raw) == pytest.approx(0.5, abs=0.5 * model.rad_per_tick)
        finally:
            link.close()

"""Every read a bus repeats through a run asks for a block with a reply length no other has (a late
reply of one must not pass for another's: ``bus/reply_lengths.py``), on every servo model the
catalogue knows."""

from __future__ import annotations

import pytest

from robot_idle.bus.channels import span
from robot_idle.bus.reply_lengths import ReplyLengths
from robot_idle.servos.catalogue import catalogue

# The repeated reads of a run besides the tick's, in the order a run first makes them.
REPEATED = (
    ("present_input_voltage", "present_temperature", "hardware_error_status"),  # the monitoring pass
    ("torque_enable",),  # the rebooted-servo check
    ("bus_watchdog",),  # the watchdog check
    ("hardware_error_status",),  # after an alert bit
)


@pytest.mark.parametrize("name", catalogue().names)
@pytest.mark.parametrize("read_velocity", [True, False])
def test_each_repeated_read_has_its_own_reply_length(name, read_velocity) -> None:
    model = catalogue().model(name)
    state = [model.register("present_position")]
    if read_velocity and model.has("present_velocity"):
        state.append(model.register("present_velocity"))
    tick = span(state)
    lengths = ReplyLengths([model], tick)
    asked = [tick]
    for names in REPEATED:
        registers = [model.register(n) for n in names if model.has(n)]
        if registers:
            asked.append(span(registers))
    blocks = [lengths.block(*wanted) for wanted in asked]
    assert (blocks[0].start, blocks[0].length) == tick  # the tick's read is never widened
    assert len({b.length for b in blocks}) == len(set(asked))
    for (start, length), block in zip(asked, blocks):
        assert block.start + block.wanted_offset == start and block.wanted_length == length
        assert block.start >= 0 and block.start + block.length <= model.table_size_bytes
        assert lengths.block(start, length) == block  # the same block every time it is asked
        data = bytes(range(block.start, block.start + block.length))
        assert block.wanted(data) == bytes(range(start, start + length))


def test_the_feetech_monitoring_pass_no_longer_shares_the_ticks_length() -> None:
    """The case the soak found: STS position + velocity (56..59) and voltage .. status (62..65), both 4 bytes."""
    model = catalogue().model("STS3215")
    tick = span([model.register("present_position"), model.register("present_velocity")])
    health = span(
        [model.register(n) for n in ("present_input_voltage", "present_temperature", "hardware_error_status")]
    )
    assert tick[1] == health[1] == 4
    block = ReplyLengths([model], tick).block(*health)
    assert (block.start, block.length) == (62, 5)  # one byte more: the moving flag at 66

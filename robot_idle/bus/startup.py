"""The start-up ping: every servo of the file must answer, with the model the file names.

A ping that gets no answer is tried once more (a glitch is not a missing servo). The
model number, and the firmware where the model has the register, are reads like any other:
a lost or corrupt reply is retried up to ``bus.retries`` times, and if it stays lost the
error says it happened here, naming the servo. Missing and wrong servos are named in one
line, all at once.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from robot_idle.bus.channels import ServoChannel
from robot_idle.bus.link import StatusError
from robot_idle.bus.transactions import Transactions
from robot_idle.errors import BusError
from robot_idle.servos.catalogue import UnknownServoModel, catalogue


@dataclass(frozen=True)
class StartupCheck:
    """What ping-all found."""

    found: Mapping[int, str]
    firmware: Mapping[int, int]


def ping_all(channels: Sequence[ServoChannel], transactions: Transactions) -> StartupCheck:
    """Every configured servo must answer with the configured model; one line names the rest."""
    link = transactions.link
    found: dict[int, str] = {}
    firmware: dict[int, int] = {}
    missing: list[str] = []
    wrong: list[str] = []
    for ch in channels:
        try:
            number = _model_number(ch, transactions)
            if number is None:
                missing.append(f"id {ch.servo_id} ({ch.joint})")
                continue
            if number != ch.model.model_number:
                try:
                    actual = catalogue().by_number(ch.model.vendor, number).name
                except UnknownServoModel:
                    actual = f"model number {number}"
                wrong.append(f"id {ch.servo_id} ({ch.joint}) is {actual}, the file says {ch.model.name}")
                continue
            found[ch.servo_id] = ch.model.name
            if ch.model.has("firmware_version"):
                firmware[ch.servo_id] = transactions.read_value(ch.servo_id, ch.model.register("firmware_version"))
        except StatusError as exc:
            raise BusError(
                f"{link.port_name}: during the start-up ping, {ch.label()} answered but its reply to a read was "
                f"{exc.kind.value} {1 + transactions.retries} time(s) (bus.retries {transactions.retries}); "
                "check its cable and power"
            ) from None
    if missing or wrong:
        parts = []
        if missing:
            parts.append(f"{len(missing)} servo(s) not answering: {', '.join(missing)}")
        if wrong:
            parts.append(f"wrong model: {'; '.join(wrong)}")
        raise BusError(
            f"{link.port_name} at {link.baud_bps} bps: {'; '.join(parts)}. Check power and cables, "
            f"or run `robot-idle scan --port {link.port_name}` to see what is on the bus"
        )
    return StartupCheck(found=found, firmware=firmware)


def _model_number(ch: ServoChannel, transactions: Transactions) -> int | None:
    """The servo's model number; None if it does not answer the ping, twice.

    On links whose ping reads the model-number register (Feetech), that read's lost reply
    raises StatusError like any read, and is retried here like any read.
    """
    link = transactions.link
    number = transactions.transact(lambda: link.ping(ch.servo_id))
    if number is None:
        number = transactions.transact(lambda: link.ping(ch.servo_id))  # one retry: a glitch is not a missing servo
    return number

"""The start-up ping: every servo of the file must answer, with the model the file names.

A ping that gets no answer is tried once more (a glitch is not a missing servo), and the servos still
missing once more after a pause (a host stall is not one either); a servo whose pings got broken bytes and no
model number is named as garbled (two servos on one id), even where a retry then got no reply at all. The
model number, and the firmware where the model has the register, are reads like any other:
a lost or corrupt reply is retried up to ``bus.retries`` times, and if it stays lost the
error says it happened here, naming the servo. Missing and wrong servos are named in one
line, all at once. When servos are missing, the first of them is pinged at the other rates
its model can run at: a bus set to another rate than the file's ``bus.baud_bps`` is then
named with the rate it answers at, instead of looking like twenty unplugged servos.
"""

from __future__ import annotations

import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from robot_idle.bus.channels import ServoChannel
from robot_idle.bus.guarded_port import PortLost
from robot_idle.bus.link import GARBLED_PING, GarbledPing, ServoLink, StatusError
from robot_idle.bus.sdk_bauds import SDK_BAUDS, sdk_baud
from robot_idle.bus.transactions import Transactions
from robot_idle.errors import BusError
from robot_idle.servos.catalogue import UnknownServoModel, catalogue

# The pause before the missing servos are pinged once more: longer than the host stalls measured on a loaded
# host (170-290 ms, docs/unattended.md), which lost a ping and its retry together.
SECOND_LOOK_S = 0.3


@dataclass(frozen=True)
class StartupCheck:
    """What ping-all found."""

    found: Mapping[int, str]
    firmware: Mapping[int, int]


def ping_all(channels: Sequence[ServoChannel], transactions: Transactions, hardware_file: str) -> StartupCheck:
    """Every configured servo must answer with the configured model; one line names the rest."""
    link = transactions.link
    found: dict[int, str] = {}
    firmware: dict[int, int] = {}
    missing: list[ServoChannel] = []
    wrong: list[str] = []

    def look(chs: Sequence[ServoChannel]) -> None:
        for ch in chs:
            try:
                number = _model_number(ch, transactions)
                if number is None:
                    missing.append(ch)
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
            except _GarbledPings as exc:
                raise BusError(
                    f"{link.port_name}: during the start-up ping, {ch.label()}: {GARBLED_PING}, "
                    f"{exc.garbled} of {exc.tries} tries{'' if exc.garbled == exc.tries else ', no reply to the rest'} "
                    f"(bus.retries {transactions.retries}); power the servos one at a time to see which share it"
                ) from None
            except StatusError as exc:
                raise BusError(
                    f"{link.port_name}: during the start-up ping, {ch.label()} answered but its reply to a read was "
                    f"{exc.kind.value} {1 + transactions.retries} time(s) (bus.retries {transactions.retries}); "
                    "check its cable and power"
                ) from None

    look(channels)
    if missing:
        # One more look after a pause: a host stall through a ping and its retry made healthy servos "missing"
        # (a newcomer trial, a loaded host: ids 1-3 named with the one really silenced).
        time.sleep(SECOND_LOOK_S)
        first_pass, missing[:] = list(missing), []
        look(first_pass)
    if missing or wrong:
        parts = []
        if missing:
            names = ", ".join(f"id {ch.servo_id} ({ch.joint})" for ch in missing)
            parts.append(f"{len(missing)} servo(s) not answering: {names}")
        if wrong:
            parts.append(f"wrong model: {'; '.join(wrong)}")
        file_bps = link.baud_bps
        other_bps = _answering_rate(missing[0], transactions) if missing else None
        advice = (
            f"Check power and cables, or run `robot-idle scan --port {link.port_name}` to see what is on the bus"
            if other_bps is None
            else f"But id {missing[0].servo_id} ({missing[0].joint}) answers at {other_bps} bps: the servos run at "
            f"another rate than {hardware_file}: bus.baud_bps {file_bps}; set it to {other_bps}, or give each "
            "servo the file's rate with `robot-idle setup --assign JOINT`"
        )
        raise BusError(f"{link.port_name} at {file_bps} bps: {'; '.join(parts)}. {advice}")
    return StartupCheck(found=found, firmware=firmware)


def _answering_rate(ch: ServoChannel, transactions: Transactions) -> int | None:
    """The first other rate (fastest first) at which the servo answers a ping; the port is left
    at its own rate again (unless it vanished meanwhile)."""
    link = transactions.link
    own_bps = link.baud_bps
    accepted = SDK_BAUDS[ch.model.vendor]
    candidates = {sdk_baud(bps, accepted) for bps in ch.model.baud_rates.values()}
    rates = sorted((r for r in candidates if r is not None and r != own_bps), reverse=True)
    found: int | None = None
    try:
        for rate in rates:
            link.set_baud_rate(rate)
            if _answers(link, ch.servo_id):
                found = rate
                break
    except PortLost:
        raise
    except BusError:
        found = None  # the probe only adds a hint: an adapter refusing a rate ends it
    link.set_baud_rate(own_bps)
    return found


def _answers(link: ServoLink, servo_id: int) -> bool:
    try:
        return link.ping(servo_id) is not None
    except PortLost:
        raise
    except BusError:
        return False  # a garbled answer at a wrong rate is no answer


class _GarbledPings(BusError):
    """A servo's start-up pings got no model number and at least one garbled answer."""

    def __init__(self, garbled: int, tries: int) -> None:
        super().__init__(f"{garbled} of {tries} pings garbled")
        self.garbled, self.tries = garbled, tries


def _model_number(ch: ServoChannel, transactions: Transactions) -> int | None:
    """The servo's model number; None if it does not answer the ping, twice; _GarbledPings if no try got the
    number and one was answered in broken bytes (two servos on its id), whatever the others did: a garbled answer
    is something on the id, and a retry that then times out does not make it a missing servo.

    On links whose ping reads the model-number register (Feetech), that read's lost reply
    raises StatusError like any read, and is retried here like any read.
    """
    link = transactions.link
    tries = garbled = 0

    def ping() -> int | None:
        nonlocal tries, garbled
        tries += 1
        try:
            return link.ping(ch.servo_id)
        except GarbledPing:
            garbled += 1
            raise

    for _ in range(2):  # one retry: a glitch is not a missing servo
        try:
            number = transactions.transact(ping)
        except GarbledPing:
            number = None  # a corrupt reply past the retries gets the same one more try as a lost one
        if number is not None:
            return number
    if garbled:
        raise _GarbledPings(garbled, tries)
    return None

"""Giving one new servo its id and baud rate from the hardware file.

Servos leave the factory with the same id (1) and a vendor baud rate, so they are set up one
at a time: only that servo on the bus. It is looked for at every rate of its model (its
factory id first, then every id), must be the model the file names, and then gets the
joint's id and the bus's baud rate, EEPROM-guard rules applied (torque off; Feetech's Lock
cleared while writing and set again), and is pinged back at the new id and rate.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass

from robot_idle.bus.hardware_file import HardwareConfig
from robot_idle.bus.link import GarbledPing, ServoLink
from robot_idle.bus.stats import BusCounters
from robot_idle.bus.tools.scan import PING_TRIES, ScanPass, ping_tries, scan_passes
from robot_idle.bus.transactions import Transactions
from robot_idle.errors import BusError
from robot_idle.servos.catalogue import EepromGuard, Protocol, Register, ServoModel, Vendor

MAX_ID = 252
# After a write nobody waits an answer for: long enough for one to pass.
SETTLE_S = 0.02


def _transactions(link: ServoLink) -> Transactions:
    """The link's transactions with a servo known to be there: a reply lost or spoilt on the way (line noise; on
    a loaded host, an answer later than the tool's short margin) is tried again, up to PING_TRIES in all, as the
    run's reads and writes are. Every action given is one that may be repeated (a write of the same value)."""
    return Transactions(link, PING_TRIES - 1, BusCounters(), ())


def _ping_back(link: ServoLink, servo_id: int) -> int | GarbledPing | None:
    """The model number of a servo that should now answer at ``servo_id``: a ping without an answer is
    tried again (the servo is expected there), up to PING_TRIES in all (ping_tries tries a lost or spoilt
    model-number read again itself)."""
    number: int | GarbledPing | None = None
    for _ in range(PING_TRIES):
        number = ping_tries(servo_id, link.ping)
        if number is not None:
            return number
    return number


@dataclass(frozen=True)
class FoundAt:
    servo_id: int
    baud_bps: int
    model_number: int


def _family(model: ServoModel) -> ScanPass:
    for scan in scan_passes([model.vendor.value], sorted(set(model.baud_rates.values()))):
        if model.protocol in scan.protocols:
            return scan
    raise BusError(f"no scan pass speaks {model.name}'s protocol {model.protocol.value}")


def find_single_servo(
    port: str, model: ServoModel, status_timeout_ms: float, progress: Callable[[str], None] = lambda _m: None
) -> FoundAt:
    """The one servo on the bus, at whichever of its model's rates it answers."""
    scan = _family(model)
    factory_id = model.register("id").default
    found: list[FoundAt] = []
    for full in (False, True):  # the factory id at every rate first: that is where a new servo is
        for baud in scan.bauds_bps:
            progress(f"looking for a {model.name} at {baud} bps" + (", every id" if full else f", id {factory_id}"))
            link = scan.make_link(port, baud, status_timeout_ms, model.big_endian)
            try:
                link.open()
                if model.protocol is Protocol.DYNAMIXEL_2 and full:
                    answers = link.broadcast_ping() or {}
                else:
                    ids = range(MAX_ID + 1) if full else [factory_id]
                    answers = {}
                    for i in ids:
                        number = ping_tries(i, link.ping)  # one corrupt reply is line noise: pinged again
                        if isinstance(number, GarbledPing):
                            raise BusError(
                                f"{number} at {baud} bps; setup --assign wants the new servo alone on the bus"
                            )
                        if number is not None:
                            answers[i] = number
            finally:
                link.close()
            found += [FoundAt(i, baud, n) for i, n in answers.items()]
        if found:
            break
    if not found:
        raise BusError(
            f"{port}: no {model.name} answered at {', '.join(map(str, scan.bauds_bps))} bps; check its "
            "power and cable, and that the adapter suits it (TTL or RS-485)"
        )
    if len(found) > 1:
        listed = ", ".join(f"id {f.servo_id} at {f.baud_bps} bps" for f in found)
        raise BusError(f"{port}: more than one servo answered ({listed}); connect only the one to set up")
    servo = found[0]
    if servo.model_number != model.model_number:
        raise BusError(
            f"{port}: the servo at id {servo.servo_id} has model number {servo.model_number}, "
            f"not a {model.name} ({model.model_number}) as the file says"
        )
    return servo


def assign(port: str, hardware: HardwareConfig, joint: str, found: FoundAt, status_timeout_ms: float) -> None:
    """Write the joint's id and the bus's baud rate into the found servo, then ping it back."""
    model = hardware.servo_model(joint)
    target_id = hardware.joints[joint].id
    target_baud = hardware.bus.baud_bps
    scan = _family(model)
    id_register = model.register("id")
    baud_register = model.register("baud_rate")
    lock = model.register("lock") if model.eeprom_guard is EepromGuard.LOCK_FLAG and model.has("lock") else None
    # Feetech keeps EEPROM writes past a power cycle only with Lock cleared meanwhile.
    feetech_lock = lock if lock is not None and model.vendor is Vendor.FEETECH else None

    def write_blind(link: ServoLink, servo_id: int, register: Register, value: int) -> None:
        link.write_no_reply(servo_id, register.address, link.encode(register, value))
        time.sleep(SETTLE_S)  # let an answer from the new id / at the new rate go by

    link = scan.make_link(port, found.baud_bps, status_timeout_ms, model.big_endian)
    link.open()
    try:
        bus = _transactions(link)
        bus.write_value(found.servo_id, model.register("torque_enable"), 0)
        if feetech_lock is not None:
            bus.write_value(found.servo_id, feetech_lock, 0)
        servo_id = found.servo_id
        if target_id != servo_id:
            write_blind(link, servo_id, id_register, target_id)
            servo_id = target_id
            if _ping_back(link, servo_id) != model.model_number:
                raise BusError(f"{port}: the servo did not take id {target_id}")
        if found.baud_bps != target_baud:
            write_blind(link, servo_id, baud_register, model.baud_register_value(target_baud))
    finally:
        link.close()
    link = scan.make_link(port, target_baud, status_timeout_ms, model.big_endian)
    link.open()
    try:
        bus = _transactions(link)
        if feetech_lock is not None:
            bus.write_value(target_id, feetech_lock, 1)
        number = _ping_back(link, target_id)
    finally:
        link.close()
    if number != model.model_number:
        raise BusError(f"{port}: after writing, no {model.name} answers at id {target_id}, {target_baud} bps")

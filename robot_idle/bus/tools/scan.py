"""Finding servos on a port: every protocol and baud rate the vendors use.

Dynamixel 2.0 answers a broadcast ping at each baud rate (one round per rate). Dynamixel
1.0 and Feetech have none, so each id is pinged in turn, and the model-number register
tells the model apart (Dynamixel 1.0 keeps it at address 0, Feetech at 3, in little-endian
on STS and big-endian on SCS). A baud rate a servo uses but the SDK does not list is tried
at the nearest rate the SDK accepts, within the 3 % a UART tolerates.

An id whose ping is answered with bytes that are no packet, PING_TRIES times in a row, is
listed apart (``GarbledId``): something is there, most often two servos on one id, whose
replies collide. One corrupt reply is line noise, and that id is pinged again. A Dynamixel
2.0 broadcast ping that read garbage cannot say whose it was: each id it did not find is
then pinged on its own.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from typing import TypeVar

from robot_idle.bus.link import GARBLED_PING, GarbledPing, RawPingLink, ServoLink, StatusError, StatusFailure
from robot_idle.bus.sdk_bauds import DYNAMIXEL_SDK_BAUDS, FEETECH_SDK_BAUDS, sdk_baud
from robot_idle.errors import BusError
from robot_idle.servos.catalogue import Protocol, ServoModel, UnknownServoModel, Vendor, catalogue

T = TypeVar("T")


@dataclass(frozen=True)
class FoundServo:
    vendor: Vendor
    protocol: str
    baud_bps: int
    servo_id: int
    model_number: int
    model: str | None
    firmware: int | None

    def describe(self) -> str:
        name = self.model or f"unknown model (number {self.model_number})"
        firmware = f", firmware {self.firmware}" if self.firmware is not None else ""
        return f"id {self.servo_id:3d}  {name:12s} (model number {self.model_number}{firmware})"


@dataclass(frozen=True)
class GarbledId:
    """An id whose ping was answered with garbage every time: something is there, but unreadable."""

    pass_name: str
    baud_bps: int
    servo_id: int

    def describe(self) -> str:
        return f"servo {self.servo_id}: {GARBLED_PING}"


@dataclass(frozen=True)
class Findings:
    """What answered at one rate (or a whole scan): the servos, and the ids that answered garbled."""

    found: list[FoundServo]
    garbled: list[GarbledId]


#: Pings of one id before its corrupt replies are taken for something there (not line noise).
PING_TRIES = 3

Finder = Callable[[ServoLink, str, int, Sequence[int], Sequence[FoundServo]], Findings]


@dataclass(frozen=True)
class ScanPass:
    """One protocol family at the baud rates its servos can be set to."""

    name: str
    vendor: Vendor
    protocols: tuple[Protocol, ...]
    bauds_bps: tuple[int, ...]
    make_link: Callable[..., ServoLink]  # (port, baud_bps, status_timeout_ms, big_endian=False)
    find: Finder


def scan_passes(
    vendors: Iterable[str] = ("dynamixel", "feetech"), bauds_bps: Sequence[int] | None = None
) -> list[ScanPass]:
    """What to try: per protocol family, the rates from the catalogue's baud tables (or ``bauds_bps``)."""
    wanted = {Vendor(v) for v in vendors}
    passes = []
    for family in FAMILIES:
        name, vendor, protocols, accepted, make_link, find = family
        if vendor not in wanted:
            continue
        if bauds_bps:
            candidates = {sdk_baud(b, accepted) for b in bauds_bps}
        else:
            candidates = {
                sdk_baud(bps, accepted)
                for model in catalogue().models.values()
                if model.protocol in protocols
                for bps in model.baud_rates.values()
            }
        rates = sorted((r for r in candidates if r is not None), reverse=True)  # fast first
        passes.append(ScanPass(name, vendor, protocols, tuple(rates), make_link, find))
    return passes


def _model_numbers(protocols: Sequence[Protocol]) -> dict[tuple[Protocol, int], ServoModel]:
    return {(m.protocol, m.model_number): m for m in catalogue().models.values() if m.protocol in protocols}


def _firmware(link: ServoLink, model: ServoModel | None, servo_id: int) -> int | None:
    if model is None or not model.has("firmware_version"):
        return None
    register = model.register("firmware_version")
    try:
        return link.decode(register, link.read(servo_id, register.address, register.size_bytes).data)
    except StatusError:
        return None


def ping_tries(servo_id: int, ping: Callable[[int], T]) -> T | GarbledPing | None:
    """``ping(servo_id)``'s answer; None if nothing answered; GarbledPing if every try came back corrupt. A ping
    answered whose model-number read then went missing or corrupt is tried again as well (a servo is there); the
    last try's StatusError is raised."""
    garbled: GarbledPing | None = None
    for attempt in range(PING_TRIES):
        try:
            return ping(servo_id)
        except GarbledPing as exc:
            garbled = exc  # line noise, or two servos: a second try tells
        except StatusError:
            # The read's reply lost or spoilt (line noise; on a loaded host, later than the tool's short margin):
            # `setup --assign` stopped on one such reply at the factory id (CI, a loaded host).
            if attempt == PING_TRIES - 1:
                raise
    return garbled


def _scan_dynamixel_2(
    link: ServoLink, name: str, baud: int, ids: Sequence[int], _found: Sequence[FoundServo]
) -> Findings:
    corrupt_before = link.failed_status[StatusFailure.CORRUPT]
    answers = {i: n for i, n in (link.broadcast_ping() or {}).items() if i in ids}
    garbled = []
    if link.failed_status[StatusFailure.CORRUPT] > corrupt_before:  # the broadcast read garbage: whose?
        for servo_id in (i for i in ids if i not in answers):
            number = ping_tries(servo_id, link.ping)
            if isinstance(number, GarbledPing):
                garbled.append(GarbledId(name, baud, servo_id))
            elif number is not None:
                answers[servo_id] = number
    found = []
    for servo_id, number in sorted(answers.items()):
        try:
            model = catalogue().by_number(Vendor.DYNAMIXEL, number)
        except UnknownServoModel:
            model = None
        found.append(
            FoundServo(
                Vendor.DYNAMIXEL,
                "2.0",
                baud,
                servo_id,
                number,
                model.name if model else None,
                _firmware(link, model, servo_id),
            )
        )
    return Findings(found, garbled)


def _scan_dynamixel_1(
    link: ServoLink, name: str, baud: int, ids: Sequence[int], _found: Sequence[FoundServo]
) -> Findings:
    known = _model_numbers((Protocol.DYNAMIXEL_1,))
    found, garbled = [], []
    for servo_id in ids:
        number = ping_tries(servo_id, link.ping)
        if isinstance(number, GarbledPing):
            garbled.append(GarbledId(name, baud, servo_id))
            continue
        if number is None:
            continue
        model = known.get((Protocol.DYNAMIXEL_1, number))
        if model is None:
            continue  # a Feetech servo answers 1.0-style pings too; its own pass names it
        found.append(
            FoundServo(Vendor.DYNAMIXEL, "1.0", baud, servo_id, number, model.name, _firmware(link, model, servo_id))
        )
    return Findings(found, garbled)


def _scan_feetech(
    link: ServoLink, name: str, baud: int, ids: Sequence[int], found_before: Sequence[FoundServo]
) -> Findings:
    if not isinstance(link, RawPingLink):  # the feetech pass makes FeetechLinks, which have it
        raise BusError(f"{link.port_name}: a Feetech scan needs a link with ping_raw, not {type(link).__name__}")
    taken = {f.servo_id for f in found_before if f.baud_bps == baud and f.protocol == "1.0"}
    known = _model_numbers((Protocol.FEETECH_STS, Protocol.FEETECH_SCS))
    found, garbled = [], []
    for servo_id in ids:
        raw = ping_tries(servo_id, link.ping_raw)
        if isinstance(raw, GarbledPing):
            garbled.append(GarbledId(name, baud, servo_id))
            continue
        if raw is None or servo_id in taken:
            continue
        little, big = int.from_bytes(raw, "little"), int.from_bytes(raw, "big")
        model = known.get((Protocol.FEETECH_STS, little)) or known.get((Protocol.FEETECH_SCS, big))
        number = model.model_number if model else little
        found.append(
            FoundServo(
                Vendor.FEETECH,
                model.protocol.value if model else "sts/scs",
                baud,
                servo_id,
                number,
                model.name if model else None,
                _firmware(link, model, servo_id),
            )
        )
    return Findings(found, garbled)


def scan_port(
    port: str,
    passes: Sequence[ScanPass],
    ids: Sequence[int],
    status_timeout_ms: float,
    progress: Callable[[str], None] = lambda _m: None,
) -> Findings:
    """Every servo that answers, per protocol family and baud rate, and every id answering garbled."""
    found: list[FoundServo] = []
    garbled: list[GarbledId] = []
    for scan in passes:
        for baud in scan.bauds_bps:
            progress(f"{scan.name} at {baud} bps")
            link = scan.make_link(port, baud, status_timeout_ms)
            try:
                link.open()
                here = scan.find(link, scan.name, baud, ids, found)
            finally:
                link.close()
            found.extend(here.found)
            garbled.extend(here.garbled)
    return Findings(found, garbled)


def _dynamixel_link(protocol: float) -> Callable[..., ServoLink]:
    def make(port: str, baud: int, status_timeout_ms: float, big_endian: bool = False) -> ServoLink:
        from robot_idle.bus.dynamixel import DynamixelLink

        return DynamixelLink(port, baud, status_timeout_ms, protocol)

    return make


def _feetech_link(port: str, baud: int, status_timeout_ms: float, big_endian: bool = False) -> ServoLink:
    from robot_idle.bus.feetech import FeetechLink

    return FeetechLink(port, baud, status_timeout_ms, big_endian=big_endian)


# name, vendor, protocols, SDK baud rates, link, finder
FAMILIES = (
    (
        "dynamixel 2.0",
        Vendor.DYNAMIXEL,
        (Protocol.DYNAMIXEL_2,),
        DYNAMIXEL_SDK_BAUDS,
        _dynamixel_link(2.0),
        _scan_dynamixel_2,
    ),
    (
        "dynamixel 1.0",
        Vendor.DYNAMIXEL,
        (Protocol.DYNAMIXEL_1,),
        DYNAMIXEL_SDK_BAUDS,
        _dynamixel_link(1.0),
        _scan_dynamixel_1,
    ),
    (
        "feetech",
        Vendor.FEETECH,
        (Protocol.FEETECH_STS, Protocol.FEETECH_SCS),
        FEETECH_SDK_BAUDS,
        _feetech_link,
        _scan_feetech,
    ),
)

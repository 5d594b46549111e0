"""Feetech buses through feetech-servo-sdk (scservo_sdk): STS/SMS and SCS servos.

Both families use Protocol-1-style packets; they differ in byte order (STS little-endian,
SCS big-endian). scservo_sdk keeps that order in one module-wide variable, set by
``PacketHandler(protocol_end)``, which its word helpers and its GroupSyncRead read. So this
module never lets the SDK assemble or split a multi-byte value: it hands the SDK raw byte
lists and does the byte order itself, per link. Two buses of different families in one
process then stay correct. STS servos answer Sync Read (0x82); SCS servos do not, so an SCS
bus reads one servo after the other (the fastest correct alternative on that protocol).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Protocol

try:
    import scservo_sdk as scs
    from scservo_sdk import scservo_def as sd
except ImportError as exc:  # pragma: no cover - depends on the installed extras
    from robot_idle.bus.bringup import StartRefused
    from robot_idle.errors import missing_extra

    # Nothing is opened or moved without the SDK: a start refused (run's status 5), not a failure while running.
    raise StartRefused(f"feetech-servo-sdk (the Feetech backend's SDK) {missing_extra('feetech')}") from exc

from robot_idle.bus.guarded_port import GuardedPort, GuardedPortMixin
from robot_idle.bus.hardware_file import HardwareConfig
from robot_idle.bus.link import ErrorByte
from robot_idle.bus.sdk_link import SdkCodes, SdkLink, SdkPacketHandler, StatusLayout, bit_names
from robot_idle.servos.catalogue import Vendor

# Packet layout (scservo_sdk.protocol_packet_handler).
PKT_ID, PKT_LENGTH, PKT_INSTRUCTION, PKT_ERROR, PKT_PARAM = 2, 3, 4, 4, 5
# Status error byte and the Status register (65) share these bits.
FEETECH_FAULT_BITS = {
    0: "input voltage error",
    1: "angle sensor error",
    2: "overheating",
    3: "overcurrent",
    5: "overload",
}


class FeetechPort(GuardedPortMixin, scs.PortHandler):
    """scservo_sdk's PortHandler with bounded waits, named failures and a real input clear."""


class FeetechPacketHandler(SdkPacketHandler, Protocol):
    """scservo_sdk's PacketHandler calls beyond the shared ones."""

    def syncReadTx(
        self, port: GuardedPort, start_address: int, data_length: int, param: list[int], param_length: int
    ) -> int: ...

    def rxPacket(self, port: GuardedPort) -> tuple[list[int], int]: ...

    def txRxPacket(self, port: GuardedPort, txpacket: list[int]) -> tuple[list[int] | None, int, int]: ...


class FeetechLink(SdkLink):
    vendor = Vendor.FEETECH
    _ph: FeetechPacketHandler
    codes = SdkCodes(sd.COMM_SUCCESS, sd.COMM_RX_TIMEOUT, sd.COMM_RX_CORRUPT, sd.BROADCAST_ID)
    # The length field counts the error byte and the checksum.
    status_layout = StatusLayout(
        id_index=PKT_ID,
        length_index=PKT_LENGTH,
        length_size_bytes=1,
        error_index=PKT_ERROR,
        param_index=PKT_PARAM,
        length_overhead=2,
    )
    corrupt_detail = "bad checksum or truncated"

    def __init__(
        self,
        port: str,
        baud_bps: int,
        status_timeout_ms: float,
        big_endian: bool,
        status_timeout_max_ms: float | None = None,
    ) -> None:
        # The SDK's global byte order is set here, but nothing below depends on it.
        handler = scs.PacketHandler(1 if big_endian else 0)
        super().__init__(
            port, baud_bps, status_timeout_ms, big_endian, FeetechPort(port), handler, status_timeout_max_ms
        )
        self.has_sync_read = not big_endian  # STS answers Sync Read, SCS does not

    def _request_sync_read(self, address: int, length: int, ids: Sequence[int]) -> int:
        return self._ph.syncReadTx(self._port, address, length, list(ids), len(ids))

    def _receive_status(self) -> tuple[list[int], int]:
        return self._ph.rxPacket(self._port)

    def ping_raw(self, servo_id: int) -> bytes | None:
        """Ping, then the model-number bytes as stored (byte order not applied)."""
        packet = [0] * 6
        packet[PKT_ID] = servo_id
        packet[PKT_LENGTH] = 2
        packet[PKT_INSTRUCTION] = sd.INST_PING
        return self.ping_then_read_model(servo_id, packet)

    def ping(self, servo_id: int) -> int | None:
        raw = self.ping_raw(servo_id)
        if raw is None:
            return None
        return int.from_bytes(raw, "big" if self.big_endian else "little")

    def decode_error_byte(self, error: int) -> ErrorByte:
        return ErrorByte(alert=False, faults=bit_names(error, FEETECH_FAULT_BITS), refused=None)

    def hardware_error_names(self, value: int) -> tuple[str, ...]:
        return bit_names(value, FEETECH_FAULT_BITS)


def link_for(hardware: HardwareConfig, port: str) -> FeetechLink:
    """The link factory for a Feetech bus: byte order from its servo models (one order per bus,
    as the file's validation ensures)."""
    bus = hardware.bus
    big_endian = hardware.servo_model(next(iter(hardware.joints))).big_endian
    return FeetechLink(port, bus.baud_bps, bus.status_timeout_ms, big_endian, bus.status_timeout_max_ms)

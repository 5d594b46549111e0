"""Dynamixel buses through dynamixel-sdk: Protocol 2.0 (X series) and 1.0 (AX, MX 1.0 firmware).

The SDK builds and checks packets (CRC-16 and byte stuffing on 2.0, checksums on 1.0);
``sdk_link.SdkLink`` adds group reads that survive one silent servo (each status packet is
taken as it comes and filed by its id); this module gives it the protocol's result codes and
status layout, and adds ping, broadcast ping, Fast Sync Read and the error bits.
Fast Sync Read (one status frame for all servos, each servo's piece ``error, id, data, CRC``)
is parsed as the SDK's own fastSyncReadRxPacket reads it: the frame
is not byte-stuffed, and its closing CRC covers the whole frame.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Protocol

try:
    import dynamixel_sdk as dxl
    from dynamixel_sdk import robotis_def as rd
except ImportError as exc:  # pragma: no cover - depends on the installed extras
    from robot_idle.errors import BackendError

    raise BackendError("the Dynamixel backend needs dynamixel-sdk: pip install 'robot_idle[dynamixel]'") from exc

from robot_idle.bus.guarded_port import GuardedPort, GuardedPortMixin
from robot_idle.bus.hardware_file import HardwareConfig
from robot_idle.bus.link import ErrorByte, SyncReadResult
from robot_idle.bus.sdk_link import SdkCodes, SdkLink, SdkPacketHandler, StatusLayout, bit_names
from robot_idle.errors import BusError
from robot_idle.servos.catalogue import Vendor

# Protocol 2.0 status-packet layout (dynamixel_sdk.protocol2_packet_handler).
P2_ID, P2_LENGTH_L, P2_LENGTH_H, P2_ERROR, P2_PARAM = 4, 5, 6, 8, 9
FAST_FRAME_HEADER = 8  # FF FF FD 00, id, length (2), instruction

P2_RESULT_CODES = {
    1: "result fail",
    2: "instruction error",
    3: "CRC error",
    4: "data range error",
    5: "data length error",
    6: "data limit error",
    7: "access error",
}
P2_ALERT_BIT = 0x80
# Hardware Error Status (X series, address 70).
X_HARDWARE_ERROR_BITS = {
    0: "input voltage error",
    2: "overheating",
    3: "motor encoder error",
    4: "electrical shock",
    5: "overload",
}
# Protocol 1.0 error byte: faults (the servo is in trouble) and refusals (the instruction was bad).
P1_FAULT_BITS = {0: "input voltage error", 2: "overheating", 5: "overload"}
P1_REFUSAL_BITS = {1: "angle limit error", 3: "range error", 4: "checksum error", 6: "instruction error"}


class DynamixelPort(GuardedPortMixin, dxl.PortHandler):
    """dynamixel_sdk's PortHandler with bounded waits and named failures."""


class DynamixelPacketHandler(SdkPacketHandler, Protocol):
    """dynamixel_sdk's PacketHandler calls beyond the shared ones (``fast``: Fast Sync Read)."""

    def syncReadTx(
        self, port: GuardedPort, start_address: int, data_length: int, param: list[int], param_length: int, fast: bool
    ) -> int: ...

    def rxPacket(self, port: GuardedPort, fast: bool) -> tuple[list[int], int]: ...

    def ping(self, port: GuardedPort, servo_id: int) -> tuple[int, int, int]: ...

    def broadcastPing(self, port: GuardedPort) -> tuple[dict[int, list[int]] | None, int]: ...


class DynamixelLink(SdkLink):
    vendor = Vendor.DYNAMIXEL
    _ph: DynamixelPacketHandler
    codes = SdkCodes(rd.COMM_SUCCESS, rd.COMM_RX_TIMEOUT, rd.COMM_RX_CORRUPT, rd.BROADCAST_ID)
    # Sync Read exists on Protocol 2.0 only: its status packets (length counts instruction, error, CRC).
    status_layout = StatusLayout(
        id_index=P2_ID,
        length_index=P2_LENGTH_L,
        length_size_bytes=2,
        error_index=P2_ERROR,
        param_index=P2_PARAM,
        length_overhead=4,
    )
    corrupt_detail = "bad CRC/checksum or truncated"

    def __init__(self, port: str, baud_bps: int, status_timeout_ms: float, protocol: float) -> None:
        if protocol not in (1.0, 2.0):
            raise BusError(f"{port}: Dynamixel protocol {protocol} is not 1.0 or 2.0")
        super().__init__(port, baud_bps, status_timeout_ms, False, DynamixelPort(port), dxl.PacketHandler(protocol))
        self.protocol = protocol
        self.has_sync_read = protocol == 2.0  # Protocol 1.0 has no Sync Read
        self.has_fast_sync_read = protocol == 2.0

    def _request_sync_read(self, address: int, length: int, ids: Sequence[int]) -> int:
        return self._ph.syncReadTx(self._port, address, length, list(ids), len(ids), False)

    def _receive_status(self) -> tuple[list[int], int]:
        return self._ph.rxPacket(self._port, False)

    def ping(self, servo_id: int) -> int | None:
        model, result, _ = self._ph.ping(self._port, servo_id)
        return int(model) if self._ping_answered(servo_id, result) else None

    def broadcast_ping(self) -> dict[int, int] | None:
        if self.protocol != 2.0:
            return None
        found, result = self._ph.broadcastPing(self._port)
        if result not in (rd.COMM_SUCCESS, rd.COMM_RX_TIMEOUT, rd.COMM_RX_CORRUPT):
            self._status(rd.BROADCAST_ID, result)
        return {int(i): int(v[0]) for i, v in (found or {}).items()}

    def fast_sync_read(self, address: int, length: int, ids: Sequence[int]) -> SyncReadResult:
        if self.protocol != 2.0:
            return super().fast_sync_read(address, length, ids)
        result = self._ph.syncReadTx(self._port, address, length, list(ids), len(ids), True)
        self._status(rd.BROADCAST_ID, result)
        packet, result = self._ph.rxPacket(self._port, True)
        self._port.release()
        if result != rd.COMM_SUCCESS:
            self.count_failed_frame(result)
            kind_missing = result == rd.COMM_RX_TIMEOUT
            return SyncReadResult({}, {}, tuple(ids) if kind_missing else (), () if kind_missing else tuple(ids))
        declared = packet[P2_LENGTH_L] | (packet[P2_LENGTH_H] << 8)
        if declared != 1 + len(ids) * (length + 4) or packet[P2_ID] != rd.BROADCAST_ID:
            self.count_failed_frame(rd.COMM_RX_CORRUPT)
            return SyncReadResult({}, {}, (), tuple(ids))
        data: dict[int, bytes] = {}
        errors: dict[int, int] = {}
        index = FAST_FRAME_HEADER
        for _ in ids:
            servo_id = packet[index + 1]
            data[servo_id] = bytes(packet[index + 2 : index + 2 + length])
            errors[servo_id] = int(packet[index])
            index += length + 4
        if set(data) != set(ids):
            self.count_failed_frame(rd.COMM_RX_CORRUPT)
            return SyncReadResult({}, {}, (), tuple(ids))
        return SyncReadResult(data, errors, (), ())

    # --- error bits -------------------------------------------------------------------------
    def decode_error_byte(self, error: int) -> ErrorByte:
        if self.protocol == 2.0:
            code = error & ~P2_ALERT_BIT
            refused = P2_RESULT_CODES.get(code, f"error code {code}") if code else None
            return ErrorByte(alert=bool(error & P2_ALERT_BIT), faults=(), refused=refused)
        refusals = bit_names(error, P1_REFUSAL_BITS)
        return ErrorByte(alert=False, faults=bit_names(error, P1_FAULT_BITS), refused=", ".join(refusals) or None)

    def hardware_error_names(self, value: int) -> tuple[str, ...]:
        return bit_names(value, X_HARDWARE_ERROR_BITS if self.protocol == 2.0 else P1_FAULT_BITS)


def link_for(hardware: HardwareConfig, port: str) -> DynamixelLink:
    """The link factory for a Dynamixel bus: the file's baud rate, status timeout and protocol."""
    bus = hardware.bus
    if bus.protocol is None:  # the file's validation requires it; said again for a hand-built config
        raise BusError(f"{port}: a dynamixel bus needs bus.protocol (1.0 or 2.0)")
    return DynamixelLink(port, bus.baud_bps, bus.status_timeout_ms, float(bus.protocol))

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
from typing import Protocol, cast

try:
    import dynamixel_sdk as dxl
    from dynamixel_sdk import robotis_def as rd
except ImportError as exc:  # pragma: no cover - depends on the installed extras
    from robot_idle.bus.bringup import StartRefused
    from robot_idle.errors import missing_extra

    # Nothing is opened or moved without the SDK: a start refused (run's status 5), not a failure while running.
    raise StartRefused(f"dynamixel-sdk (the Dynamixel backend's SDK) {missing_extra('dynamixel')}") from exc

from robot_idle.bus.dynamixel_packets import Protocol2Packets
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

    def updateCRC(self, crc_accum: int, data_blk_ptr: Sequence[int], data_blk_size: int) -> int: ...

    def ping(self, port: GuardedPort, servo_id: int) -> tuple[int, int, int]: ...

    def broadcastPing(self, port: GuardedPort) -> tuple[dict[int, list[int]] | None, int]: ...


class Protocol1PacketHandler(Protocol):
    """dynamixel_sdk's Protocol 1.0 PacketHandler: its status receive takes no Fast option."""

    def rxPacket(self, port: GuardedPort) -> tuple[list[int], int]: ...


# Protocol 1.0 status packets: FF FF id length error params checksum (length counts error and checksum).
P1_STATUS_LAYOUT = StatusLayout(
    id_index=2, length_index=3, length_size_bytes=1, error_index=4, param_index=5, length_overhead=2
)
P1_INSTRUCTION_INDEX = 4  # an instruction packet: FF FF id length instruction params checksum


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

    def __init__(
        self,
        port: str,
        baud_bps: int,
        status_timeout_ms: float,
        protocol: float,
        status_timeout_max_ms: float | None = None,
    ) -> None:
        if protocol not in (1.0, 2.0):
            raise BusError(f"{port}: Dynamixel protocol {protocol} is not 1.0 or 2.0")
        # Protocol 2.0: the SDK's handler with its CRC and stuffing loops made cheaper (same packets).
        handler = Protocol2Packets() if protocol == 2.0 else dxl.PacketHandler(protocol)
        super().__init__(port, baud_bps, status_timeout_ms, False, DynamixelPort(port), handler, status_timeout_max_ms)
        self.protocol = protocol
        if protocol == 1.0:
            self.status_layout = P1_STATUS_LAYOUT
        self.has_sync_read = protocol == 2.0  # Protocol 1.0 has no Sync Read
        self.has_fast_sync_read = protocol == 2.0

    def _request_sync_read(self, address: int, length: int, ids: Sequence[int]) -> int:
        return self._ph.syncReadTx(self._port, address, length, list(ids), len(ids), False)

    def _receive_status(self) -> tuple[list[int], int]:
        if self.protocol == 1.0:
            return cast(Protocol1PacketHandler, self._ph).rxPacket(self._port)
        return self._ph.rxPacket(self._port, False)

    def ping(self, servo_id: int) -> int | None:
        if self.protocol == 1.0:  # its SDK ping reads the model number with readTxRx: see ping_then_read_model
            packet = [0] * 6
            packet[P1_STATUS_LAYOUT.id_index] = servo_id
            packet[P1_STATUS_LAYOUT.length_index] = 2
            packet[P1_INSTRUCTION_INDEX] = rd.INST_PING
            raw = self.ping_then_read_model(servo_id, packet)
            return None if raw is None else int.from_bytes(raw, "little")
        model, result, _ = self._ph.ping(self._port, servo_id)  # Protocol 2.0's ping reply holds the number
        return int(model) if self._ping_answered(servo_id, result) else None

    def broadcast_ping(self) -> dict[int, int] | None:
        if self.protocol != 2.0:
            return None
        found, result = self._ph.broadcastPing(self._port)
        if result not in (rd.COMM_SUCCESS, rd.COMM_RX_TIMEOUT, rd.COMM_RX_CORRUPT):
            self._status(rd.BROADCAST_ID, result)
        if result == rd.COMM_RX_CORRUPT:
            self.count_failed_frame(result)  # some answer was garbled; a scan pings the rest one by one
        return {int(i): int(v[0]) for i, v in (found or {}).items()}

    def fast_sync_read(self, address: int, length: int, ids: Sequence[int]) -> SyncReadResult:
        """One frame for all. A frame that broke off still gives the pieces before the break:
        each piece's CRC runs from the frame's start through that piece (so the last one is the
        frame's own CRC), and a piece is taken only if its CRC checks. The result names the
        servo whose piece failed its CRC as corrupt, and every servo after the break (or after a
        frame that never started) as missing."""
        if self.protocol != 2.0:
            return super().fast_sync_read(address, length, ids)
        result = self._ph.syncReadTx(self._port, address, length, list(ids), len(ids), True)
        self._status(rd.BROADCAST_ID, result)
        while True:
            # The SDK's Fast receive takes any valid packet as the frame: one of another id is a
            # stray (a reply that came after its own transaction gave up), counted late and passed.
            packet, result = self.next_status(lambda: self._ph.rxPacket(self._port, True))
            if result != rd.COMM_SUCCESS or packet[P2_ID] == rd.BROADCAST_ID:
                break
            self._port.count_late(len(packet))
            if self._expired():
                packet, result = [], rd.COMM_RX_TIMEOUT
                break
        self._port.release()
        whole = result == rd.COMM_SUCCESS  # the SDK checked the frame's CRC, which covers every piece
        data, errors, bad_piece = self._fast_pieces(packet, length, ids, check_crc=not whole)
        if whole and len(data) == len(ids):
            return SyncReadResult(data, errors, (), ())
        # A frame the SDK took as whole but whose pieces do not check (or name the wrong ids)
        # is corrupt like any frame that fails its CRC; counted once, however many pieces.
        self.count_failed_frame(result if result != rd.COMM_SUCCESS else rd.COMM_RX_CORRUPT)
        corrupt = () if bad_piece is None else (bad_piece,)
        missing = tuple(i for i in ids if i not in data and i not in corrupt)
        return SyncReadResult(data, errors, missing, corrupt)

    def _fast_pieces(
        self, packet: Sequence[int], length: int, ids: Sequence[int], check_crc: bool
    ) -> tuple[dict[int, bytes], dict[int, int], int | None]:
        """The pieces of a Fast Sync Read frame (``error, id, data, CRC`` each), in order, up to
        the first whose id is not the one asked for or (``check_crc``) whose CRC does not check;
        that servo's id, or None when the frame ended first."""
        data: dict[int, bytes] = {}
        errors: dict[int, int] = {}
        piece = length + 4
        if (
            len(packet) < FAST_FRAME_HEADER
            or list(packet[:4]) != [0xFF, 0xFF, 0xFD, 0x00]
            or packet[P2_ID] != rd.BROADCAST_ID
            or (packet[P2_LENGTH_L] | (packet[P2_LENGTH_H] << 8)) != 1 + len(ids) * piece
        ):
            return data, errors, None
        update_crc = self._ph.updateCRC
        crc = update_crc(0, packet, FAST_FRAME_HEADER) if check_crc else 0
        index = FAST_FRAME_HEADER
        for servo_id in ids:
            end = index + piece
            if end > len(packet):
                return data, errors, None  # cut short here: this servo and the rest did not come
            if packet[index + 1] != servo_id:
                return data, errors, servo_id
            if check_crc:
                crc = update_crc(crc, packet[index : end - 2], piece - 2)
                if crc != packet[end - 2] | (packet[end - 1] << 8):
                    return data, errors, servo_id
                crc = update_crc(crc, packet[end - 2 : end], 2)
            data[servo_id] = bytes(packet[index + 2 : index + 2 + length])
            errors[servo_id] = int(packet[index])
            index = end
        return data, errors, None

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
    return DynamixelLink(port, bus.baud_bps, bus.status_timeout_ms, float(bus.protocol), bus.status_timeout_max_ms)

"""A ``ServoLink`` over a vendor SDK of the dynamixel_sdk design (dynamixel_sdk, scservo_sdk).

Both SDKs ship the same PortHandler and the same PacketHandler calls (readTxRx, writeTxRx,
writeTxOnly, syncWriteTxOnly, rxPacket, getTxRxResult); only their result codes, their status
packet layout and two call signatures differ. Those differences are data (``SdkCodes``,
``StatusLayout``) and two small hooks here; port handling, the result-to-error mapping, the
unicast transactions and the Sync Read collection are written once.

Sync Read collects each status packet as it comes and files it by its id: the SDKs'
GroupSyncRead stops at the first missing reply and its per-id receive discards packets from
other ids, so one absent servo would lose every reply after it.
"""

from __future__ import annotations

import abc
import functools
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Protocol

from robot_idle.bus.guarded_port import GuardedPort
from robot_idle.bus.link import GarbledPing, Reply, ServoLink, StatusError, StatusFailure, SyncReadResult
from robot_idle.bus.reply_margin import silence_histogram
from robot_idle.errors import BusError
from robot_idle.servos.catalogue import Vendor, catalogue


@dataclass(frozen=True)
class SdkCodes:
    """The SDK's communication results and broadcast id (the two SDKs number them differently)."""

    success: int
    rx_timeout: int
    rx_corrupt: int
    broadcast_id: int


@dataclass(frozen=True)
class StatusLayout:
    """Where a status packet keeps its fields, and how its length field relates to the payload."""

    id_index: int
    length_index: int
    length_size_bytes: int  # little-endian
    error_index: int
    param_index: int
    #: The length field counts the payload plus this many bytes (error byte, checksum...).
    length_overhead: int

    def declared_length(self, packet: Sequence[int]) -> int:
        field = packet[self.length_index : self.length_index + self.length_size_bytes]
        return int.from_bytes(bytes(field), "little")


class SdkPacketHandler(Protocol):
    """The PacketHandler calls both SDKs share, with the same arguments (the SDKs are untyped:
    this is what ``SdkLink`` relies on). Results are the SDK's communication codes; data and
    parameters are lists of byte values."""

    def readTx(self, port: GuardedPort, servo_id: int, address: int, length: int) -> int: ...

    def txRxPacket(self, port: GuardedPort, txpacket: list[int]) -> tuple[list[int] | None, int, int]: ...

    def writeTxRx(
        self, port: GuardedPort, servo_id: int, address: int, length: int, data: list[int]
    ) -> tuple[int, int]: ...

    def writeTxOnly(self, port: GuardedPort, servo_id: int, address: int, length: int, data: list[int]) -> int: ...

    def syncWriteTxOnly(
        self, port: GuardedPort, start_address: int, data_length: int, param: list[int], param_length: int
    ) -> int: ...

    def getTxRxResult(self, result: int) -> str: ...


@functools.cache
def model_number_register(vendor: Vendor) -> tuple[int, int]:
    """(address, size) of the model-number register, at one place on every table of the vendor's in the catalogue."""
    registers = {
        (m.register("model_number").address, m.register("model_number").size_bytes)
        for m in catalogue().models.values()
        if m.vendor is vendor
    }
    if len(registers) != 1:
        raise BusError(
            f"the catalogue's {vendor.value} models disagree on the model-number register: {sorted(registers)}"
        )
    return next(iter(registers))


def bit_names(value: int, names: Mapping[int, str]) -> tuple[str, ...]:
    """The names of the bits set in ``value``, in the mapping's order."""
    return tuple(name for bit, name in names.items() if value & (1 << bit))


class SdkLink(ServoLink):
    """Port handling and transactions shared by the SDK-backed links."""

    codes: SdkCodes
    status_layout: StatusLayout
    #: What a corrupt status packet means on this protocol, for the error message.
    corrupt_detail: str

    def __init__(
        self,
        port: str,
        baud_bps: int,
        status_timeout_ms: float,
        big_endian: bool,
        sdk_port: GuardedPort,
        packet_handler: SdkPacketHandler,
        status_timeout_max_ms: float | None = None,
    ) -> None:
        """``status_timeout_max_ms``: the margin's ceiling, as measured silences ask (None: the margin
        stays at ``status_timeout_ms``)."""
        super().__init__(port, baud_bps, status_timeout_ms, big_endian=big_endian)
        self._port = sdk_port
        self._port.configure(status_timeout_ms, status_timeout_max_ms)
        self._ph = packet_handler

    # --- hooks for the SDK's differing signatures ------------------------------------------
    @abc.abstractmethod
    def _request_sync_read(self, address: int, length: int, ids: Sequence[int]) -> int:
        """Send the Sync Read instruction; the SDK's result code."""

    @abc.abstractmethod
    def _receive_status(self) -> tuple[list[int], int]:
        """One status packet from the port and the SDK's result code."""

    # --- port -------------------------------------------------------------------------------
    def open(self) -> None:
        self._port.openPort()
        if not self._port.setBaudRate(self.baud_bps):
            self._port.closePort()
            raise BusError(f"{self.port_name}: the adapter cannot run at {self.baud_bps} bps")

    def close(self) -> None:
        self._port.closePort()

    def set_baud_rate(self, baud_bps: int) -> None:
        if not self._port.setBaudRate(baud_bps):  # reopens the port at the new rate
            raise BusError(f"{self.port_name}: the adapter cannot run at {baud_bps} bps")
        self.baud_bps = baud_bps

    def release(self) -> None:
        self._port.release()

    def set_status_timeout_ms(self, timeout_ms: float) -> None:
        self.status_timeout_ms = timeout_ms
        margin = self._port.margin
        self._port.configure_margin(timeout_ms, max(margin.ceiling_ms, timeout_ms))

    @property
    def status_margin_highest_ms(self) -> float:
        return self._port.margin.highest_ms

    @property
    def reply_silences(self) -> Mapping[str, int]:
        return silence_histogram(self._port.margin.silence_counts)

    @property
    def tx_bytes(self) -> int:
        return self._port.tx_bytes

    @property
    def rx_bytes(self) -> int:
        return self._port.rx_bytes

    @property
    def late_rx_bytes(self) -> int:
        return self._port.late_rx_bytes

    # --- transactions -----------------------------------------------------------------------
    def _status(self, servo_id: int, result: int) -> None:
        """Raise the error a non-success SDK result means."""
        if result == self.codes.success:
            return
        if result == self.codes.rx_timeout:
            self.failed_status[StatusFailure.MISSING] += 1
            raise StatusError(self.port_name, servo_id, StatusFailure.MISSING, "no reply in time")
        if result == self.codes.rx_corrupt:
            self.failed_status[StatusFailure.CORRUPT] += 1
            raise StatusError(self.port_name, servo_id, StatusFailure.CORRUPT, self.corrupt_detail)
        raise BusError(f"{self.port_name}: servo {servo_id}: {self._ph.getTxRxResult(result)}")

    def read(self, servo_id: int, address: int, length: int) -> Reply:
        # Not the SDK's readTxRx: it takes the first valid packet from the servo's id as the
        # answer, whatever its length. A reply that came after its own transaction gave up (a
        # late one) would then be read as this one's (a late 8-byte position reply read as a
        # 1-byte temperature). A packet of another id or length is skipped as a stray.
        self._status(servo_id, self._ph.readTx(self._port, servo_id, address, length))
        layout = self.status_layout
        while True:
            packet, result = self.next_status(self._receive_status)
            if result != self.codes.success:
                break
            if (
                packet[layout.id_index] == servo_id
                and layout.declared_length(packet) == length + layout.length_overhead
            ):
                break
            self._port.count_late(len(packet))  # another transaction's reply, come late
            if self._expired():
                result = self.codes.rx_timeout
                break
        self._port.release()
        self._status(servo_id, result)
        data = bytes(packet[layout.param_index : layout.param_index + length])
        if len(data) != length:
            self.failed_status[StatusFailure.CORRUPT] += 1
            raise StatusError(self.port_name, servo_id, StatusFailure.CORRUPT, f"{len(data)} bytes, expected {length}")
        return Reply(data, int(packet[layout.error_index]))

    def ping_then_read_model(self, servo_id: int, ping_packet: list[int]) -> bytes | None:
        """The ping instruction (``ping_packet``), then the model-number bytes as stored (byte order not
        applied) through ``read``; None when the ping is not answered in time.

        Not the SDKs' ping of these protocols: its model-number read takes the first packet from the id
        as its answer, and after a retried ping that is the retry's own ping reply, come late (a ping
        answered by the read's late reply before it): the SDK then indexes past that reply's end."""
        _, result, _ = self._ph.txRxPacket(self._port, ping_packet)
        if not self._ping_answered(servo_id, result):
            return None
        address, size = model_number_register(self.vendor)
        return self.read(servo_id, address, size).data

    def write(self, servo_id: int, address: int, data: bytes) -> Reply:
        result, error = self._ph.writeTxRx(self._port, servo_id, address, len(data), list(data))
        self._status(servo_id, result)
        return Reply(b"", int(error))

    def write_no_reply(self, servo_id: int, address: int, data: bytes) -> None:
        result = self._ph.writeTxOnly(self._port, servo_id, address, len(data), list(data))
        self._status(servo_id, result)

    def broadcast_write(self, address: int, data: bytes) -> None:
        broadcast = self.codes.broadcast_id
        result = self._ph.writeTxOnly(self._port, broadcast, address, len(data), list(data))
        self._status(broadcast, result)

    def sync_write(self, address: int, length: int, payload: Mapping[int, bytes]) -> None:
        param: list[int] = []
        for servo_id, data in payload.items():
            param.append(servo_id)
            param.extend(data)
        result = self._ph.syncWriteTxOnly(self._port, address, length, param, len(param))
        self._status(self.codes.broadcast_id, result)

    def sync_read(self, address: int, length: int, ids: Sequence[int]) -> SyncReadResult:
        if not self.has_sync_read:
            return self.read_each(address, length, ids)
        self._status(self.codes.broadcast_id, self._request_sync_read(address, length, ids))
        layout = self.status_layout
        turn = {servo_id: k for k, servo_id in enumerate(ids)}
        pending = set(ids)
        data: dict[int, bytes] = {}
        errors: dict[int, int] = {}
        taken_bytes = 0
        last_turn = -1
        corrupt: list[int] = []
        while pending:
            packet, result = self.next_status(self._receive_status)
            if result == self.codes.success:
                servo_id = packet[layout.id_index]
                if servo_id in turn and layout.declared_length(packet) == length + layout.length_overhead:
                    if turn[servo_id] <= last_turn:
                        # The servos answer in the request's order, and a late reply to the read before
                        # (the same servos, the same length) comes ahead of all of this read's: a reply
                        # out of turn shows that every one taken so far was such a late one.
                        self._port.count_late(taken_bytes)
                        pending.update(data)
                        data.clear()
                        errors.clear()
                        taken_bytes = 0
                    data[servo_id] = bytes(packet[layout.param_index : layout.param_index + length])
                    errors[servo_id] = int(packet[layout.error_index])
                    pending.discard(servo_id)
                    taken_bytes += len(packet)
                    last_turn = turn[servo_id]
                    continue
                # A stray: another request's late reply (its length differs), or a servo not asked.
                self._port.count_late(len(packet))
                if self._expired():
                    break
                continue
            if result == self.codes.rx_corrupt and len(packet) > layout.id_index and packet[layout.id_index] in pending:
                corrupt.append(packet[layout.id_index])
                pending.discard(packet[layout.id_index])
            if self._expired():
                break
            # A corrupt packet with time left: the next servo's reply may still come.
        missing = tuple(i for i in ids if i in pending)
        self._port.release()
        self.failed_status[StatusFailure.MISSING] += len(missing)
        self.failed_status[StatusFailure.CORRUPT] += len(corrupt)
        return SyncReadResult(data, errors, missing, tuple(corrupt))

    def next_status(self, receive: Callable[[], tuple[list[int], int]]) -> tuple[list[int], int]:
        """One status packet from the SDK's parser (``receive``); the bytes it passed over to find a
        packet's start are counted late: they are the rest of a reply that came after its own
        transaction gave up, landed in this one's stream after the clear before it (the SDK keeps
        the packet's wire length in the list it returns, stuffed bytes included)."""
        rx_before = self._port.rx_bytes
        packet, result = receive()
        passed_over = self._port.rx_bytes - rx_before - len(packet)
        if passed_over > 0:
            self._port.count_late(passed_over)
        return packet, result

    def count_failed_frame(self, result: int) -> None:
        """Count a status frame the SDK reported missing or corrupt (a ping's, a Fast Sync Read's)."""
        if result == self.codes.rx_timeout:
            self.failed_status[StatusFailure.MISSING] += 1
        elif result == self.codes.rx_corrupt:
            self.failed_status[StatusFailure.CORRUPT] += 1

    def _ping_answered(self, servo_id: int, result: int) -> bool:
        """A ping's SDK result: False (counted) when nothing answered in time, so the id is taken as
        absent; True on success. A corrupt reply is something answering (counted, GarbledPing: the
        caller retries it as line noise, or names it); any other failure (the port, the adapter) is raised."""
        if result == self.codes.rx_timeout:
            self.count_failed_frame(result)
            return False
        if result == self.codes.rx_corrupt:
            self.count_failed_frame(result)
            raise GarbledPing(self.port_name, servo_id)
        self._status(servo_id, result)
        return True

    def _expired(self) -> bool:
        return self._port.getTimeSinceStart() > self._port.packet_timeout

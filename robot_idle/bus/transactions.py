"""Transactions on a link as the backend makes them: bounded retries, and a vanished port remembered.

Every bus action goes through ``guard`` so that once the port is gone (``PortLost``) the
shutdown does not talk to it; unicast reads and writes go through ``transact``, which
repeats a missing or corrupt reply up to the file's ``bus.retries`` times and counts each
retry, and each corrupt reply against its joint (a noisy cable shows in the report whichever
read it spoils; missing replies are counted by the per-tick read, whose misses in a row stop
the robot). ``guard`` also holds the bus lock: the watchdog feeder's thread sends between the
loop's transactions, never inside one.
"""

from __future__ import annotations

import threading
from collections.abc import Callable, Sequence
from typing import TypeVar

from robot_idle.bus.channels import ServoChannel
from robot_idle.bus.guarded_port import PortLost
from robot_idle.bus.link import Reply, ServoLink, StatusError, StatusFailure
from robot_idle.bus.stats import BusCounters
from robot_idle.errors import BusError
from robot_idle.servos.catalogue import Register

T = TypeVar("T")


class Transactions:
    """One link's transactions with retries and port-loss tracking."""

    def __init__(self, link: ServoLink, retries: int, counters: BusCounters, channels: Sequence[ServoChannel]) -> None:
        self.link = link
        self.retries = retries
        self._counters = counters
        self._by_id = {ch.servo_id: ch for ch in channels}
        self._port_lost = False
        #: Held for each bus action; re-entrant (a guarded action may guard its parts).
        self.lock = threading.RLock()

    @property
    def port_lost(self) -> bool:
        """True once the serial port vanished: nothing more can be sent."""
        return self._port_lost

    def guard(self, action: Callable[[], T]) -> T:
        """Run a bus action, alone on the bus; a vanished port is remembered so shutdown does not talk to it."""
        with self.lock:
            try:
                return action()
            except PortLost:
                self._port_lost = True
                raise

    def transact(self, action: Callable[[], T]) -> T:
        """A unicast transaction with the file's bounded retries for a missing or corrupt reply."""
        attempt = 0
        while True:
            try:
                return self.guard(action)
            except StatusError as exc:
                if exc.kind is StatusFailure.CORRUPT:
                    ch = self._by_id.get(exc.servo_id)
                    self._counters.count_corrupt(ch.joint if ch is not None else f"id {exc.servo_id}")
                if attempt >= self.retries:
                    raise
                attempt += 1
                self._counters.retries += 1

    def read_value(self, servo_id: int, register: Register) -> int:
        """One register of one servo (retried like any read), decoded."""
        link = self.link
        reply: Reply = self.transact(lambda: link.read(servo_id, register.address, register.size_bytes))
        return link.decode(register, reply.data)

    def write_value(self, servo_id: int, register: Register, value: int) -> None:
        """Write one register and wait for the servo's answer; a refusal is a BusError naming it."""
        link = self.link
        data = link.encode(register, value)
        reply = self.transact(lambda: link.write(servo_id, register.address, data))
        refused = link.decode_error_byte(reply.error).refused
        if refused:
            ch = self._by_id.get(servo_id)
            who = ch.label() if ch is not None else f"servo {servo_id}"
            raise BusError(f"{link.port_name}: {who} refused {register.name} = {value}: {refused}")

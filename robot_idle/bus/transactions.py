"""Transactions on a link as the backend makes them: bounded retries, and a vanished port remembered.

Every bus action goes through ``guard`` so that once the port is gone (``PortLost``) the
shutdown does not talk to it; unicast reads and writes go through ``transact``, which
repeats a missing or corrupt reply up to the file's ``bus.retries`` times and counts each.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import TypeVar

from robot_idle.bus.guarded_port import PortLost
from robot_idle.bus.link import Reply, ServoLink, StatusError
from robot_idle.bus.stats import BusCounters
from robot_idle.errors import BusError
from robot_idle.servos.catalogue import Register

T = TypeVar("T")


class Transactions:
    """One link's transactions with retries and port-loss tracking."""

    def __init__(self, link: ServoLink, retries: int, counters: BusCounters, labels: Mapping[int, str]) -> None:
        self.link = link
        self.retries = retries
        self._counters = counters
        self._labels = labels  # servo id -> "servo 3 (l_knee, XM430-W350)" for error messages
        self._port_lost = False

    @property
    def port_lost(self) -> bool:
        """True once the serial port vanished: nothing more can be sent."""
        return self._port_lost

    def guard(self, action: Callable[[], T]) -> T:
        """Run a bus action; a vanished port is remembered so shutdown does not talk to it."""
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
            except StatusError:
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
            who = self._labels.get(servo_id, f"servo {servo_id}")
            raise BusError(f"{link.port_name}: {who} refused {register.name} = {value}: {refused}")

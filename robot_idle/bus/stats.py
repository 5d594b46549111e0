"""The bus's counters while it runs, the snapshot the run report reads, and its warnings.

``BusCounters`` is the one mutable record the pieces of the backend (per-tick I/O, monitor,
watchdog) count into; ``BusStats`` is the frozen copy handed to the report. ``Warnings``
says a message the first time and counts its repeats (a fault can recur every tick).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field


@dataclass
class BusCounters:
    """What happened on the bus so far; missing and corrupt status packets are per joint."""

    reads: int = 0
    writes: int = 0
    retries: int = 0
    fast_read_fallbacks: int = 0
    monitor_samples: int = 0
    watchdog_rearms: int = 0
    watchdog_feeds: int = 0  # last goals re-sent by the feeder while the loop stalled
    watchdog_lapses: int = 0  # the bus quiet for longer than the watchdog: the servos stopped until re-armed
    missing_status: dict[str, int] = field(default_factory=dict)
    corrupt_status: dict[str, int] = field(default_factory=dict)

    @classmethod
    def for_joints(cls, joints: Iterable[str]) -> BusCounters:
        """Zeroed counters; the per-joint tables list the joints in bus order."""
        names = list(joints)
        return cls(missing_status=dict.fromkeys(names, 0), corrupt_status=dict.fromkeys(names, 0))

    def count_missing(self, joint: str) -> None:
        self.missing_status[joint] = self.missing_status.get(joint, 0) + 1

    def count_corrupt(self, joint: str) -> None:
        self.corrupt_status[joint] = self.corrupt_status.get(joint, 0) + 1


@dataclass(frozen=True)
class BusStats:
    """Counters for the run report."""

    reads: int
    writes: int
    read_mode: str
    retries: int
    missing_status: Mapping[str, int]
    corrupt_status: Mapping[str, int]
    fast_read_fallbacks: int
    monitor_samples: int
    derated: tuple[str, ...]
    warnings: tuple[str, ...]
    tx_bytes: int
    rx_bytes: int
    last_health: Mapping[str, Mapping[str, float]]
    watchdog_rearms: int
    watchdog_feeds: int
    watchdog_lapses: int
    #: Every failed status frame as it happened, retried or not: "missing" / "corrupt".
    failed_status: Mapping[str, int]
    late_rx_bytes: int
    #: The highest status margin a read waited with (``bus.status_timeout_ms`` .. ``status_timeout_max_ms``).
    status_margin_highest_ms: float
    #: The reply silences measured (before a reply, between replies, a late reply's), counted by range of ms.
    reply_silences: Mapping[str, int]


class Warnings:
    """Messages said once and counted every time."""

    def __init__(self, say: Callable[[str], None]) -> None:
        self._say = say
        self._counts: dict[str, int] = {}  # message -> how many times it happened

    def warn(self, message: str) -> None:
        seen = self._counts.get(message, 0)
        self._counts[message] = seen + 1
        if not seen:
            self._say(message)

    def summary(self) -> tuple[str, ...]:
        """Each message once, with its count when it repeated."""
        return tuple(m if n == 1 else f"{m} ({n} times)" for m, n in self._counts.items())

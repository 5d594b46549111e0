"""Live tuning of configs/behaviour.yaml while the robot runs: edit, save, watch.

``SettingsWatcher.poll`` is called from the loop thread every tick; at most every
``poll_interval_s`` of wall time it stats the file (no read unless it changed). A valid
edit is handed to the behaviour, which applies what can change live (IK weights, feedback
gains) and names what waits for the next start (loop rate, simulator realism). An
invalid edit prints its one-line error and the previous settings stay in force.
"""

from __future__ import annotations

import sys
from collections.abc import Callable
from pathlib import Path

from robot_idle.app.settings import BehaviourSettings, load_settings
from robot_idle.config.file_poll import POLL_INTERVAL_S, FilePoll
from robot_idle.errors import ConfigError


def _stderr(message: str) -> None:
    print(message, file=sys.stderr, flush=True)


class SettingsWatcher:
    def __init__(
        self,
        path: Path,
        current: BehaviourSettings,
        apply: Callable[[BehaviourSettings, BehaviourSettings], list[str]],
        report: Callable[[str], None] = _stderr,
        poll_interval_s: float = POLL_INTERVAL_S,
    ) -> None:
        self.path = Path(path)
        self.current = current
        self._apply = apply
        self._report = report
        self._poll = FilePoll(lambda: [self.path], poll_interval_s)

    def poll(self, now_s: float | None = None) -> bool:
        """Apply a saved edit; True when new settings took effect."""
        if not self._poll.changed(now_s):
            return False
        try:
            new = load_settings(self.path)
        except ConfigError as error:
            self._report(f"{error} (not applied; the previous settings stay in force)")
            return False
        notes = self._apply(self.current, new)
        self.current = new
        self._report(f"{self.path.name} reloaded" + (f"; {'; '.join(notes)}" if notes else ""))
        return True


def changes_needing_restart(old: BehaviourSettings, new: BehaviourSettings) -> list[str]:
    """Sections that only take effect at the next start, named for the user."""
    waiting = [name for name in ("loop", "safety", "sim") if getattr(old, name) != getattr(new, name)]
    return [f"{name}: takes effect at the next start" for name in waiting]

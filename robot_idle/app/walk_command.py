"""The walking command: a constant velocity (``--walk vx,vy,wz``), a timed script (``--walk-script FILE``),
or keys (viewer arrows/WASD, a terminal teleop), and the alive behaviour that walks on it.

A script is a YAML list of ``{t, vx, vy, wz}`` (seconds, m/s, m/s, rad/s) in time order: each entry holds from
its t until the next one's (missing velocities are 0). The gait itself rate-limits every change.
"""

from __future__ import annotations

import threading
from collections.abc import Mapping
from pathlib import Path

import pydantic

from robot_idle.app.alive import AliveBehaviour, alive_settings
from robot_idle.app.settings import BehaviourSettings
from robot_idle.config.loader import StrictModel, describe_validation_error, read_yaml
from robot_idle.errors import ConfigError
from robot_idle.pipeline.control.balance_then_walk import BalanceThenWalk
from robot_idle.pipeline.control.footsteps import WalkCommand
from robot_idle.pipeline.control.nominal import NominalBody
from robot_idle.pipeline.control.tipped_state import TippingEstimator
from robot_idle.pipeline.control.walk import CommandSource, WalkStyle
from robot_idle.pipeline.estimate import Estimator
from robot_idle.pipeline.gestures.gestures import Gestures
from robot_idle.robot.model import RobotModel


def parse_walk(text: str) -> WalkCommand:
    """``vx,vy,wz`` (m/s, m/s, rad/s; trailing ones may be left out) -> WalkCommand."""
    parts = [p.strip() for p in text.split(",") if p.strip()]
    if not 1 <= len(parts) <= 3:
        raise ConfigError("--walk", text, "expected VX[,VY[,WZ]] in m/s, m/s, rad/s, e.g. 0.2,0,0")
    try:
        vx, vy, wz = [float(p) for p in parts] + [0.0] * (3 - len(parts))
    except ValueError:
        raise ConfigError("--walk", text, "expected numbers: VX[,VY[,WZ]] in m/s, m/s, rad/s") from None
    # The bounds a script's entries have: one place for what a walk may be asked.
    e = _valid_entry({"t": 0.0, "vx": vx, "vy": vy, "wz": wz}, "--walk", "", "expected VX[,VY[,WZ]] in m/s, m/s, rad/s")
    return WalkCommand(e.vx, e.vy, e.wz)


def stand_still(t_s: float) -> WalkCommand:
    """The command to stand (no state: what a throwaway copy of a walking behaviour walks on)."""
    return WalkCommand()


class _Elapsed:
    """Times count from the first query (the loop's first tick): on a robot the clock starts before the
    bring-up move, and a walk must not begin the moment the loop does."""

    def __init__(self) -> None:
        self._t0: float | None = None

    def since_start(self, t_s: float) -> float:
        if self._t0 is None:
            self._t0 = t_s
        return t_s - self._t0


class ConstantCommand(_Elapsed):
    def __init__(self, command: WalkCommand, start_s: float = 0.0, stop_s: float | None = None) -> None:
        super().__init__()
        self.command, self.start_s, self.stop_s = command, start_s, stop_s

    def __call__(self, t_s: float) -> WalkCommand:
        t_s = self.since_start(t_s)
        if t_s < self.start_s or (self.stop_s is not None and t_s >= self.stop_s):
            return WalkCommand()
        return self.command


_SCRIPT_TAKES = "entries take t, vx, vy, wz (s, m/s, m/s, rad/s)"


class _ScriptEntry(StrictModel):
    t: float = pydantic.Field(ge=0.0, description="from this time on (s)")
    vx: float = pydantic.Field(0.0, ge=-2.0, le=2.0, description="forward, m/s")
    vy: float = pydantic.Field(0.0, ge=-2.0, le=2.0, description="left, m/s")
    wz: float = pydantic.Field(0.0, ge=-3.0, le=3.0, description="turning left, rad/s")


def _valid_entry(data: object, file: str, key_prefix: str, takes: str = _SCRIPT_TAKES) -> _ScriptEntry:
    """A script entry (or ``--walk``'s velocity) validated, any problem a ConfigError in the config files' words
    followed by what the input takes."""
    try:
        return _ScriptEntry.model_validate(data)
    except pydantic.ValidationError as error:
        first = error.errors()[0]
        where = ".".join(str(x) for x in first["loc"])
        message = describe_validation_error(first, _ScriptEntry)
        raise ConfigError(file, f"{key_prefix}{where}", f"{message}; {takes}") from None


class ScriptCommand(_Elapsed):
    """Piecewise-constant command from a list of (t, command), in time order (t from the loop's first tick)."""

    def __init__(self, entries: list[tuple[float, WalkCommand]], source: str = "--walk-script") -> None:
        super().__init__()
        if not entries or any(later[0] <= earlier[0] for earlier, later in zip(entries, entries[1:], strict=False)):
            raise ValueError("a walk script has at least one entry, in strictly increasing time order")
        self.entries = list(entries)
        self.source = source  # the file, for the messages

    def check_comes(self, seconds: float) -> None:
        """An entry timed at or after the run's end would never be walked: said, as for a push, rather than a run
        reported without it (its time is most likely a typo, or the run too short)."""
        for i, (t, _) in enumerate(self.entries):
            if t >= seconds:
                raise ConfigError(
                    self.source,
                    f"[{i}].t",
                    f"{t:g} s is at or after the run's end ({seconds:g} s): it would never come",
                )

    @staticmethod
    def load(path: Path) -> ScriptCommand:
        path = Path(path)
        data = read_yaml(path)  # a missing file or bad syntax: one line with the place, as for the config files
        if not isinstance(data, list) or not data:
            raise ConfigError(str(path), "", "a walk script is a YAML list of {t, vx, vy, wz} entries, at least one")
        entries: list[tuple[float, WalkCommand]] = []
        for i, item in enumerate(data):
            e = _valid_entry(item, str(path), f"[{i}].")
            # An entry out of order is most likely a typo in its time: sorting it would walk another script.
            if entries and e.t <= entries[-1][0]:
                raise ConfigError(
                    str(path),
                    f"[{i}].t",
                    f"{e.t:g} s is not after entry [{i - 1}]'s {entries[-1][0]:g} s; entries go in time order",
                )
            entries.append((e.t, WalkCommand(e.vx, e.vy, e.wz)))
        return ScriptCommand(entries, str(path))

    def __call__(self, t_s: float) -> WalkCommand:
        t_s = self.since_start(t_s)
        current = WalkCommand()
        for t, cmd in self.entries:
            if t_s >= t:
                current = cmd
        return current


class KeyCommand:
    """Keys set the command (thread-safe): arrows/WASD step speed and turning, space stops."""

    def __init__(self, speed_step_m_s: float = 0.05, turn_step_rad_s: float = 0.2) -> None:
        self._lock = threading.Lock()
        self._cmd = WalkCommand()
        self.speed_step_m_s = speed_step_m_s
        self.turn_step_rad_s = turn_step_rad_s

    def __call__(self, t_s: float) -> WalkCommand:
        with self._lock:
            return self._cmd

    def set(self, command: WalkCommand) -> None:
        with self._lock:
            self._cmd = command

    def press(self, key: str) -> WalkCommand | None:
        """``key``: one of up/down/left/right/w/a/s/d/q/e/space (q/e side steps). Returns the new command."""
        dv, dw = self.speed_step_m_s, self.turn_step_rad_s
        deltas = {
            "up": (dv, 0.0, 0.0),
            "w": (dv, 0.0, 0.0),
            "down": (-dv, 0.0, 0.0),
            "s": (-dv, 0.0, 0.0),
            "left": (0.0, 0.0, dw),
            "a": (0.0, 0.0, dw),
            "right": (0.0, 0.0, -dw),
            "d": (0.0, 0.0, -dw),
            "q": (0.0, dv, 0.0),
            "e": (0.0, -dv, 0.0),
        }
        with self._lock:
            if key == "space":
                self._cmd = WalkCommand()
            elif key in deltas:
                a, b, c = deltas[key]
                cur = self._cmd
                self._cmd = WalkCommand(round(cur.vx_m_s + a, 4), round(cur.vy_m_s + b, 4), round(cur.wz_rad_s + c, 4))
            else:
                return None
            return self._cmd


class TerminalKeys:
    """A terminal keyboard teleop for ``robot-idle run --walk-keys``: a thread reads single keys from stdin
    (arrows or w/a/s/d: faster/slower, turn; q/e: side steps; space: stop) into a KeyCommand."""

    def __init__(self, keys: KeyCommand, say=print) -> None:  # type: ignore[no-untyped-def]
        self.keys = keys
        self._say = say
        self._thread = threading.Thread(target=self._run, daemon=True)

    def start(self) -> None:
        self._thread.start()

    def _run(self) -> None:
        import sys
        import termios
        import tty

        if not sys.stdin.isatty():
            self._say("walk keys: stdin is not a terminal; the command stays at zero")
            return
        fd = sys.stdin.fileno()
        old = termios.tcgetattr(fd)
        arrows = {"A": "up", "B": "down", "C": "right", "D": "left"}
        try:
            tty.setcbreak(fd)
            while True:
                ch = sys.stdin.read(1)
                if ch == "\x1b" and sys.stdin.read(1) == "[":
                    ch = arrows.get(sys.stdin.read(1), "")
                key = "space" if ch == " " else ch.lower()
                cmd = self.keys.press(key)
                if cmd is not None:
                    self._say(f"walk: vx {cmd.vx_m_s:+.2f} m/s, vy {cmd.vy_m_s:+.2f} m/s, wz {cmd.wz_rad_s:+.2f} rad/s")
        finally:
            termios.tcsetattr(fd, termios.TCSADRAIN, old)


def command_from(walk: str | None, walk_script: Path | None) -> ConstantCommand | ScriptCommand | None:
    if walk is not None and walk_script is not None:
        raise ConfigError("--walk-script", str(walk_script), "give --walk or --walk-script, not both")
    if walk is not None:
        return ConstantCommand(parse_walk(walk), start_s=1.0)
    if walk_script is not None:
        return ScriptCommand.load(walk_script)
    return None


class MoodWalkStyle:
    """The blended mood's walking style (``() -> WalkStyle``), made anew only when its factors change: the walking
    controller asks for it many times a tick, and the same style object lets it keep what it works out from one."""

    def __init__(self, gestures: Gestures) -> None:
        self._gestures = gestures
        self._factors: Mapping[str, float] | None = None
        self._style = WalkStyle()

    def __call__(self) -> WalkStyle:
        factors = self._gestures.walk_parameters()
        if factors is not self._factors:
            self._factors, self._style = factors, WalkStyle(**factors)
        return self._style


def walking_behaviour(
    robot: RobotModel,
    settings: BehaviourSettings,
    path: Path,
    seed: int,
    mood: str | None,
    command: CommandSource,
    tipping: bool = True,
    moods_dir: Path | None = None,
) -> AliveBehaviour:
    """The alive behaviour with the balance and walking controllers in its base-controller seat (``tipping``: the IMU-tipped
    state estimate, as the balance behaviour uses; without it the sole's tilt goes unseen and 0.2 m/s falls)."""
    nominal = NominalBody.of(robot)

    def controller(gestures: Gestures) -> BalanceThenWalk:
        # Standing (before a walk, after it, and while a person steering it leaves the keys alone), a push must find
        # the balance controller's steps, not the walking controller's stance (balance_then_walk.py).
        style = MoodWalkStyle(gestures)
        tick_s = 1.0 / settings.loop.rate_hz
        return BalanceThenWalk(
            robot, nominal, command, settings.walk, settings.stand, settings.balance, gestures, style, tick_s
        )

    return AliveBehaviour(
        robot,
        alive_settings(settings, path, mood, moods_dir=moods_dir),
        seed,
        estimator=TippingEstimator(robot) if tipping else Estimator(robot),
        controller_for=controller,
    )

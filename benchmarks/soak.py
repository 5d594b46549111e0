"""Soak: a long unattended simulated run of the alive behaviour, with a life going on around it.

One process, one loop, as on a robot left running: random trunk pushes inside a conservative
fraction of the robot's hold envelope, mood switches, and live edits of the configuration
(a private copy of configs/: behaviour.yaml, gestures.yaml, the moods) while it runs, some
of them invalid on purpose (they must be rejected and the previous settings kept).
Measured: falls, the process's resident memory once per simulated minute (its slope in kB
per simulated minute, fitted after a warm-up), and the tick's p50 / p99 / max per minute.

Each valid edit (behaviour.yaml and the mood files alike) is watched every tick until the running
behaviour has the saved value: its lag from the save in wall and in simulated seconds, or missing
if it is not in force ``EDIT_DEADLINE_WALL_S`` after the save (or when the next edit comes). The
deadline is wall time, as the runner polls the files (a user edits in real time; the simulation
runs as fast as the host lets it, 15-20x real time on a free core here, so a few simulated seconds
can be less than one 0.25 s poll).

The envelope: the largest 0.1 s trunk impulse the robot survives in position hold, bisected
per direction as benchmarks/push.py does (or given with --envelope-ns). A push's impulse is
``--push-fraction`` (0.35) of the envelope at its direction (the smaller of the two
neighbouring measured directions) times a uniform factor in [0.3, 1].

A fall ends the loop's segment: it is counted, and a fresh robot carries on for the rest of
the time, in the same process (memory keeps being sampled).

    nice python benchmarks/soak.py [--minutes 30] [--robot default] [--seed 0] [--json out.json]
    python benchmarks/soak.py --quick        # 3 simulated minutes, coarse envelope
"""

from __future__ import annotations

import argparse
import json
import math
import os
import re
import shutil
import tempfile
import time
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from robot_idle.app.alive import AliveBehaviour, alive_settings
from robot_idle.app.settings import BehaviourSettings, default_settings_path
from robot_idle.app.simulate import BEHAVIOURS, SimOptions, run_simulation
from robot_idle.pipeline.gestures.moods import default_moods_dir, default_settings_file
from robot_idle.robot.model import RobotModel
from robot_idle.runtime.behaviour import Behaviour
from robot_idle.runtime.loop import TickRecord
from robot_idle.runtime.timing import StreamingPercentiles
from robot_idle.simulation.mujoco_backend import MujocoSim, Push
from robot_idle.simulation.telemetry import RunMonitor

DIRECTIONS_DEG = (0, 45, 90, 135, 180, 225, 270, 315)
PUSH_DURATION_S = 0.1
WARM_UP_MIN = 2  # memory slope fitted from here on (imports, caches and arenas settle first)
PAGE = os.sysconf("SC_PAGE_SIZE")


def rss_kb() -> float:
    with open("/proc/self/statm", encoding="ascii") as f:
        return int(f.read().split()[1]) * PAGE / 1024.0


# --- the envelope -------------------------------------------------------------------------------
def hold_survives(robot: str, direction_deg: float, impulse_ns: float) -> bool:
    outcome = run_simulation(
        SimOptions(robot=robot, seconds=4.0, behaviour="hold", seed=1, pushes=(Push(1.0, direction_deg, impulse_ns),))
    )
    return not outcome.report.fell


def hold_envelope_ns(robot: str, iterations: int, high_ns: float = 6.0) -> dict[int, float]:
    """Per direction, the last survived bisection midpoint (as benchmarks/push.py)."""
    out = {}
    for direction in DIRECTIONS_DEG:
        low, high = 0.0, high_ns
        for _ in range(iterations):
            mid = 0.5 * (low + high)
            if hold_survives(robot, direction, mid):
                low = mid
            else:
                high = mid
        out[direction] = low
    return out


def envelope_at(envelope: dict[int, float], direction_deg: float) -> float:
    """The smaller of the two measured directions around ``direction_deg`` (conservative)."""
    d = direction_deg % 360.0
    below = int(d // 45) * 45 % 360
    above = (below + 45) % 360
    return min(envelope[below], envelope[above])


# --- live edits on a private copy of the configuration ------------------------------------------
@dataclass
class ConfigCopy:
    root: Path

    @property
    def behaviour_file(self) -> Path:
        return self.root / "behaviour.yaml"

    @property
    def gestures_file(self) -> Path:
        return self.root / "gestures.yaml"

    @property
    def moods_dir(self) -> Path:
        return self.root / "moods"

    @staticmethod
    def make(into: Path) -> ConfigCopy:
        into.mkdir(parents=True, exist_ok=True)
        shutil.copy(default_settings_path(), into / "behaviour.yaml")
        shutil.copy(default_settings_file(), into / "gestures.yaml")
        shutil.copytree(default_moods_dir(), into / "moods", dirs_exist_ok=True)
        return ConfigCopy(into)

    def set_value(self, path: Path, key: str, value: str) -> None:
        """Replace the first ``key: number`` in the file, saved as an editor does (write, then rename)."""
        text = path.read_text(encoding="utf-8")
        new, n = re.subn(rf"(\b{re.escape(key)}:\s*)[-+0-9.eE]+", rf"\g<1>{value}", text, count=1)
        if n != 1:
            raise SystemExit(f"soak: no {key!r} to edit in {path}")
        tmp = path.with_suffix(".tmp")
        tmp.write_text(new, encoding="utf-8")
        os.replace(tmp, path)


# (file chooser, key, valid range) for the edits the soak makes
EDITS = (
    ("behaviour", "gain_per_s", (3.0, 5.0)),  # feedback: applied live
    ("behaviour", "damping_weight_per_rad", (0.04, 0.07)),  # ik: rebuilt live
    ("mood", "glances_per_min", (6.0, 16.0)),
    ("mood", "rate_per_min", (16.0, 30.0)),
)

# How long a saved edit may take to be in force, in wall time (edits are polled in wall time,
# config/file_poll.POLL_INTERVAL_S, whatever the simulation's speed): a few polls.
EDIT_DEADLINE_WALL_S = 2.0


def live_value(behaviour: AliveBehaviour, key: str, mood: str | None) -> float:
    """The value in force in the running behaviour for an edited key (``mood``: the mood file edited)."""
    if key == "gain_per_s":
        return behaviour.feedback.settings.gain_per_s
    if key == "damping_weight_per_rad":
        return behaviour.ik.settings.damping_weight_per_rad
    assert mood is not None
    params = behaviour.gestures.library.get(mood)
    return params.gaze.glances_per_min if key == "glances_per_min" else params.breathing.rate_per_min


@dataclass
class PendingEdit:
    """A valid saved edit, watched every tick until the behaviour has it (or its deadline passes)."""

    key: str
    value: float
    mood: str | None
    saved_wall_s: float
    saved_sim_s: float


# --- the observer that runs the soak's life -------------------------------------------------------
@dataclass
class Minute:
    minute: int
    rss_kb: float
    tick_p50_us: float
    tick_p99_us: float
    tick_max_us: float
    ticks: int


@dataclass
class SoakLog:
    minutes: list[Minute] = field(default_factory=list)
    pushes: list[dict[str, float]] = field(default_factory=list)
    falls: list[dict[str, Any]] = field(default_factory=list)
    mood_switches: int = 0
    edits_valid: int = 0
    edits_invalid: int = 0
    edits_checked_applied: int = 0
    edits_checked_missing: int = 0
    # per valid edit checked: wall and simulated seconds from the save to the value in force (None: never)
    edit_lags: list[dict[str, Any]] = field(default_factory=list)


class SoakLife:
    """Per tick (an observer): pushes, mood switches, edits, and the per-minute figures."""

    def __init__(
        self,
        log: SoakLog,
        rng: np.random.Generator,
        envelope: dict[int, float],
        fraction: float,
        config: ConfigCopy,
        t_offset_s: float,
        push_every_s: tuple[float, float],
        mood_every_s: tuple[float, float],
        edit_every_s: tuple[float, float],
    ) -> None:
        self.log, self.rng, self.envelope, self.fraction, self.config = log, rng, envelope, fraction, config
        self.t_offset_s = t_offset_s  # simulated time already run by earlier segments
        self.push_every_s, self.mood_every_s, self.edit_every_s = push_every_s, mood_every_s, edit_every_s
        self.sim: MujocoSim | None = None
        self.behaviour: AliveBehaviour | None = None
        self.monitor: RunMonitor | None = None
        self.fell = False
        self._minute_hist = StreamingPercentiles()
        self._next_minute_s = (math.floor(t_offset_s / 60.0) + 1) * 60.0
        self._next_push_s = t_offset_s + 5.0 + rng.uniform(*push_every_s)
        self._next_mood_s = t_offset_s + rng.uniform(*mood_every_s)
        self._next_edit_s = t_offset_s + rng.uniform(*edit_every_s)
        self._pending: PendingEdit | None = None
        self._invalid_pending = False

    def attach_sim(self, sim: MujocoSim) -> None:
        self.sim = sim
        self.monitor = RunMonitor(sim)

    def attach_behaviour(self, behaviour: Behaviour) -> None:
        assert isinstance(behaviour, AliveBehaviour)
        self.behaviour = behaviour

    def on_tick(self, tick: TickRecord) -> None:
        assert self.sim is not None and self.monitor is not None and self.behaviour is not None
        t = self.t_offset_s + tick.t_s  # soak time
        self._minute_hist.add(tick.compute_us)
        self.monitor.on_tick(tick)
        if self.monitor.fell and not self.fell:
            self.fell = True
            last = self.log.pushes[-1] if self.log.pushes else None
            self.log.falls.append(
                {"t_s": round(t, 2), "mood": self.behaviour.mood, "last_push": last, "since_push_s": None}
            )
            if last is not None:
                self.log.falls[-1]["since_push_s"] = round(t - last["t_s"], 2)
        if t >= self._next_minute_s:
            self._close_minute(t)
        if t >= self._next_push_s:
            self._push(tick.t_s, t)
        if t >= self._next_mood_s:
            self._next_mood_s = t + self.rng.uniform(*self.mood_every_s)
            names = [n for n in self.behaviour.mood_names if n != self.behaviour.mood]
            self.behaviour.request_mood(str(self.rng.choice(names)))
            self.log.mood_switches += 1
        if self._pending is not None:
            self._check_edit(t, time.monotonic())
        if t >= self._next_edit_s:
            self._next_edit_s = t + self.rng.uniform(*self.edit_every_s)
            if self._pending is not None:  # the next save comes before the last one's deadline
                self._close_edit(None, t, time.monotonic())
            self._edit(t)

    def finish(self, t: float) -> None:
        """Close the minute in progress when the segment ends (a fall, or the end of the soak)."""
        if self._minute_hist.count:
            self._close_minute(t)

    def _close_minute(self, t: float) -> None:
        h = self._minute_hist
        p = h.summary()
        self.log.minutes.append(
            Minute(
                int(round(self._next_minute_s / 60.0)),  # the boundary it ends at; the last may be partial
                round(rss_kb(), 1),
                round(p.p50, 1),
                round(p.p99, 1),
                round(p.max, 1),
                h.count,
            )
        )
        self._minute_hist = StreamingPercentiles()
        self._next_minute_s += 60.0

    def _push(self, sim_t: float, t: float) -> None:
        assert self.sim is not None
        self._next_push_s = t + self.rng.uniform(*self.push_every_s)
        direction = float(self.rng.uniform(0.0, 360.0))
        impulse = self.fraction * envelope_at(self.envelope, direction) * float(self.rng.uniform(0.3, 1.0))
        self.sim.schedule_push(Push(sim_t + 0.02, direction, impulse, PUSH_DURATION_S))
        self.log.pushes.append({"t_s": round(t, 2), "direction_deg": round(direction, 1), "impulse_ns": impulse})

    def _edit(self, t: float) -> None:
        assert self.behaviour is not None
        if self._invalid_pending:
            # Put the file right again: the soak's next edit is always valid after an invalid one.
            self._invalid_pending = False
            self.config.set_value(self.config.behaviour_file, "gain_per_s", "4.0")
            self.log.edits_valid += 1
            return
        if self.rng.uniform() < 0.1:
            self.config.set_value(self.config.behaviour_file, "gain_per_s", "-1.0")  # out of range: rejected
            self._invalid_pending = True
            self.log.edits_invalid += 1
            return
        where, key, (lo, hi) = EDITS[int(self.rng.integers(len(EDITS)))]
        value = round(float(self.rng.uniform(lo, hi)), 3)
        mood = None
        if where == "behaviour":
            self.config.set_value(self.config.behaviour_file, key, repr(value))
        else:
            mood = str(self.rng.choice(self.behaviour.mood_names))
            self.config.set_value(self.config.moods_dir / f"{mood}.yaml", key, repr(value))
        if not math.isclose(live_value(self.behaviour, key, mood), value):  # an edit to the same value shows nothing
            self._pending = PendingEdit(key, value, mood, time.monotonic(), t)
        self.log.edits_valid += 1

    def _check_edit(self, t: float, wall_s: float) -> None:
        """Is the saved value in force yet? Given up past its wall-time deadline."""
        assert self.behaviour is not None and self._pending is not None
        edit = self._pending
        if math.isclose(live_value(self.behaviour, edit.key, edit.mood), edit.value):
            self._close_edit(True, t, wall_s)
        elif wall_s - edit.saved_wall_s > EDIT_DEADLINE_WALL_S:
            self._close_edit(None, t, wall_s)

    def _close_edit(self, applied: bool | None, t: float, wall_s: float) -> None:
        assert self._pending is not None
        edit, self._pending = self._pending, None
        self.log.edit_lags.append(
            {
                "key": edit.key,
                "mood": edit.mood,
                "applied": bool(applied),
                "wall_s": round(wall_s - edit.saved_wall_s, 3),
                "sim_s": round(t - edit.saved_sim_s, 3),
            }
        )
        if applied:
            self.log.edits_checked_applied += 1
        else:
            self.log.edits_checked_missing += 1


def soak_behaviour_factory(config: ConfigCopy):  # type: ignore[no-untyped-def]
    """The alive behaviour watching the private copy (moods and gestures too, not only behaviour.yaml)."""

    def make(
        robot: RobotModel,
        settings: BehaviourSettings,
        path: Path,
        seed: int,
        mood: str | None,
        moods_dir: Path | None,
    ) -> Behaviour:
        s = replace(
            alive_settings(settings, config.behaviour_file, mood),
            moods_dir=moods_dir or config.moods_dir,
            gestures_file=config.gestures_file,
        )
        return AliveBehaviour(robot, s, seed)

    return make


def slope_kb_per_min(minutes: list[Minute]) -> float | None:
    pts = [(m.minute, m.rss_kb) for m in minutes if m.minute > WARM_UP_MIN]
    if len(pts) < 2:  # a short run: every minute, warm-up included (an upper bound on the slope)
        pts = [(m.minute, m.rss_kb) for m in minutes]
    if len(pts) < 2:
        return None
    x, y = np.asarray(pts).T
    return float(np.polyfit(x, y, 1)[0])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--minutes", type=float, default=30.0, help="simulated minutes")
    parser.add_argument("--robot", default="default")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--push-fraction", type=float, default=0.35, help="of the hold envelope")
    parser.add_argument("--envelope-iterations", type=int, default=5, help="bisection steps per direction")
    parser.add_argument(
        "--envelope-ns", type=float, default=None, help="one envelope for all directions (no bisection)"
    )
    parser.add_argument("--quick", action="store_true", help="3 simulated minutes, 3 bisection steps, busier life")
    parser.add_argument("--json", type=Path, default=None, help="also write the full log here")
    args = parser.parse_args()
    minutes = 3.0 if args.quick else args.minutes
    iterations = 3 if args.quick else args.envelope_iterations
    busy = args.quick
    push_every = (4.0, 10.0) if busy else (8.0, 25.0)
    mood_every = (10.0, 25.0) if busy else (30.0, 90.0)
    edit_every = (5.0, 15.0) if busy else (20.0, 60.0)

    wall0, cpu0 = time.perf_counter(), time.process_time()
    if args.envelope_ns is not None:
        envelope = dict.fromkeys(DIRECTIONS_DEG, args.envelope_ns)
    else:
        envelope = hold_envelope_ns(args.robot, iterations)
    print(
        f"hold envelope (N s, 0.1 s push) by direction: {envelope}; pushes at {args.push_fraction} x 0.3-1", flush=True
    )
    rng = np.random.default_rng(args.seed)
    log = SoakLog()
    rss_start = rss_kb()
    total_s = 60.0 * minutes
    done_s = 0.0
    segments = 0
    ticks = 0
    with tempfile.TemporaryDirectory(prefix="soak-configs-") as tmp:
        config = ConfigCopy.make(Path(tmp))
        BEHAVIOURS["soak-alive"] = soak_behaviour_factory(config)
        run_wall0 = time.perf_counter()
        while done_s < total_s - 1e-6:
            life = SoakLife(log, rng, envelope, args.push_fraction, config, done_s, push_every, mood_every, edit_every)
            outcome = run_simulation(
                SimOptions(
                    robot=args.robot,
                    seconds=total_s - done_s,
                    seed=args.seed + segments,
                    behaviour="soak-alive",
                    settings_path=config.behaviour_file,
                ),
                extra_observers=(life,),
                stop_requested=lambda life=life: life.fell,
                on_sim_ready=life.attach_sim,
                on_behaviour=life.attach_behaviour,
            )
            done_s += outcome.report.seconds
            life.finish(done_s)
            ticks += outcome.report.ticks
            segments += 1
            if life.fell:
                # Let the next segment start on its feet; the fall is in the log.
                print(f"fall at {done_s:.1f} s: {log.falls[-1]}", flush=True)
        run_wall = time.perf_counter() - run_wall0

    slope = slope_kb_per_min(log.minutes)
    p99s = [m.tick_p99_us for m in log.minutes]
    summary = {
        "robot": args.robot,
        "simulated_min": round(done_s / 60.0, 2),
        "ticks": ticks,
        "segments": segments,
        "falls": len(log.falls),
        "pushes": len(log.pushes),
        "push_impulse_ns_max": round(max((p["impulse_ns"] for p in log.pushes), default=0.0), 3),
        "mood_switches": log.mood_switches,
        "edits_valid": log.edits_valid,
        "edits_invalid": log.edits_invalid,
        "edits_checked_applied": log.edits_checked_applied,
        "edits_checked_missing": log.edits_checked_missing,
        "edit_lag_wall_s_max": max((e["wall_s"] for e in log.edit_lags if e["applied"]), default=None),
        "edit_lag_sim_s_max": max((e["sim_s"] for e in log.edit_lags if e["applied"]), default=None),
        "rss_start_mib": round(rss_start / 1024.0, 1),
        "rss_end_mib": round(rss_kb() / 1024.0, 1),
        "rss_slope_kb_per_sim_min": None if slope is None else round(slope, 1),
        "tick_p99_us_per_min_median": round(float(np.median(p99s)), 1) if p99s else None,
        "tick_p99_us_per_min_max": round(max(p99s), 1) if p99s else None,
        "real_time_factor": round(done_s / run_wall, 2),
        "wall_s": round(time.perf_counter() - wall0, 1),
        "cpu_s": round(time.process_time() - cpu0, 1),
    }
    print(f"{'min':>4}{'RSS MiB':>10}{'tick p50':>10}{'p99 us':>10}{'max us':>10}{'ticks':>8}")
    for m in log.minutes:
        print(
            f"{m.minute:>4}{m.rss_kb / 1024.0:>10.2f}{m.tick_p50_us:>10.1f}{m.tick_p99_us:>10.1f}"
            f"{m.tick_max_us:>10.1f}{m.ticks:>8}"
        )
    for key, value in summary.items():
        print(f"{key}: {value}")
    if args.json is not None:
        args.json.write_text(
            json.dumps(
                {
                    "summary": summary,
                    "envelope_ns": envelope,
                    "minutes": [m.__dict__ for m in log.minutes],
                    "pushes": log.pushes,
                    "falls": log.falls,
                    "edits": log.edit_lags,
                },
                indent=2,
            )
            + "\n",
            encoding="utf-8",
        )


if __name__ == "__main__":
    main()

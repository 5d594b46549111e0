"""Watching a simulated run: fall and slip monitoring, recording to .npz, video, the JSON report."""

from __future__ import annotations

import json
import math
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import mujoco
import numpy as np

from robot_idle.compiled import kernel
from robot_idle.geometry.side import Side
from robot_idle.robot.model import Frame
from robot_idle.runtime.loop import LoopStats, TickRecord
from robot_idle.simulation.mujoco_backend import MujocoSim
from robot_idle.simulation.render import FrameRenderer, VideoSettings, VideoWriter, camera_id, shadow_map_size

FALL_HEIGHT_FRACTION = 0.6
FALL_TILT_RAD = math.radians(45.0)
# Upright, for where a run that fell had got to before its fall: a third of the fall's tilt, halfway to its height.
# Walking stays inside it (sim/default at 0.8 m/s: 14.5 deg, 0.98 of the height); a fall leaves it 0.2-0.5 s before
# the fall's 45 deg (sim/default pushed while walking: past 15 deg at 3.20 s, fell at 3.44 s, 0.14 m of CoM apart).
UPRIGHT_TILT_RAD = math.radians(15.0)
UPRIGHT_HEIGHT_FRACTION = 0.8
# A foot counts as a stance foot while it carries this fraction of the robot's weight.
STANCE_LOAD_FRACTION = 0.15


class RunMonitor:
    """Ground-truth watch of a simulated run: falls, trunk height, stance-foot slip, limits."""

    def __init__(self, sim: MujocoSim) -> None:
        self.sim = sim
        self.nominal_trunk_height_m = sim.nominal_trunk_height_m
        self.fell = False
        self.fall_time_s: float | None = None
        self.limit_violations = 0
        # The running figures _watch_tick keeps (_MIN_HEIGHT...): the lowest trunk height, the largest slip, the CoM's
        # ground point and the time at the last tick the trunk was upright.
        self._track = np.array([math.inf, 0.0, 0.0, 0.0, float(sim.data.time)])
        # Per foot (left, right): whether it is loaded, and where it was first loaded (x, y).
        self._anchors = np.zeros((2, 3))
        self._load_threshold_n = STANCE_LOAD_FRACTION * sim.robot_mass_kg * 9.81
        robot = sim.robot
        self._lower = robot.lower_rad - 1e-9
        self._upper = robot.upper_rad + 1e-9
        # What it reads of the truth each tick, as views of the simulator's data: the trunk's
        # height and tilt, the feet's positions, their loads (sim.truth() also computes the
        # CoM velocity, which this monitor does not use, for ~40 us a tick).
        data, trunk = sim.data, robot.trunk_body_id
        self._trunk_pos = data.xpos[trunk]
        self._trunk_zz = data.xmat[trunk].reshape(3, 3)[2, 2:3]
        self._com_pos = data.subtree_com[trunk]
        self._track[_UPRIGHT_X], self._track[_UPRIGHT_Y] = self._com_pos[0], self._com_pos[1]
        self._fall_height_m = FALL_HEIGHT_FRACTION * self.nominal_trunk_height_m
        self._upright_height_m = UPRIGHT_HEIGHT_FRACTION * self.nominal_trunk_height_m
        self._left_foot_pos = _frame_position(data, robot.feet[Side.LEFT].frame)
        self._right_foot_pos = _frame_position(data, robot.feet[Side.RIGHT].frame)
        # The per-tick kernels loaded from numba's cache now, on throwaway state, not in the run's first tick.
        # (no load on either foot: the anchors stay unset; the figures go to a copy).
        self._watch(float(data.time), np.array(robot.stance_rad, dtype=np.float64), 0.0, 0.0, self._track.copy())

    @property
    def min_trunk_height_m(self) -> float:
        return float(self._track[_MIN_HEIGHT])

    @property
    def max_stance_slip_m(self) -> float:
        return float(self._track[_MAX_SLIP])

    @property
    def upright_com_xy(self) -> tuple[float, float]:
        """The CoM's ground point at the last tick the trunk was upright (before any fall)."""
        return float(self._track[_UPRIGHT_X]), float(self._track[_UPRIGHT_Y])

    @property
    def upright_time_s(self) -> float:
        return float(self._track[_UPRIGHT_T])

    def _watch(self, t_s: float, sent: np.ndarray, left_n: float, right_n: float, track: np.ndarray) -> int:
        return _watch_tick(
            t_s,
            sent,
            self._lower,
            self._upper,
            self._trunk_pos,
            self._trunk_zz,
            self._com_pos,
            self._fall_height_m,
            self._upright_height_m,
            self.fell,
            left_n,
            right_n,
            self._load_threshold_n,
            self._left_foot_pos,
            self._right_foot_pos,
            self._anchors,
            track,
        )

    def on_tick(self, tick: TickRecord) -> None:
        sent = tick.q_sent_rad
        left, right = self.sim.foot_normal_force_pair()
        seen = self._watch(tick.t_s, sent, left, right, self._track)
        if seen & _OUT_OF_BOUNDS:
            # Independent of the safety filter: count what actually reached the backend.
            self.limit_violations += int(
                np.count_nonzero((sent < self._lower) | (sent > self._upper) | ~np.isfinite(sent))
            )
        if seen & _FALLS:
            self.fell = True
            self.fall_time_s = tick.t_s  # the simulator's time: it steps after the observers


# What _watch_tick saw (bits) and the running figures it keeps (RunMonitor._track).
_OUT_OF_BOUNDS, _FALLS = 1, 2
_MIN_HEIGHT, _MAX_SLIP, _UPRIGHT_X, _UPRIGHT_Y, _UPRIGHT_T = range(5)


@kernel()
def _watch_tick(
    t_s: float,
    sent: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    trunk_pos: np.ndarray,
    trunk_zz: np.ndarray,
    com_pos: np.ndarray,
    fall_height_m: float,
    upright_height_m: float,
    fell: bool,
    left_n: float,
    right_n: float,
    threshold_n: float,
    left_pos: np.ndarray,
    right_pos: np.ndarray,
    anchors: np.ndarray,
    track: np.ndarray,
) -> int:
    """The monitor's tick in one call: the sent targets against the limits (NaN fails both comparisons, so the
    quick test lets no violation through uncounted), the trunk's height and tilt (as MujocoSim.truth(): Python's
    clamp, libm's acos) against a fall or for the upright point, the feet's slips (``_watch_slips``); ``track``
    updated in place, the bits of what the caller counts returned (_OUT_OF_BOUNDS, _FALLS: not yet fallen)."""
    seen = 0 if within_bounds(sent, lower, upper) else _OUT_OF_BOUNDS
    height = trunk_pos[2]
    cosine = trunk_zz[0] if trunk_zz[0] < 1.0 else 1.0  # max(-1.0, min(1.0, zz)), a NaN taken as 1.0
    cosine = cosine if cosine > -1.0 else -1.0
    tilt = math.acos(cosine)
    if height < track[_MIN_HEIGHT]:  # as Python's min(lowest, height)
        track[_MIN_HEIGHT] = height
    if not fell and (height < fall_height_m or tilt > FALL_TILT_RAD):
        seen |= _FALLS
    elif not fell and tilt < UPRIGHT_TILT_RAD and height >= upright_height_m:
        track[_UPRIGHT_X], track[_UPRIGHT_Y], track[_UPRIGHT_T] = com_pos[0], com_pos[1], t_s
    track[_MAX_SLIP] = _watch_slips(left_n, right_n, threshold_n, left_pos, right_pos, anchors, track[_MAX_SLIP])
    return seen


@kernel()
def _watch_slips(
    left_n: float,
    right_n: float,
    threshold_n: float,
    left_pos: np.ndarray,
    right_pos: np.ndarray,
    anchors: np.ndarray,
    max_slip_m: float,
) -> float:
    """Each loaded foot's drift on the ground from where it was first loaded (``anchors``' rows, updated:
    loaded or not, x, y); returns the largest drift so far (``max_slip_m`` or more: the run's slip)."""
    for row in range(2):
        force, pos = (left_n, left_pos) if row == 0 else (right_n, right_pos)
        anchor = anchors[row]
        if not force >= threshold_n:  # unloaded (or NaN): the next load anchors anew
            anchor[0] = 0.0
        elif anchor[0] == 0.0:
            anchor[0], anchor[1], anchor[2] = 1.0, pos[0], pos[1]
        else:
            dx, dy = pos[0] - anchor[1], pos[1] - anchor[2]
            slip = math.sqrt(dx * dx + dy * dy)
            if slip > max_slip_m:  # as Python's max(max_slip_m, slip): a NaN drift is no maximum
                max_slip_m = slip
    return max_slip_m


@kernel()
def within_bounds(q: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> bool:
    """``(q >= lower).all() and (q <= upper).all()`` in one pass: false on a NaN, as numpy's comparisons."""
    for i in range(q.shape[0]):  # noqa: SIM110 (compiled: no generators)
        if not (q[i] >= lower[i] and q[i] <= upper[i]):
            return False
    return True


def _frame_position(data: object, frame: Frame) -> np.ndarray:
    """A view of the frame's world position in ``data`` (valid as the simulation steps)."""
    if int(frame.kind) == int(mujoco.mjtObj.mjOBJ_SITE):
        return data.site_xpos[frame.id]  # type: ignore[attr-defined]
    return data.xpos[frame.id]  # type: ignore[attr-defined]


class RealTimePacing:
    """Holds simulated time to the wall clock: edits and mouse drags happen in real time."""

    def __init__(self) -> None:
        self._offset_s: float | None = None

    def on_tick(self, tick: TickRecord) -> None:
        if self._offset_s is None:
            self._offset_s = time.perf_counter() - tick.t_s
        ahead = tick.t_s - (time.perf_counter() - self._offset_s)
        if ahead > 0:
            time.sleep(ahead)


class Recorder:
    """Keeps t, qpos, ctrl (as sent) for every tick; saves them with the model to reload them.

    qvel and the applied ctrl (after the command latency) are kept too, so that a replay
    through mj_forward reproduces the contact forces (centre of pressure) and CoM velocity
    (capture point) of the run; tick_us is each tick's compute time.
    """

    def __init__(self, sim: MujocoSim) -> None:
        self.sim = sim
        self._t: list[float] = []
        self._qpos: list[np.ndarray] = []
        self._qvel: list[np.ndarray] = []
        self._ctrl: list[np.ndarray] = []
        self._ctrl_applied: list[np.ndarray] = []
        self._q_target: list[np.ndarray] = []
        self._tick_us: list[float] = []

    def on_tick(self, tick: TickRecord) -> None:
        self._t.append(tick.t_s)
        self._qpos.append(self.sim.data.qpos.copy())
        self._qvel.append(self.sim.data.qvel.copy())
        self._ctrl_applied.append(self.sim.data.ctrl.copy())
        self._tick_us.append(tick.compute_us)
        ctrl = np.zeros(self.sim.model.nu)
        ctrl[self.sim.robot.actuator_ids] = self.sim.robot.transmission.servo_of(tick.q_sent_rad)
        self._ctrl.append(ctrl)
        self._q_target.append(tick.q_sent_rad.copy())

    def save(self, path: Path) -> Path:
        """Write the .npz and, beside it, the composed scene MJCF it refers to."""
        path = Path(path).resolve()
        path.parent.mkdir(parents=True, exist_ok=True)
        model_path = path.with_suffix(".xml")
        model_path.write_text(self.sim.scene.xml, encoding="utf-8")
        m = self.sim.model

        np.savez_compressed(
            path,
            t=np.asarray(self._t),
            qpos=np.asarray(self._qpos).reshape(len(self._t), m.nq),
            qvel=np.asarray(self._qvel).reshape(len(self._t), m.nv),
            ctrl=np.asarray(self._ctrl).reshape(len(self._t), m.nu),
            ctrl_applied=np.asarray(self._ctrl_applied).reshape(len(self._t), m.nu),
            q_target=np.asarray(self._q_target),
            tick_us=np.asarray(self._tick_us),
            joint_names=np.asarray(self.sim.robot.joint_names),
            robot_description=np.asarray(str(self.sim.robot.description_path)),
            actuator_names=np.asarray([mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_ACTUATOR, i) for i in range(m.nu)]),
            model_path=np.asarray(str(model_path)),
        )
        return path


class VideoObserver:
    """Renders frames at ``settings.fps`` of simulated time into an MP4 (only the frames kept are
    rendered), with a progress bar on stderr; measures its own rendering speed."""

    def __init__(self, sim: MujocoSim, path: Path, seconds: float, settings: VideoSettings | None = None) -> None:
        self.sim = sim
        self.settings = settings or VideoSettings()
        s = self.settings
        sim.model.vis.quality.shadowsize = shadow_map_size(s.width, s.height)  # visual only, physics unchanged
        self._renderer = FrameRenderer(
            sim.model, s.width, s.height, sim.robot.trunk_body_id, fixed_camera=camera_id(sim.model, s.camera)
        )
        self._writer = VideoWriter(path, s.fps)
        self._period = 1.0 / s.fps
        self._next_t = 0.0
        self._seconds = max(seconds, 1e-9)
        self._shown = -1
        self.frames = 0
        self.render_s = 0.0  # wall time spent rendering and encoding

    def on_tick(self, tick: TickRecord) -> None:
        t = self.sim.data.time
        if t + 1e-9 >= self._next_t:
            start = time.perf_counter()
            self._writer.add(self._renderer.render(self.sim.data))
            self.render_s += time.perf_counter() - start
            self.frames += 1
            self._next_t += self._period
            self._progress(t)

    def summary(self) -> dict[str, Any]:
        """What was filmed and how fast it rendered, for the report."""
        s = self.settings
        rate = self.frames / self.render_s if self.render_s > 0 else None
        return {
            "frames": self.frames,
            "resolution": f"{s.width}x{s.height}",
            "fps": s.fps,
            "camera": s.camera,
            "quality": self._renderer.quality.describe(),
            "render_s": round(self.render_s, 3),
            "frames_per_s": round(rate, 1) if rate else None,
        }

    def _progress(self, t: float) -> None:
        pct = min(100, int(100 * t / self._seconds))
        # Every percent on a terminal; every 10 % into a log file.
        if pct != self._shown and (sys.stderr.isatty() or pct % 10 == 0):
            self._shown = pct
            bar = "#" * (pct // 4)
            sys.stderr.write(f"\rvideo [{bar:<25}] {pct:3d}%")
            if pct == 100:
                sys.stderr.write("\n")
            sys.stderr.flush()

    def close(self) -> None:
        if self._shown != 100:
            self._shown = 99
            self._progress(self._seconds)
        self._writer.close()
        self._renderer.close()


@dataclass(frozen=True)
class RunReport:
    robot: str
    model_path: str
    seconds: float
    ticks: int
    fell: bool
    fall_time: float | None
    min_trunk_height_m: float
    max_stance_slip_mm: float
    limit_violations: int
    nan_events: int
    tick_us: dict[str, float]
    overruns: int
    extra: dict[str, Any] = field(default_factory=dict)

    def as_dict(self) -> dict[str, Any]:
        out = {k: v for k, v in self.__dict__.items() if k != "extra"}
        out.update(self.extra)
        return out

    def save(self, path: Path) -> None:
        Path(path).parent.mkdir(parents=True, exist_ok=True)
        Path(path).write_text(json.dumps(self.as_dict(), indent=2) + "\n", encoding="utf-8")


def build_report(
    robot_name: str,
    model_path: str,
    seconds: float,
    stats: LoopStats,
    monitor: RunMonitor,
    extra: dict[str, Any] | None = None,
) -> RunReport:
    return RunReport(
        robot=robot_name,
        model_path=model_path,
        seconds=seconds,
        ticks=stats.ticks,
        fell=monitor.fell,
        fall_time=monitor.fall_time_s,
        min_trunk_height_m=round(monitor.min_trunk_height_m, 5),
        max_stance_slip_mm=round(1000.0 * monitor.max_stance_slip_m, 3),
        limit_violations=monitor.limit_violations,
        nan_events=stats.non_finite_events,
        tick_us=stats.tick_us.as_dict(),
        overruns=stats.overruns,
        extra=dict(extra or {}),
    )

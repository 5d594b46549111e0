"""Ground-truth watch of a walking run: achieved velocity, loaded-foot slip, swing clearance, steps, flight.

For benchmarks and tests only (it reads the simulator's truth, which the stack never does).

- velocity: the centre of mass's displacement over a window, in the heading the trunk had at its start
  (forward, left) and the trunk's yaw rate;
- slip: while a foot carries at least ``load_fraction`` of the weight its sole must not move; the largest
  horizontal travel of a loaded sole from where it was first loaded;
- clearance: the highest the sole rises above where it stood, per unloaded phase (median and least);
- touchdowns: the times a foot becomes loaded again after an unloaded phase (step timing);
- flight: ticks with neither foot in contact (a running gait's flight phase).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from robot_idle.geometry.side import Side
from robot_idle.runtime.loop import TickRecord
from robot_idle.simulation.mujoco_backend import MujocoSim

LOADED_FRACTION = 0.10
CONTACT_N = 0.5
MIN_SWING_S = 0.06  # an unloaded phase shorter than this is a rocking foot, not a step  # a foot with less normal force than this is off the ground


@dataclass
class _Foot:
    anchor: np.ndarray | None = None
    lift_z: float | None = None
    peak_z: float = -math.inf
    unloaded_since: float | None = None


@dataclass
class GaitProbe:
    sim: MujocoSim
    load_fraction: float = LOADED_FRACTION
    t: list[float] = field(default_factory=list)
    com: list[np.ndarray] = field(default_factory=list)
    yaw: list[float] = field(default_factory=list)
    max_slip_m: float = 0.0
    slip_events: list[tuple[float, str, float]] = field(default_factory=list)
    clearances_m: list[float] = field(default_factory=list)
    touchdowns: list[tuple[float, str]] = field(default_factory=list)
    flight_ticks: int = 0
    ticks: int = 0
    feet_xy: list[tuple[np.ndarray, np.ndarray]] = field(default_factory=list)
    loads: list[tuple[float, float]] = field(default_factory=list)
    min_foot_gap_m: float = math.inf

    def __post_init__(self) -> None:
        self._feet = {side: _Foot() for side in Side}
        self._threshold = self.load_fraction * self.sim.robot_mass_kg * 9.81

    def on_tick(self, tick: TickRecord) -> None:
        truth = self.sim.truth()
        self.ticks += 1
        self.t.append(truth.t_s)
        self.com.append(truth.com_pos_m[:2].copy())
        self.yaw.append(truth.trunk_yaw_rad)
        self.feet_xy.append((truth.foot_pos_m[Side.LEFT][:2].copy(), truth.foot_pos_m[Side.RIGHT][:2].copy()))
        self.loads.append((truth.foot_normal_force_n[Side.LEFT], truth.foot_normal_force_n[Side.RIGHT]))
        self.min_foot_gap_m = min(
            self.min_foot_gap_m,
            float(np.linalg.norm(truth.foot_pos_m[Side.LEFT][:2] - truth.foot_pos_m[Side.RIGHT][:2])),
        )
        if all(truth.foot_normal_force_n[s] < CONTACT_N for s in Side):
            self.flight_ticks += 1
        for side in Side:
            foot = self._feet[side]
            pos = truth.foot_pos_m[side]
            if truth.foot_normal_force_n[side] >= self._threshold:
                if foot.unloaded_since is not None and truth.t_s - foot.unloaded_since >= MIN_SWING_S:
                    if foot.lift_z is not None and foot.peak_z > -math.inf:
                        self.clearances_m.append(foot.peak_z - foot.lift_z)
                    self.touchdowns.append((truth.t_s, side.value))
                foot.unloaded_since = None
                if foot.anchor is None:
                    foot.anchor = pos[:2].copy()
                else:
                    slip = float(np.linalg.norm(pos[:2] - foot.anchor))
                    if slip > self.max_slip_m:
                        self.max_slip_m = slip
                        self.slip_events.append((truth.t_s, side.value, slip))
                foot.lift_z = float(pos[2])
                foot.peak_z = -math.inf
            else:
                foot.anchor = None
                if foot.unloaded_since is None:
                    foot.unloaded_since = truth.t_s
                foot.peak_z = max(foot.peak_z, float(pos[2]))

    # -- summaries ---------------------------------------------------------------------------------
    def velocity(self, t0: float, t1: float) -> tuple[float, float, float]:
        """Mean (forward, left, yaw rate) between t0 and t1: each tick's centre-of-mass step taken in the
        trunk's heading at that tick (a curved path counts its length, not its chord)."""
        t = np.asarray(self.t)
        if len(t) < 2:
            return 0.0, 0.0, 0.0
        i0 = int(np.searchsorted(t, t0))
        i1 = min(int(np.searchsorted(t, t1)), len(t) - 1)
        if i1 <= i0:
            return 0.0, 0.0, 0.0
        dt = t[i1] - t[i0]
        com = np.asarray(self.com[i0 : i1 + 1])
        yaws = np.unwrap(np.asarray(self.yaw[i0 : i1 + 1]))
        # Heading smoothed over about a stride: the trunk yaws back and forth with each step.
        k = min(len(yaws), 61)
        smooth = np.convolve(np.pad(yaws, (k // 2, k - 1 - k // 2), mode="edge"), np.ones(k) / k, mode="valid")
        d = np.diff(com, axis=0)
        c, s = np.cos(smooth[:-1]), np.sin(smooth[:-1])
        fwd = float(np.sum(c * d[:, 0] + s * d[:, 1])) / dt
        left = float(np.sum(-s * d[:, 0] + c * d[:, 1])) / dt
        return fwd, left, float((yaws[-1] - yaws[0]) / dt)

    def step_intervals(self) -> list[float]:
        times = [t for t, _ in self.touchdowns]
        return [b - a for a, b in zip(times, times[1:])]

    def flight_fraction(self) -> float:
        return self.flight_ticks / max(self.ticks, 1)

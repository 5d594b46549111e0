"""Watching a run on real servos: what reached the bus, a recording, the JSON report.

A real robot has no ground truth, so the record holds what the robot sensed and what it
was sent; the report adds the bus's own counters (retries, missing and corrupt status
packets, derated servos, bytes on the wire).
"""

from __future__ import annotations

import json
from dataclasses import asdict
from pathlib import Path
from typing import Any

import numpy as np

from robot_idle.bus.stats import BusStats
from robot_idle.runtime.loop import TickRecord


class HardwareMonitor:
    """Counts ticks and any target outside the joint limits that reached the bus (must stay 0)."""

    def __init__(self, lower_rad: np.ndarray, upper_rad: np.ndarray) -> None:
        self._lower = np.asarray(lower_rad) - 1e-9
        self._upper = np.asarray(upper_rad) + 1e-9
        self.ticks = 0
        self.limit_violations = 0
        self.first_t_s: float | None = None
        self.last_t_s: float | None = None

    def on_tick(self, tick: TickRecord) -> None:
        sent = tick.q_sent_rad
        self.limit_violations += int(np.count_nonzero((sent < self._lower) | (sent > self._upper) | ~np.isfinite(sent)))
        self.ticks += 1
        if self.first_t_s is None:
            self.first_t_s = tick.t_s
        self.last_t_s = tick.t_s

    @property
    def seconds(self) -> float:
        if self.first_t_s is None or self.last_t_s is None:
            return 0.0
        return self.last_t_s - self.first_t_s


class HardwareRecorder:
    """Keeps, per tick: time, measured joints and velocities, targets desired and sent, the IMU."""

    def __init__(self, joint_names: tuple[str, ...]) -> None:
        self.joint_names = joint_names
        self._rows: dict[str, list[np.ndarray | float]] = {
            key: []
            for key in ("t", "q_measured", "qd_measured", "q_desired", "q_sent", "imu_quat", "imu_gyro", "imu_acc")
        }

    def on_tick(self, tick: TickRecord) -> None:
        rows = self._rows
        m = tick.measured
        rows["t"].append(tick.t_s)
        rows["q_measured"].append(m.q_rad.copy())
        rows["qd_measured"].append(m.qd_rad_s.copy())
        rows["q_desired"].append(np.asarray(tick.q_desired_rad, dtype=float).copy())
        rows["q_sent"].append(tick.q_sent_rad.copy())
        nan3 = np.full(3, np.nan)
        rows["imu_quat"].append(m.imu.quat_wxyz.copy() if m.imu is not None else np.full(4, np.nan))
        rows["imu_gyro"].append(m.imu.gyro_rad_s.copy() if m.imu is not None else nan3)
        rows["imu_acc"].append(m.imu.acc_m_s2.copy() if m.imu is not None else nan3)

    def save(self, path: Path, hardware_file: str) -> Path:
        path = Path(path).resolve()
        path.parent.mkdir(parents=True, exist_ok=True)
        n = len(self._rows["t"])
        widths = {"imu_quat": 4, "imu_gyro": 3, "imu_acc": 3}
        arrays = {
            key: (np.asarray(values, dtype=float) if values else np.zeros((0, widths.get(key, len(self.joint_names)))))
            for key, values in self._rows.items()
            if key != "t"
        }
        np.savez_compressed(
            path,
            t=np.asarray(self._rows["t"], dtype=float).reshape(n),
            joint_names=np.asarray(self.joint_names),
            hardware_file=np.asarray(hardware_file),
            # Plain float and string arrays only: no pickles, so a record loads with numpy's default.
            allow_pickle=False,
            **arrays,
        )
        return path


def bus_summary(stats: BusStats, ticks: int) -> dict[str, Any]:
    """The bus counters for the report, with bytes per tick."""
    out = asdict(stats)
    out["missing_status"] = dict(stats.missing_status)
    out["corrupt_status"] = dict(stats.corrupt_status)
    out["failed_status"] = dict(stats.failed_status)
    out["last_health"] = {k: dict(v) for k, v in stats.last_health.items()}
    out["derated"] = list(stats.derated)
    out["warnings"] = list(stats.warnings)
    out["bytes_per_tick"] = round((stats.tx_bytes + stats.rx_bytes) / ticks, 1) if ticks else None
    return out


def save_report(path: Path, report: dict[str, Any]) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(report, indent=2, default=_plain) + "\n", encoding="utf-8")
    return path


def _plain(value: Any) -> Any:
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    raise TypeError(f"cannot write {type(value).__name__} to JSON")

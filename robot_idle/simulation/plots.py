"""Figures of a recorded run (``robot-idle plot``): balance over time, footsteps from above,
joint targets against their limits, tick timing. PNGs, drawn offscreen with matplotlib."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from robot_idle.errors import ConfigError, missing_extra
from robot_idle.geometry.side import Side
from robot_idle.simulation.replay import Record, Replay, footsteps, sole_corners

SIDE_COLOUR = {Side.LEFT: "tab:blue", Side.RIGHT: "tab:red"}


def _pyplot():
    try:
        import matplotlib
    except ImportError:
        raise ConfigError("plot", "matplotlib", missing_extra("plot")) from None
    matplotlib.use("Agg")  # files only: no display needed, none opened
    import matplotlib.pyplot as plt

    return plt


def plot_balance(rep: Replay, path: Path) -> Path:
    """CoM, capture point and centre of pressure along x and y, inside the support polygon's extent."""
    plt = _pyplot()
    fig, axes = plt.subplots(3, 1, figsize=(10, 9), sharex=True)
    t = rep.t_s
    for axis, (ax, name) in enumerate(zip(axes[:2], ("x (forward)", "y (left)"))):
        lo = np.array([p[:, axis].min() if len(p) else np.nan for p in rep.support_polygons])
        hi = np.array([p[:, axis].max() if len(p) else np.nan for p in rep.support_polygons])
        ax.fill_between(t, 1000 * lo, 1000 * hi, color="0.85", step="post", label="support polygon")
        ax.plot(t, 1000 * rep.com_m[:, axis], color="k", lw=1.4, label="CoM")
        ax.plot(t, 1000 * rep.capture_point_m[:, axis], color="tab:orange", lw=1.0, label="capture point")
        ax.plot(t, 1000 * rep.cop_m[:, axis], color="tab:green", lw=0.7, alpha=0.8, label="centre of pressure")
        ax.set_ylabel(f"{name} [mm]")
        ax.grid(alpha=0.3)
    axes[0].legend(loc="upper right", fontsize=8, ncol=4)
    ax = axes[2]
    ax.plot(t, 1000 * rep.com_margin_m(), color="k", lw=1.2, label="CoM")
    cp_margin = np.array([_margin(p, c) for p, c in zip(rep.support_polygons, rep.capture_point_m)])
    ax.plot(t, 1000 * cp_margin, color="tab:orange", lw=1.0, label="capture point")
    ax.plot(t, 1000 * rep.cop_margin_m(), color="tab:green", lw=0.7, alpha=0.8, label="centre of pressure")
    ax.axhline(0.0, color="tab:red", lw=0.8, ls="--")
    ax.set_ylabel("inside support polygon [mm]\n(< 0: outside)")
    ax.set_xlabel("time [s]")
    ax.legend(loc="lower right", fontsize=8, ncol=3)
    ax.grid(alpha=0.3)
    fig.suptitle("balance: CoM, capture point, centre of pressure and the support polygon")
    return _save(fig, path)


def _margin(polygon: np.ndarray, point: np.ndarray) -> float:
    from robot_idle.simulation.replay import polygon_margin

    return polygon_margin(polygon, point) if np.all(np.isfinite(point)) else math.nan


def plot_footsteps(rep: Replay, path: Path) -> Path:
    """From above: every touchdown's sole outline, the feet's paths, the CoM's and capture point's."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(7, 7))
    for side, t_s, pos, yaw in footsteps(rep):
        c, s = math.cos(yaw), math.sin(yaw)
        rot = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
        length, width = rep.foot_size_m[side]
        corners = 1000 * sole_corners(pos, rot, length, width)
        ring = np.vstack([corners, corners[:1]])
        ax.plot(ring[:, 0], ring[:, 1], color=SIDE_COLOUR[side], lw=1.2)
        ax.annotate(f"{t_s:.1f}s", 1000 * pos[:2], fontsize=7, color=SIDE_COLOUR[side], ha="center")
    for side in Side:
        p = 1000 * rep.foot_pos_m[side]
        ax.plot(p[:, 0], p[:, 1], color=SIDE_COLOUR[side], lw=0.6, alpha=0.5, label=f"{side.value} sole path")
    ax.plot(1000 * rep.com_m[:, 0], 1000 * rep.com_m[:, 1], color="k", lw=1.0, label="CoM")
    ax.plot(
        1000 * rep.capture_point_m[:, 0],
        1000 * rep.capture_point_m[:, 1],
        color="tab:orange",
        lw=0.6,
        alpha=0.8,
        label="capture point",
    )
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x (forward) [mm]")
    ax.set_ylabel("y (left) [mm]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper right")
    ax.set_title("footsteps from above (outlines at each touchdown)")
    return _save(fig, path)


def plot_joints(record: Record, path: Path) -> Path:
    """Each joint's target (as sent) and measured position against its limits."""
    plt = _pyplot()
    robot = record.robot
    n = robot.n_joints
    cols = 4
    rows = math.ceil(n / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(4 * cols, 2.2 * rows), sharex=True, squeeze=False)
    t = record.t_s
    q = record.qpos[:, robot.qpos_adr]
    for i, name in enumerate(robot.joint_names):
        ax = axes[i // cols][i % cols]
        lo, hi = robot.lower_rad[i], robot.upper_rad[i]
        ax.axhspan(lo, hi, color="0.93")
        ax.axhline(lo, color="tab:red", lw=0.8)
        ax.axhline(hi, color="tab:red", lw=0.8)
        ax.plot(t, record.q_target_rad[:, i], color="tab:blue", lw=1.0, label="target")
        ax.plot(t, q[:, i], color="k", lw=0.6, alpha=0.7, label="measured")
        used = np.concatenate([record.q_target_rad[:, i], q[:, i]])
        span = max(float(used.max() - used.min()), 0.02)
        # Zoom on the motion but keep the nearer limit in view when it is close.
        low_view = min(float(used.min()) - 0.3 * span, lo if float(used.min()) - lo < 2 * span else np.inf)
        high_view = max(float(used.max()) + 0.3 * span, hi if hi - float(used.max()) < 2 * span else -np.inf)
        ax.set_ylim(low_view, high_view)
        ax.set_title(f"{name}  [{lo:.2f}, {hi:.2f}] rad", fontsize=8)
        ax.tick_params(labelsize=7)
        ax.grid(alpha=0.3)
    for j in range(n, rows * cols):
        axes[j // cols][j % cols].axis("off")
    axes[0][0].legend(fontsize=7)
    fig.suptitle("joint targets (blue) and measured positions (black) against the limits (red), rad")
    return _save(fig, path)


def plot_timing(record: Record, path: Path, rate_hz: float | None = None) -> Path:
    """Each tick's compute time (read -> cycle -> filter -> write) and its distribution."""
    plt = _pyplot()
    fig, (ax, hist) = plt.subplots(1, 2, figsize=(11, 3.8), gridspec_kw={"width_ratios": [3, 1]})
    us = record.tick_us
    t = record.t_s[: len(us)]
    ax.plot(t, us / 1000.0, lw=0.6, color="tab:blue")
    period_ms = 1000.0 / rate_hz if rate_hz else float(np.median(np.diff(record.t_s))) * 1000.0
    ax.axhline(period_ms, color="tab:red", lw=0.8, ls="--", label=f"tick period {period_ms:.1f} ms")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("compute per tick [ms]")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    p50, p99 = (np.percentile(us, [50, 99]) / 1000.0) if len(us) else (math.nan, math.nan)
    hist.hist(us / 1000.0, bins=60, color="tab:blue", orientation="horizontal")
    hist.set_xscale("log")  # the slow ticks are few; on a linear axis they vanish
    hist.set_xlabel("ticks (log)")
    hist.set_title(f"p50 {p50:.2f} ms, p99 {p99:.2f} ms", fontsize=9)
    hist.sharey(ax)
    fig.suptitle("tick timing (wall clock, this machine)")
    return _save(fig, path)


def _save(fig, path: Path) -> Path:  # type: ignore[no-untyped-def]
    import matplotlib.pyplot as plt

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot_record(record: Record, rep: Replay, out_dir: Path) -> list[Path]:
    """All four figures into ``out_dir``, named after the record."""
    stem = record.path.stem
    out = Path(out_dir)
    written = [
        plot_balance(rep, out / f"{stem}_balance.png"),
        plot_footsteps(rep, out / f"{stem}_footsteps.png"),
        plot_joints(record, out / f"{stem}_joints.png"),
    ]
    if len(record.tick_us):
        written.append(plot_timing(record, out / f"{stem}_timing.png"))
    return written

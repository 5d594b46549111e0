"""Streaming a run to the Rerun viewer (``--rerun``) or to an .rrd file (``--rerun FILE.rrd``).

One observer for ``sim`` and ``run``: it keeps its own MjData of the robot's model and poses it
every tick from a ``qpos`` source (the simulator's state, or on servos the measured joints with
the IMU's orientation), then logs what that pose implies: the bodies (primitive geoms under
per-body transforms), CoM, capture point (CoM + its finite-difference velocity / omega), the
soles, joint targets against measured positions, and each tick's compute time.

Entity paths (the tests read them back):
    world/robot/<body>            Transform3D per tick; its geoms logged once, static
    world/com, world/capture_point, world/feet/{left,right}, world/support_polygon
    joints/target/<joint>, joints/measured/<joint>, timing/compute_us, balance/{com,capture_point}/{x,y}
"""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

import mujoco
import numpy as np

from robot_idle.errors import ConfigError, missing_extra
from robot_idle.geometry.side import Side
from robot_idle.robot.model import RobotModel
from robot_idle.runtime.loop import TickRecord
from robot_idle.simulation.mujoco_backend import MujocoSim
from robot_idle.simulation.replay import convex_hull, sole_corners

GRAVITY_M_S2 = 9.81
VIEWER = "viewer"  # the value of a bare --rerun: spawn the viewer rather than write a file
SCALAR_BATCH = 10  # ticks: a tenth of a second behind at 100 Hz, live in the viewer all the same
SIDE_RGB = {Side.LEFT: (60, 120, 220), Side.RIGHT: (220, 70, 60)}

QposSource = Callable[[TickRecord], np.ndarray]


def open_stream(target: str, application_id: str = "robot_idle") -> Any:
    """A Rerun recording stream: ``VIEWER`` spawns the viewer, anything else is an .rrd path to write."""
    try:
        import rerun as rr
    except ImportError:
        raise ConfigError("--rerun", target, f"rerun-sdk {missing_extra('rerun')}") from None
    stream = rr.RecordingStream(application_id)
    if target == VIEWER:
        stream.spawn()
    else:
        path = Path(target)
        if path.suffix != ".rrd":
            raise ConfigError("--rerun", target, "expected a file ending in .rrd (or no value, for the viewer)")
        path.parent.mkdir(parents=True, exist_ok=True)
        stream.save(path)
    return stream


def sim_qpos(sim: MujocoSim) -> QposSource:
    """The simulator's own state: the pose as it is, base included."""
    return lambda tick: sim.data.qpos.copy()


def measured_qpos(robot: RobotModel) -> QposSource:
    """On servos: the measured joints, the trunk oriented by the IMU and set down so the lower sole is on z = 0."""
    model = robot.model
    data = mujoco.MjData(model)
    fq = robot.free_qpos_adr

    def source(tick: TickRecord) -> np.ndarray:
        q = np.zeros(model.nq)
        q[fq + 3 : fq + 7] = tick.measured.imu.quat_wxyz if tick.measured.imu is not None else [1, 0, 0, 0]
        q[robot.qpos_adr] = tick.measured.q_rad
        data.qpos[:] = q
        mujoco.mj_kinematics(model, data)
        lowest = min(float(robot.feet[side].frame.pose(data)[0][2]) for side in Side)
        q[fq + 2] = -lowest
        return q

    return source


class RerunObserver:
    """Logs a run to Rerun, every ``every`` ticks for the 3-D scene and every tick for the plots."""

    def __init__(self, robot: RobotModel, stream: Any, qpos: QposSource, every: int = 2) -> None:
        import rerun as rr

        self._rr = rr
        self.robot = robot
        self.stream = stream
        self._qpos = qpos
        self._every = max(1, every)
        self._model = robot.model
        self._data = mujoco.MjData(self._model)
        self._trunk = robot.trunk_body_id
        # The robot's bodies: those under the trunk's free joint (the floor and the sky are not).
        self._bodies = [b for b in range(1, self._model.nbody) if self._model.body_rootid[b] == self._trunk]
        self._paths = {b: f"world/robot/{self._body_name(b)}" for b in self._bodies}
        self._last_com: tuple[float, np.ndarray] | None = None
        self.ticks_logged = 0
        # Plots are sent as columns every SCALAR_BATCH ticks: one log call per scalar per tick
        # costs more than the tick itself.
        self._scalar_paths = (
            [f"joints/target/{n}" for n in robot.joint_names]
            + [f"joints/measured/{n}" for n in robot.joint_names]
            + [
                "timing/compute_us",
                "balance/com/x",
                "balance/com/y",
                "balance/capture_point/x",
                "balance/capture_point/y",
            ]
        )
        self._scalar_t: list[float] = []
        self._scalar_rows: list[np.ndarray] = []
        self._log_geometry()

    def _body_name(self, b: int) -> str:
        return mujoco.mj_id2name(self._model, mujoco.mjtObj.mjOBJ_BODY, b) or f"body{b}"

    def _log_geometry(self) -> None:
        rr, m = self._rr, self._model
        self.stream.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
        for g in range(m.ngeom):
            b = int(m.geom_bodyid[g])
            if b not in self._paths or m.geom_rgba[g][3] == 0:
                continue
            path = f"{self._paths[b]}/geom{g}"
            kind, size = int(m.geom_type[g]), m.geom_size[g]
            rgba = tuple(int(255 * c) for c in m.geom_rgba[g])
            quat = m.geom_quat[g]
            self.stream.log(
                path,
                rr.Transform3D(translation=m.geom_pos[g], quaternion=rr.Quaternion(xyzw=[*quat[1:], quat[0]])),
                static=True,
            )
            if kind == int(mujoco.mjtGeom.mjGEOM_BOX):
                shape = rr.Boxes3D(half_sizes=[size], colors=[rgba], fill_mode="solid")
            elif kind == int(mujoco.mjtGeom.mjGEOM_SPHERE):
                shape = rr.Ellipsoids3D(half_sizes=[[size[0]] * 3], colors=[rgba], fill_mode="solid")
            elif kind == int(mujoco.mjtGeom.mjGEOM_ELLIPSOID):
                shape = rr.Ellipsoids3D(half_sizes=[size], colors=[rgba], fill_mode="solid")
            elif kind == int(mujoco.mjtGeom.mjGEOM_CAPSULE):
                # MuJoCo's capsule is centred on its frame along z; Rerun's starts at the origin.
                shape = rr.Capsules3D(
                    lengths=[2 * size[1]], radii=[size[0]], translations=[[0, 0, -size[1]]], colors=[rgba]
                )
            elif kind == int(mujoco.mjtGeom.mjGEOM_CYLINDER):
                shape = rr.Cylinders3D(lengths=[2 * size[1]], radii=[size[0]], colors=[rgba], fill_mode="solid")
            else:
                continue  # meshes, planes, height fields: not drawn (the default robots use primitives)
            self.stream.log(path, shape, static=True)

    def on_tick(self, tick: TickRecord) -> None:
        rr, m, d, stream = self._rr, self._model, self._data, self.stream
        stream.set_time("time", duration=tick.t_s)
        d.qpos[:] = self._qpos(tick)
        mujoco.mj_kinematics(m, d)
        mujoco.mj_comPos(m, d)
        com = d.subtree_com[self._trunk].copy()
        # The capture point from the CoM's finite-difference velocity: the same for sim and servos.
        vel = np.zeros(3)
        if self._last_com is not None and tick.t_s > self._last_com[0]:
            vel = (com - self._last_com[1]) / (tick.t_s - self._last_com[0])
        self._last_com = (tick.t_s, com)
        omega = math.sqrt(GRAVITY_M_S2 / max(float(com[2]), 1e-3))
        cp = com[:2] + vel[:2] / omega
        self._scalar_t.append(tick.t_s)
        self._scalar_rows.append(
            np.concatenate([tick.q_sent_rad, tick.measured.q_rad, [tick.compute_us, com[0], com[1], cp[0], cp[1]]])
        )
        if len(self._scalar_t) >= SCALAR_BATCH:
            self._send_scalars()
        self.ticks_logged += 1
        if tick.index % self._every:
            return
        for b, path in self._paths.items():
            quat = d.xquat[b]
            stream.log(path, rr.Transform3D(translation=d.xpos[b], quaternion=rr.Quaternion(xyzw=[*quat[1:], quat[0]])))
        stream.log("world/com", rr.Points3D([com], radii=[0.008], colors=[(0, 0, 0)]))
        stream.log("world/capture_point", rr.Points3D([[cp[0], cp[1], 0.0]], radii=[0.006], colors=[(255, 140, 0)]))
        corners = []
        for side in Side:
            foot = self.robot.feet[side]
            pos, rot = foot.frame.pose(d)
            sole = sole_corners(pos, rot, foot.length_m, foot.width_m)
            corners.append(sole)
            ring = np.vstack([sole, sole[:1]])
            stream.log(
                f"world/feet/{side.value}",
                rr.LineStrips3D([np.column_stack([ring, np.full(len(ring), pos[2])])], colors=[SIDE_RGB[side]]),
            )
        # Both soles' hull: the double-stance support polygon (which sole is loaded is not sensed on servos).
        hull = convex_hull(np.concatenate(corners))
        ring = np.vstack([hull, hull[:1]])
        stream.log(
            "world/support_polygon",
            rr.LineStrips3D([np.column_stack([ring, np.zeros(len(ring))])], colors=[(120, 120, 120)]),
        )

    def _send_scalars(self) -> None:
        if not self._scalar_t:
            return
        rr = self._rr
        times = rr.TimeColumn("time", duration=self._scalar_t)
        rows = np.asarray(self._scalar_rows)
        for i, path in enumerate(self._scalar_paths):
            self.stream.send_columns(path, indexes=[times], columns=rr.Scalars.columns(scalars=rows[:, i]))
        self._scalar_t, self._scalar_rows = [], []

    def close(self) -> None:
        self._send_scalars()
        self.stream.flush()
        disconnect = getattr(self.stream, "disconnect", None)
        if callable(disconnect):
            disconnect()


class SimRerun:
    """``--rerun`` on ``sim``: the observer is made once the simulator exists (``attach``, the
    ``on_sim_ready`` hook of run_simulation) and forwards ticks to it."""

    def __init__(self, target: str, every: int = 2) -> None:
        self.target = target
        self.every = every
        self.observer: RerunObserver | None = None

    def attach(self, sim: MujocoSim) -> None:
        self.observer = RerunObserver(sim.robot, open_stream(self.target), sim_qpos(sim), self.every)

    def on_tick(self, tick: TickRecord) -> None:
        if self.observer is not None:
            self.observer.on_tick(tick)

    def close(self) -> None:
        if self.observer is not None:
            self.observer.close()

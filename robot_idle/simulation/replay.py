"""A recorded run replayed through MuJoCo: CoM, capture point, centre of pressure, support polygon.

A record (``robot-idle sim --record X.npz``, simulation/telemetry.py ``Recorder``) holds the
state of every tick and the composed scene beside it. Replaying a tick is one ``mj_forward``
on that state: positions give the CoM and the soles, velocities the capture point, and the
contact solve (with the ctrl the actuators had) the contact forces, from which the centre of
pressure. Nothing here feeds back into a run: it is for looking at runs afterwards.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

from robot_idle.errors import ConfigError
from robot_idle.geometry.side import Side
from robot_idle.robot.model import RobotModel
from robot_idle.robot.validate import load_robot
from robot_idle.simulation.telemetry import STANCE_LOAD_FRACTION

GRAVITY_M_S2 = 9.81
REQUIRED_FIELDS = ("t", "qpos", "qvel", "ctrl_applied", "q_target", "joint_names", "model_path", "robot_description")


@dataclass(frozen=True)
class Record:
    """The arrays of a record file, and the robot bound to the composed scene beside it."""

    path: Path
    t_s: np.ndarray  # (n,)
    qpos: np.ndarray  # (n, nq)
    qvel: np.ndarray  # (n, nv)
    ctrl_applied: np.ndarray  # (n, nu)
    q_target_rad: np.ndarray  # (n, joints) as sent
    tick_us: np.ndarray  # (n,) compute time per tick; empty when not recorded
    robot: RobotModel


def load_record(path: Path) -> Record:
    """Read a record and reload its model; a one-line ConfigError names the file and what is missing."""
    path = Path(path)
    if not path.is_file():
        raise ConfigError(str(path), "record", "file not found")
    with np.load(path, allow_pickle=False) as z:
        missing = [k for k in REQUIRED_FIELDS if k not in z.files]
        if missing:
            raise ConfigError(
                str(path),
                ", ".join(missing),
                "missing from the record (re-record it with `robot-idle sim --record`); it has: " + ", ".join(z.files),
            )
        arrays = {k: z[k] for k in z.files}
    model_path = Path(str(arrays["model_path"]))
    if not model_path.is_file():
        # The record and its MJCF travel together; look beside the record if it was moved.
        model_path = path.with_suffix(".xml")
    if not model_path.is_file():
        raise ConfigError(str(path), "model_path", f"the composed scene {model_path} is not there")
    description, description_path = load_robot(Path(str(arrays["robot_description"])))
    model = mujoco.MjModel.from_xml_path(str(model_path))
    robot = RobotModel(description, description_path, model)
    return Record(
        path=path,
        t_s=arrays["t"],
        qpos=arrays["qpos"],
        qvel=arrays["qvel"],
        ctrl_applied=arrays["ctrl_applied"],
        q_target_rad=arrays["q_target"],
        tick_us=arrays.get("tick_us", np.zeros(0)),
        robot=robot,
    )


@dataclass(frozen=True)
class Replay:
    """Per tick, in the world frame (m, N)."""

    t_s: np.ndarray  # (n,)
    com_m: np.ndarray  # (n, 3)
    capture_point_m: np.ndarray  # (n, 2) instantaneous capture point, com + v / omega
    cop_m: np.ndarray  # (n, 2) NaN while nothing touches the ground
    normal_force_n: np.ndarray  # (n,) total vertical contact force
    foot_pos_m: dict[Side, np.ndarray]  # (n, 3) sole frames
    foot_yaw_rad: dict[Side, np.ndarray]  # (n,)
    foot_loaded: dict[Side, np.ndarray]  # (n,) bool: carries >= STANCE_LOAD_FRACTION of the weight
    support_polygons: list[np.ndarray]  # per tick, (k, 2) counter-clockwise hull of the loaded soles
    foot_size_m: dict[Side, tuple[float, float]]  # (length, width)
    mass_kg: float

    def com_margin_m(self) -> np.ndarray:
        """Signed distance of the CoM's ground point inside the support polygon (negative = outside)."""
        return np.array([polygon_margin(p, c[:2]) for p, c in zip(self.support_polygons, self.com_m)])

    def cop_margin_m(self) -> np.ndarray:
        return np.array(
            [
                polygon_margin(p, c) if np.all(np.isfinite(c)) else np.nan
                for p, c in zip(self.support_polygons, self.cop_m)
            ]
        )


def sole_corners(pos: np.ndarray, rot: np.ndarray, length_m: float, width_m: float) -> np.ndarray:
    """The four corners (4, 2) of a sole rectangle, on the ground plane."""
    out = []
    for sx, sy in ((0.5, 0.5), (-0.5, 0.5), (-0.5, -0.5), (0.5, -0.5)):
        out.append((pos + rot @ np.array([sx * length_m, sy * width_m, 0.0]))[:2])
    return np.asarray(out)


def convex_hull(points: np.ndarray) -> np.ndarray:
    """Counter-clockwise hull (Andrew's monotone chain) of (k, 2) points."""
    pts = sorted({(float(x), float(y)) for x, y in points})
    if len(pts) <= 2:
        return np.asarray(pts)

    def cross(o: tuple[float, float], a: tuple[float, float], b: tuple[float, float]) -> float:
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower: list[tuple[float, float]] = []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    upper: list[tuple[float, float]] = []
    for p in reversed(pts):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    return np.asarray(lower[:-1] + upper[:-1])


def polygon_margin(polygon: np.ndarray, point: np.ndarray) -> float:
    """Signed distance from ``point`` to the edges of a counter-clockwise convex polygon (> 0 inside)."""
    if len(polygon) < 3:
        return -math.inf
    margins = []
    for a, b in zip(polygon, np.roll(polygon, -1, axis=0)):
        edge = b - a
        normal = np.array([-edge[1], edge[0]]) / (np.linalg.norm(edge) + 1e-12)  # inward for CCW
        margins.append(float((point - a) @ normal))
    return min(margins)


def replay(record: Record) -> Replay:
    """mj_forward on every recorded tick; contact forces by mj_contactForce for the centre of pressure."""
    robot = record.robot
    m = robot.model
    d = mujoco.MjData(m)
    trunk = robot.trunk_body_id
    mass = float(np.sum(m.body_mass[m.body_rootid == trunk]))
    load_threshold = STANCE_LOAD_FRACTION * mass * GRAVITY_M_S2
    foot_bodies = {side: robot.feet[side].frame.body_id(m) for side in Side}
    n = len(record.t_s)
    com = np.zeros((n, 3))
    cp = np.zeros((n, 2))
    cop = np.full((n, 2), np.nan)
    fz_total = np.zeros(n)
    foot_pos = {side: np.zeros((n, 3)) for side in Side}
    foot_yaw = {side: np.zeros(n) for side in Side}
    loaded = {side: np.zeros(n, dtype=bool) for side in Side}
    polygons: list[np.ndarray] = []
    wrench = np.zeros(6)
    for k in range(n):
        d.qpos[:] = record.qpos[k]
        d.qvel[:] = record.qvel[k]
        d.ctrl[:] = record.ctrl_applied[k]
        mujoco.mj_forward(m, d)
        mujoco.mj_subtreeVel(m, d)
        com[k] = d.subtree_com[trunk]
        vel = d.subtree_linvel[trunk]
        omega = math.sqrt(GRAVITY_M_S2 / max(float(com[k, 2]), 1e-3))
        cp[k] = com[k, :2] + vel[:2] / omega
        side_force = {side: 0.0 for side in Side}
        moment = np.zeros(2)
        total = 0.0
        for i in range(d.ncon):
            c = d.contact[i]
            mujoco.mj_contactForce(m, d, i, wrench)
            # The contact frame's first row is the normal; the force in world coordinates is frame^T f.
            f_world = c.frame.reshape(3, 3).T @ wrench[:3]
            fz = abs(float(f_world[2]))
            total += fz
            moment += fz * c.pos[:2]
            b1, b2 = m.geom_bodyid[c.geom1], m.geom_bodyid[c.geom2]
            for side, body in foot_bodies.items():
                if body in (b1, b2):
                    side_force[side] += fz
        fz_total[k] = total
        if total > 1e-6:
            cop[k] = moment / total
        corners = []
        for side in Side:
            foot = robot.feet[side]
            pos, rot = foot.frame.pose(d)
            foot_pos[side][k] = pos
            foot_yaw[side][k] = math.atan2(rot[1, 0], rot[0, 0])
            loaded[side][k] = side_force[side] >= load_threshold
            if loaded[side][k]:
                corners.append(sole_corners(pos, rot, foot.length_m, foot.width_m))
        polygons.append(convex_hull(np.concatenate(corners)) if corners else np.zeros((0, 2)))
    return Replay(
        t_s=record.t_s,
        com_m=com,
        capture_point_m=cp,
        cop_m=cop,
        normal_force_n=fz_total,
        foot_pos_m=foot_pos,
        foot_yaw_rad=foot_yaw,
        foot_loaded=loaded,
        support_polygons=polygons,
        foot_size_m={side: (robot.feet[side].length_m, robot.feet[side].width_m) for side in Side},
        mass_kg=mass,
    )


def footsteps(rep: Replay) -> list[tuple[Side, float, np.ndarray, float]]:
    """(side, touchdown time, sole position, yaw) for every time a foot becomes loaded, the first stance included."""
    steps = []
    for side in Side:
        on = rep.foot_loaded[side]
        starts = np.flatnonzero(on & ~np.concatenate([[False], on[:-1]]))
        for k in starts:
            steps.append((side, float(rep.t_s[k]), rep.foot_pos_m[side][k].copy(), float(rep.foot_yaw_rad[side][k])))
    return sorted(steps, key=lambda s: s[1])

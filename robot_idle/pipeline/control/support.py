"""Support polygons: the soles' corners, their convex hull, how far a point is outside it; the
sideways axis between the feet."""

from __future__ import annotations

import numpy as np

from robot_idle.geometry.pose import Pose
from robot_idle.geometry.side import Side
from robot_idle.robot.model import FootGeometry


def side_sign(side: Side) -> float:
    """+1 for the left foot, -1 for the right (the plan frame's y points left)."""
    return 1.0 if side is Side.LEFT else -1.0


def lateral_axis(feet: dict[Side, Pose]) -> np.ndarray:
    """Unit vector on the ground from the right sole to the left sole."""
    d = (feet[Side.LEFT].pos_m - feet[Side.RIGHT].pos_m)[:2]
    return d / max(float(np.linalg.norm(d)), 1e-9)


def sole_corners(pose: Pose, foot: FootGeometry) -> np.ndarray:
    """(4, 2) ground corners of a flat sole."""
    out = []
    for sx, sy in ((0.5, 0.5), (-0.5, 0.5), (-0.5, -0.5), (0.5, -0.5)):
        out.append((pose.pos_m + pose.rot @ np.array([sx * foot.length_m, sy * foot.width_m, 0.0]))[:2])
    return np.asarray(out)


def convex_hull(points: np.ndarray) -> np.ndarray:
    """Counter-clockwise hull (Andrew's monotone chain)."""
    pts = sorted(map(tuple, np.asarray(points, dtype=float)))

    def cross(o: tuple, a: tuple, b: tuple) -> float:
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower: list[tuple] = []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    upper: list[tuple] = []
    for p in reversed(pts):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    return np.asarray(lower[:-1] + upper[:-1])


def distance_outside(point: np.ndarray, hull: np.ndarray) -> float:
    """Signed distance of ``point`` from a convex CCW polygon: > 0 outside, < 0 inside (depth)."""
    p = np.asarray(point, dtype=float)[:2]
    n = len(hull)
    inside_depth = np.inf
    outside = 0.0
    for i in range(n):
        a, b = hull[i], hull[(i + 1) % n]
        edge = b - a
        normal = np.array([edge[1], -edge[0]]) / max(float(np.linalg.norm(edge)), 1e-12)  # outward for CCW
        d = float((p - a) @ normal)
        inside_depth = min(inside_depth, -d)
        if d > 0:
            t = float(np.clip((p - a) @ edge / float(edge @ edge), 0.0, 1.0))
            outside = max(outside, float(np.linalg.norm(p - (a + t * edge))))
    return outside if outside > 0 else -inside_depth


def nearest_in(point: np.ndarray, corners: np.ndarray) -> np.ndarray:
    """The point of a convex polygon (its corners in any order) nearest to ``point``."""
    hull = convex_hull(corners)
    p = np.asarray(point, dtype=float)[:2]
    if distance_outside(p, hull) <= 0:
        return p.copy()
    best, best_d = hull[0], np.inf
    for i in range(len(hull)):
        a, b = hull[i], hull[(i + 1) % len(hull)]
        edge = b - a
        t = float(np.clip((p - a) @ edge / float(edge @ edge), 0.0, 1.0))
        q = a + t * edge
        d = float(np.linalg.norm(p - q))
        if d < best_d:
            best, best_d = q, d
    return np.asarray(best, dtype=float)

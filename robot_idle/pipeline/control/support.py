"""Support polygons: the soles' corners, their convex hull, how far a point is outside it; the
sideways axis between the feet."""

from __future__ import annotations

import math

import numpy as np

from robot_idle.compiled import kernel
from robot_idle.geometry import vectors
from robot_idle.geometry.pose import Pose
from robot_idle.geometry.side import Side
from robot_idle.robot.model import FootGeometry


def side_sign(side: Side) -> float:
    """+1 for the left foot, -1 for the right (the plan frame's y points left)."""
    return 1.0 if side is Side.LEFT else -1.0


# The last feet asked about and their axis (a controller asks several times a tick for the same two Poses, which
# are immutable; held here, the Poses' ids cannot be reused while they are compared).
_last_axis: tuple[Pose, Pose, np.ndarray] | None = None


def lateral_axis(feet: dict[Side, Pose]) -> np.ndarray:
    """Unit vector on the ground from the right sole to the left sole (read-only)."""
    global _last_axis
    left, right = feet[Side.LEFT], feet[Side.RIGHT]
    last = _last_axis
    if last is not None and last[0] is left and last[1] is right:
        return last[2]
    d = left.pos_m[:2] - right.pos_m[:2]
    axis = d / max(vectors.norm(d), 1e-9)
    axis.setflags(write=False)
    _last_axis = (left, right, axis)
    return axis


def sole_corners(pose: Pose, foot: FootGeometry) -> np.ndarray:
    """(4, 2) ground corners of a flat sole."""
    out = []
    for sx, sy in ((0.5, 0.5), (-0.5, 0.5), (-0.5, -0.5), (0.5, -0.5)):
        out.append((pose.pos_m + pose.rot @ np.array([sx * foot.length_m, sy * foot.width_m, 0.0]))[:2])
    return np.asarray(out)


class SoleHulls:
    """Each sole's ground hull (``convex_hull(sole_corners(pose, foot))``), remade only when that sole's plan pose
    changes: a step's aim and a settling shuffle's balance check ask for the same one every tick (shared)."""

    def __init__(self, soles: dict[Side, FootGeometry]) -> None:
        self._soles = soles
        self._last: dict[Side, tuple[Pose, np.ndarray]] = {}

    def of(self, side: Side, pose: Pose) -> np.ndarray:
        last = self._last.get(side)
        if last is None or last[0] is not pose:
            # Left writable, as the other cached hulls: the compiled distance takes writable arrays only (a
            # read-only one would be another compilation, in the loop); callers never write into it.
            last = self._last[side] = (pose, convex_hull(sole_corners(pose, self._soles[side])))
        return last[1]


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
    return distance_outside_xy(float(point[0]), float(point[1]), np.asarray(hull, dtype=float))


@kernel()
def distance_outside_xy(px: float, py: float, hull: np.ndarray) -> float:
    """``distance_outside`` of the point (px, py) from a float hull array (writable: the compiled signature)."""
    # Compiled: the control stage asks this twice a tick, and a numpy call per edge cost more than the geometry.
    n = hull.shape[0]
    inside_depth = np.inf
    outside = 0.0
    for i in range(n):
        ax, ay = hull[i, 0], hull[i, 1]
        j = (i + 1) % n
        ex, ey = hull[j, 0] - ax, hull[j, 1] - ay
        length = max(math.sqrt(ex * ex + ey * ey), 1e-12)
        d = (px - ax) * (ey / length) + (py - ay) * (-ex / length)  # along the outward normal (CCW)
        inside_depth = min(inside_depth, -d)
        if d > 0:
            t = min(max(((px - ax) * ex + (py - ay) * ey) / (ex * ex + ey * ey), 0.0), 1.0)
            dx, dy = px - (ax + t * ex), py - (ay + t * ey)
            outside = max(outside, math.sqrt(dx * dx + dy * dy))
    return outside if outside > 0 else -inside_depth


def nearest_in(point: np.ndarray, corners: np.ndarray) -> np.ndarray:
    """The point of a convex polygon (its corners in any order) nearest to ``point``."""
    return nearest_on(point, convex_hull(corners))


def nearest_on(point: np.ndarray, hull: np.ndarray) -> np.ndarray:
    """The point of a convex CCW polygon (``convex_hull``'s result) nearest to ``point``."""
    p = np.asarray(point, dtype=float)[:2]
    if distance_outside(p, hull) <= 0:
        return p.copy()
    # In floats, each operation as numpy's on the 2-vectors rounds it (vectors.dot2 for their dots and the norm's):
    # a step's aim and the hip strategy ask every tick of a recovery, and the arrays cost more than the geometry.
    px, py = p.tolist()
    corners = hull.tolist()
    best, best_d = None, math.inf
    for i, (ax, ay) in enumerate(corners):
        bx, by = corners[(i + 1) % len(corners)]
        ex, ey = bx - ax, by - ay
        t = min(max(vectors.dot2(px - ax, py - ay, ex, ey) / vectors.dot2(ex, ey, ex, ey), 0.0), 1.0)  # np.clip
        qx, qy = ax + t * ex, ay + t * ey
        d = math.sqrt(vectors.dot2(px - qx, py - qy, px - qx, py - qy))
        if d < best_d:
            best, best_d = (qx, qy), d
    return np.array(best) if best is not None else np.asarray(hull[0], dtype=float)

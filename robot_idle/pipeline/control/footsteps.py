"""DCM footstep planning: where the next feet go for a velocity command, and the capture-point plan over them.

Footsteps follow a walking frame (the point midway between the feet, heading along its x) that moves
with the command (vx, vy, wz) one step period at a time. Sideways and turning motion is taken only on
the steps whose swing foot leads that way (the left foot opens a step to the left or a left turn, the
right foot then closes to the stance width), so the feet never cross or close in on each other.

The capture-point (DCM) plan runs backwards from the last planned foothold (Englsberger et al., TRO 2015):
with the centre of pressure p_j held on foothold j for a step period T, xi_start_j = p_j + (xi_end_j - p_j)
exp(-omega T) and xi_end_{j-1} = xi_start_j; the plan ends where the robot is to come to rest
(midway between the last two feet). The reference now is xi_ref(t) = p_0 + (xi_end_0 - p_0) exp(omega (t - T)).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from robot_idle.geometry.pose import Pose
from robot_idle.geometry.side import Side


@dataclass(frozen=True)
class WalkCommand:
    """A velocity command in the walking frame: forward and left in m/s, turning left in rad/s."""

    vx_m_s: float = 0.0
    vy_m_s: float = 0.0
    wz_rad_s: float = 0.0

    @property
    def is_zero(self) -> bool:
        return abs(self.vx_m_s) < 1e-4 and abs(self.vy_m_s) < 1e-4 and abs(self.wz_rad_s) < 1e-4

    def clipped(
        self, vx_max: float, vx_min: float, vy_max: float, wz_max: float, walk_power: float = 1.0
    ) -> WalkCommand:
        """Within the walking range: a command past it is scaled back along its own direction until its reach is one.
        Its reach is its share of the turning limit plus the walking velocity's, the ``walk_power``-norm of its shares
        of the forward (or backward) and sideways limits: a step that goes forward, sideways and turns at once takes
        each from the same reach, and under 1 the power takes more from a diagonal than the shares' sum does (at
        the shares' sum of one the gait fell diagonally, docs/walking.md, "The walking range")."""
        vx, vy, wz = self.vx_m_s, self.vy_m_s, self.wz_rad_s
        if not (math.isfinite(vx) and math.isfinite(vy) and math.isfinite(wz)):
            return WalkCommand()  # no direction to scale back along: stand
        x_limit = vx_max if vx >= 0.0 else vx_min
        # An axis with no range asks nothing (a zero limit would otherwise take the whole command with it).
        vx, vy, wz = (vx if x_limit > 0.0 else 0.0), (vy if vy_max > 0.0 else 0.0), (wz if wz_max > 0.0 else 0.0)
        p = walk_power
        walk = ((abs(vx) / max(x_limit, 1e-9)) ** p + (abs(vy) / max(vy_max, 1e-9)) ** p) ** (1.0 / p)
        reach = walk + abs(wz) / max(wz_max, 1e-9)
        if reach <= 1.0:
            return self if (vx, vy, wz) == (self.vx_m_s, self.vy_m_s, self.wz_rad_s) else WalkCommand(vx, vy, wz)
        return WalkCommand(vx / reach, vy / reach, wz / reach)


@dataclass(frozen=True)
class StepLimits:
    """Where a swing sole may land relative to the stance sole (stance heading frame)."""

    max_forward_m: float
    max_backward_m: float
    min_width_m: float  # sole centre to sole centre, sideways: soles never touch
    max_width_m: float
    max_yaw_rad: float  # relative yaw of the two soles, opening only


def yaw_of(rot: np.ndarray) -> float:
    return math.atan2(float(rot[1, 0]), float(rot[0, 0]))


def halfway_yaw(a: Pose, b: Pose) -> float:
    """The heading halfway between two poses' (rad), the short way round."""
    ya, yb = yaw_of(a.rot), yaw_of(b.rot)
    return ya + 0.5 * math.remainder(yb - ya, 2.0 * math.pi)


def yaw_matrix(yaw_rad: float) -> np.ndarray:
    c, s = math.cos(yaw_rad), math.sin(yaw_rad)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def side_sign(side: Side) -> float:
    return 1.0 if side is Side.LEFT else -1.0


def frame_of_stance(stance: Pose, stance_side: Side, half_width_m: float) -> tuple[np.ndarray, float]:
    """The walking frame (x, y ground point, yaw) implied by the stance sole."""
    yaw = yaw_of(stance.rot)
    p = stance.pos_m[:2] - side_sign(stance_side) * half_width_m * np.array([-math.sin(yaw), math.cos(yaw)])
    return p, yaw


def next_footstep(
    stance: Pose,
    stance_side: Side,
    command: WalkCommand,
    period_s: float,
    half_width_m: float,
    limits: StepLimits,
) -> Pose:
    """Where the swing foot (the other side) goes for ``command`` over one step period, inside ``limits``."""
    swing = stance_side.other
    s = side_sign(swing)
    origin, yaw = frame_of_stance(stance, stance_side, half_width_m)
    # Sideways and turning only on the steps whose swing foot leads that way (twice the per-step share).
    dy = 2.0 * command.vy_m_s * period_s if s * command.vy_m_s > 0 else 0.0
    dyaw = 2.0 * command.wz_rad_s * period_s if s * command.wz_rad_s > 0 else 0.0
    dx = command.vx_m_s * period_s
    new_yaw = yaw + dyaw
    mid_yaw = yaw + 0.5 * dyaw
    heading = yaw_matrix(mid_yaw)[:2, :2]
    frame = origin + heading @ np.array([dx, dy])
    foot = frame + s * half_width_m * np.array([-math.sin(new_yaw), math.cos(new_yaw)])
    return clip_step(
        stance, stance_side, Pose.taking(np.array([foot[0], foot[1], stance.pos_m[2]]), yaw_matrix(new_yaw)), limits
    )


def clip_step(stance: Pose, stance_side: Side, target: Pose, limits: StepLimits) -> Pose:
    """``target`` moved into the swing foot's reachable, collision-free region beside the stance sole."""
    s = side_sign(stance_side.other)
    yaw = yaw_of(stance.rot)
    rel_yaw = math.remainder(yaw_of(target.rot) - yaw, 2.0 * math.pi)
    # The swing foot may only turn outward (toe-out): turning in would bring the toes together.
    rel_yaw = min(max(s * rel_yaw, 0.0), limits.max_yaw_rad) * s
    h = yaw_matrix(yaw)
    rel = h.T @ (target.pos_m - stance.pos_m)
    x = min(max(float(rel[0]), -limits.max_backward_m), limits.max_forward_m)
    # A toe-out foot needs more width at the toes: keep the soles' inner edges apart.
    w = min(max(s * float(rel[1]), limits.min_width_m), limits.max_width_m)
    pos = stance.pos_m + h @ np.array([x, s * w, 0.0])
    pos[2] = target.pos_m[2]
    return Pose.taking(pos, yaw_matrix(yaw + rel_yaw))


@dataclass(frozen=True)
class DcmPlan:
    xi_ref_m: np.ndarray  # (2,) capture point reference now
    cop_ref_m: np.ndarray  # (2,) planned centre of pressure now
    xi_end_m: np.ndarray  # (2,) planned capture point at the end of the current step


def dcm_plan(
    cops: list[np.ndarray], terminal_m: np.ndarray, time_left_s: float, period_s: float, omega: float
) -> DcmPlan:
    """Capture-point reference for the centres of pressure ``cops`` (current one first), each held a period,
    ending at ``terminal_m`` (where the robot comes to rest) at the end of the last one."""
    pts = [np.asarray(c, dtype=float)[:2] for c in cops]
    xi_end = np.asarray(terminal_m, dtype=float)[:2].copy()
    decay = math.exp(-omega * period_s)
    for p in reversed(pts[1:]):
        xi_end = p + (xi_end - p) * decay
    p0 = pts[0]
    xi_ref = p0 + (xi_end - p0) * math.exp(-omega * max(time_left_s, 0.0))
    return DcmPlan(xi_ref, p0.copy(), xi_end)

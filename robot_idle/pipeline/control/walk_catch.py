"""The sideways catch while walking: a push toward the stance foot, past its sole's outer edge.

Walking, a sideways push that comes as (or just before) a foot lands, toward that foot, puts the capture point
past the outer edge of the sole that carries the body for the whole next step, while the other foot swings on
the far side: the soles never cross and the feet already stand at their narrowest, so no step of the other foot
reaches it, and lifting the loaded foot to step out puts the centre of pressure on the far foot and the capture
point runs away (measured on sim/default at 0.2 m/s, 0.74 N s to the left at 4.0 and 4.103 s: the capture point
0.3-1.6 cm past the left sole's outer edge for 0.3 s, that sole rolling onto the edge, the trunk with it, and the
right foot, landed on the clock in the frame of a sole taken as flat, staying 15-35 mm up; docs/walking.md).

The standing recovery's answer to the same push (balance.py, the sideways two-step's counterweight) is used
here: while the capture point is past that edge the body pivots on it as one piece, so the free foot is held
out wide and high in the stance sole's tipped frame, the leg's mass and the hip's reaction turning the body
back, and the pelvis goes down in that frame, which on the edge moves the centre of mass back inside. Once the
capture point is back inside the edge and the sole nearly flat, the foot goes straight down, still in that
frame (the body rolling back sets it on the ground), and lands when the IMU-tipped sole height says so. The
walk's clock and its model stop meanwhile, the model held to the measured centre of mass across the walking
direction so the pelvis goal does not drive the body further onto the edge.

It begins a tenth of a sole inside that edge: a push can leave the capture point just short of it while the
sole rolls onto it (measured: 0.70 N s to the left at 4.0 s, 4 mm inside by the estimate while the sole rolled 10
degrees, and no catch); begun there, 0.70 / 0.74 / 0.80 N s sideways at the benchmark's six push times hold 26 of
36 runs against 23 at the edge, and 22-26 from 0.2 to 0.05 sole inside (docs/walking.md).

Everything is taken from the estimate (the measured capture point, the IMU-tipped sole heights), never from
the simulation's truth, and lengths scale with the robot's leg and sole.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pydantic

from robot_idle.config.loader import StrictModel
from robot_idle.geometry.pose import Pose
from robot_idle.geometry.side import Side
from robot_idle.pipeline.control.footsteps import side_sign, yaw_matrix, yaw_of
from robot_idle.pipeline.control.tipped_state import TippedBodyState
from robot_idle.pipeline.estimate import BodyState
from robot_idle.profiles import smootherstep


class CatchSettings(StrictModel):
    """configs/behaviour.yaml ``walk: catch:``. Lengths in leg lengths (the hip's height) or sole widths,
    times in 1/omega; the standing counterweight's numbers (balance.py) where they mean the same."""

    enabled: bool = pydantic.Field(True, description="catch a sideways push past the stance sole's outer edge")
    outside_soles: float = pydantic.Field(
        -0.1,
        ge=-0.5,
        le=0.5,
        description="the catch begins once the measured capture point is this many sole widths past the stance "
        "sole's outer edge (negative: inside it; while the other foot is up)",
    )
    back_soles: float = pydantic.Field(
        0.25,
        ge=0.0,
        le=0.5,
        description="and the foot goes down once it is back this many sole widths inside that edge",
    )
    out_legs: float = pydantic.Field(
        0.6,
        ge=0.0,
        le=1.5,
        description="meanwhile the free foot is held this much (in leg lengths) wider than the stance width, in the "
        "stance sole's frame (the hip roll's range bounds what the IK reaches)",
    )
    lift_legs: float = pydantic.Field(0.2, ge=0.0, le=0.5, description="and this high, in leg lengths")
    crouch_legs: float = pydantic.Field(
        0.1,
        ge=0.0,
        le=0.4,
        description="and the pelvis this much lower in the stance sole's tipped frame: on that sole's edge it moves "
        "the centre of mass back inside",
    )
    descent_omega: float = pydantic.Field(
        0.39, ge=0.05, le=3.0, description="then straight down from where it was held, in 1/omega"
    )
    contact_legs: float = pydantic.Field(
        0.018,
        ge=0.0,
        le=0.2,
        description="it has landed once the IMU-tipped estimate has its sole this low (in leg lengths), or two "
        "descents after it began to come down",
    )
    settle_omega: float = pydantic.Field(
        6.0,
        ge=0.0,
        le=30.0,
        description="once it is down the walk waits with both feet down, at most this long (in 1/omega), until the "
        "capture point is within back_soles of the feet's middle across",
    )
    max_omega: float = pydantic.Field(
        8.0, ge=1.0, le=30.0, description="the foot is held out at most this long (in 1/omega)"
    )


@dataclass(frozen=True)
class CatchScale:
    """The catch's settings on one robot."""

    outside_m: float
    back_m: float
    out_m: float
    lift_m: float
    crouch_m: float
    descent_s: float
    contact_m: float
    settle_s: float
    max_s: float
    omega: float

    @staticmethod
    def of(s: CatchSettings, leg_m: float, sole_width_m: float, omega: float) -> CatchScale:
        return CatchScale(
            outside_m=s.outside_soles * sole_width_m,
            back_m=s.back_soles * sole_width_m,
            out_m=s.out_legs * leg_m,
            lift_m=s.lift_legs * leg_m,
            crouch_m=s.crouch_legs * leg_m,
            descent_s=s.descent_omega / omega,
            contact_m=s.contact_legs * leg_m,
            settle_s=s.settle_omega / omega,
            max_s=s.max_omega / omega,
            omega=omega,
        )


def outside_edge_m(stance: Pose, stance_width_m: float, side: Side, xi_m: np.ndarray) -> float:
    """How far the capture point is past ``side``'s sole's outer edge (m; negative: inside), across the sole."""
    heading = yaw_matrix(yaw_of(stance.rot))[:2, :2]
    lateral = float((heading.T @ (np.asarray(xi_m, dtype=float)[:2] - stance.pos_m[:2]))[1])
    return side_sign(side) * lateral - 0.5 * stance_width_m


class SideCatch:
    """The catch's state through one catch (the gait's CATCH and CAUGHT modes, walk_catch_mode.py): started by a
    push, held out, set down (``step``), then the wait on the wide base (``settling``)."""

    def __init__(self, settings: CatchSettings, scale: CatchScale) -> None:
        self.settings = settings
        self.scale = scale
        self._started_s = 0.0
        self._descent_s: float | None = None
        self.held_m = np.zeros(3)
        self._crouch = 0.0
        self._t_last: float | None = None
        self.caught_s = 0.0  # all catches' time (benchmarks: an unpushed walk never catches)
        self.catches = 0

    def starts(self, stance: Side, stance_pose: Pose, stance_width_m: float, xi_m: np.ndarray) -> bool:
        """Whether a catch begins now: the measured capture point past the stance sole's outer edge."""
        if not self.settings.enabled:
            return False
        return outside_edge_m(stance_pose, stance_width_m, stance, xi_m) > self.scale.outside_m

    def begin(self, t_s: float, swing_now: Pose) -> None:
        self._started_s = t_s
        self._descent_s = None
        self.held_m = swing_now.pos_m.copy()
        self.catches += 1

    def step(
        self,
        state: BodyState,
        stance: Side,
        stance_pose: Pose,
        stance_width_m: float,
        along_m: float,
        ground_m: np.ndarray,
        swing_rot: np.ndarray,
        dt_s: float,
    ) -> Pose | None:
        """The free foot's goal this tick (in the stance sole's plan frame, as the IK takes it): held out while the
        body is on the edge, then straight down to ``ground_m`` (the ground below where it is held, plan frame);
        None once it is down."""
        sc, t = self.scale, state.t_s
        started = self._started_s
        self.caught_s += dt_s
        outside = outside_edge_m(stance_pose, stance_width_m, stance, state.capture_point_m)
        descent = self._descent_s
        if descent is None and t - started < sc.max_s and outside > -sc.back_m:
            heading = yaw_matrix(yaw_of(stance_pose.rot))
            lateral = side_sign(stance.other) * sc.out_m
            pos = stance_pose.pos_m + heading @ np.array([along_m, lateral, sc.lift_m])
            self.held_m = pos.copy()
            return Pose(pos, swing_rot)
        if descent is None:
            self._descent_s = descent = t
        down = isinstance(state, TippedBodyState) and float(state.other_sole_m[2] - stance_pose.pos_m[2]) < sc.contact_m
        if down or t - descent >= 2.0 * sc.descent_s:
            self._descent_s = None
            return None
        k = smootherstep((t - descent) / sc.descent_s)
        return Pose((1.0 - k) * self.held_m + k * np.asarray(ground_m, dtype=float), swing_rot)

    def settling(self, waited_s: float, xi_m: np.ndarray, mid_m: np.ndarray, yaw: float, landed: Side) -> bool:
        """After a catch, both feet down (``landed`` set down ``waited_s`` ago): whether the walk still waits for
        the body to come off the stance sole's edge onto the wide base (its capture point not yet within
        ``back_soles`` of the feet's middle, from the side it comes from)."""
        heading = yaw_matrix(yaw)[:2, :2]
        across = side_sign(landed) * float((heading.T @ (np.asarray(xi_m, dtype=float)[:2] - np.asarray(mid_m)[:2]))[1])
        return across < -self.scale.back_m and waited_s < self.scale.settle_s

    def lowered(self, record: Pose, above_m: float, dt_s: float) -> Pose:
        """The landed foot's record (plan frame) while the walk waits after a catch, lowered at the pendulum's pace
        while the IMU-tipped estimate has its sole ``above_m`` over the stance sole: that sole, rolled on its edge,
        rolls back flat under the body, and a foot held at its record was lifted with it (on sim/default 12-44 mm
        up, carrying nothing, and the body went back over the stance sole's edge)."""
        up = above_m - self.scale.contact_m
        if up <= 0.0:
            return record
        drop = up * min(1.0, dt_s * self.scale.omega)
        return Pose(record.pos_m - np.array([0.0, 0.0, drop]), record.rot)

    def crouch_m(self, t_s: float, crouched: bool) -> float:
        """How far the pelvis is lowered now: toward the crouch while ``crouched`` (the foot held out and until the
        walk steps again), back up after, at the pendulum's pace (rising as the foot came down extended the legs
        and lifted the stance foot off the ground)."""
        dt = 0.0 if self._t_last is None else max(t_s - self._t_last, 0.0)
        self._t_last = t_s
        goal = self.scale.crouch_m if crouched else 0.0
        alpha = min(1.0, self.scale.omega * dt)
        self._crouch += alpha * (goal - self._crouch)
        return self._crouch

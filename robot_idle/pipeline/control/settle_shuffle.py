"""Settling shuffles in quiet stance: take the weight off a foot, let it shuffle, put it back.

The gestures decide when a shuffle is due and what it looks like (the free foot's offset);
this cycle makes a foot free for it, safely, and sets it down again:

1. QUIET: both feet loaded. When a shuffle is due and the body is still, a foot is chosen to move:
   the other one than last time (the first time: the one that is not the IK's base, carrying less).
   Always freeing the same foot let the other, never unloaded, creep (up to 36.5 mm in 300 s of
   quiet stance on sim/tall, docs/history/balance.md); taking turns sets each foot down afresh in turn;
2. SHIFT: the pelvis glides sideways until the centre of mass is over the support sole.
   The foot is freed only once the measured capture point is inside that sole by a
   margin; a shift that does not get there in time is given up (back to 5);
3. FREE: the gestures lift the foot and move it; while it is up, its own target glides to
   a new place near its home spot. If the capture point nears the support sole's edge,
   the gestures' offset fades out within a fraction of a second (the foot comes down);
4. SET_DOWN: the foot comes down on its new place and rests there, still unloaded;
5. RETURN: where the foot came to rest is that foot's stance pose from now on; the pelvis glides back.

A push ends the cycle: in SHIFT or RETURN (both feet down) once the capture point runs ahead of where the shift's own
glide takes the CoM, the weight then gliding back to the middle, within ``abort_s`` if pushed onto the other foot and
over ``shift_s`` otherwise; in FREE, pushed toward the free
foot, at once with that foot down where it is (``_put_down``: the body lands on it), and so once the capture point is
past the feet's midline while the guard's fade runs; pushed the other way the guard above sets the foot down and a
step may take it over.

Where it came to rest, not where it was aimed: a foot set down lands a few millimetres from its
target (the servos' lag and sag), and a stance pose that differs from where the foot stands makes
the stiff legs push the soles toward it with the weight on both, so both creep, slowly, until the
gap is gone (3.7 mm of creep over 20 s on sim/tall after one shuffle). The place is the encoders'
reading of the resting sole averaged over the second half of the rest (its noise averages out,
and it is read once: a stance target that followed the encoders every tick would shake the legs).

Sag: a position servo holds its goal only up to an error that grows with its load, and a
leg carrying the whole robot sags (the pelvis rolls down toward the free side by a few
millimetres at the foot). A free foot targeted at floor height would then still press on
the floor and drag. While the foot is up and no shuffle moves it, the cycle compares where
the encoders say the free sole is with where it was asked to be and integrates the gap
into a bounded correction of its target; the correction holds through the shuffle and
fades as the weight comes back (the sag goes with the load). The stance places themselves
stay the plan's, never an encoder reading: noise fed into a stance target shakes the legs.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass
from typing import Protocol

import numpy as np
import pydantic

from robot_idle.config.loader import StrictModel
from robot_idle.geometry import vectors
from robot_idle.geometry.pose import Pose
from robot_idle.geometry.side import LEFT, RIGHT, Side
from robot_idle.pipeline.control.body_scale import BodyScale
from robot_idle.pipeline.control.support import (
    SoleHulls,
    distance_outside,
    lateral_axis,
    side_sign,
)
from robot_idle.pipeline.estimate import BodyState
from robot_idle.pipeline.gestures.shuffle import ShuffleStatus
from robot_idle.profiles import Quintic
from robot_idle.robot.model import FootGeometry


class ShuffleSource(Protocol):
    """Where shuffles come from (the gestures)."""

    def shuffle_status(self) -> ShuffleStatus: ...

    def shuffle_due(self) -> bool: ...  # shuffle_status().due

    def pelvis_offset_m(self) -> np.ndarray: ...


class ShufflePhase(enum.Enum):
    QUIET = "quiet"
    SHIFT = "shift"
    FREE = "free"
    SET_DOWN = "set_down"
    RETURN = "return"


_QUIET = ShufflePhase.QUIET  # as a global: asked every tick (robot_idle/geometry/side.py says why)


class SettleShuffleSettings(StrictModel):
    """configs/behaviour.yaml ``stand: shuffles:``."""

    enabled: bool = pydantic.Field(True, description="free a foot now and then for the gestures' settling shuffles")
    shift_s: float = pydantic.Field(1.4, ge=0.3, le=5.0, description="pelvis glide onto the support foot, and back")
    # Lengths are the robot's own (the metres of one robot would be wrong for another): the weight shift and
    # the margins inside the support sole in sole widths, since the shift is sideways and the sole's width is
    # the room the CoM has; the lifts in leg lengths, since the loaded leg's sag is its joints' error times
    # the leg. ``ShuffleLengths.of`` turns them into one robot's metres.
    replaced_keys = {
        "com_depth_m": "com_depth_soles (sole widths)",
        "max_shift_m": "max_shift_soles (sole widths)",
        "max_shift_legs": "max_shift_soles (sole widths)",
        "unload_margin_m": "unload_margin_soles (sole widths)",
        "abort_margin_m": "abort_margin_soles (sole widths)",
        "unweight_lift_m": "unweight_lift_legs (leg lengths)",
        "max_sag_correction_m": "max_sag_correction_legs (leg lengths)",
        "home_radius_m": "home_radius_soles (sole widths)",
        "inward_limit_m": "inward_limit_soles (sole widths)",
    }
    com_depth_soles: float = pydantic.Field(
        0.41,
        ge=0.0,
        le=1.0,
        description="the centre of mass goes this far (in sole widths) past the support sole's inner edge (at most "
        "over its centre)",
    )
    max_shift_soles: float = pydantic.Field(
        0.53,
        ge=0.0,
        le=1.5,
        description="the pelvis moves at most this far sideways, in sole widths (the shift carries the CoM onto the "
        "sole; in leg lengths sim/tall's larger shift made its loaded sole slip 3.3 mm): past it, the IK would "
        "straighten the support knee",
    )
    still_soles: float = pydantic.Field(
        0.0724946,
        gt=0.0,
        le=2.0,
        description="a cycle starts only while the centre of mass's speed over omega (how far ahead of it the "
        "capture point runs) is under this many sole widths",
    )
    unload_margin_soles: float = pydantic.Field(
        0.235,
        ge=0.0,
        le=0.5,
        description="the capture point must be this deep (in sole widths) inside the support sole before the other "
        "foot is freed",
    )
    abort_margin_soles: float = pydantic.Field(
        0.0,
        ge=0.0,
        le=0.5,
        description="the free foot comes down at once when the capture point is less than this (in sole widths) "
        "inside the sole",
    )
    wait_unloaded_s: float = pydantic.Field(
        0.8, ge=0.0, le=5.0, description="give up a shift that has not unloaded the foot after this long"
    )
    wait_shuffle_s: float = pydantic.Field(
        2.0, ge=0.1, le=10.0, description="put the foot back if no shuffle started this long after it was freed"
    )
    unweight_lift_legs: float = pydantic.Field(
        0.027,
        ge=0.0,
        le=0.15,
        description="the freed foot's target rises this much (in leg lengths: the sag is the joints' error times the "
        "leg) first: a loaded position-servo leg sags, so a foot targeted at floor height still presses on the floor",
    )
    unweight_s: float = pydantic.Field(0.5, ge=0.05, le=2.0, description="time the freed foot takes to rise")
    set_down_s: float = pydantic.Field(
        0.4,
        ge=0.05,
        le=2.0,
        description="the foot comes down on its new place and rests, unloaded, this long before the weight returns",
    )
    abort_s: float = pydantic.Field(
        0.25, ge=0.02, le=1.0, description="an aborted shuffle's foot is down within this long"
    )
    disturbed_soles: float = pydantic.Field(
        0.2,
        gt=0.0,
        le=2.0,
        description="a push: the capture point runs this far (in sole widths) ahead of where the weight shift's own "
        "glide takes the centre of mass; a shift or a return then ends, the weight gliding back to the middle within "
        "abort_s if pushed onto the other foot, else over shift_s",
    )
    quiet_between_s: float = pydantic.Field(2.0, ge=0.0, le=60.0, description="quiet double stance between two cycles")
    sag_gain_per_s: float = pydantic.Field(
        8.0, ge=0.0, le=50.0, description="how fast the free foot's sag correction closes the gap"
    )
    max_sag_correction_legs: float = pydantic.Field(
        0.054, ge=0.0, le=0.2, description="bound of that correction, in leg lengths (the sag is the leg's)"
    )
    home_radius_soles: float = pydantic.Field(
        0.19,
        ge=0.0,
        le=1.0,
        description="a new place stays this near the foot's home spot, in sole widths (the sole's narrower side, "
        "so no direction moves the stance by more than a fraction of the foot)",
    )
    inward_limit_soles: float = pydantic.Field(
        0.062, ge=0.0, le=0.5, description="and at most this much (in sole widths) nearer the other foot"
    )


@dataclass(frozen=True)
class ShuffleLengths:
    """The shuffle settings' lengths in one robot's metres (``SettleShuffleSettings`` holds them in its sizes)."""

    com_depth_m: float
    max_shift_m: float
    disturbed_m: float
    unload_margin_m: float
    abort_margin_m: float
    unweight_lift_m: float
    max_sag_correction_m: float
    home_radius_m: float
    inward_limit_m: float
    still_speed_m_s: float  # the centre of mass counts as still under this speed

    @staticmethod
    def of(settings: SettleShuffleSettings, body: BodyScale) -> ShuffleLengths:
        sole, leg = body.sole_width_m, body.leg_m
        return ShuffleLengths(
            com_depth_m=settings.com_depth_soles * sole,
            max_shift_m=settings.max_shift_soles * sole,
            disturbed_m=settings.disturbed_soles * sole,
            unload_margin_m=settings.unload_margin_soles * sole,
            abort_margin_m=settings.abort_margin_soles * sole,
            unweight_lift_m=settings.unweight_lift_legs * leg,
            max_sag_correction_m=settings.max_sag_correction_legs * leg,
            home_radius_m=settings.home_radius_soles * sole,
            inward_limit_m=settings.inward_limit_soles * sole,
            still_speed_m_s=settings.still_soles * sole * body.omega_rad_s,
        )


@dataclass(frozen=True)
class ShuffleTargets:
    """This tick's part of the controller output."""

    pelvis_shift_m: np.ndarray  # added to the stance pelvis (and the desired CoM)
    swing_foot: Pose  # target of the moving foot (its stance pose while loaded)
    loaded: bool  # the moving foot carries weight (it must not move)
    free_foot_gain: float  # share of the gestures' free-foot offset that applies (0..1)
    locked: bool  # the support foot must not change (a cycle is under way)
    support: Side  # the IK's base: the cycle's support foot while locked, else the one given

    @classmethod
    def trusted(
        cls,
        pelvis_shift_m: np.ndarray,
        swing_foot: Pose,
        loaded: bool,
        free_foot_gain: float,
        locked: bool,
        support: Side,
    ) -> ShuffleTargets:
        """The constructor's targets (it converts nothing) without a frozen dataclass's per-field setattr: made
        every tick."""
        targets = object.__new__(cls)
        fields = targets.__dict__  # item by item: less than an update() with keywords
        fields["pelvis_shift_m"] = pelvis_shift_m
        fields["swing_foot"] = swing_foot
        fields["loaded"] = loaded
        fields["free_foot_gain"] = free_foot_gain
        fields["locked"] = locked
        fields["support"] = support
        return targets


class _Glide:
    """A smooth move of a vector to a goal: quintic, starting from the present position,
    velocity and acceleration (a retarget mid-move has no kink), ending at rest."""

    def __init__(self, start: np.ndarray) -> None:
        self._move = Quintic.hold(np.asarray(start, dtype=float))

    def to(self, goal: np.ndarray, t0_s: float, duration_s: float) -> None:
        """Start at ``t0_s`` (now or later) from where the glide is then."""
        m = self._move
        self._move = Quintic.between(
            t0_s,
            max(duration_s, 1e-3),
            m.position(t0_s),
            np.asarray(goal, dtype=float),
            m.velocity(t0_s),
            m.acceleration(t0_s),
        )

    def stop(self, t_s: float, duration_s: float) -> None:
        """Come to rest within ``duration_s``, about where the present velocity carries it."""
        m = self._move
        v = m.velocity(t_s)
        self._move = Quintic.between(
            t_s, duration_s, m.position(t_s), m.position(t_s) + 0.5 * duration_s * v, v, m.acceleration(t_s)
        )

    @property
    def goal(self) -> np.ndarray:
        return self._move.target.copy()

    def velocity(self, t_s: float) -> np.ndarray:
        return self._move.velocity(t_s)

    def at(self, t_s: float) -> np.ndarray:
        return self._move.position(t_s).copy()

    @property
    def move(self) -> Quintic:
        """The present move (immutable; a retarget makes a new one)."""
        return self._move

    def done(self, t_s: float) -> bool:
        return t_s >= self._move.end_s


# What _hold_sway cancels while no cycle runs (read-only: only ever added to).
_NO_SWAY = np.zeros(3)
_NO_SWAY.setflags(write=False)

# The foot's own glide to its new place runs while the gestures' lift is well up.
_GLIDE_FROM, _GLIDE_TO = 0.2, 0.8


class SettleShuffle:
    """The shuffle cycle's state; ``step`` once per tick with the support foot and the feet's poses."""

    def __init__(
        self,
        home: dict[Side, Pose],
        soles: dict[Side, FootGeometry],
        source: ShuffleSource,
        body: BodyScale,
        settings: SettleShuffleSettings | None = None,
    ) -> None:
        self.settings = settings or SettleShuffleSettings()
        # What the quiet tick reads of the settings (frozen), once: a pydantic attribute read costs a slot hook.
        self._enabled, self._quiet_between_s = self.settings.enabled, self.settings.quiet_between_s
        self.lengths = ShuffleLengths.of(self.settings, body)
        self.source = source
        self.home = {side: home[side].pos_m.copy() for side in Side}
        self.soles = soles
        self._sole_hulls = SoleHulls(soles)
        self.phase = _QUIET
        self.shuffles_done = 0
        self.aborted = 0
        self._phase_t0_s = -np.inf
        self._last_t_s = 0.0
        self._quiet_since_s = 0.0
        self._shift = _Glide(np.zeros(3))
        self._shift_goal = np.zeros(3)
        self._quiet_shift: tuple[Quintic, np.ndarray] | None = None  # _pelvis_shift's, for the shift's move
        self._quiet_targets: ShuffleTargets | None = None  # the quiet phase's last targets
        self._foot = _Glide(np.zeros(3))
        self._gain = _Glide(np.zeros(1))
        self._aborting = False
        self._lift = _Glide(np.zeros(1))
        # The free foot's sag correction: what the last cycle on that support foot ended with,
        # glided in as the foot unloads, plus what this cycle integrates; faded as the weight returns.
        self._sag = _Glide(np.zeros(3))
        self._sag_integral = np.zeros(3)
        self._learned_sag = {side: np.zeros(3) for side in Side}
        self._moving: ShuffleStatus | None = None
        self._support: Side | None = None  # the cycle's support foot (the other one moves)
        self._rest_sum, self._rest_n = np.zeros(2), 0  # the resting sole's encoder readings, summed
        self.last_moved: Side | None = None
        self.moved = {side: 0 for side in Side}  # cycles that set each foot down on a new place

    @property
    def phase(self) -> ShufflePhase:
        return self._phase

    @phase.setter
    def phase(self, phase: ShufflePhase) -> None:
        self._phase = phase
        # A foot is off the ground (or resting unloaded) for a shuffle: set with the phase, read as a plain attribute
        # (the balance controller asks several times a tick).
        self.foot_free = phase is ShufflePhase.FREE or phase is ShufflePhase.SET_DOWN

    @property
    def fading(self) -> bool:
        """The guard's fade is under way: the capture point neared the support sole's edge and the free foot is
        coming down within ``abort_s``."""
        return self.phase is ShufflePhase.FREE and self._aborting

    def free_foot_margin_m(self, capture_point_m: np.ndarray, feet: dict[Side, Pose]) -> float | None:
        """How deep the capture point lies inside the support sole while a foot is up (negative: outside);
        None when no foot is up. What the guard watches, for measuring how safe the shuffles are."""
        if self.phase is not ShufflePhase.FREE or self._support is None:
            return None
        return self._depth_inside(self._support, feet, np.asarray(capture_point_m[:2], dtype=float))

    def rehome(self, feet: dict[Side, Pose]) -> None:
        """The feet's home spots are where they stand now (after corrective steps)."""
        self.home = {side: feet[side].pos_m.copy() for side in Side}

    def cancel(self, t_s: float) -> None:
        """A push: the balance controller takes the feet over; the cycle starts again from quiet."""
        if self.phase is not _QUIET:
            self.aborted += 1
        self.phase = _QUIET
        self._quiet_since_s = t_s
        self._shift = _Glide(np.zeros(3))
        self._shift_goal = np.zeros(3)
        self._gain = _Glide(np.zeros(1))
        self._lift = _Glide(np.zeros(1))
        self._sag, self._sag_integral = _Glide(np.zeros(3)), np.zeros(3)
        self._aborting = False
        self._moving = None
        self._support = None

    def _depth_inside(self, support: Side, feet: dict[Side, Pose], point_xy: np.ndarray) -> float:
        """How deep ``point_xy`` lies inside the support sole (negative: outside)."""
        hull = self._sole_hulls.of(support, feet[support])
        return -distance_outside(point_xy, hull)

    def _enter(self, phase: ShufflePhase, t_s: float) -> None:
        self.phase, self._phase_t0_s = phase, t_s
        if phase is ShufflePhase.SET_DOWN:
            self._rest_sum, self._rest_n = np.zeros(2), 0

    def _new_place(self, moving: Side, excursion_m: np.ndarray) -> np.ndarray:
        """Near home: within ``home_radius_m``, and no more than ``inward_limit_m`` toward the other foot."""
        offset = np.array([excursion_m[0], excursion_m[1], 0.0])
        norm = float(np.linalg.norm(offset))
        if norm > self.lengths.home_radius_m:
            offset *= self.lengths.home_radius_m / norm
        inward = -side_sign(moving)  # toward the other foot, in y
        offset[1] = inward * min(inward * offset[1], self.lengths.inward_limit_m)
        return self.home[moving] + offset

    def _over_support(self, support: Side, feet: dict[Side, Pose], from_m: np.ndarray) -> np.ndarray:
        """The sideways shift that takes the centre of mass from ``from_m`` to ``com_depth_m`` past the
        support sole's inner edge. Only as far as needed: the hips' roll range is small on many robots,
        and the IK straightens the knees when the pelvis asks for more than the hips can give."""
        outward = side_sign(support) * lateral_axis(feet)  # from the other foot toward the support sole
        centre = float(feet[support].pos_m[:2] @ outward)
        half_width = 0.5 * self.soles[support].width_m
        goal = centre - half_width + min(self.lengths.com_depth_m, half_width)
        shift = min(max(0.0, goal - float(from_m[:2] @ outward)), self.lengths.max_shift_m) * outward
        return np.array([shift[0], shift[1], 0.0])

    def step(self, state: BodyState, support: Side, feet: dict[Side, Pose]) -> tuple[ShuffleTargets, Pose | None]:
        """This tick's targets, and the moving foot's new stance pose once it is down on it.

        ``support`` is the IK's base as the stance chose it; while a cycle is under way the cycle's own
        support foot (``ShuffleTargets.support``) is the base instead."""
        targets, landed = self._step(state, support, feet)
        self._last_t_s = state.t_s
        return targets, landed

    def _step(self, state: BodyState, support: Side, feet: dict[Side, Pose]) -> tuple[ShuffleTargets, Pose | None]:
        s = self.settings
        t = state.t_s
        landed: Pose | None = None
        if self.phase is _QUIET:
            rested = t - self._quiet_since_s >= self._quiet_between_s
            # Due asked before still: both are looks, and a shuffle is seldom due (the speed's norm then unneeded).
            if self._enabled and rested and self.source.shuffle_due() and self._still(state):
                # Take turns: the foot that stood through the last cycle moves in this one.
                self._support = support if self.last_moved is None else self.last_moved
                support = self._support
                mid = 0.5 * (feet[LEFT].pos_m + feet[RIGHT].pos_m)
                self._shift_goal = self._over_support(support, feet, mid)
                self._shift.to(self._shift_goal, t, s.shift_s)
                self._enter(ShufflePhase.SHIFT, t)
            else:
                # Quiet on: both feet loaded where they stand, no shift beyond the last one's rest, nothing locked
                # (what the rest of this tick comes to in this phase, without walking through it).
                # Kept while its parts are the same (immutable, by identity): quiet stance's, tick after tick.
                shift, swing, kept = self._pelvis_shift(t), feet[support.other], self._quiet_targets
                if (
                    kept is None
                    or kept.pelvis_shift_m is not shift
                    or kept.swing_foot is not swing
                    or kept.support is not support
                ):
                    kept = self._quiet_targets = ShuffleTargets.trusted(shift, swing, True, 0.0, False, support)
                return kept, None
        elif self._support is not None:
            support = self._support
        moving = support.other
        # SET_DOWN runs on: ending it there too, the foot taken as down where it is, fell in one more of those runs.
        if self.phase in (ShufflePhase.SHIFT, ShufflePhase.RETURN):
            ahead = self._ahead(state)
            if math.hypot(float(ahead[0]), float(ahead[1])) > self.lengths.disturbed_m:
                # Where the push alone carries the body (the CoM plus the push's lead): onto the moving foot or not.
                self._let_go(t, self._toward_moving_foot(support, feet, state.com_m[:2] + ahead))
        if self.phase is _QUIET:
            pass
        elif self.phase is ShufflePhase.SHIFT:
            deep = self._depth_inside(support, feet, state.capture_point_m)
            if self._shift.done(t) and deep >= self.lengths.unload_margin_m:
                self._foot = _Glide(feet[moving].pos_m)
                # The gestures get the foot once it is up (their settle time counts from then).
                self._gain = _Glide(np.zeros(1))
                self._gain.to(np.ones(1), t + s.unweight_s, 1e-3)
                self._aborting = False
                self._lift = _Glide(np.zeros(1))
                self._lift.to(np.array([self.lengths.unweight_lift_m]), t, s.unweight_s)
                self._sag = _Glide(np.zeros(3))
                self._sag.to(self._learned_sag[support], t, s.unweight_s)
                self._sag_integral = np.zeros(3)
                self._moving = None
                self._enter(ShufflePhase.FREE, t)
            elif t - self._phase_t0_s > s.shift_s + s.wait_unloaded_s:
                self._return(t)
        elif self.phase is ShufflePhase.FREE:
            landed = self._free_step(state, support, feet, moving)
            if self.phase is ShufflePhase.SET_DOWN:
                self._shift_to_body(state, feet, t)
        elif self.phase is ShufflePhase.SET_DOWN:
            if t - self._phase_t0_s >= 0.5 * s.set_down_s and state.other_sole_m is not None:
                self._rest_sum = self._rest_sum + np.asarray(state.other_sole_m[:2], dtype=float)
                self._rest_n += 1
            if t - self._phase_t0_s >= s.set_down_s:
                place = self._foot.goal.copy()
                if self._rest_n > 0:
                    place[:2] = self._rest_sum / self._rest_n
                landed = Pose(place, feet[moving].rot)
                self.last_moved = moving
                self.moved[moving] += 1
                self._return(t)
                total = self._sag_now(t)
                self._learned_sag[support] = total
                self._sag, self._sag_integral = _Glide(total), np.zeros(3)
                self._sag.to(np.zeros(3), t, s.shift_s)  # the sag goes as the weight returns
        elif self.phase is ShufflePhase.RETURN and self._shift.done(t):
            self.phase = _QUIET
            self._quiet_since_s = t
            self._support = None
        unloaded = self.phase in (ShufflePhase.FREE, ShufflePhase.SET_DOWN)
        stance = landed if landed is not None else feet[moving]
        swing = stance
        if unloaded:
            swing = Pose(self._planned(t), stance.rot)
        if unloaded or self.phase is ShufflePhase.RETURN:
            swing = Pose(swing.pos_m + self._sag_now(t), swing.rot)
        gain = min(max(float(self._gain.at(t)[0]), 0.0), 1.0) if self.phase is ShufflePhase.FREE else 0.0
        targets = ShuffleTargets.trusted(
            self._pelvis_shift(t),
            swing,
            loaded=not unloaded,
            free_foot_gain=gain,
            locked=self.phase is not _QUIET,
            support=support,
        )
        return targets, landed

    def _still(self, state: BodyState) -> bool:
        """The centre of mass moves slower than the still speed (a cycle may start)."""
        return vectors.norm(state.com_vel_m_s[:2]) < self.lengths.still_speed_m_s

    def _pelvis_shift(self, t_s: float) -> np.ndarray:
        """The weight shift plus the sway it holds back (``_hold_sway``). In quiet stance with the shift's move over,
        that is the move's rest plus none, the same floats every tick: kept (read-only) for the move it belongs to
        rather than made again each tick."""
        if self.phase is _QUIET:
            move = self._shift.move
            if not t_s <= move.t0_s and t_s >= move.t0_s + move.duration_s:  # where Quintic.position is its target
                kept = self._quiet_shift
                if kept is None or kept[0] is not move:
                    value = move.target + _NO_SWAY
                    value.setflags(write=False)
                    kept = self._quiet_shift = (move, value)
                return kept[1]
        return self._shift.at(t_s) + self._hold_sway(t_s)

    def _hold_sway(self, t_s: float) -> np.ndarray:
        """Cancels the gestures' sideways pelvis offset (sway, weight shift) in proportion to how far
        the cycle has shifted the weight: over one foot, a sway toward the free foot would take the
        centre of mass off the support sole."""
        if self.phase is _QUIET:
            return _NO_SWAY
        goal = float(np.linalg.norm(self._shift_goal))
        if goal < 1e-6:
            return np.zeros(3)
        direction = self._shift_goal / goal
        progress = min(max(float(self._shift.at(t_s) @ direction) / goal, 0.0), 1.0)
        sideways = float(self.source.pelvis_offset_m() @ direction)
        return -progress * sideways * direction

    def _planned(self, t_s: float) -> np.ndarray:
        """The free foot's own target (the gestures' shuffle comes on top)."""
        return self._foot.at(t_s) + np.array([0.0, 0.0, float(self._lift.at(t_s)[0])])

    def _sag_now(self, t_s: float) -> np.ndarray:
        total = self._sag.at(t_s) + self._sag_integral
        norm = float(np.linalg.norm(total))
        bound = self.lengths.max_sag_correction_m
        return total * (bound / norm) if norm > bound else total

    def _correct_sag(self, state: BodyState, dt_s: float) -> None:
        if state.other_sole_m is None:
            return
        gap = self._planned(state.t_s) - state.other_sole_m
        self._sag_integral = self._sag_integral + self.settings.sag_gain_per_s * dt_s * gap
        # Anti-windup: the integral never carries the total past its bound.
        self._sag_integral = self._sag_now(state.t_s) - self._sag.at(state.t_s)

    def _free_step(self, state: BodyState, support: Side, feet: dict[Side, Pose], moving: Side) -> Pose | None:
        """The free foot's phase; the moving foot's new stance pose if a push has set it down (then the cycle is over)."""
        s = self.settings
        t = state.t_s
        status = self.source.shuffle_status()
        aborting = self._aborting
        # Only before the shuffle: while the foot moves, the servos' lag is no sag.
        if self._moving is None and not aborting:
            self._correct_sag(state, max(0.0, t - self._last_t_s))
        if self._moving is None and not aborting and status.start_s >= self._phase_t0_s:
            self._moving = status
            d = status.duration_s
            self._foot.to(
                self._new_place(moving, status.excursion_m),
                status.start_s + _GLIDE_FROM * d,
                (_GLIDE_TO - _GLIDE_FROM) * d,
            )
        if not aborting and self._depth_inside(support, feet, state.capture_point_m) < self.lengths.abort_margin_m:
            pushed = float(np.linalg.norm(self._ahead(state))) > self.lengths.disturbed_m
            if pushed and self._toward_moving_foot(support, feet, state.capture_point_m):
                # Pushed toward the free foot: the body falls onto it, which it already carries (it is only a few
                # millimetres up). The cycle ends at once, that foot down where it is and the weight shift gone, so
                # the stance (and the IK's base) follows the weight; gliding it down for another half second
                # held the IK on a support foot that had lifted off and threw the body back over it. Only for a push
                # (the capture point ``disturbed_m`` ahead of the CoM): on a slow drift there (sim/default nervous,
                # no push, once a minute) the foot and the shift gone in a tick hit the servos' speed cap, and the
                # guard's fade below is soon enough.
                return self._put_down(support, t, feet)
            # Losing balance over the support foot: the foot comes down now, where it is.
            self._gain.to(np.zeros(1), t, s.abort_s)
            self._lift.to(np.zeros(1), t, s.abort_s)
            self._foot.stop(t, s.abort_s)
            self.aborted += 1
            self._aborting = aborting = True
        if aborting and self._onto_moving_foot(support, feet, state.capture_point_m):
            # Landing on the free foot while the guard's fade glides it down: the cycle ends at once, as for a push
            # at the crossing (``_onto_moving_foot``).
            return self._put_down(support, t, feet)
        if aborting:
            if self._gain.done(t):
                self._enter(ShufflePhase.SET_DOWN, t)
            return None
        if self._moving is not None and t >= self._moving.end_s:
            self.shuffles_done += 1
            self._set_down(t)
        elif self._moving is None and t - self._phase_t0_s > s.wait_shuffle_s:
            self._set_down(t)  # nothing came: the foot comes down where it rose
        return None

    def _ahead(self, state: BodyState) -> np.ndarray:
        """How far the capture point runs ahead of where the shift's own glide takes the centre of mass (it leads the
        CoM by the velocity over omega): a push's, not the shift's."""
        v = self._shift.velocity(state.t_s)
        return (np.asarray(state.com_vel_m_s[:2], dtype=float) - v[:2]) / state.omega_rad_s

    def _let_go(self, t_s: float, toward_moving: bool) -> None:
        """A push while both feet are down (the shift or the return): the cycle ends and the stance names the IK's base
        from the weight again. Held on, the shift freed a foot while the push rocked the body (the support sole tipped
        0.15 rad) or carried the CoM out past the support sole's outer edge with the other foot idle.

        The weight glides back to the middle within ``abort_s`` only for a push onto the moving foot (``toward_moving``:
        the body goes there anyway); for any other push over ``shift_s``, as a shift's own return. Pushed from behind
        just as the return began (sim/default, nervous, the support foot a step behind the other), the quick glide threw
        the body sideways onto the other foot while it pitched back over the support heel and lifted that foot: the
        stance then followed the weight onto it and the support foot, carrying nothing, stepped back too short
        (random_pushes seed 1, fell at 9.82 s; tests/test_shuffle_push.py's case after a first push)."""
        shift = self._shift
        shift.to(np.zeros(3), t_s, self.settings.abort_s if toward_moving else self.settings.shift_s)
        self.cancel(t_s)
        self._shift = shift

    def _toward_moving_foot(self, support: Side, feet: dict[Side, Pose], point_m: np.ndarray) -> bool:
        """``point_m`` lies past the support sole's inner edge, on the moving foot's side."""
        return self._inward_of(support, feet, point_m) > 0.5 * self.soles[support].width_m

    def _onto_moving_foot(self, support: Side, feet: dict[Side, Pose], point_m: np.ndarray) -> bool:
        """``point_m`` (the capture point) lies past the feet's midline, on the moving foot's side: the body comes to
        rest nearer that foot than the support one, so that foot is to carry it.

        Why, while the guard's fade runs: a push is told from a drift once, on the tick the capture point crosses the
        support sole's inner edge, by its lead over the CoM, and the estimate's velocity trails a push by a tick or two.
        Pushed toward the free foot (random_pushes sim/default nervous seed 2, 90 deg, 0.71 x, at 51.94 s) the lead
        read 12.1 mm against the 12.8 mm bar at the crossing and 16.5 mm a tick later, so the fade began: the body
        landed on the free foot (all of its 26 N 30 ms later), the support foot lifted 2-14 mm but stayed the IK's
        base and the only loaded sole, the untip (the body rolled on a sole's edge) pulled the pelvis 40 mm further over
        it, and the body was thrown back out over that sole's outer edge (fell at 52.82 s). Telling a push by its lead
        on every tick of the fade also put the foot down on drifts (sim/tall seed 2: leads of 13-19 mm about its
        16 mm bar), and each such put-down changed the rest of the run. Where the capture point goes tells them apart:
        a drift's stayed within 7 mm past the support sole's inner edge (sim/tall, nervous), the midline 20 mm past
        it (14 mm on sim/default)."""
        moving = feet[support.other].pos_m[:2]
        return self._inward_of(support, feet, point_m) > 0.5 * self._inward_of(support, feet, moving)

    @staticmethod
    def _inward_of(support: Side, feet: dict[Side, Pose], point_m: np.ndarray) -> float:
        """How far ``point_m`` lies from the support sole's centre toward the other foot (sideways)."""
        inward = -side_sign(support) * lateral_axis(feet)  # from the support sole toward the other foot
        return float((np.asarray(point_m[:2], dtype=float) - feet[support].pos_m[:2]) @ inward)

    def _put_down(self, support: Side, t_s: float, feet: dict[Side, Pose]) -> Pose:
        """The free foot's stance pose where it is now, on the ground; the cycle is over (a push landed the body on
        that foot: gliding it down kept the lifted support foot as the IK's base)."""
        moving = support.other
        place = self._foot.at(t_s).copy()
        place[2] = feet[moving].pos_m[2]
        self.cancel(t_s)
        self.last_moved = moving
        self.moved[moving] += 1  # down on a new place (where its glide had got to): the feet take turns on
        return Pose(place, feet[moving].rot)

    def _shift_to_body(self, state: BodyState, feet: dict[Side, Pose], t_s: float) -> None:
        """The shift glides, over the set down, to where the centre of mass stands sideways (never further out).

        A leg carrying the whole robot sags: the pelvis rolls down toward the free side, and the CoM stands short of
        the shift (nervous seed 0: 25 mm against 34 on sim/default, 31 against 45 on sim/tall). Set down, the free foot
        takes weight back and the sag goes: with the shift still there the CoM went out past it (34.6 and 51 mm),
        the least outward margin of the whole cycle, just as the return begins. Where the body already is, the un-sag
        carries it back only to there."""
        goal = float(np.linalg.norm(self._shift_goal))
        if goal < 1e-6:
            return
        direction = self._shift_goal / goal
        mid = 0.5 * (feet[LEFT].pos_m[:2] + feet[RIGHT].pos_m[:2])
        body = float((np.asarray(state.com_m[:2], dtype=float) - mid) @ direction[:2])
        now = float(self._shift.at(t_s) @ direction)
        self._shift.to(min(max(body, 0.0), now) * direction, t_s, self.settings.set_down_s)

    def _set_down(self, t_s: float) -> None:
        # Down in the first half of the phase, then at rest while the servos settle onto the place.
        self._lift.to(np.zeros(1), t_s, 0.5 * self.settings.set_down_s)
        self._enter(ShufflePhase.SET_DOWN, t_s)

    def _return(self, t_s: float) -> None:
        self._shift.to(np.zeros(3), t_s, self.settings.shift_s)
        self._enter(ShufflePhase.RETURN, t_s)

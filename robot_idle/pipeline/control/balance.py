"""Standing balance against pushes: ankle, hip (trunk), then steps; the default controller.

Same role as StandController (``cycle(state, dt) -> ControllerOutput``), and while nothing pushes
the robot it *is* the StandController (quiet stance, settling shuffles), with the strategies a
person uses against a push layered on, in order, each switchable (``balance.strategies``):

1. **ankle**: capture-point feedback through the ankles; the pelvis leans against the capture
   point's lead over the CoM (v / omega), so the stiff ankles move the CoP toward it, inside the sole;
2. **hip** (hip_strategy.py): past both soles the trunk leans toward the fall, the CMP beyond the CoP;
   else the paper's VPP trunk law in its physically consistent form (trunk_vpp.py) turns it in pitch and
   roll while the capture point nears the soles' edge or a step is under way;
3. **step**: from the push's onset, when the capture point looked at 1 / omega ahead on its rate reaches the
   loaded soles' edge (``trigger``), landing short of the capture point (r_P 0.7):
   - the foot the capture point heads toward is loaded and stays; the other swings (during a
     settling shuffle the free foot swings at once: it is already unloaded);
   - SHIFT: the pelvis moves over the stance foot until the swing foot is unloaded (or time is up);
   - SWING: the foot lifts and travels to where the capture point will be at touchdown,
     stance + r_P (xi(T) - stance), re-aimed through the first part of the swing, inside the step
     limits; the path runs a servo lag ahead of the clock and the foot comes down only once the
     *measured* sole is over its spot (position servos lag their goals);
   - a step back (the capture point behind the stance sole at lift-off): the body rolls onto its heels during
     the swing, so the swing sole goes toe down against the stance sole's tilt (level again by touchdown), and
     it lands nearer the capture point (``step.backward_*``); the swing sole's pitch against the stance sole's tilt,
     by the step's kind, is one rule (robot_idle/pipeline/control/swing_pitch.py);
   - which recovery (one step, a crossing step, a sideways two-step in or out first) is chosen from N-step
     capturability with the robot's own steps (robot_idle/pipeline/control/capturability.py). A capture point
     heading out past the stance sole's outer edge is captured by no step on the free foot's own side, and a
     crossing step only where the hip roll carries the leg across: else two steps. The free foot, lifted by the roll onto that edge, is
     held out wide and high in the stance sole's tipped frame (a counterweight) until the body rolls
     back, then set straight down (touchdown by the IMU-tipped sole height); once the weight is on it
     the loaded foot, now free, follows (``trigger.two_step_first: in``: the free foot steps in under
     the body first instead);
   - TRANSFER: both feet down, the pelvis moves over the new stance; STAND again, another step if
     the capture point is still outside.

A fall is detected early (tilt, CoM height, or a capture point beyond any reachable step): the
controller stops stepping and crouches (protective pose), and says so (``fall_detected_s``).

Swing targets are planned on level ground (the gravity frame) and handed to the IK in the plan frame
of the support sole, which tips when the robot rolls onto an edge (TippedBodyState).
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from robot_idle.geometry import vectors
from robot_idle.geometry.pose import Pose
from robot_idle.geometry.side import LEFT, RIGHT, Side
from robot_idle.pipeline.control.ahead_step import lean_share, stance_lean
from robot_idle.pipeline.control.airborne_foot import AirborneFoot
from robot_idle.pipeline.control.ankle_strategy import ankle_offset
from robot_idle.pipeline.control.balance_settings import BalanceScale, BalanceSettings
from robot_idle.pipeline.control.blend import Blend
from robot_idle.pipeline.control.body_scale import BodyScale
from robot_idle.pipeline.control.capturability import Recovery, RecoveryPlanner, longest_step_m
from robot_idle.pipeline.control.diagonal_step import goes_in
from robot_idle.pipeline.control.hip_strategy import UPRIGHT, HipStrategy, VppPosture, roll_pitch
from robot_idle.pipeline.control.nominal import NominalBody
from robot_idle.pipeline.control.output import ControllerOutput, Phase
from robot_idle.pipeline.control.pendulum import capture_point_after
from robot_idle.pipeline.control.placement import StepLimits, place_step
from robot_idle.pipeline.control.recovered_stance import RecoveredStance
from robot_idle.pipeline.control.second_step import SecondStep
from robot_idle.pipeline.control.settle_shuffle import ShufflePhase, ShuffleSource
from robot_idle.pipeline.control.stance_reach import StanceReach
from robot_idle.pipeline.control.stand import StandController, StandSettings
from robot_idle.pipeline.control.step_record import StepRecord
from robot_idle.pipeline.control.stepping import StepMachine, StepPhase
from robot_idle.pipeline.control.support import (
    SoleHulls,
    convex_hull,
    distance_outside_xy,
    lateral_axis,
    nearest_on,
    side_sign,
    sole_corners,
)
from robot_idle.pipeline.control.swing import lift_profile_rise, swing_pose
from robot_idle.pipeline.control.swing_lift import led_height
from robot_idle.pipeline.control.swing_pitch import LEVEL, StepKind, SwingPitch, step_kind, swing_pitch
from robot_idle.pipeline.control.tipped_state import TippedBodyState
from robot_idle.pipeline.control.trunk_inertia import TrunkInertia
from robot_idle.pipeline.estimate import BodyState
from robot_idle.profiles import smootherstep
from robot_idle.robot.model import RobotModel

# The step machine's phases the tick asks for, as globals (robot_idle/geometry/side.py says why).
_STAND, _SWING = StepPhase.STAND, StepPhase.SWING
_SET_DOWN = (StepPhase.TRANSFER, _STAND)  # both feet meant to be down: recovered_stance.py may follow them
_BOTH: tuple[Side, ...] = (LEFT, RIGHT)  # both soles loaded
# _feet_floats': the mid-feet point and the lateral axis (x, y each), each sole's centre, the outer edges' offsets.
_FeetFloats = tuple[float, float, float, float, dict[Side, tuple[float, float]], tuple[float, float]]
_FLOAT = np.dtype(float)  # given to np.array of Python floats: the same array without the type's discovery


class BalanceController:
    """``cycle(state, dt) -> ControllerOutput``: quiet stance, and ankle, hip and stepping strategies when pushed."""

    detects_falls = True
    walking = False

    def __init__(
        self,
        robot: RobotModel,
        nominal: NominalBody,
        settings: BalanceSettings | None = None,
        stand: StandSettings | None = None,
        shuffle_source: ShuffleSource | None = None,
        tick_s: float = 0.01,
        origin: NominalBody | None = None,
        trunk: TrunkInertia | None = None,
    ) -> None:
        self.robot = robot
        self.nominal = nominal
        self.settings = settings or BalanceSettings()
        # The robot's own figures (servo stiffness about the hips' axes, the trunk's lean, the hip roll's reach) from
        # its nominal body at the plan frame's origin: they pick joints by world axes, which a stance turned by a
        # walk (``nominal`` moved onto its feet, balance_then_walk.py) would turn away from (found in review: at 45
        # deg the hips' stiffness read 1.0 for 21.1 N m/rad).
        own = origin or nominal
        self.body = BodyScale.of(robot, own)
        self.scale = BalanceScale.of(self.settings, self.body, tick_s)
        sc = self.scale
        # What the tick reads of the settings (frozen), once: a pydantic model's attribute read goes through
        # BaseModel.__getattr__'s slot hook (about 0.13 us against 0.03), and a quiet tick made some twenty.
        st = self.settings
        self._ankle_on, self._hip_on, self._step_on = st.strategies.ankle, st.strategies.hip, st.strategies.step
        self._ankle_gain, self._ankle_tipped_rad = st.ankle.gain, st.ankle.tipped_rad
        self._untip_in_steps = st.ankle.untip_in_steps
        self._ankle_play_gain_m = st.ankle.gain * sc.ankle_play_m  # (gain * play) * quiet: _finish's order
        # _falling's, every tick: fixed figures (each the product _falling made, the same floats)
        self._fall_reach_m = longest_step_m(sc) + self.body.sole_length_m
        self._fall_height_m = st.fall.height_fraction * self.body.com_height_m
        self._fall_limit_m = st.fall.beyond_reach_factor * self._fall_reach_m
        self.limits = StepLimits(
            gain=self.settings.step.step_gain,
            max_forward_m=sc.max_forward_m,
            max_backward_m=sc.max_backward_m,
            min_width_m=sc.min_width_m,
            max_width_m=sc.max_width_m,
            in_width_m=self.body.sole_width_m + sc.sole_gap_m,
        )
        # A step back lands nearer the capture point (docs/history/balance.md, "The step back").
        self._back_limits = replace(self.limits, gain=self.settings.step.backward_step_gain)
        # And a step straight ahead nearer it too (docs/history/balance.md, "The step straight ahead").
        self._ahead_limits = replace(
            self.limits, gain=self.settings.step.ahead_step_gain, max_forward_m=sc.ahead_max_forward_m
        )
        self.stand = StandController(
            nominal,
            self.body,
            stand,
            soles=robot.feet if shuffle_source is not None else None,
            shuffle_source=shuffle_source,
        )
        self.feet: dict[Side, Pose] = self.stand.feet  # one set of feet: the stand's
        self.support = self.stand.support
        self.machine = StepMachine(sc.settle_s, self.settings.trigger.max_steps)
        self._mid_cache: tuple[Pose, Pose, np.ndarray] | None = None
        self._floats_cache: tuple[Pose, Pose, _FeetFloats] | None
        self._floats_cache = None
        self._pelvis_over_feet = nominal.pelvis.pos_m - self._mid_feet()
        stance = self.settings.recovered_stance
        leg = self.body.leg_m
        self._reach = StanceReach(stance.keep_leg_reach, nominal, leg, stance.leg_reach_slack_legs * leg)
        self._com_from_pelvis = nominal.com_m - nominal.pelvis.pos_m
        self._pelvis = Blend(nominal.pelvis.pos_m)
        self._swing_start = nominal.feet[RIGHT]
        self._swing_target = nominal.feet[RIGHT]  # level frame
        self._descent_started_s: float | None = None
        self._descent_from = nominal.feet[RIGHT].pos_m.copy()
        self._swing_now = nominal.feet[RIGHT].pos_m.copy()
        self._step_in = False  # this step is the first of a sideways two-step
        self._first_out = self.settings.trigger.two_step_first == "out"  # ... its free foot goes out (else in) first
        # The trigger's sideways rule: two-steps on, the free foot out first (asked every tick; the settings are fixed).
        self._out_first = self.settings.trigger.two_step and self._first_out
        self._crossing = False  # this step crosses the free foot over the stance foot
        fallback = Recovery.OUT_THEN_IN if self._first_out else Recovery.IN_THEN_OUT
        self.recoveries = RecoveryPlanner(robot, own, sc, fallback)  # the choice, from N-step capturability
        self._recovery = Recovery.STEP  # the recovery the step under way belongs to
        self._sideways = False  # this recovery began as a sideways two-step (until the robot stands again)
        self._follow_up = False  # waiting for the weight to move before the second step
        self._other_was_up = False  # meanwhile the roll lifted the waiting foot off the ground
        self._shift_max_s = sc.shift_max_s
        self._lift_s = 0.0
        self._kind = StepKind.FORWARD  # this swing's kind, decided at lift-off
        self._transfer_s = sc.transfer_s  # longer after a step straight ahead (docs/balance.md, "The forward edge")
        self._last: ControllerOutput | None = None
        self._xi_last: tuple[float, float] | None = None
        self._xi_rate = (0.0, 0.0)  # the capture point's rate, filtered (m/s, x and y)
        self._rate_dt, self._rate_alpha = math.nan, 0.0  # the last tick length and the rate filter's gain for it
        self._last_t = 0.0
        self._hip = HipStrategy(
            trunk or TrunkInertia.of(robot, own),  # given: the same figures, made once (5 ms of a 10 ms tick)
            self.settings.hip,
            VppPosture.of(self.settings.hip, self.body, sc.vpp_above_com_m, sc.hip_active_outside_m),
            self.body.omega_rad_s,
        )
        self._ankle_shift = (0.0, 0.0)  # the ankle strategy's pelvis offset (x, y), through the encoders' play (m)
        self._crouch = 0.0  # the pelvis lowered while a sideways counterweight is held out (m)
        self._gesture_gain = 1.0
        self._finish_t: float | None = None  # the last tick's time (_finish's own clock)
        self.fall_detected_s: float | None = None
        self.fall_reason = ""
        self._hull_cache: tuple[Pose, Pose, np.ndarray, float, float] | None = None
        self._sole_hulls = SoleHulls(robot.feet)
        self._loaded_hull_cache: tuple[tuple[Side, ...], Pose, Pose, np.ndarray, np.ndarray] | None = None
        self.steps: list[StepRecord] = []
        self._recovered = RecoveredStance(self.settings.recovered_stance, self.body, self.scale.early_contact_height_m)
        self._second_step = SecondStep(self.settings.step.second_step_crouch_legs * self.body.leg_m)
        self._airborne = AirborneFoot(self.settings.step.airborne_foot, 2.0 * self.scale.early_contact_height_m)

    # -- geometry --------------------------------------------------------------------------
    def _mid_feet(self) -> np.ndarray:
        """The point on the ground between the soles (read-only), rebuilt only when a foot's plan pose changes."""
        left, right = self.feet[LEFT], self.feet[RIGHT]
        cached = self._mid_cache
        if cached is None or cached[0] is not left or cached[1] is not right:
            mid = 0.5 * (left.pos_m + right.pos_m)
            point = np.array([mid[0], mid[1], 0.0])
            point.setflags(write=False)
            cached = self._mid_cache = (left, right, point)
        return cached[2]

    def _stance_pelvis(self) -> np.ndarray:
        """Over the middle of the feet, lowered where a sole stands ahead of or behind its hip (stance_reach.py)."""
        pelvis = self._mid_feet() + self._pelvis_over_feet
        pelvis[2] -= self._reach.drop_m(self.feet, pelvis[:2])
        return pelvis

    def _corners(self, sides: tuple[Side, ...]) -> np.ndarray:
        return np.vstack([sole_corners(self.feet[s], self.robot.feet[s]) for s in sides])

    def _hull(self) -> np.ndarray:
        """The loaded soles' hull (robot_idle/pipeline/control/support.py)."""
        return self._loaded_soles()[2]

    def _loaded_soles(self) -> tuple[int, np.ndarray, np.ndarray]:
        """How many soles are loaded (the stance sole in a swing, the support sole while a shuffle frees the other, else
        both), their corners and their hull, rebuilt only when which soles carry weight or their plan poses change
        (Poses are immutable)."""
        status = self.machine.status
        shuffles = self.stand.shuffles
        sides = _BOTH
        if status.phase is _SWING:
            sides = (status.stance,)
        elif status.phase is _STAND and shuffles is not None and shuffles.foot_free:
            sides = (self.stand.support,)
        left, right = self.feet[LEFT], self.feet[RIGHT]
        cached = self._loaded_hull_cache
        if cached is None or cached[0] != sides or cached[1] is not left or cached[2] is not right:
            corners = self._corners(sides)
            corners.setflags(write=False)
            # Both soles loaded: their hull is the both-soles one, the same array (_finish tells it by identity).
            hull = self._both_soles_hull()[0] if sides == _BOTH else convex_hull(corners)
            cached = (sides, left, right, corners, hull)
            self._loaded_hull_cache = cached
        return len(sides), cached[3], cached[4]

    def _feet_floats(self) -> _FeetFloats:
        """The mid-feet point and the lateral axis (x and y of each), each sole's centre and where the soles' outer
        edges lie along that axis, as floats: the trigger asks for them every tick, and they change only when a foot's
        plan pose does (Poses are immutable)."""
        left, right = self.feet[LEFT], self.feet[RIGHT]
        cached = self._floats_cache
        if cached is None or cached[0] is not left or cached[1] is not right:
            (mx, my), (ax, ay) = self._mid_feet()[:2].tolist(), lateral_axis(self.feet).tolist()
            (lx, ly), (rx, ry) = left.pos_m[:2].tolist(), right.pos_m[:2].tolist()
            centres = {LEFT: (lx, ly), RIGHT: (rx, ry)}
            # The outer edges' offsets from the mid-feet point along the axis (the right sole's below, the left's above:
            # (centre - mid) . axis -/+ half its width), each a nanometre inward, far more than any rounding of these
            # or of _lateral_from: an offset strictly between them is past neither outer edge (_beyond_outer_edge).
            soles = self.robot.feet
            edges = (
                (rx - mx) * ax + (ry - my) * ay - 0.5 * soles[RIGHT].width_m + 1e-9,
                (lx - mx) * ax + (ly - my) * ay + 0.5 * soles[LEFT].width_m - 1e-9,
            )
            cached = self._floats_cache = (left, right, (mx, my, ax, ay, centres, edges))
        return cached[2]

    def _lateral_from(self, side: Side, x: float, y: float) -> float:
        """How far the point (x, y) lies from ``side``'s sole centre toward the other foot."""
        sign = -side_sign(side)
        _, _, ax, ay, centres, _ = self._feet_floats()
        cx, cy = centres[side]
        # (point - centre) . (sign * axis) in floats, rounded as numpy rounds it on arrays (vectors.dot2)
        return vectors.dot2(x - cx, y - cy, sign * ax, sign * ay)

    # -- decisions ---------------------------------------------------------------------------
    def _update_support_by_com(self, state: BodyState) -> None:
        # The IK's base is the foot nearer the centre of mass (hysteresis: no flip-flopping), not one in the air.
        offset = float((state.com_m[:2] - self._mid_feet()[:2]) @ lateral_axis(self.feet))
        h = self.stand.hysteresis_m
        new = self.support
        if self.support is LEFT and offset < -h:
            new = RIGHT
        elif self.support is RIGHT and offset > h:
            new = LEFT
        if not self._base_in_the_air(state, self.support, new):
            self.support = new

    def _axis_offset(self, x: float, y: float) -> float:
        """How far the point (x, y) lies from the mid-feet point along the lateral axis (toward the left sole)."""
        mx, my, ax, ay, _, _ = self._feet_floats()
        return vectors.dot2(x - mx, y - my, ax, ay)  # (xi - mid) . axis, as numpy rounds it

    def _stance_at(self, offset: float) -> Side:
        """The foot a capture point ``offset`` along the axis heads toward (past the hysteresis), else the support."""
        if abs(offset) > self.stand.hysteresis_m:
            return LEFT if offset > 0 else RIGHT
        return self.support

    def _choose_stance(self, x: float, y: float) -> Side:
        """The foot the capture point (x, y) heads toward (past the hysteresis), else the support foot."""
        return self._stance_at(self._axis_offset(x, y))

    def _within_outer_edges(self, offset: float) -> bool:
        """A capture point ``offset`` along the axis is surely past neither sole's outer edge (without asking
        _beyond_outer_edge: the bounds hold a margin over the rounding, _feet_floats)."""
        low, high = self._feet_floats()[5]
        return low < offset < high

    def _beyond_outer_edge(self, stance: Side, x: float, y: float) -> bool:
        """The capture point (x, y) heads out past the stance sole's outer edge: the other foot cannot reach it."""
        return self._lateral_from(stance, x, y) < -0.5 * self.robot.feet[stance].width_m

    def _swing_unloaded(self, stance: Side, xi: np.ndarray) -> bool:
        half_width = 0.5 * self.robot.feet[stance].width_m
        return self._lateral_from(stance, float(xi[0]), float(xi[1])) <= half_width - self.scale.unloaded_margin_m

    def _predicted(self, state: BodyState) -> tuple[float, float]:
        """The capture point the trigger looks at, (x, y): 1 / omega ahead on its rate before a recovery's steps."""
        x, y = float(state.capture_point_m[0]), float(state.capture_point_m[1])
        if self.machine.status.steps_taken > 0:
            # In a recovery's rebound (a step taken, not yet stood settled) the rate is the robot's own rocking,
            # which the ankles stop inside the soles; the look-ahead is for a push's onset (docs/balance.md).
            return x, y
        ahead, (rate_x, rate_y) = self.scale.trigger_predict_s, self._xi_rate
        return x + ahead * rate_x, y + ahead * rate_y

    def _aim(self, stance: Side, state: BodyState, time_to_touchdown_s: float) -> Pose:
        xi = state.capture_point_m
        cop = nearest_on(xi, self._sole_hulls.of(stance, self.feet[stance]))  # nearest_in(xi, the sole's corners)
        xi_td = capture_point_after(xi, cop, state.omega_rad_s, time_to_touchdown_s)
        first = self._step_in
        inward = first and not self._first_out
        outward = first and self._first_out
        limits = {StepKind.BACKWARD: self._back_limits, StepKind.AHEAD: self._ahead_limits}.get(self._kind, self.limits)
        sign = side_sign(stance.other)
        if self.settings.step.in_past_one_step and not first and not self._crossing and self._kind is StepKind.FORWARD:
            # One step will not do: in under the body, so the weight comes onto it (diagonal_step.py).
            landing = place_step(self.feet[stance], sign, xi_td, limits).target
            feet = self.robot.feet
            inward = goes_in(self.feet[stance], feet[stance], landing, feet[stance.other], xi_td)
        return place_step(self.feet[stance], sign, xi_td, limits, inward, outward, self._crossing).target

    def _falling(self, state: BodyState) -> str:
        if state.trunk_tilt_rad > self.scale.fall_tilt_rad:
            return f"trunk tilt {state.trunk_tilt_rad:.2f} rad"
        height = float(state.com_m[2]) - float(self.feet[self.support].pos_m[2])
        if height < self._fall_height_m:
            return f"CoM height {height:.3f} m"
        limit = self._fall_limit_m
        hull, cx, cy = self._both_soles_hull()
        # The hull holds its corners' mean, so the point lies at most its distance from that mean outside:
        # well within the limit (the margin covers rounding), the exact distance cannot exceed it either.
        x, y = state.capture_point_m.tolist()
        if math.hypot(x - cx, y - cy) < limit * (1.0 - 1e-9):
            return ""
        outside = distance_outside_xy(x, y, hull)
        if outside > limit:
            return f"capture point {outside:.3f} m outside the soles"
        return ""

    def _both_soles_hull(self) -> tuple[np.ndarray, float, float]:
        """Both soles' hull and its corners' mean, rebuilt only when a foot's plan pose changes (Poses are immutable)."""
        left, right = self.feet[LEFT], self.feet[RIGHT]
        cached = self._hull_cache
        if cached is None or cached[0] is not left or cached[1] is not right:
            hull = convex_hull(self._corners((LEFT, RIGHT)))
            cached = (left, right, hull, float(hull[:, 0].mean()), float(hull[:, 1].mean()))
            self._hull_cache = cached
        return cached[2], cached[3], cached[4]

    # -- the tick ----------------------------------------------------------------------------
    def initial_support(self) -> tuple[Side, Pose]:
        return self.support, self.feet[self.support]

    def fall_detected(self) -> tuple[float, str] | None:
        return None if self.fall_detected_s is None else (self.fall_detected_s, self.fall_reason)

    @property
    def steps_taken(self) -> int:
        return self.machine.total_steps

    @property
    def stepping_ahead(self) -> bool:
        """The current (or last) swing is a step straight ahead (swing_pitch.step_kind), with ``step.ahead_step_gain``."""
        return self._kind is StepKind.AHEAD

    @property
    def phase(self) -> StepPhase:
        return self.machine.status.phase

    def _track_rate(self, state: BodyState) -> None:
        # In floats, the same operations in the same order as on the (2,) arrays (a numpy call each cost more).
        x, y = state.capture_point_m.tolist()
        if self._xi_last is not None and state.t_s > self._last_t:
            dt = state.t_s - self._last_t
            if dt != self._rate_dt:  # the filter's gain for this tick length, made again only when it changes
                self._rate_dt, self._rate_alpha = dt, 1.0 - math.exp(-dt * self.body.omega_rad_s)
            alpha = self._rate_alpha
            last_x, last_y = self._xi_last
            rate_x, rate_y = self._xi_rate
            self._xi_rate = (
                rate_x + alpha * ((x - last_x) / dt - rate_x),
                rate_y + alpha * ((y - last_y) / dt - rate_y),
            )
        self._xi_last, self._last_t = (x, y), state.t_s

    def cycle(self, state: BodyState | None, dt_s: float) -> ControllerOutput:
        if state is None:
            out = self.stand.cycle(None, dt_s)
            self._last = out
            return out
        t = state.t_s
        self._track_rate(state)
        if self.fall_detected_s is None:
            reason = self._falling(state)
            if reason:
                self.fall_detected_s, self.fall_reason = t, reason
        if self.fall_detected_s is not None:
            return self._protective(state)
        shuffle = self.stand.shuffles
        if self.machine.status.phase in _SET_DOWN and not (shuffle is not None and shuffle.foot_free):
            self._recovered.follow(state, self.feet, dt_s)  # the rocking after a step set a sole down elsewhere
        if self.machine.status.phase is _STAND:
            if self._should_step(state):
                self._start_recovery(state)
            else:
                base = self.support
                out = self.stand.cycle(state, dt_s)
                if self._base_in_the_air(state, base, self.stand.support):  # airborne_foot.py
                    self.stand.support = base
                    out = replace(out, support=base, support_pose=self.feet[base], swing_foot=self.feet[base.other])
                self.support = self.stand.support
                self._pelvis.hold(out.pelvis.pos_m, t)  # a Pose's: read-only
                return self._finish(out, state)
        return self._stepping(state)

    def _should_step(self, state: BodyState) -> bool:
        t = state.t_s
        x, y = self._predicted(state)  # the same all through (nothing here changes the rate or the steps taken)
        outside = distance_outside_xy(x, y, self._hull())
        if outside > -0.25 * self.body.sole_width_m:
            self.machine.note_disturbed(t)  # with steps off too: quiet() hands the feet over only once settled
        if not self._step_on:
            return False
        shuffles = self.stand.shuffles
        free = shuffles is not None and shuffles.foot_free
        if free:
            # The shuffle's own guard sets its free foot down as soon as the capture point leaves the support
            # sole; a step takes the foot over only past what both soles (that foot down) ride out. Taking it
            # over at the support sole's edge stepped in quiet stance (kid_unlimited, calm: 3.2 mm slip).
            outside = distance_outside_xy(x, y, self._both_soles_hull()[0])
        if not self.machine.may_step(t):
            return False
        offset = self._axis_offset(x, y)
        stance = self._stance_at(offset)
        sideways = not free and self._out_first and not self._within_outer_edges(offset)
        if sideways and self._beyond_outer_edge(stance, x, y):
            if self.recoveries.crosses(stance, self.feet[stance], np.array([x, y])):
                return True  # a crossing step captures it (capturability.py): the free foot crosses now, on the rate
            # Sideways, out first: the roll onto the stance sole's outer edge lifts the free foot; it goes out as a
            # counterweight once the capture point itself (not looked at ahead) is past that edge: the look-ahead
            # lifted a foot the roll had not yet unloaded (270 deg at 1.575 N s fell with it).
            nx, ny = float(state.capture_point_m[0]), float(state.capture_point_m[1])
            outside_now = distance_outside_xy(nx, ny, self._hull())
            return outside_now > self.scale.sideways_trigger_outside_m and self._beyond_outer_edge(
                self._choose_stance(nx, ny), nx, ny
            )
        if outside <= self.scale.trigger_outside_m:
            return False
        if free:
            return True
        return self.settings.trigger.two_step or not self._beyond_outer_edge(stance, x, y)

    def _start_recovery(self, state: BodyState) -> None:
        t = state.t_s
        x, y = self._predicted(state)
        xi = np.array([x, y])
        shuffles = self.stand.shuffles
        free = shuffles is not None and shuffles.foot_free
        if free:
            # The shuffle's free foot is unloaded already: it steps at once, the support foot is the stance.
            stance = self.stand.support
            start = self._last.swing_foot if self._last is not None else self.feet[stance.other]
        else:
            stance = self._choose_stance(x, y)
            start = self.feet[stance.other]
        if shuffles is not None:
            shuffles.cancel(t)
        now = self._last.pelvis.pos_m if self._last is not None else self._pelvis.at(t)
        self._pelvis.to(now, t, 1e-3, now)
        self._choose(t, stance, xi)
        self._sideways = self._step_in
        self._second_step.over()
        self.machine.start_step(t, stance)
        self.support = stance
        self._shift_max_s = self.scale.shift_max_s
        if free:
            self._lift(state, Pose(start.pos_m.copy(), self.feet[stance.other].rot))
        else:
            self._shift_toward(stance, t, self.scale.shift_move_s)

    def _shift_toward(self, stance: Side, t: float, duration_s: float) -> None:
        # Sideways only: the sagittal capture point is the step's business.
        axis = lateral_axis(self.feet)
        over = float((self.feet[stance].pos_m - self._mid_feet())[:2] @ axis) * axis
        goal = self._stance_pelvis() + self.settings.shift.pelvis_over_stance_fraction * np.array(
            [over[0], over[1], 0.0]
        )
        self._pelvis.to(goal, t, duration_s, self._pelvis.at(t))

    def _lift(self, state: BodyState, start: Pose) -> None:
        t = state.t_s
        # A sagittal or diagonal step's foot in the air swings from where it is (airborne_foot.py).
        other = not self._sideways and self.support is self.machine.status.stance
        start = self._airborne.take_off(state, start, self.robot.feet[self.machine.status.stance.other], other)
        status = self.machine.lift(t)
        self.support = status.stance
        # The weight shift stops where it got to: the stance ankle holds the rest.
        now = self._pelvis.at(t)
        # Also the second step of a sideways two-step (not the counterweight): a target left ahead there slid the soles
        # more after the recovery (sim/tall, 90 and 270 deg, 3.30-3.40 N s: mean 3.5 -> 3.2 mm, docs/balance.md).
        if self.settings.shift.stop_at_body and not self._step_in:
            now = self._pelvis_back_to_body(state, status.stance, now)
        self._pelvis.to(now, t, 1e-3, now)
        self._swing_start = start
        stance = status.stance
        self._airborne.took_off(float(start.pos_m[2] - self.feet[stance].pos_m[2]))
        self._kind = step_kind(
            self._sideways, self.feet[stance], self.robot.feet[stance], self._mid_feet(), state.capture_point_m
        )
        self._swing_target = self._aim(status.stance, state, self.scale.swing_s)
        self._descent_started_s = None
        self._swing_now = start.pos_m.copy()
        self._lift_s = t

    def _pelvis_back_to_body(self, state: BodyState, stance: Side, pelvis_m: np.ndarray) -> np.ndarray:
        """The pelvis target brought back, sideways, to where the body is (the measured CoM), if it is ahead of it
        toward the stance foot.

        Moving the CoM toward the stance foot needs the CoP under the swing foot: a pelvis target still ahead of the
        body at lift-off has the legs push on, through the swing foot, so it lifts loaded (17 of 25 N, traced
        backward on sim/default), drags its heel and turns the body on the stance heel (docs/balance.md). Where the
        body is, the legs stop pushing and the swing foot comes off unloaded; the capture point already past the
        stance sole's inner edge carries the CoM the rest of the way."""
        toward = lateral_axis(self.feet) * side_sign(stance)
        body = np.asarray(state.com_m, dtype=float) - self._com_from_pelvis
        ahead = float((pelvis_m[:2] - body[:2]) @ toward)
        if ahead <= 0.0:
            return pelvis_m
        return pelvis_m - ahead * np.array([toward[0], toward[1], 0.0])

    def _stepping(self, state: BodyState) -> ControllerOutput:
        sc = self.scale
        t = state.t_s
        xi = state.capture_point_m
        status = self.machine.status
        if status.phase is StepPhase.SHIFT:
            elapsed = status.elapsed_s(t)
            if elapsed >= sc.support_hold_s:
                self.support = status.stance
            unloaded = self._swing_unloaded(status.stance, xi)
            if self._follow_up:
                # Second step of a sideways recovery: the loaded foot lifts only once the weight has moved
                # onto the foot that stepped in; if it does not, the stance rides it out.
                # Unloaded: the capture point is on the new stance sole. Not merely the foot off the ground: the
                # rebound's roll onto the new sole's outer edge lifts it while the capture point turns back short
                # of that sole, and the body comes back down on it where it is; stepping it in put it under the
                # returning body (sim/tall, 90 deg, 3.2-3.3 N s fell after the second step).
                on_stance = self.support is status.stance
                up = on_stance and self._other_sole_up(state)
                if on_stance and elapsed >= self._shift_max_s and unloaded:
                    self._follow_up = False
                    # The rebound heads out past the new stance sole's outer edge: the mirror case, the foot
                    # that lifts is a counterweight again rather than a step in.
                    self._choose(t, status.stance, xi, mirror=True)
                    self._lift(state, self.feet[status.stance.other])
                elif elapsed >= self.scale.follow_up_wait_s:
                    self._follow_up = False
                    self._retake_other(state)
                    self.machine.touch_down(t, count=False)
                    self._transfer_s = sc.transfer_s
                    self._pelvis.to(self._stance_pelvis(), t, sc.transfer_s, self._pelvis.at(t))
                elif up:
                    self._other_was_up = True
                elif self._other_was_up and on_stance and self._sole_on_ground(state):
                    # The roll set it down again where it was not planned: hold it where it is, or the legs push
                    # the soles apart while the robot stands wide (3.6 mm of creep after the recovery).
                    self._other_was_up = False
                    self._retake_other(state)
            elif self.support is status.stance and (unloaded or elapsed >= self._shift_max_s):
                self._lift(state, self.feet[status.stance.other])
        status = self.machine.status
        if status.phase is _SWING:
            out = self._swing(state)
            if out is not None:
                return out
        status = self.machine.status
        if status.phase is StepPhase.TRANSFER:
            # The IK re-anchors a new base foot where its last solution put it: let it first bring
            # the landed foot onto its recorded pose, or the legs push the soles apart.
            if status.elapsed_s(t) >= sc.support_hold_s:
                self._update_support_by_com(state)
            if status.elapsed_s(t) >= self._transfer_s:
                self.machine.stand(t)
                self.stand.support = self.support
                self.stand.rebase(self._stance_pelvis() - self.nominal.pelvis.pos_m)
        return self._output(Phase.DOUBLE_SUPPORT, self.feet[self.support.other], True, state)

    def _choose(self, t_s: float, stance: Side, xi: np.ndarray, mirror: bool = False) -> None:
        """The recovery from N-step capturability (capturability.py): a sideways two-step (in or out first), a crossing
        step, or one step (the step rule's, or in under the body past its one-step bound: diagonal_step.py).
        ``mirror``: the second step of a sideways two-step, where only an out-first two-step starts again (the
        rebound heading out past the new stance sole's outer edge: that foot lifts as a counterweight)."""
        if mirror:  # the same recovery goes on: only its foot's role is decided here, and no new choice recorded
            again = self.recoveries.evaluate(stance, self.feet[stance], xi)
            self._first_out = again.chosen.kind is Recovery.OUT_THEN_IN
            self._step_in = again.sideways and self._first_out
            return
        choice = self.recoveries.choose(t_s, stance, self.feet[stance], xi)
        kind = choice.chosen.kind
        self._recovery = kind
        self._step_in = choice.sideways and kind.steps == 2
        self._first_out = kind is Recovery.OUT_THEN_IN
        self._crossing = kind is Recovery.CROSSOVER

    def _counterweight_held(self) -> bool:
        return (
            self.machine.status.phase is _SWING
            and self._step_in
            and self._first_out
            and self._descent_started_s is None
        )

    def _counterweight_swing(self, state: BodyState) -> ControllerOutput | None:
        """Sideways, out first: the free foot is a counterweight while the body rolls out, then the wide base.

        While the capture point is past the stance sole's outer edge the body pivots on that edge as one piece;
        the free foot is held out wide and high in the stance sole's (tipped) frame, so the leg's mass and the
        hip's reaction turn the body back. Once the capture point is back inside, the foot goes to its landing
        spot and down, still in that frame: the rolling back sets it on the ground. It has landed when the
        IMU-tipped sole height says so, not when a clock runs out."""
        sc = self.scale
        t = state.t_s
        status = self.machine.status
        stance = status.stance
        elapsed = status.elapsed_s(t)
        if self._descent_started_s is None:
            self._swing_target = self._aim(stance, state, sc.swing_s * max(1.0 - elapsed / sc.swing_s, 0.0))
        # Held out until the capture point is back a quarter sole inside that edge (no flip-flopping at the edge).
        xi = state.capture_point_m
        inside = self._lateral_from(stance, float(xi[0]), float(xi[1])) + 0.5 * self.robot.feet[stance].width_m
        back = 0.25 * self.robot.feet[stance].width_m
        # ... and the stance sole is nearly flat again (IMU): on the edge, balanced there, the foot stays out.
        tilted = isinstance(state, TippedBodyState) and state.sole_tilt_rad > self.settings.step.counterweight_until_rad
        if inside < 0.0 or (self._descent_started_s is None and (inside < back or tilted)):
            self._descent_started_s = None
            heading = self._swing_target.rot
            offset = self._swing_target.pos_m - self.feet[stance].pos_m
            along = float(offset @ heading[:, 0])
            lateral = side_sign(stance.other) * sc.counterweight_width_m
            pos = self.feet[stance].pos_m + heading @ np.array([along, lateral, sc.counterweight_lift_m])
        else:
            if self._descent_started_s is None:
                # Straight down from where the counterweight is: the rebound needs that wide a base.
                self._descent_started_s = t
                self._descent_from = self._swing_now.copy()
                ground = np.array([self._swing_now[0], self._swing_now[1], self.feet[stance].pos_m[2]])
                self._swing_target = Pose(ground, self._swing_target.rot)
            elif self._sole_on_ground(state) or elapsed >= sc.counterweight_max_s:
                self._touch_down(state)
                return None
            k = smootherstep((t - self._descent_started_s + sc.servo_lead_s) / sc.descent_s)
            ground = self._swing_target.pos_m - np.array([0.0, 0.0, sc.touchdown_depth_m])
            pos = (1.0 - k) * self._descent_from + k * ground
        if elapsed >= sc.counterweight_max_s:
            self._touch_down(state)
            return None
        self._swing_now = pos.copy()
        return self._output(Phase.SINGLE_SUPPORT, Pose(pos, self._swing_target.rot), False, state)

    def _swing(self, state: BodyState) -> ControllerOutput | None:
        sc = self.scale
        s = self.settings.step
        t = state.t_s
        status = self.machine.status
        if self._step_in and self._first_out:
            return self._counterweight_swing(state)
        fraction = status.elapsed_s(t) / sc.swing_s
        if fraction <= s.retarget_until_fraction:
            self._swing_target = self._aim(status.stance, state, sc.swing_s * (1.0 - fraction))
        descent_started_s = self._descent_started_s  # read once: mypy narrows a local, not an attribute
        descending = descent_started_s is not None
        if not descending and (self._over_target(state) or fraction >= s.latest_descent_fraction):
            self._descent_started_s = t
            self._descent_from = self._swing_now.copy()
        # In a sideways recovery neither the descent's clock nor the swing's lands a foot the IMU-tipped sole height
        # has still up: a body rolling out over the wide stance sole's outer edge held the foot 30 mm up when they ran
        # out, and it came down 27 mm from where the touchdown was recorded, the legs then dragging the soles to the
        # record (sim/tall, the step in after the wide step, 270 deg, 3.25-3.3 N s). The foot waits on its spot for
        # the body to roll back, as the counterweight's does, at the latest counterweight_max_pendulum_times after
        # lift-off. (Sagittal steps keep the clocks: waiting for the estimate there landed the default robot's
        # forward steps a tick or two later and 1.08 N s forward fell.)
        measured = isinstance(state, TippedBodyState) and self._sideways
        timed_out = descent_started_s is not None and (t - descent_started_s) >= sc.descent_s
        overdue = fraction >= s.max_swing_fraction and (not measured or status.elapsed_s(t) >= sc.counterweight_max_s)
        done = (timed_out or fraction >= s.max_swing_fraction) and not measured
        if done or (descending and self._sole_on_ground(state)) or overdue:
            self._touch_down(state)
            return None
        ahead = min(1.0, fraction + sc.servo_lead_s / sc.swing_s)
        pose = swing_pose(self._swing_start, self._swing_target, ahead, sc.lift_m, sc.touchdown_depth_m)
        k = 0.0
        if self._descent_started_s is None:
            # Held up until the foot is over its landing spot: it comes down, not in sideways.
            height = self._swing_target.pos_m[2] + sc.lift_m * lift_profile_rise(ahead)
            if isinstance(state, TippedBodyState):  # raised by what the measured sole lacks (swing_lift.py)
                gain = s.ahead_lift_lead_gain if self._kind is StepKind.AHEAD else s.lift_lead_gain
                rise = float(state.other_sole_m[2]) - self._swing_target.pos_m[2]
                height = led_height(height, sc.lift_m * lift_profile_rise(fraction), rise, gain, sc.lift_m)
            height = self._airborne.held(height, float(self._swing_target.pos_m[2]))  # airborne_foot.py
        else:
            k = smootherstep((t - self._descent_started_s + sc.servo_lead_s) / sc.descent_s)
            height = (1 - k) * self._descent_from[2] + k * (self._swing_target.pos_m[2] - sc.touchdown_depth_m)
        pitch = self._swing_pitch(state, k)
        pose = pitch.on_level(pose)
        pos = np.array([pose.pos_m[0], pose.pos_m[1], height]) + self._body_lead(state)
        pose = Pose(pos, pose.rot)
        self._swing_now = pose.pos_m.copy()
        return self._output(Phase.SINGLE_SUPPORT, pitch.on_plan(self._in_plan(state, pose)), False, state)

    def _swing_pitch(self, state: BodyState, descent: float) -> SwingPitch:
        """The swing sole's pitch against the stance sole's IMU tilt (robot_idle/pipeline/control/swing_pitch.py)."""
        if not isinstance(state, TippedBodyState):
            return LEVEL
        stance = self.machine.status.stance
        length = self.robot.feet[stance.other].length_m
        return swing_pitch(self._kind, state.level_rot, self.feet[stance].rot, descent, length, self.settings.step)

    def _body_lead(self, state: BodyState) -> np.ndarray:
        """In a sideways recovery: how far, sideways, the measured body is from the pelvis the controller last asked
        for, taken off the swing target, so the foot lands where it is aimed from the body that is really there.

        The IK places the swing foot for the pelvis it was asked for. In the second step of a sideways two-step the
        body is still moving onto the stance foot. The pelvis command stays where the weight shift had got to at
        lift-off, and the ankle strategy leans it a further 25-30 mm back against the capture point's lead. So the
        command ran 50-80 mm behind the CoM, and the servos, already at their speed, brought the foot in 40-55 mm
        past its aim toward the stance sole. A correction that then pulled it back out once past (since removed: with
        this lead it never acted) turned the swing leg's momentum round onto the one loaded sole. That sole was
        rolled onto its inner edge with 0.6 of the weight on it, and slid 5-10 mm (sim/tall, 90 and 270 deg, 3.3-3.4
        N s, seeds 1-3). This acts through the whole swing, before the foot is past."""
        if not self._sideways or self._last is None:
            return np.zeros(3)
        axis = lateral_axis(self.feet)
        body = np.asarray(state.com_m, dtype=float) - self._com_from_pelvis
        behind = float((self._last.pelvis.pos_m - body)[:2] @ axis)
        return behind * np.array([axis[0], axis[1], 0.0])

    def _touch_down(self, state: BodyState) -> None:
        sc = self.scale
        t = state.t_s
        status = self.machine.status
        swing_side = status.stance.other
        landed = self._landed(state)
        self.steps.append(
            StepRecord(
                swing=swing_side,
                step_in=self._step_in,
                recovery=self._recovery,
                lift_s=self._lift_s,
                planned_touchdown_s=self._lift_s + sc.swing_s,
                touchdown_s=t,
                start_m=self._swing_start.pos_m.copy(),
                aimed_m=self._swing_target.pos_m.copy(),
                landed_m=landed.pos_m.copy(),
            )
        )
        self.feet[swing_side] = landed
        self._recovered.landed(t)
        self.machine.touch_down(t)
        # The second step of a two-step only where the sole that stayed still cannot hold the capture point: a push
        # the first step's counterweight (or a shuffle's free foot put down) has ridden out needs no second step, and
        # the weight shift onto the landed foot then threw the body over that foot (docs/balance.md).
        two_step = self._step_in and not self._stance_holds(state, status.stance)
        if two_step and self.machine.status.steps_taken < self.settings.trigger.max_steps:
            # Sideways, second step: the foot that stepped in (or out) carries, the other steps once unloaded.
            self._step_in = False
            self._follow_up = True
            self._second_step.first_landed()
            self._other_was_up = False
            self.machine.start_step(t, swing_side)
            self._shift_max_s = max(sc.follow_up_shift_s, sc.support_hold_s + 1e-3)
            self._shift_toward(swing_side, t, self._shift_max_s)
            return
        self._step_in = False
        self._second_step.over()
        self._transfer_s = sc.ahead_transfer_s if self._kind is StepKind.AHEAD else sc.transfer_s
        self._pelvis.to(self._stance_pelvis(), t, sc.transfer_s, self._pelvis.at(t))

    def _stance_holds(self, state: BodyState, stance: Side) -> bool:
        """The ``stance`` sole alone holds the capture point (LIPM: in place, no step)."""
        held = self.recoveries.evaluate(stance, self.feet[stance], state.capture_point_m)
        return held.chosen.kind is Recovery.IN_PLACE

    def _over_target(self, state: BodyState) -> bool:
        if not isinstance(state, TippedBodyState):
            return False
        d = float(np.linalg.norm(state.other_sole_m[:2] - self._swing_target.pos_m[:2]))
        return d < self.scale.descend_within_m

    def _other_sole_up(self, state: BodyState) -> bool:
        if not isinstance(state, TippedBodyState):
            return False
        return float(state.other_sole_m[2]) > 2.0 * self.scale.early_contact_height_m

    def _base_in_the_air(self, state: BodyState, base: Side, new: Side) -> bool:
        """The IK's base would move onto a foot in the air (airborne_foot.py; not while a shuffle names it)."""
        if new is base:
            return False
        free = self.stand.shuffles is not None and self.stand.shuffles.foot_free
        return not free and self._airborne.other_up(state, self.robot.feet[new])

    def _sole_on_ground(self, state: BodyState) -> bool:
        if not isinstance(state, TippedBodyState):
            return False
        return float(state.other_sole_m[2]) < self.scale.early_contact_height_m

    def _retake_other(self, state: BodyState) -> None:
        """The loaded foot that waited for the second step: held where its sole really is (IMU-tipped estimate)."""
        if not isinstance(state, TippedBodyState) or self.support is not self.machine.status.stance:
            return
        other = self.support.other
        pos = state.other_sole_m.copy()
        pos[2] = self.feet[other].pos_m[2]
        self.feet[other] = Pose(pos, self.feet[other].rot)

    def _landed(self, state: BodyState) -> Pose:
        """Where the swing sole is at touchdown, on the ground: servos lag, so not always the target.

        Holding both feet where they really are keeps the legs from pushing the soles apart."""
        target = self._swing_target
        if not isinstance(state, TippedBodyState):
            return target
        pos = state.other_sole_m.copy()
        pos[2] = target.pos_m[2]
        return Pose(pos, target.rot)

    @staticmethod
    def _in_plan(state: BodyState, pose: Pose) -> Pose:
        if not isinstance(state, TippedBodyState):
            return pose
        return Pose(state.to_plan(pose.pos_m), state.level_rot.T @ pose.rot)

    def _protective(self, state: BodyState) -> ControllerOutput:
        """Fallen (or about to): no more steps; both feet down where they are, crouched low."""
        status = self.machine.status
        if status.phase is not _STAND:
            if status.phase is _SWING:
                self.feet[status.stance.other] = self._landed(state)
            self.machine.stand(state.t_s)
        base = self._pelvis.at(state.t_s)
        pelvis = Pose(base - np.array([0.0, 0.0, self.scale.crouch_m]), self.nominal.pelvis.rot)
        out = ControllerOutput(
            phase=Phase.DOUBLE_SUPPORT,
            support=self.support,
            support_pose=self.feet[self.support],
            swing_foot=self.feet[self.support.other],
            pelvis=pelvis,
            com_desired_m=pelvis.pos_m + self._com_from_pelvis,
            swing_foot_loaded=True,
            gesture_pelvis_gain=0.0,
        )
        self._last = out
        return out

    def _output(self, phase: Phase, swing: Pose, loaded: bool, state: BodyState) -> ControllerOutput:
        pelvis_pos = self._pelvis.at(state.t_s)
        out = ControllerOutput.trusted(
            phase=phase,
            support=self.support,
            support_pose=self.feet[self.support],
            swing_foot=swing,
            pelvis=Pose.taking(pelvis_pos, self.nominal.pelvis.rot),
            com_desired_m=pelvis_pos + self._com_from_pelvis,
            swing_foot_loaded=loaded,
        )
        return self._finish(out, state)

    def _finish(self, out: ControllerOutput, state: BodyState) -> ControllerOutput:
        """The ankle and hip strategies on top of the stance or step, and the gestures' share of the pelvis."""
        recovering = self.machine.status.phase is not _STAND
        if not recovering:
            self._sideways = False
        legs, corners, loaded_hull = self._loaded_soles()  # once: none change in here
        xi_x, xi_y = state.capture_point_m.tolist()
        depth = -distance_outside_xy(xi_x, xi_y, loaded_hull)
        quiet = 0.0 if recovering else self._quiet_share(depth)
        # The pelvis position in floats (each component by the same operations in the same order as on the array).
        ox, oy, oz = out.pelvis.pos_m.tolist()
        px, py, pz = ox, oy, oz
        pelvis_rot = out.pelvis.rot
        if self._ankle_on:
            # Only while the capture point is inside the soles: with the CoP at an edge, ankle torque tips the foot.
            inside = min(max(depth / (0.25 * self.body.sole_width_m), 0.0), 1.0)
            # Through a play of the encoders' resolution while the stance is quiet: v is differenced encoder
            # positions, and a CoM crossing one encoder step in a tick reads as a velocity spike (and the capture
            # point's depth, the gate, as a jump) that, applied at once, zigzagged the hip and ankle targets tick
            # to tick. The play narrows to none as the capture point nears the soles' edge (as the gestures'
            # sway fades) and during a step: a push's offset passes at once, as before.
            width = self._ankle_play_gain_m * quiet
            com_x, com_y, _ = state.com_m.tolist()
            self._ankle_shift = ankle_offset(
                *self._ankle_shift,
                xi_x,
                xi_y,
                com_x,
                com_y,
                self._ankle_gain,
                inside,
                self.scale.ankle_max_m,
                width,
            )
            px += self._ankle_shift[0]
            py += self._ankle_shift[1]
            tipped = self._tip_share(state, legs) if isinstance(state, TippedBodyState) else 0.0
            # A sideways two-step keeps it: the rocking edge to edge on the new stance after the second step
            # slid the soles 15 mm without it (270 deg, 1.575 N s); sagittal and diagonal early steps lose it.
            untip = self._untip_in_steps or not recovering or self._sideways
            if untip and isinstance(state, TippedBodyState) and tipped > 0.0:
                # Rolled onto the soles' edges (the IMU sees it): bring the CoM back over the middle of the
                # loaded soles in the level frame, so gravity sets the soles down flat again. Not during a step
                # (unless untip_in_steps): with early steps, pulling the CoM back over the old soles threw the
                # robot into the rebound (docs/balance.md).
                level = np.array(
                    [state.pivot_m + state.level_rot @ (np.array([c[0], c[1], 0.0]) - state.pivot_m) for c in corners]
                )
                centre = level[:, :2].mean(axis=0)
                back = tipped * self.settings.ankle.untip_gain * (centre - np.asarray(state.com_m[:2]))
                norm = float(np.linalg.norm(back))
                bound = 0.5 * self.body.sole_length_m
                if norm > bound:
                    back *= bound / norm
                px += float(back[0])
                py += float(back[1])
        last_t = self._finish_t
        alpha = min(1.0, self.body.omega_rad_s * max(state.t_s - (state.t_s if last_t is None else last_t), 0.0))
        self._finish_t = state.t_s
        hip = UPRIGHT
        if self._hip_on:  # hip_strategy.py: the trunk turned toward a fall (the hips under it hold the CoM)
            both_hull = self._both_soles_hull()[0]
            hip = self._hip.tick(
                state,
                self._com_from_pelvis,
                loaded_hull,
                both_hull,
                float(self.feet[self.support].pos_m[2]),
                legs,
                not recovering,
                depth,
                -depth if loaded_hull is both_hull else None,  # both soles loaded: the same distance
            )
        roll, pitch = hip.roll_rad, hip.pitch_rad
        px += hip.shift_x_m
        py += hip.shift_y_m
        # Sideways, while the free foot is held out: the pelvis goes down in the stance sole's tipped frame, which
        # on that sole's edge moves the CoM back inside the edge (and lowers what falls back in the rebound).
        # ... and while the second step of a sideways two-step swings (robot_idle/pipeline/control/second_step.py).
        crouch = 0.0  # standing: neither (both ask for a swing under way)
        if recovering:
            crouch = (
                self.scale.counterweight_crouch_m
                if self._counterweight_held()
                else self._second_step.crouch_m(self.machine.status.phase)
            )
        self._crouch += alpha * (crouch - self._crouch)
        pz -= self._crouch
        if (roll != 0.0 or pitch != 0.0) and math.sqrt(vectors.dot2(roll, pitch, roll, pitch)) > 1e-6:  # as numpy's
            pelvis_rot = roll_pitch(roll, pitch) @ pelvis_rot
        # Gestures' sway and weight shifts fade out near the soles' edge (IMU-tipped estimate), off in a step.
        goal = quiet
        self._gesture_gain += (
            alpha * (goal - self._gesture_gain) if goal > self._gesture_gain else goal - self._gesture_gain
        )
        # The desired CoM moves with the pelvis: com + (pelvis - pelvis before), per component.
        cx, cy, cz = out.com_desired_m.tolist()
        result = out.with_body(
            Pose.taking(np.array([px, py, pz], _FLOAT), pelvis_rot),
            np.array([cx + (px - hip.shift_x_m - ox), cy + (py - hip.shift_y_m - oy), cz + (pz - oz)], _FLOAT),
            out.gesture_pelvis_gain * self._gesture_gain,
        )
        if self.machine.status.phase is _SWING and isinstance(state, TippedBodyState):
            stance = self.feet[self.machine.status.stance]
            share = lean_share(self.machine.status.elapsed_s(state.t_s) / self.scale.swing_s, self.settings.step)
            result = stance_lean(result, self._kind, state.level_rot, stance, share)
        self._last = result
        return result

    def _tip_share(self, state: TippedBodyState, legs: int) -> float:
        """How far the body stands rolled onto the soles' edges: 0 up to ``ankle.tipped_rad`` of tilt, 1 from
        twice that; the tilt is the support sole's, and with both feet loaded the smaller of the two soles'.

        A foot set down pitched (on its heel, after a step) next to a flat, loaded one shows its own tilt
        once it is the IK's base, the body not rolled at all; and a share that switched fully on at a
        threshold sent the CoM half a sole length toward the soles' middle in one tick: the foot it came
        onto slid 6-7 mm (sim/tall, 45 deg, 3.3 N s)."""
        limit = self._ankle_tipped_rad
        if legs == 2:  # both soles loaded (_loaded_soles' count)
            other = state.other_sole_tilt_rad
            if other <= limit:  # the smaller tilt is within the limit: none (the support sole's acos unneeded)
                return 0.0
            tilt = min(state.sole_tilt_rad, other)
        else:
            tilt = state.sole_tilt_rad
        return min(max((tilt - limit) / max(limit, 1e-6), 0.0), 1.0)

    def _quiet_share(self, depth_m: float) -> float:
        """1 while the capture point is deep inside the loaded soles (0.35 sole width), 0 within 0.1 of their edge."""
        w = self.body.sole_width_m
        return min(max((depth_m - 0.1 * w) / (0.25 * w), 0.0), 1.0)

    def quiet(self, t_s: float) -> bool:
        """Standing settled (the capture point still for the settle time), no settling shuffle under way (its weight
        shift moves the pelvis by centimetres), no fall seen: another controller may take the feet."""
        shuffles = self.stand.shuffles
        shuffling = shuffles is not None and shuffles.phase is not ShufflePhase.QUIET
        return self.fall_detected_s is None and not shuffling and self.machine.settled(t_s)

    def step_records(self) -> list[dict[str, object]]:
        return [s.as_dict() for s in self.steps]

    def report(self) -> dict[str, object]:
        return {
            "steps": len(self.steps),
            "step_records": self.step_records(),
            **self.recoveries.report(),
            "fall_detected_s": self.fall_detected_s,
            "fall_reason": self.fall_reason,
            "protective_pose": self.fall_detected_s is not None,
        }

    def reset_time(self, t_s: float) -> None:
        self.machine.reset(t_s)
        p = self._pelvis.at(t_s)
        self._pelvis.to(p, t_s, 1e-3, p)

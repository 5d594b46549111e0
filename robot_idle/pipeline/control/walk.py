"""Walking as controlled falling: the gait state machine on the capture point (DCM walking).

Same role as StandController (``cycle(state, dt) -> ControllerOutput``). With a zero velocity command it
*is* a StandController (the alive stance, settling shuffles included). A command starts the gait:

- a pendulum model (LIPM, omega = sqrt(g / z0) of this robot) carries the centre of mass; its centre of
  pressure follows the DCM plan over the planned footholds (footsteps.py), p = p_ref + K (xi - xi_ref), held
  inside the sole(s) that are down. The pelvis follows the model's centre of mass (position servos make the
  body follow it), so the real centre of pressure goes where the model's does;
- every step: DOUBLE SUPPORT (weight moving onto the stance foot) -> SWING (swing.py's lift-carry-set-down
  path, led ahead of the clock by the servo lag) -> touchdown (the foot is recorded where the encoders put
  it) -> DOUBLE SUPPORT -> the landed foot becomes the stance foot. A loaded foot never moves: the IK's base
  is the stance foot, the other is held where it stands until its swing begins;
- each foothold comes from the command (step size and steering), moved by the measured capture point's
  predicted miss at touchdown (measured state vs the model, re-aimed through the first part of the swing),
  and the model's capture point is pulled toward the measured one at every step;
- a zero command plans a closing step beside the stance foot, then the capture point comes to rest midway
  between the feet and the StandController takes over again.

The gait's modes and their transitions are gait_mode.py; a sideways push past the stance sole's outer edge is its
CATCH and CAUGHT modes (walk_catch_mode.py).

Step period and lengths scale with the robot (1/omega, hip height, sole size); moods scale them again
(WalkStyle, from the mood files).
"""

from __future__ import annotations

import collections
import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from robot_idle.geometry.pose import Pose
from robot_idle.geometry.side import Side
from robot_idle.pipeline.control.backward_lead import lead_share, led_backward_goal
from robot_idle.pipeline.control.body_scale import BodyScale
from robot_idle.pipeline.control.footsteps import (
    StepLimits,
    WalkCommand,
    clip_step,
    dcm_plan,
    halfway_yaw,
    next_footstep,
    side_sign,
    yaw_matrix,
    yaw_of,
)
from robot_idle.pipeline.control.gait_mode import CATCH_MODES, GaitMode, GaitStatus
from robot_idle.pipeline.control.landing_overshoot import LandingOvershoot, forward_landing_share
from robot_idle.pipeline.control.landing_pitch import descent_share, landing_pitch_rad, pitched_down
from robot_idle.pipeline.control.load_sag import stiffness_ratio
from robot_idle.pipeline.control.nominal import NominalBody, standing_on
from robot_idle.pipeline.control.output import ControllerOutput, Phase
from robot_idle.pipeline.control.pendulum import natural_frequency
from robot_idle.pipeline.control.settle_shuffle import ShuffleSource
from robot_idle.pipeline.control.stance_yaw_hold import StanceYawHold
from robot_idle.pipeline.control.stand import StandController, StandSettings
from robot_idle.pipeline.control.support import convex_hull, nearest_on, sole_corners
from robot_idle.pipeline.control.swing import swing_pose
from robot_idle.pipeline.control.tipped_state import TippedBodyState, level_rotation
from robot_idle.pipeline.control.walk_catch import CatchScale, SideCatch
from robot_idle.pipeline.control.walk_catch_mode import after_catch, catch_begins, catch_tick
from robot_idle.pipeline.control.walk_settings import WalkLengths, WalkSettings
from robot_idle.pipeline.estimate import BodyState
from robot_idle.robot.model import RobotModel

CommandSource = Callable[[float], WalkCommand]


@dataclass(frozen=True)
class WalkStyle:
    """How a mood walks, as factors on the robot's own gait (1 = the robot's default)."""

    period_scale: float = 1.0  # > 1: slower cadence
    length_scale: float = 1.0  # < 1: shorter steps (a lower speed limit)
    lift_scale: float = 1.0  # < 1: feet closer to the ground
    pelvis_drop_leg_fraction: float = 0.0  # > 0: walks lower, knees more bent

    def kept(self, keep: float) -> WalkStyle:
        """The style with what asks more of the leg servos than the robot's own gait kept to ``keep`` (0 .. 1): a
        slower cadence (longer steps at the speed), a lower swing, a lower pelvis (more bent knees). A quicker
        cadence, a higher lift and shorter steps ask no more and stay whole."""
        if keep >= 1.0:
            return self
        keep = max(keep, 0.0)
        return WalkStyle(
            period_scale=min(self.period_scale, 1.0 + (self.period_scale - 1.0) * keep),
            length_scale=self.length_scale,
            lift_scale=max(self.lift_scale, 1.0 + (self.lift_scale - 1.0) * keep),
            pelvis_drop_leg_fraction=self.pelvis_drop_leg_fraction * keep,
        )


@dataclass(frozen=True)
class _StyleFigures:
    """The gait's figures for one walking style (WalkController._figures)."""

    style: WalkStyle
    limits: StepLimits
    max_speed_m_s: float
    rest_period_s: float
    gait_range: tuple[float, float, float, float]


def _same_pose(a: Pose, b: Pose) -> bool:
    return a is b or (np.array_equal(a.pos_m, b.pos_m) and np.array_equal(a.rot, b.rot))


def _turn_rate(limits: StepLimits, rest_period_s: float) -> float:
    """The fastest turn: the widest turning step opens the feet over two steps at the rest period."""
    return 0.5 * limits.max_yaw_rad / rest_period_s


def _side_speed(limits: StepLimits, half_width_m: float, rest_period_s: float) -> float:
    """Sideways speed at the widest side step: the leading foot opens it over one period at rest, the other closes
    over the next."""
    return 0.5 * (limits.max_width_m - 2.0 * half_width_m) / rest_period_s


class WalkController:
    """``cycle(state, dt) -> ControllerOutput``: stand when told to stand, walk when told to walk."""

    detects_falls = False  # no early fall detection of its own while walking: the IMU tilt guard stops a fall

    def fall_detected(self) -> tuple[float, str] | None:
        return None

    def __init__(
        self,
        robot: RobotModel,
        nominal: NominalBody,
        command: CommandSource,
        settings: WalkSettings | None = None,
        stand: StandSettings | None = None,
        shuffle_source: ShuffleSource | None = None,
        style: Callable[[], WalkStyle] | None = None,
    ) -> None:
        self.robot = robot
        self.nominal = nominal
        self._measured_range = robot.description.walk_range  # read each tick; the description is frozen
        self.command_source = command
        self.settings = settings or WalkSettings()
        self._stand_settings = stand or StandSettings()
        self._shuffle_source = shuffle_source
        self._style = style or WalkStyle
        self._style_figures: _StyleFigures | None = None
        # The DCM preview and the support polygon of the last tick, with what they were made from (plan_cops,
        # _support_polygon).
        self._preview: tuple[tuple[object, ...], Pose, Pose, tuple[list[np.ndarray], np.ndarray]] | None = None
        self._polygon: tuple[Pose, Pose, tuple[bool, Side], np.ndarray] | None = None
        self._planned: tuple[tuple[object, ...], Pose, Pose, Pose] | None = None  # _planned_step's
        self._body = BodyScale.of(robot, nominal)  # the quiet stance's lengths scale from it
        self.hip_height_m = float(nominal.pelvis.pos_m[2])
        # The margins and bands in metres, from this robot's hip height.
        self.lengths = WalkLengths.of(self.settings, self.hip_height_m)
        m = self.lengths.cop_margin_m
        self._shrunk_soles = {
            side: dataclasses.replace(
                foot, length_m=max(foot.length_m - 2 * m, 0.004), width_m=max(foot.width_m - 2 * m, 0.004)
            )
            for side, foot in robot.feet.items()
        }
        self.stand = StandController(
            nominal, self._body, self._stand_settings, soles=robot.feet, shuffle_source=shuffle_source
        )
        self.feet: dict[Side, Pose] = dict(nominal.feet)
        # Where each foot was aimed when it landed (``feet`` is where it landed): the next step is planned from
        # the aim, so a foot the lagging servos set down long or short does not carry its error into the pace.
        self._aimed: dict[Side, Pose] = dict(nominal.feet)
        self.support = Side.LEFT
        self.status = GaitStatus(GaitMode.STAND, Side.LEFT, 0.0, 0)
        self.steps_taken = 0
        # The robot's own scales.
        self.z0_m = float(nominal.com_m[2] - nominal.feet[Side.LEFT].pos_m[2])
        self.omega = natural_frequency(self.z0_m)
        # (leg servo speed / omega / lift_reference_speed_omega)^2, at most 1: how fast the slowest leg servo is for
        # this robot's pendulum (1: fast enough for the full swing); the IK caps every joint of the swinging leg.
        reference = self.settings.lift_reference_speed_omega
        self._leg_speed_ratio = self._body.leg_speed_rad_s / self.omega / reference  # over what the full swing wants
        self._leg_speed_share = min(1.0, self._leg_speed_ratio**2)
        # The walking range's share for leg servos soft against the pendulum (1 for stiff ones).
        self._soft_servos = (
            min(1.0, stiffness_ratio(robot, self._body) / self.settings.load_sag_stiffness_off)
            ** self.settings.range_soft_servo_power
        )
        # How much of the mood's demanding factors the gait keeps (WalkStyle.kept): all of them below the forward
        # swing shape, none in it (pace_share > 0) nor on legs slow for their pendulum (_leg_speed_share < 1), where
        # the robot's own gait has its leg servos at their speed and torque limits. Measured (docs/walking.md, "Moods
        # at pace"): on sim/default tired and bored fell at 0.2 m/s with their slower cadence, lower swing and lower
        # pelvis, and walked with them gone; kept in part over the shape's blend they fell too (tired at 0.18 m/s, 3
        # of 3). On sim/tall tired fell at 0.1 m/s with them and walked without. It glides over one step of the
        # robot's own rest period (_follow_pace), so the period too changes within a step, continuously. Set once
        # the command is (below).
        self.half_width_m = 0.5 * float(abs(nominal.feet[Side.LEFT].pos_m[1] - nominal.feet[Side.RIGHT].pos_m[1]))
        self._pelvis_from_com = nominal.pelvis.pos_m - nominal.com_m
        self._pelvis_height = float(nominal.pelvis.pos_m[2])
        # The pendulum model (ground plane: centre of mass position and velocity) and the gait's command (rate
        # limited). Public, with the swing's target / goal / landed flag below: the gait's CATCH and CAUGHT modes
        # (walk_catch_mode.py) read and write them.
        self.model_x_m = nominal.com_m[:2].copy()
        self.model_v_m_s = np.zeros(2)
        self._bias = np.zeros(2)
        self.command = WalkCommand()
        self._style_keep = self._keep_target()
        self._t_last: float | None = None
        self._history: collections.deque[tuple[float, np.ndarray]] = collections.deque()
        self._deviation = np.zeros(2)
        self._com_feedback_share = 1.0
        # World up in the plan frame where the ground lies (the soles are recorded flat on it): level ground until
        # the IMU sees both soles lying tilted together (_follow_ground).
        self._ground_up = np.array([0.0, 0.0, 1.0])
        # The heading hold (_steered): the commanded heading (the integral of the command's turn), the planned one
        # (the integral of the turn the footsteps are planned for) and the soles' heading slip at the walk's start.
        self._heading_cmd = 0.0
        self._heading_plan = 0.0
        self._slip_at_start = 0.0
        s = self.settings  # the forward landings' learnt overshoot past their aim (landing_overshoot.py)
        self._overshoot = LandingOvershoot(
            s.landing_overshoot_gain,
            s.max_landing_overshoot_leg_fraction * self.hip_height_m,
            s.landing_overshoot_share,
        )
        self._turn_planned = 0.0
        # The stance sole's yaw held by its hip (stance_yaw_hold.py): on legs slow for their pendulum, walking forward.
        self._yaw_hold_gain_per_s = s.slow_leg_stance_yaw_hold_gain_omega * self.omega
        self._yaw_hold = StanceYawHold(s.stance_yaw_hold_leak_omega / self.omega, s.max_stance_yaw_hold_rad)

        self._swing_start: Pose = nominal.feet[Side.RIGHT]
        self.swing_target: Pose = nominal.feet[Side.RIGHT]  # where this step's swing foot is aimed, plan frame
        self._swing_planned: Pose = nominal.feet[Side.RIGHT]
        self.swing_landed = False  # this step's swing foot is down (touch_down)
        self._lifted = False  # the swing foot has left the ground this step
        self._held_s = 0.0  # how long this step's lift-off has been held back (_hold_lift)
        self.lift_held_s = 0.0  # and all steps' (benchmarks: an unpushed walk never holds)
        self._raw = WalkCommand()  # the command as given, before the rate limit
        self.cop_m = nominal.com_m[:2].copy()
        self.xi_ref_m = nominal.com_m[:2].copy()
        self.trace: list[tuple[float, str, np.ndarray, float]] = []  # (t, side, landed pos, yaw): touchdowns
        sole_w = max(f.width_m for f in robot.feet.values())
        self.swing_goal: Pose = nominal.feet[Side.RIGHT]  # the free foot's last goal, plan frame
        self.catch = SideCatch(
            self.settings.catch, CatchScale.of(self.settings.catch, self.hip_height_m, sole_w, self.omega)
        )

    @property
    def landing_overshoot(self) -> LandingOvershoot:
        """The forward landings' learnt overshoot past their aim (landing_overshoot.py), read-only for observers."""
        return self._overshoot

    def _slow_forward(self) -> bool:
        """Walking forward on legs slow for their pendulum: the landings' overshoot is learnt and led (on fast legs,
        sim/default's, taking out its 19 mm at 0.3 m/s fell at 5.4 s)."""
        return self.command.vx_m_s > 0.0 and self._leg_speed_share < 1.0

    # -- the robot's gait numbers ------------------------------------------------------------------
    def period_s(self, cmd: WalkCommand | None = None) -> float:
        """The step period walking ``cmd`` (default: the command the gait walks), in the style the gait walks."""
        return self._period_s(cmd or self.command, self.pace_style())

    def _period_s(self, cmd: WalkCommand, style: WalkStyle) -> float:
        return self._period_at(cmd.vx_m_s, self.max_speed_m_s(), style)

    def _period_at(self, vx_m_s: float, max_speed_m_s: float, style: WalkStyle) -> float:
        s = self.settings
        share = min(1.0, abs(vx_m_s) / max(max_speed_m_s, 1e-6))
        periods = s.step_period_omega + share * (s.fast_period_omega - s.step_period_omega)
        return style.period_scale * periods / self.omega

    def _rest_period_s(self) -> float:
        """The mood's own period at rest: the backward, sideways and turning limits are the mood's, like its top
        speed, whatever the gait keeps of its cadence at a pace."""
        return self._figures().rest_period_s

    def pace_style(self) -> WalkStyle:
        """The mood's walking style as the gait walks it at its pace (WalkStyle.kept, ``_style_keep``)."""
        return self._style().kept(self._style_keep)

    def _keep_target(self) -> float:
        return 1.0 if self.pace_share() <= 0.0 and self._leg_speed_share >= 1.0 else 0.0

    def _follow_pace(self, dt_s: float) -> None:
        # Over the robot's own rest period: the glide's pace must not hang on the style it glides.
        rate = dt_s * self.omega / self.settings.step_period_omega
        self._style_keep += min(max(self._keep_target() - self._style_keep, -rate), rate)

    def pace_share(self) -> float:
        """How far into the forward speed range the gait is (0 at rest and walking backward, 1 at the top). The
        swing's shape goes with it: at rest a smootherstep over part of the swing after a quarter step in double
        support; at the top, where the leg servos' speed is the limit, a cruise over nearly all of a longer swing,
        led further ahead of the lagging servos.

        Measured against the robot's own top speed, not the mood's: over a swing the foot travels two steps in
        the swing's share of the period, so its speed goes with the walking speed whatever the mood's cadence
        and step length; a slow mood's lower, shorter steps walked at its own top speed do not need the shape
        (and fall with it: their low swing catches the floor)."""
        s = self.settings
        return min(1.0, max(0.0, (self._range_share() - s.pace_start_share) / (s.pace_full_share - s.pace_start_share)))

    def _range_share(self) -> float:
        """The forward command as a share of the robot's own top speed (the longest step at the fast period)."""
        s = self.settings
        top = s.max_forward_leg_fraction * self.hip_height_m / (s.fast_period_omega / self.omega)
        return max(self.command.vx_m_s, 0.0) / max(top, 1e-6)

    def top_share(self) -> float:
        """How far the gait is from the forward shape's full blend (pace_full_share) to the robot's top speed
        (0 .. 1). The swing foot's speed at its landing grows with the step: near the top the carry ends earlier
        (top_carry_end_fraction) and the path leads further (top_servo_lead_s), the leg servos at their speed
        cap through more of the swing (measured on sim/default at 0.3 m/s: a foot carried on to 95 % of the
        swing landed moving forward at 0.3-0.5 m/s, braked by the ground, and slid 2-3 mm at its impact)."""
        s = self.settings
        return min(1.0, max(0.0, (self._range_share() - s.pace_full_share) / (1.0 - s.pace_full_share)))

    def double_support_s(self) -> float:
        s, pace = self.settings, self.pace_share()
        return (s.double_support_fraction + pace * (s.fast_double_support_fraction - s.double_support_fraction)) * (
            self.period_s()
        )

    def lift_m(self) -> float:
        """Swing clearance: a share of the hip height, less for legs whose servos are slow for their pendulum
        (the foot must get up and down within a fraction of 1/omega; how far a servo turns in that time
        goes with its speed over omega, and the foot's acceleration with its square)."""
        return self.settings.lift_leg_fraction * self.hip_height_m * self._leg_speed_share

    def trunk_lean_rad(self) -> float:
        """Forward pitch of the pelvis goal walking forward: slow_leg_trunk_lean_rad x its share of the speed range
        (0 below slow_leg_lean_start_share of the robot's top speed, 1 from pace_full_share on) x how far its leg
        servos fall short of the speed their pendulum asks for (1 - _leg_speed_share; 0 for legs fast enough, so
        such a robot walks upright at every speed).

        It starts below the forward swing shape (pace_share, from half the top speed): on sim/tall at 0.2 m/s (0.49
        of its range) with the long landings taken out (landing_overshoot.py) but no lean, 1 of 12 seeds walked
        20 s (the others fell back at 4.5-18 s); leaning from 0.2 of the range, 12 of 12 (0.225-0.229 m/s, slip
        1.7-3.4 mm). Starting at 0.3 or 0.4 of the range it also walked there but 0.25 m/s fell on 2 / 3 of 12
        seeds in its speed-up (from 0.2: 1 of 12, as with the lean from half the range).

        Legs slow for their pendulum swing late and low: on sim/tall (leg servos 0.58 omega, the reference 0.74)
        at 0.25 m/s the trunk pitched back a little more each step (2 to 12 degrees over 2 s), the body fell
        behind the model and stalled behind the front foot's heel (4.2-7.0 s, 12 seeds). Leaning the trunk forward puts the
        centre of mass ahead over the stance foot; the stance hips hold the upper body's weight moment (they
        stay below 80 % of stall there). On sim/default (servos at the reference: no lean) a lean of 0.03 rad either
        way at 0.3 m/s made 3 of 8 seeds fall (1 of 12 upright): its hip pitch servos are at stall in a third of
        the ticks already."""
        s = self.settings
        lean_share = (self._range_share() - s.slow_leg_lean_start_share) / (
            s.pace_full_share - s.slow_leg_lean_start_share
        )
        return s.slow_leg_trunk_lean_rad * min(1.0, max(0.0, lean_share)) * (1.0 - self._leg_speed_share)

    def landing_toe_down_rad(self) -> float:
        """The swing sole's toe-down lead at touchdown walking forward (landing_pitch.py; 0 on legs fast enough)."""
        return landing_pitch_rad(self.settings.slow_leg_landing_pitch_rad, self.pace_share(), self._leg_speed_share)

    def limits(self) -> StepLimits:
        return self._figures().limits

    def _figures(self) -> _StyleFigures:
        """What the mood's style sets of the gait (its step limits, top speed, rest period, walking range), worked out
        once per style: the mood's factors hold between its blends, and the tick asks for these many times."""
        style = self._style()
        figures = self._style_figures
        # By value when not the same object: a controller given no style source makes a new default one each ask.
        if figures is None or (figures.style is not style and figures.style != style):
            figures = self._style_figures = self._work_out(style)
        return figures

    def _work_out(self, style: WalkStyle) -> _StyleFigures:
        s = self.settings
        foot_w = max(f.width_m for f in self.robot.feet.values())
        leg = self.hip_height_m * style.length_scale
        limits = StepLimits(
            max_forward_m=s.max_forward_leg_fraction * leg,
            max_backward_m=s.max_backward_leg_fraction * leg,
            min_width_m=foot_w + self.lengths.width_margin_m,
            max_width_m=2.0 * self.half_width_m + s.max_extra_width_leg_fraction * leg,
            max_yaw_rad=s.max_yaw_rad,
        )
        # Forward speed at the longest step and the fastest cadence.
        max_speed = (
            s.max_forward_leg_fraction
            * self.hip_height_m
            * style.length_scale
            / (style.period_scale * s.fast_period_omega / self.omega)
        )
        rest_period = self._period_at(0.0, max_speed, style)
        return _StyleFigures(
            style, limits, max_speed, rest_period, self._gait_range_of(style, limits, max_speed, rest_period)
        )

    def max_speed_m_s(self) -> float:
        """Forward speed at the longest step and the fastest cadence."""
        return self._figures().max_speed_m_s

    @property
    def asked(self) -> WalkCommand:
        """The command as last asked of the gait, clipped to its walking range (before the rate limits)."""
        return self._raw

    def within_range(self, command: WalkCommand) -> WalkCommand:
        """What the gait would walk of ``command``: clipped to the walking range."""
        return command.clipped(*self.walking_range(), walk_power=self.settings.range_walk_power)

    def walking_range(self) -> tuple[float, float, float, float]:
        """The command's limits (forward, backward, sideways m/s, turning rad/s): the gait's own range (gait_range),
        each no more than the robot's measured one where its description has it (``walk_range``)."""
        ranges = self.gait_range()
        measured = self._measured_range
        if measured is None:
            return ranges
        return (
            min(ranges[0], measured.forward_m_s),
            min(ranges[1], measured.backward_m_s),
            min(ranges[2], measured.sideways_m_s),
            min(ranges[3], measured.turn_rad_s),
        )

    def gait_range(self) -> tuple[float, float, float, float]:
        """The range the gait works out for this robot and mood: shares of what the step limits give at the mood's
        own cadence (WalkSettings ``range_*``; measured in docs/walking.md, "The walking range")."""
        return self._figures().gait_range

    def _gait_range_of(
        self, style: WalkStyle, lim: StepLimits, max_speed_m_s: float, rest_period_s: float
    ) -> tuple[float, float, float, float]:
        s = self.settings
        # The mood's top speed is its own longest step at its own cadence, whatever the cadence at that pace.
        t_ref = self._period_at(max_speed_m_s, max_speed_m_s, style)
        # Legs slow for the swing swing late, the more so the longer the step (sim/tall fell at 0.283 m/s forward
        # and 0.193 backward with their speed ratio to the first power, where 0.25 and 0.15 walk). The swing is the
        # one the gait keeps at its top (WalkStyle.kept): a quicker cadence or a higher lift asks the legs for more
        # speed (nervous on sim/default fell at 0.298 m/s, 3 of 3; alert at 0.26, curious at 0.265).
        top = style.kept(0.0)
        legs = self._leg_speed_ratio
        # The lift squared: with it to the first power alert (lift 1.1) fell at 0.246 m/s on sim/default.
        mood = top.period_scale / top.lift_scale**2
        slow_legs = min(1.0, legs * mood) ** s.range_slow_leg_power
        # Sideways the robot's own legs set the range; a mood's quicker or higher swing takes from it as forward
        # (nervous on sim/default fell sideways at 0.104 m/s, 1 of 3).
        quick_mood = (min(1.0, legs * mood) / min(1.0, legs)) ** s.range_slow_leg_power
        ranges = (
            s.range_forward_share * slow_legs * lim.max_forward_m / t_ref,
            s.range_backward_share * slow_legs * lim.max_backward_m / rest_period_s,
            s.range_side_share * quick_mood * _side_speed(lim, self.half_width_m, rest_period_s),
            s.range_turn_share * _turn_rate(lim, rest_period_s),
        )
        if self._soft_servos >= 1.0:
            return ranges
        # Servos soft for the body walk slower even with their sag taken out (load_sag.py).
        return (
            ranges[0] * self._soft_servos,
            ranges[1] * self._soft_servos,
            ranges[2] * self._soft_servos,
            ranges[3] * self._soft_servos,
        )

    def speed_up_rate_m_s2(self) -> float:
        """How fast the forward or backward walking speed may grow: a share of omega^2 times half the sole's
        length, the acceleration the pendulum gets with its centre of pressure at the sole's edge (2.1 m/s^2 on
        sim/default, 1.9 on sim/tall). The body gains speed through a centre of pressure behind it, followed a
        servo lag late; gained faster than that, it falls behind the plan while the steps grow, the stance foot
        rolls onto its heel and slides (sim/default at 0.3 m/s with the 0.6 m/s^2 ramp: the trunk 14 degrees
        back at the end of the ramp, the next stance foot sliding 16 mm; docs/walking.md)."""
        half_sole = 0.5 * min(f.length_m for f in self.robot.feet.values())
        return self.settings.speed_up_sole_share * self.omega * self.omega * half_sole

    def _limited_command(self, t_s: float) -> WalkCommand:
        raw = self.within_range(self.command_source(t_s))
        dt = 0.0 if self._t_last is None else max(0.0, t_s - self._t_last)
        self._t_last = t_s
        a, w = self.settings.speed_command_rate_m_s2 * dt, self.settings.turn_command_rate_rad_s2 * dt
        up = min(a, self.speed_up_rate_m_s2() * dt)

        def toward(cur: float, goal: float, rate: float) -> float:
            return cur + min(max(goal - cur, -rate), rate)

        def along(cur: float, goal: float) -> float:
            # Gaining speed along the soles is slower than losing it (speed_up_rate_m_s2): a stop is a closing
            # step, not a push through the centre of pressure.
            return toward(cur, goal, up if goal * cur >= 0.0 and abs(goal) > abs(cur) else a)

        c = self.command
        self.command = WalkCommand(
            along(c.vx_m_s, raw.vx_m_s), toward(c.vy_m_s, raw.vy_m_s, a), toward(c.wz_rad_s, raw.wz_rad_s, w)
        )
        if raw.is_zero and self.command.is_zero:
            self.command = WalkCommand()
        self._raw = raw
        return raw

    # -- geometry ------------------------------------------------------------------------------------
    def mid(self) -> np.ndarray:
        """The midpoint of the two feet on the ground plane."""
        return 0.5 * (self.feet[Side.LEFT].pos_m[:2] + self.feet[Side.RIGHT].pos_m[:2])

    def feet_yaw(self) -> float:
        """The heading halfway between the two feet's (rad)."""
        return halfway_yaw(self.feet[Side.LEFT], self.feet[Side.RIGHT])

    def plan_cops(self, stance: Side, target: Pose, period: float) -> tuple[list[np.ndarray], np.ndarray]:
        """The DCM plan's centres of pressure (the stance foot, ``target``, then the previewed footsteps of the
        command) and its terminal capture point; with no command, just the stance foot and ``target`` (terminal: their midpoint).

        The preview is kept while its inputs hold (most ticks of a step: the same feet, aim, command and period)."""
        sole = self.feet[stance]
        resting = self.command.is_zero  # the command's, not the steered one's (a turn held to nothing still previews)
        cmd = WalkCommand() if resting else self._steered(self.command)
        lim = self.limits()
        key = (stance, resting, lim, cmd, period)
        kept = self._preview
        if kept is not None and kept[0] == key and kept[1] is sole and _same_pose(kept[2], target):
            return kept[3]
        cops = [sole.pos_m[:2], target.pos_m[:2]]
        if resting:
            plan = (cops, 0.5 * (cops[0] + cops[1]))
        else:
            prev, side, pose = sole, stance.other, target
            for _ in range(self.settings.preview_steps):
                nxt = next_footstep(pose, side, cmd, period, self.half_width_m, lim)
                prev, pose, side = pose, nxt, side.other
                cops.append(nxt.pos_m[:2])
            plan = (cops, 0.5 * (prev.pos_m[:2] + pose.pos_m[:2]))
        self._preview = (key, sole, target, plan)
        return plan

    def _support_polygon(self, both: bool, stance: Side) -> np.ndarray:
        """The soles' hull (counter-clockwise, convex_hull's), each sole shrunk by the CoP margin: kept while the feet
        stand where they are."""
        left, right = self.feet[Side.LEFT], self.feet[Side.RIGHT]
        kept = self._polygon
        if kept is not None and kept[0] is left and kept[1] is right and kept[2] == (both, stance):
            return kept[3]
        sides = list(Side) if both else [stance]
        # Left writable, as support.py's cached hulls: the compiled distance takes writable arrays only.
        hull = convex_hull(np.vstack([sole_corners(self.feet[side], self._shrunk_soles[side]) for side in sides]))
        self._polygon = (left, right, (both, stance), hull)
        return hull

    # -- the tick ------------------------------------------------------------------------------------
    def initial_support(self) -> tuple[Side, Pose]:
        return self.stand.initial_support()

    @property
    def mode(self) -> GaitMode:
        return self.status.mode

    @property
    def walking(self) -> bool:
        """Stepping (not stood on its stance): the legs' load offset is for walking only (load_sag.py)."""
        return self.status.mode is not GaitMode.STAND

    def cycle(self, state: BodyState | None, dt_s: float) -> ControllerOutput:
        if state is None:
            return self.stand.cycle(state, dt_s)
        t = state.t_s
        raw = self._limited_command(t)
        self._follow_pace(dt_s)
        st = self.status
        if st.mode is GaitMode.STAND:
            out = self.stand.cycle(state, dt_s)
            self.support = out.support
            if (raw.is_zero and self.command.is_zero) or not out.swing_foot_loaded:
                return out
            # Start walking from where the stance controller holds the body.
            self.feet = dict(self.stand.feet)
            self._aimed = dict(self.feet)
            self.model_x_m = out.com_desired_m[:2].copy()
            self.model_v_m_s = np.zeros(2)
            self._bias = np.zeros(2)
            self._history.clear()
            self._heading_cmd = self._heading_plan = 0.0
            self._slip_at_start = state.heading_slip_rad

            stance = self._first_stance(raw, state)
            self.status = GaitStatus(GaitMode.START, stance, t, 0)
            self.swing_target = self.feet[stance.other]
        self._hold_heading(state, dt_s)
        return self._walk(state, dt_s, t)

    def _first_stance(self, raw: WalkCommand, state: BodyState) -> Side:
        # The foot leading a side step or turn swings first; otherwise the one carrying less weight.
        if abs(raw.vy_m_s) > 1e-4:
            return Side.RIGHT if raw.vy_m_s > 0 else Side.LEFT
        if abs(raw.wz_rad_s) > 1e-4:
            return Side.RIGHT if raw.wz_rad_s > 0 else Side.LEFT
        offset = float(state.com_m[1] - self.mid()[1])
        return Side.LEFT if offset >= 0 else Side.RIGHT

    def _walk(self, state: BodyState, dt_s: float, t: float) -> ControllerOutput:
        s = self.settings
        st = self.status
        period = self.period_s()
        omega = self.omega
        xi_meas = np.asarray(state.capture_point_m, dtype=float)[:2]
        # The body follows the model a servo lag late: compare the measurement with the model as it was then.
        xi_then = self._model_then(t)
        k_bias = min(1.0, dt_s / s.bias_time_constant_s)
        self._bias += k_bias * ((xi_meas - xi_then) - self._bias)
        deviation = xi_meas - xi_then - self._bias
        # The body follows the model late and with less sway (servo compliance): only a miss beyond
        # what a normal step shows is taken as a disturbance.
        heading = yaw_matrix(self.feet_yaw())[:2, :2]
        local = heading.T @ deviation
        band = np.array(self.lengths.deadband_m)
        local = np.sign(local) * np.maximum(0.0, np.abs(local) - band)
        deviation = heading @ local
        self._deviation = deviation
        elapsed = t - st.step_start_s
        pace = self.pace_share()
        ds = self.double_support_s()
        both_down = True
        held = False
        swing_out: Pose | None = None

        if st.mode is GaitMode.STEP and self._lifted and catch_begins(self, state):
            st = self.status
        if st.mode is GaitMode.START:
            # Both feet down; the capture point moves onto the first stance foot before its first step.
            target = next_footstep(
                self.feet[st.stance], st.stance, self._steered(self.command), period, self.half_width_m, self.limits()
            )
            cops, terminal = self.plan_cops(st.stance, target, period)
            plan = dcm_plan([self.mid(), *cops], terminal, period - elapsed, period, omega)
            if elapsed >= period:
                self._begin_step(st.stance, st.step_start_s + period, state)
                return self._walk(state, dt_s, t)
        elif st.mode is GaitMode.STOP:
            mid = self.mid()
            plan = dcm_plan([mid], mid, 0.0, period, omega)
            xi_model = self.model_x_m + self.model_v_m_s / omega
            settled = elapsed >= s.stop_settle_s and float(np.linalg.norm(xi_model - mid)) < 0.004
            if not self.command.is_zero:
                self._begin_step(self._stance_after_stop(), t, state)
                return self._walk(state, dt_s, t)
            if settled:
                return self._to_stand(state, dt_s)
        elif st.mode is GaitMode.CAUGHT:
            mid = self.mid()
            plan = dcm_plan([mid], mid, 0.0, period, omega)
            then = after_catch(self, state, dt_s, xi_meas)
            if then is GaitMode.START:
                return self._walk(state, dt_s, t)
            if then is GaitMode.STAND:
                return self._to_stand(state, dt_s)
        elif st.mode is GaitMode.CATCH:
            caught = catch_tick(self, state, dt_s, deviation, xi_meas)
            if caught is None:  # the foot is down: CAUGHT
                return self._walk(state, dt_s, t)
            swing_out, plan = caught
            held, both_down = True, False
        else:
            stance, swing = st.stance, st.stance.other
            swing_time = period - ds
            lift_at = 0.5 * ds
            held = not self._lifted and self._hold_lift(swing, elapsed, lift_at, xi_meas, dt_s)
            if held:
                elapsed = t - self.status.step_start_s
            fraction = (elapsed - lift_at) / swing_time
            if fraction >= 0.0 and not self._lifted:
                self._lifted = True
                if self._backward():
                    self._rear_as_measured(swing, state)
            if 0.0 <= fraction <= s.retarget_until_fraction and not self.swing_landed:
                self.aim(stance, period, elapsed, deviation, xi_meas)
            cops, terminal = self.plan_cops(stance, self.swing_target, period)
            plan = dcm_plan(cops, terminal, period - elapsed, period, omega)
            if fraction >= 1.0 and not self.swing_landed:
                self.touch_down(swing, state, t)
            if elapsed >= period:
                self._boundary(state, t)
                return self._walk(state, dt_s, t)
            if 0.0 <= fraction < 1.0 and not self.swing_landed:
                both_down = False
                style = self.pace_style()
                top = self.top_share()
                servo_lead = s.servo_lead_s + pace * (s.fast_servo_lead_s - s.servo_lead_s)
                servo_lead += top * (s.top_servo_lead_s - s.fast_servo_lead_s)
                carry_end = s.carry_end_fraction + pace * (s.fast_carry_end_fraction - s.carry_end_fraction)
                carry_end += top * (s.top_carry_end_fraction - s.fast_carry_end_fraction)
                lead = min(1.0, fraction + servo_lead / swing_time)
                lift = self.lift_m() * style.lift_scale
                pose = swing_pose(
                    self._swing_start,
                    self._overshoot.goal(self._backward_led(self.swing_target), self._slow_forward()),
                    lead,
                    lift,
                    self.lengths.touchdown_depth_m,
                    carry=(
                        s.carry_start_fraction + pace * (s.fast_carry_start_fraction - s.carry_start_fraction),
                        carry_end,
                    ),
                    lift=(
                        s.rise_end_fraction,
                        s.backward_fall_start_fraction if self._backward() else s.fall_start_fraction,
                    ),
                    carry_ramp=s.carry_ramp_fraction,
                    cruise_share=pace,
                )
                # On legs slow for their pendulum the sole comes down toe up: led toe down (landing_pitch.py).
                fall_start = s.backward_fall_start_fraction if self._backward() else s.fall_start_fraction
                swing_out = pitched_down(pose, self.landing_toe_down_rad() * descent_share(lead, fall_start))

        # The pendulum model: its centre of pressure tracks the DCM plan inside the support.
        xi_model = self.model_x_m + self.model_v_m_s / omega
        cop = plan.cop_ref_m + s.dcm_gain * (xi_model - plan.xi_ref_m)
        cop = nearest_on(cop, self._support_polygon(both_down, st.stance))
        self.cop_m, self.xi_ref_m = cop, plan.xi_ref_m
        if not held:
            # A held lift-off stops the model with the gait's clock: on its own it would run on toward the
            # swing foot's landing the plan expects, and carry the pelvis away from the foot the body is on.
            acc = omega * omega * (self.model_x_m - cop)
            self.model_v_m_s = self.model_v_m_s + acc * dt_s
            self.model_x_m = self.model_x_m + self.model_v_m_s * dt_s
        self._history.append((t, self.model_x_m + self.model_v_m_s / omega))

        while len(self._history) > 2 and self._history[1][0] <= t - 2.0 * s.servo_lag_s:
            self._history.popleft()
        self._follow_ground(state, both_down, dt_s)
        return self._output(state, swing_out, both_down, dt_s, swing_in_plan=self.status.mode is GaitMode.CATCH)

    def _follow_ground(self, state: BodyState, both_down: bool, dt_s: float) -> None:
        """Follow the ground's slope: world up as the IMU sees it from the stance sole, while both soles are down
        and the encoders put them on one plane.

        The soles are recorded flat and the IK holds the trunk square to the stance sole, so on a ramp the whole
        body tips back with the ground (measured on the 5 degree ramp: soles 5 degrees toe up, the trunk 10 back,
        the capture point behind the model and the steps shortened to 2 cm until the robot fell back). A sole
        rolling on its heel or lying on a tile's edge is not the ground: the other sole then lies at another
        attitude, and a tilt taken from it turns the goals with the body's own fall (the tilt followed fast, per
        stance, fed back so: docs/walking.md). Two soles down on one tilted plane are the ground, and it changes
        slowly, so it is followed over several steps."""
        s = self.settings
        if s.ground_time_constant_omega <= 0.0 or not both_down or not isinstance(state, TippedBodyState):
            return
        if state.soles_apart_rad > s.ground_coplanar_rad or state.sole_tilt_rad > s.max_ground_slope_rad:
            return
        up = np.asarray(state.level_rot[2], dtype=float)  # world up in the plan frame
        k = min(1.0, dt_s * self.omega / s.ground_time_constant_omega)
        blended = self._ground_up + k * (up - self._ground_up)
        self._ground_up = blended / float(np.linalg.norm(blended))

    @property
    def ground_slope_rad(self) -> float:
        """The ground's slope as followed (_follow_ground), before the level-ground threshold."""
        return math.acos(max(-1.0, min(1.0, float(self._ground_up[2]))))

    def _ground_rotation(self) -> np.ndarray | None:
        """Plan frame -> gravity's frame for the ground as followed, or None where it is taken as level.

        A slope under ``min_ground_slope_rad`` is level ground: the soles' agreement there is the walk's own rock
        (on flat ground the followed tilt peaks at 0.3-1.1 degrees, 1.7 walking backward at 0.1 m/s, and goals
        turned by that much made 0.3 m/s fall and backward 0.1 m/s slip 0.9 mm more); from there to twice that
        the slope is blended in."""
        up, lo = self._ground_up, self.settings.min_ground_slope_rad
        tilt = math.acos(max(-1.0, min(1.0, float(up[2]))))
        if tilt <= lo or tilt <= 1e-9:
            return None
        applied = tilt * min(1.0, (tilt - lo) / max(lo, 1e-9))
        horizontal = up[:2] / max(float(np.linalg.norm(up[:2])), 1e-12)
        return level_rotation(
            np.array([horizontal[0] * math.sin(applied), horizontal[1] * math.sin(applied), math.cos(applied)])
        )

    def _ground_pivot(self, state: BodyState) -> np.ndarray:
        """The point the goals are turned about: the one the estimator's level frame turns about (the stance sole's
        lowest corner). About the sole's centre instead, the swing goal came out 4 mm off the ramp and the pelvis
        goal as much off the body's level frame: the ramp at 0.15 m/s fell at 8.1 / 6.9 / 4.6 s (seeds 0-2), and
        with the swing goal's turn alone moved, at 13.8 / 12.9 / 9.8 s."""
        return state.pivot_m if isinstance(state, TippedBodyState) else self.feet[self.support].pos_m

    def _upright_on_ground(self, state: BodyState, pose: Pose) -> Pose:
        """A pose given upright in the world (gravity's frame) about the stance sole, in the plan frame where the
        ground, as followed, lies flat."""
        ground = self._ground_rotation()
        if ground is None:
            return pose
        back = ground.T
        pivot = self._ground_pivot(state)
        return Pose.taking(pivot + back @ (pose.pos_m - pivot), back @ pose.rot)

    def _on_ground(self, state: BodyState, pose: Pose) -> Pose:
        """A pose given in the plan frame (on the ground as followed) in gravity's frame about the stance sole: the
        swing foot's goal is then taken into the stance sole's frame as the IMU sees it (_in_plan), so it lands
        parallel to the ground whatever the stance sole's own tilt."""
        ahead = self._ground_rotation()
        if ahead is None:
            return pose
        # About the point _in_plan turns about, so that on the ground as followed the two turns cancel.
        pivot = self._ground_pivot(state)
        return Pose.taking(pivot + ahead @ (pose.pos_m - pivot), ahead @ pose.rot)

    def _hold_lift(self, swing: Side, elapsed: float, lift_at: float, xi_meas: np.ndarray, dt_s: float) -> bool:
        """The foot about to lift still carries the body: both feet stay down (the gait's clock and its model stop)
        while the measured capture point is over that sole, nearer its centre than ``lift_hold_sole_fraction`` of
        the sole's width.

        A push sets the body swaying out of step with the gait: at its lift-off time the capture point can be
        over the foot that is to swing (walking unpushed it is 7 cm from it on sim/default), and a loaded foot
        lifted on the clock is dragged and tips the body over it (docs/walking.md, Pushes while walking). Both
        feet down, the stiff legs bring the body back toward the model's centre of mass as standing does."""
        s = self.settings
        if elapsed < lift_at - dt_s or self._held_s >= s.max_lift_hold_omega / self.omega:
            return False
        foot = self.feet[swing]
        heading = yaw_matrix(yaw_of(foot.rot))[:2, :2]
        outward = side_sign(swing) * float((heading.T @ (xi_meas - foot.pos_m[:2]))[1])
        if outward <= -s.lift_hold_sole_fraction * self.robot.feet[swing].width_m and not self._side_stepping():
            return False
        # ... and only while the body is off its plan toward that foot (the capture point's miss past its band): a
        # walk's own sway (backward, turning) brings the capture point near the lifting sole for a tick or two.
        if side_sign(swing) * float((heading.T @ self._deviation)[1]) <= 0.0:
            return False
        st = self.status
        self._held_s += dt_s
        self.lift_held_s += dt_s
        self.status = GaitStatus(st.mode, st.stance, st.step_start_s + dt_s, st.steps)
        return True

    def _side_stepping(self) -> bool:
        """A sideways command: then a lift-off waits whenever the body is off its plan toward the lifting foot,
        wherever the capture point is (_hold_lift), and the pelvis goal leads the sway less (_side_lead).

        The body sways less and later than the model (servo compliance), and at 0.1 m/s on
        sim/default its capture point trailed the model's by 3 cm more at each landing of the leading foot (10 cm
        by 3.5 s), so at the closing foot's lift-off it was still 9 cm from the leading sole it had to get onto,
        inside the pair; the body never got onto that sole, swung back and fell over the closing foot's outer edge
        (docs/history/walking.md, Sideways 0.1 m/s). Both feet down, with the clock and the model stopped, the stiff legs
        bring the body onto the stance foot first."""
        return abs(self.command.vy_m_s) > 1e-4

    def max_turn_rad_s(self) -> float:
        """The fastest turn: the widest turning step opens the feet over two steps at the rest period."""
        figures = self._figures()
        return _turn_rate(figures.limits, figures.rest_period_s)

    def _hold_heading(self, state: BodyState, dt_s: float) -> None:
        """The turn the footsteps are planned for: the command's, plus the heading error over heading_hold_steps.

        The footsteps are planned in a frame anchored at the stance sole's plan pose, so a sole that pivots on the
        ground (on its edge walking sideways) or a foot set down turned off its aim turns the robot and the plan
        never sees it: sim/default walking sideways at 0.1 m/s turned at +0.05 rad/s with no turn commanded
        (docs/history/walking.md, Heading while walking sideways). The estimator's heading slip (IMU against encoders) is that turn. The error is the
        commanded heading less the planned heading and the slip since the walk began; the plan turns back the part
        of it past heading_deadband_rad over heading_hold_steps step periods, within the turn limit. Planned and
        commanded headings are integrals of commands, not measured footstep headings, so a turn's own lag behind
        the command is not taken as error (a slip turning at a steady rate is left as a steady error: the band
        plus that rate over the gain). The band leaves the soles' twist from step to step alone: without it the
        first steps' small corrections doubled a slide at the start on one seed (sim/default sideways 0.1 m/s:
        3.1 mm against 1.8; docs/walking.md)."""
        slip = state.heading_slip_rad - self._slip_at_start
        error = math.remainder(self._heading_cmd - self._heading_plan - slip, 2.0 * math.pi)
        cmd = self.command
        turn = cmd.wz_rad_s
        if not cmd.is_zero:
            s = self.settings
            gain = 1.0 / (s.heading_hold_steps * self.period_s())
            past = math.copysign(max(0.0, abs(error) - s.heading_deadband_rad), error)
            top = self.max_turn_rad_s()
            turn = min(max(turn + gain * past, -top), top)
        self._turn_planned = turn
        self._heading_cmd += cmd.wz_rad_s * dt_s
        self._heading_plan += turn * dt_s

    def _steered(self, cmd: WalkCommand) -> WalkCommand:
        """``cmd`` with the heading hold's turn (_hold_heading); a zero command (a closing step) stays zero."""
        if cmd.is_zero:
            return cmd
        return dataclasses.replace(cmd, wz_rad_s=self._turn_planned)

    def max_side_speed_m_s(self) -> float:
        """Sideways speed at the widest side step: the leading foot opens it over one period at rest, the other
        closes over the next."""
        figures = self._figures()
        return _side_speed(figures.limits, self.half_width_m, figures.rest_period_s)

    def side_share(self) -> float:
        """How far into the robot's own sideways speed range the command is (0 .. 1)."""
        return min(1.0, abs(self.command.vy_m_s) / max(self.max_side_speed_m_s(), 1e-6))

    def _side_lead(self, rot: np.ndarray) -> np.ndarray:
        """The pelvis goal's lead on the model walking sideways: along the walking frame's x as always
        (``body_lead_s``), across it less, down to ``side_body_lead_s`` at the top of the sideways range.

        The model sways across several centimetres a step walking sideways, and a pelvis goal led by the full 0.05 s
        of that swaying velocity overshoots at each end of the sway: the hip roll servos push the body past the
        stance sole's trailing edge, the sole rolls onto it (10-18 degrees, the trunk with it) and pivots, and the
        other foot, set down in the frame of a sole taken as flat, stays in the air (sim/default at 0.1 m/s, docs/
        walking.md: 0.05 s slid 6.5 mm and fell on 2 seeds of 4, 0.035 s fell, 0.02 s held all 4 under 3 mm)."""
        s = self.settings
        across = s.body_lead_s + self.side_share() * (s.side_body_lead_s - s.body_lead_s)
        h = rot[:2, :2]
        return h @ ((h.T @ self.model_v_m_s) * np.array([s.body_lead_s, across]))

    def _backward(self) -> bool:
        return self.command.vx_m_s < 0.0

    def _backward_led(self, target: Pose) -> Pose:
        """Walking backward, the swing goal led against the body's travel over the servo lag (backward_lead.py)."""
        if not self._backward():
            return target
        s = self.settings
        share = lead_share(s.backward_swing_lead_lag_share, self._leg_speed_share, s.backward_lead_min_leg_speed_share)
        return led_backward_goal(target, self.model_v_m_s, s.servo_lag_s, share)

    def _rear_as_measured(self, rear: Side, state: BodyState) -> None:
        """Walking backward, the rear foot at its lift-off is recorded where the encoders see it from the stance sole.

        A backward step lands late and the lagging leg carries the foot on past the place recorded at its timed
        touchdown (measured: 41-50 mm behind the stance sole then, 49-82 mm 0.1 s later); by its next lift-off
        the record is centimetres off, and the swing started from it both drags the unloading foot back to it
        and plans the step from the wrong start (the gait overshot backward by 40 %). Forward the same record
        made 0.2 m/s fall within 4 s (docs/walking.md), so it is taken walking backward only."""
        if state.other_sole_m is None:
            return
        foot = self.feet[rear]
        self.feet[rear] = Pose(np.asarray(state.other_sole_m, dtype=float).copy(), foot.rot)
        self._swing_start = self.feet[rear]

    def _model_then(self, t: float) -> np.ndarray:
        lag = self.settings.servo_lag_s
        then = self.model_x_m + self.model_v_m_s / self.omega
        for t_h, xi_h in self._history:
            if t_h <= t - lag:
                then = xi_h
            else:
                break
        return then

    def _stance_after_stop(self) -> Side:
        cmd = self.command
        if abs(cmd.vy_m_s) > 1e-4:
            return Side.RIGHT if cmd.vy_m_s > 0 else Side.LEFT
        if abs(cmd.wz_rad_s) > 1e-4:
            return Side.RIGHT if cmd.wz_rad_s > 0 else Side.LEFT
        return self.support

    def _begin_step(self, stance: Side, t0: float, state: BodyState) -> None:
        self.status = GaitStatus(GaitMode.STEP, stance, t0, self.status.steps)
        self.support = stance
        self._swing_start = self.feet[stance.other]
        self.swing_landed = False
        self._lifted = False
        self._held_s = 0.0
        self._swing_planned = self._planned_step(stance, self.period_s(), self.command)
        self.swing_target = self._swing_planned

    def aim(self, stance: Side, period: float, elapsed: float, deviation: np.ndarray, xi_meas: np.ndarray) -> None:
        """Re-aim this step's foothold (``swing_target``): the planned step moved by the capture point's
        ``deviation`` grown to touchdown, stepped back over the heel when needed, clipped to the step limits."""
        s = self.settings
        planned = self._planned_step(stance, period, self._command_at(period - elapsed))
        # The measured capture point's miss, grown to touchdown by the pendulum, forward and sideways in the
        # stance sole's heading.
        heading = yaw_matrix(yaw_of(self.feet[stance].rot))[:2, :2]
        local = heading.T @ deviation * math.exp(self.omega * max(period - elapsed, 0.0))
        miss = heading @ (local * np.array([s.forward_step_adjust_gain, s.step_adjust_gain]))
        n = float(np.linalg.norm(miss))
        if n > self.lengths.max_step_adjust_m:
            miss *= self.lengths.max_step_adjust_m / n
        moved = Pose.taking(planned.pos_m + np.array([miss[0], miss[1], 0.0]), planned.rot)
        moved = self._stepping_back_over_the_heel(stance, moved, xi_meas, max(period - elapsed, 0.0))
        self._swing_planned = planned
        self.swing_target = clip_step(self.feet[stance], stance, moved, self.limits())

    def _stepping_back_over_the_heel(self, stance: Side, target: Pose, xi_meas: np.ndarray, time_left_s: float) -> Pose:
        """Walking forward, a step back when the body falls back over the stance heel.

        On a sole that landed on a tile's edge the body stops dead (measured: the centre of mass stalled within 40
        ms of the landing and the capture point went 4 cm behind the stance heel), while the model and its
        footholds run on; the step adjustment, capped at 4 cm, put the next foot 11 cm ahead of the capture point
        and the robot fell backward. With the capture point behind the heel the centre of pressure is at the
        heel, and the capture point diverges from there: at touchdown it is the heel plus its offset grown by
        exp(omega t). The foothold goes no further ahead than that (the step limits still hold)."""
        if self.command.vx_m_s <= 0.0:
            return target
        sole = self.feet[stance]
        heading = yaw_matrix(yaw_of(sole.rot))[:2, :2]
        heel = sole.pos_m[:2] - heading[:, 0] * (0.5 * self.robot.feet[stance].length_m)
        behind = float(heading[:, 0] @ (np.asarray(xi_meas, dtype=float)[:2] - heel))
        if behind >= 0.0:
            return target
        reach = behind * math.exp(self.omega * time_left_s)
        rel = heading.T @ (target.pos_m[:2] - heel)
        rel[0] = min(float(rel[0]), reach)
        xy = heel + heading @ rel
        return Pose.taking(np.array([xy[0], xy[1], target.pos_m[2]]), target.rot)

    def _command_at(self, time_left_s: float) -> WalkCommand:
        """The command the step is for: after a stop, zero if the rate-limited command will have come to rest
        by the touchdown (the step is the closing one), else the command now."""
        c, s = self.command, self.settings
        if c.is_zero or not self._raw.is_zero:
            return c
        a, w = s.speed_command_rate_m_s2 * time_left_s, s.turn_command_rate_rad_s2 * time_left_s
        resting = abs(c.vx_m_s) <= a and abs(c.vy_m_s) <= a and abs(c.wz_rad_s) <= w
        return WalkCommand() if resting else c

    def _planned_step(self, stance: Side, period: float, cmd: WalkCommand) -> Pose:
        """The foothold for ``cmd``, paced from where the stance foot was aimed (less ``landing_error_gain`` of its
        landing error) and kept inside the step limits from where it landed; kept while its inputs hold (a step's
        aim asks every tick)."""
        landed, aimed = self.feet[stance], self._aimed[stance]
        key = (stance, period, cmd, self._steered(cmd), self.limits(), self.pace_share())
        kept = self._planned
        if kept is not None and kept[0] == key and kept[1] is landed and kept[2] is aimed:
            return kept[3]
        step = self._plan_step(stance, landed, aimed, period, cmd)
        self._planned = (key, landed, aimed, step)
        return step

    def _plan_step(self, stance: Side, landed: Pose, aimed: Pose, period: float, cmd: WalkCommand) -> Pose:
        # A closing step (zero command) goes beside the foot where it stands. Walking forward in the rest shape
        # (the foot arrives early in the swing and dwells) a landing short of its aim is not the servos' lag but
        # a low swing caught on the floor: taking it out asks the next, equally low swing for a longer step
        # (the tired mood at 0.15 m/s slid 18-23 mm and fell at 13.6 s with it). So forward the share goes with
        # the forward shape's; sideways it is whole, backward none (below).
        g = 0.0 if cmd.is_zero else self.settings.landing_error_gain
        if cmd.vx_m_s > 0.0:
            g *= forward_landing_share(landed, aimed, self.pace_share(), self._leg_speed_share)
        elif cmd.vx_m_s < 0.0:
            # Backward the rear foot's record is re-taken from the encoders at its lift-off (_rear_as_measured):
            # pacing from its aim on top of that ignored the measurement (-0.15 m/s fell at 6.7 s; from the
            # landing: -0.185 m/s, slip 1.3 mm over 10 s).
            g = 0.0
        base = Pose.taking(landed.pos_m + g * (aimed.pos_m - landed.pos_m), landed.rot)
        planned = next_footstep(base, stance, self._steered(cmd), period, self.half_width_m, self.limits())
        return clip_step(landed, stance, planned, self.limits())

    def touch_down(self, swing: Side, state: BodyState, t: float) -> None:
        """Record the ``swing`` foot down at ``swing_target`` (its ground-plane position as measured where known),
        mark the step landed and count it."""
        target = self.swing_target
        pos = target.pos_m.copy()
        if state.other_sole_m is not None:
            measured = np.asarray(state.other_sole_m, dtype=float)
            pos[:2] = measured[:2]
            self._overshoot.learn(pos, target, self._slow_forward())  # unmeasured, pos is the aim: nothing to learn
        self.feet[swing] = Pose(pos, target.rot)
        self._aimed[swing] = target
        self.swing_landed = True
        self.steps_taken += 1
        self.trace.append((t, swing.value, pos.copy(), yaw_of(target.rot)))

    def _boundary(self, state: BodyState, t: float) -> None:
        st = self.status
        period = self.period_s()
        new_stance = st.stance.other
        # The model's capture point moves toward the measured one: each step starts from the real state.
        self.model_v_m_s = self.model_v_m_s + self.settings.state_blend_gain * self._deviation * self.omega
        if self.command.is_zero and self._feet_together():
            self.status = GaitStatus(GaitMode.STOP, new_stance, st.step_start_s + period, st.steps + 1)
            self.support = new_stance
            return
        self.status = GaitStatus(GaitMode.STEP, new_stance, st.step_start_s + period, st.steps + 1)
        self._begin_step(new_stance, st.step_start_s + period, state)

    def _feet_together(self) -> bool:
        left, right = self.feet[Side.LEFT], self.feet[Side.RIGHT]
        rel = yaw_matrix(yaw_of(right.rot)).T @ (left.pos_m - right.pos_m)
        yaw = abs(math.remainder(yaw_of(left.rot) - yaw_of(right.rot), 2 * math.pi))
        tol = self.lengths.together_tolerance_m
        return abs(rel[0]) < tol and abs(rel[1] - 2 * self.half_width_m) < tol and yaw < 0.08

    def _to_stand(self, state: BodyState, dt_s: float) -> ControllerOutput:
        """Hand over to a StandController on the feet where they now stand."""
        self.stand_where_the_feet_are(state.t_s)
        out = self.stand.cycle(state, dt_s)
        self.support = out.support
        return out

    def take_stance(self, stand: StandController, t_s: float, dt_s: float) -> None:
        """Walk from another controller's stance (balance_then_walk.py): its StandController, running, with its
        feet and the IK's base. The command's rate limit counts from the tick before, as if this controller had
        stood it, not from the end of its last walk."""
        self.stand = stand
        self.feet = dict(stand.feet)
        self.support = stand.support
        self._t_last = t_s - dt_s
        self.status = GaitStatus(GaitMode.STAND, self.support, t_s, self.status.steps)

    def stand_where_the_feet_are(self, t_s: float) -> None:
        """A StandController on ``feet`` (where they stand), the gait in STAND: at a walk's end, and for a walk
        begun from feet another controller put down (balance_then_walk.py)."""
        self.stand = StandController(
            standing_on(self.nominal, self.feet),
            self._body,
            self._stand_settings,
            soles=self.robot.feet,
            shuffle_source=self._shuffle_source,
        )
        self.stand.support = self.support
        self.status = GaitStatus(GaitMode.STAND, self.support, t_s, self.status.steps)

    def _ground_z(self) -> float:
        return 0.5 * float(self.feet[Side.LEFT].pos_m[2] + self.feet[Side.RIGHT].pos_m[2])

    def _output(
        self, state: BodyState, swing: Pose | None, both_down: bool, dt_s: float, swing_in_plan: bool = False
    ) -> ControllerOutput:
        support = self.support
        yaw = self.feet_yaw() if swing is None else halfway_yaw(self.feet[support], swing)
        rot = yaw_matrix(yaw)
        offset = rot @ self._pelvis_from_com
        style = self.pace_style()
        z = self._ground_z() + self._pelvis_height - style.pelvis_drop_leg_fraction * self.hip_height_m
        z -= self.catch.crouch_m(state.t_s, self.status.mode in CATCH_MODES)
        # Position servos let the body trail its goal: the pelvis goal leads the model by the lag.
        lead = self.model_v_m_s * self.settings.body_lead_s
        if self._side_stepping():
            lead = self._side_lead(rot)
        lean = self.trunk_lean_rad()
        c, sn = math.cos(lean), math.sin(lean)
        pitch = np.array([[c, 0.0, sn], [0.0, 1.0, 0.0], [-sn, 0.0, c]])  # about the heading's left axis, nose down
        pelvis = self._upright_on_ground(
            state,
            Pose.taking(
                np.array([self.model_x_m[0] + lead[0] + offset[0], self.model_x_m[1] + lead[1] + offset[1], z]),
                self._yaw_held(state, dt_s, rot) @ pitch @ self.nominal.pelvis.rot,
            ),
        )
        com = self._upright_on_ground(
            state,
            Pose.taking(np.array([self.model_x_m[0], self.model_x_m[1], z - self._pelvis_from_com[2]]), np.eye(3)),
        ).pos_m
        other = self.feet[support.other]
        # Arms swing against the legs: each hand forward as the other side's foot is ahead.
        feet_now = dict(self.feet)
        if swing is not None:
            feet_now[support.other] = swing
        ahead = float(rot[:, 0] @ (feet_now[Side.LEFT].pos_m - feet_now[Side.RIGHT].pos_m))
        a = self.settings.arm_swing_gain * ahead
        cap = self.settings.max_arm_swing_leg_fraction * self.hip_height_m
        a = min(max(a, -cap), cap)
        if swing is not None:
            other = swing if swing_in_plan else self.in_plan(state, self._on_ground(state, swing))
            self.swing_goal = other
        return ControllerOutput(
            phase=Phase.DOUBLE_SUPPORT if both_down else Phase.SINGLE_SUPPORT,
            support=support,
            support_pose=self.feet[support],
            swing_foot=other,
            pelvis=pelvis,
            com_desired_m=com,
            swing_foot_loaded=both_down,
            hand_swing_m=(-a, a),
            # The gait's pendulum carries the pelvis; the gestures' sway and weight shifts on top move the
            # centre of mass off the plan the footsteps were placed for (measured: a calm mood 1 mm wider in
            # sway made backward walking fall), so they stay out while walking; head, arms and breath go on.
            gesture_pelvis_gain=0.0,
            com_feedback_share=self._feedback_share(dt_s),
        )

    def _yaw_held(self, state: BodyState, dt_s: float, rot: np.ndarray) -> np.ndarray:
        """The pelvis goal's heading ``rot`` turned against the stance sole's turn on the ground (stance_yaw_hold.py):
        walking forward on legs slow for their pendulum, at a gain x the forward swing shape's share (pace_share);
        otherwise ``rot`` itself once the offset has relaxed to zero, so every other walk is as without it."""
        active = self.status.mode in (GaitMode.START, GaitMode.STEP) and self._slow_forward()
        gain = self._yaw_hold_gain_per_s * self.pace_share() if active else 0.0
        turn = self._yaw_hold.update(state.support, state.heading_slip_rad, dt_s, gain)
        return yaw_matrix(turn) @ rot if turn != 0.0 else rot

    def _feedback_share(self, dt_s: float) -> float:
        """How much of the IK's CoM feedback (pipeline/feedback.py) is in force while walking.

        That feedback integrates the gap between the model's centre of mass and the IK's whole-body one, which
        a walking gait keeps nonzero (the body leads the model, the swing leg carries mass ahead, speed-capped
        joints fall short): at its bound it holds the body 1-1.5 cm behind the model in the walking direction.
        Measured on sim/default (docs/walking.md): forward at 0.15-0.2 m/s needs that trailing body (without it
        the swing feet, landing short of their aims, fall behind the body and it falls forward within 2 s);
        backward it makes the body lean over the toes of the rear foot and fall within 5 s, and without it
        backward walking at 0.1 and 0.15 m/s holds 20 s. So the feedback fades out while walking backward (at
        the double-support rate: over a quarter step) and back in for any other command and when stopping."""
        st = self.status
        goal = 0.0 if st.mode in (GaitMode.START, GaitMode.STEP, GaitMode.CATCH) and self.command.vx_m_s < 0.0 else 1.0
        rate = dt_s / max(self.double_support_s(), 1e-6)
        self._com_feedback_share += min(max(goal - self._com_feedback_share, -rate), rate)
        return self._com_feedback_share

    @staticmethod
    def in_plan(state: BodyState, pose: Pose) -> Pose:
        """``pose`` from the level (gravity-aligned) frame into a tipped state's plan frame; as it is otherwise."""
        if not isinstance(state, TippedBodyState):
            return pose
        return Pose.taking(state.to_plan(pose.pos_m), state.level_rot.T @ pose.rot)

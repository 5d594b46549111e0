"""WalkSettings: the walking controller's tuning (configs/behaviour.yaml ``walk:``).

Lengths are given as fractions of the robot's own dimensions (WalkLengths turns them into its metres) and times in
units of its pendulum time constant 1/omega = sqrt(z0 / g), so one set of numbers walks every robot; the five
lengths still in metres are so by measurement (docs/walking.md, "The walk's margins in the robot's own lengths").
"""

from __future__ import annotations

from dataclasses import dataclass

import pydantic

from robot_idle.config.loader import StrictModel
from robot_idle.pipeline.control.walk_catch import CatchSettings


class WalkSettings(StrictModel):
    """configs/behaviour.yaml ``walk:``."""

    step_period_omega: float = pydantic.Field(
        2.0, ge=0.8, le=6.0, description="one step (lift-off to lift-off of the other foot) in units of 1/omega"
    )
    fast_period_omega: float = pydantic.Field(
        2.0,
        ge=0.8,
        le=6.0,
        description="the step period at the top of the forward speed range (the steps grow to the legs' reach "
        "rather than the cadence rising: a quicker swing is beyond the leg servos' speed)",
    )
    double_support_fraction: float = pydantic.Field(
        0.25, ge=0.05, le=0.6, description="share of a step period with both feet down"
    )
    fast_double_support_fraction: float = pydantic.Field(
        0.12,
        ge=0.05,
        le=0.6,
        description="the same at the top of the forward speed range (the swing gets more of the step)",
    )
    lift_leg_fraction: float = pydantic.Field(
        0.11, ge=0.0, le=0.4, description="swing foot clearance as a fraction of the hip height"
    )
    lift_reference_speed_omega: float = pydantic.Field(
        0.74,
        gt=0.0,
        le=5.0,
        description="leg servos at least this fast (no-load speed in units of omega) lift the full share; "
        "slower ones lift (speed / omega / this)^2 of it",
    )
    slow_leg_trunk_lean_rad: float = pydantic.Field(
        0.24,
        ge=0.0,
        le=1.0,
        description="walking forward the trunk leans forward by this x its share of the speed range (from "
        "slow_leg_lean_start_share to pace_full_share of the top speed) x the leg servos' speed shortfall (1 - (speed / omega / lift_reference_speed_omega)^2; 0 for fast legs): "
        "slow legs swing late and the body falls back behind the front foot",
    )
    slow_leg_lean_start_share: float = pydantic.Field(
        0.2,
        ge=0.0,
        lt=1.0,
        description="the trunk lean (slow_leg_trunk_lean_rad) starts at this share of the top forward speed and is "
        "whole from pace_full_share: the body lags on slow legs below the forward swing shape's range too",
    )
    max_forward_leg_fraction: float = pydantic.Field(
        0.42, ge=0.0, le=1.0, description="swing sole ahead of the stance sole, at most, as a fraction of hip height"
    )
    max_backward_leg_fraction: float = pydantic.Field(
        0.25, ge=0.0, le=1.0, description="swing sole behind the stance sole, at most, as a fraction of hip height"
    )
    # Five lengths stay in metres, measured so (docs/walking.md, "The walk's margins in the robot's own lengths"):
    # scaled with the sole's width the two margins made soft_servos fall (4 of 16 seeds at its range's top), the
    # touchdown depth and the deadbands scaled with the hip height made sim/tall fall at 0.25 m/s.
    width_margin_m: float = pydantic.Field(
        0.012, ge=0.0, le=0.05, description="the soles' inner edges stay at least this far apart"
    )
    max_extra_width_leg_fraction: float = pydantic.Field(
        0.35, ge=0.0, le=1.0, description="a side step may widen the stance by this fraction of hip height"
    )
    max_yaw_rad: float = pydantic.Field(0.4, ge=0.0, le=0.8, description="a turning step opens the feet at most this")
    carry_start_fraction: float = pydantic.Field(
        0.12, ge=0.0, le=0.5, description="the swing foot starts travelling at this share of the swing (it lifts first)"
    )
    carry_end_fraction: float = pydantic.Field(0.85, ge=0.5, le=1.0, description="and arrives over its spot here")
    pace_start_share: float = pydantic.Field(
        0.5,
        ge=0.0,
        lt=1.0,
        description="the swing starts to take its forward shape (the fast_* values) at this share of the robot's "
        "own forward speed range (whatever the mood: the swing foot's speed goes with the walking speed)",
    )
    pace_full_share: float = pydantic.Field(
        0.6,
        gt=0.0,
        le=1.0,
        description="and has it fully from this share on (blended in from pace_start_share)",
    )
    fast_carry_start_fraction: float = pydantic.Field(
        0.02, ge=0.0, le=0.5, description="carry_start_fraction at the top of the forward speed range"
    )
    fast_carry_end_fraction: float = pydantic.Field(
        0.95, ge=0.5, le=1.0, description="carry_end_fraction once the forward shape is in (pace_full_share)"
    )
    top_carry_end_fraction: float = pydantic.Field(
        0.82,
        ge=0.5,
        le=1.0,
        description="and at the robot's top forward speed, blended in from pace_full_share (the foot is over its "
        "spot before the last of its descent: carried on to the end at speed it lands still moving forward, "
        "braked by the ground)",
    )
    carry_ramp_fraction: float = pydantic.Field(
        0.12,
        ge=0.05,
        le=0.5,
        description="at the top of the forward speed range the swing foot speeds up and slows down over this share "
        "of its travel each and cruises between (peak speed 1 / (1 - this) times the mean; smootherstep's, used at "
        "rest, is 1.875): the leg servos' top speed is the limit there",
    )
    rise_end_fraction: float = pydantic.Field(0.3, ge=0.05, le=0.5, description="fully lifted from here")
    fall_start_fraction: float = pydantic.Field(0.75, ge=0.5, le=0.95, description="coming down from here")
    backward_fall_start_fraction: float = pydantic.Field(
        0.6,
        ge=0.5,
        le=0.95,
        description="walking backward, coming down from here (the rear-going foot lands later: its ankle works "
        "at stall torque through more of the swing)",
    )
    backward_swing_lead_lag_share: float = pydantic.Field(
        0.5,
        ge=0.0,
        le=1.0,
        description="walking backward, the swing goal is led forward by this share of the model's travel over "
        "servo_lag_s (the foot comes down behind its aim by the body's travel over the lag; a longer lead shortens "
        "the steps under a body that does not slow with them: backward_lead.py)",
    )
    backward_lead_min_leg_speed_share: float = pydantic.Field(
        0.8,
        ge=0.0,
        lt=1.0,
        description="the backward swing lead fades out for legs slow for their pendulum: whole at a leg speed share "
        "((leg servo speed / omega / lift_reference_speed_omega)^2) of 1, none from this share down",
    )
    arm_swing_gain: float = pydantic.Field(
        0.4, ge=0.0, le=1.5, description="hand forward per m the other side's foot is ahead (arms swing against legs)"
    )
    max_arm_swing_leg_fraction: float = pydantic.Field(0.12, ge=0.0, le=0.4, description="at most, hip heights")
    dcm_gain: float = pydantic.Field(
        2.0, ge=1.0, le=6.0, description="K in p = p_ref + K (xi - xi_ref): capture-point tracking through the CoP"
    )
    cop_margin_m: float = pydantic.Field(
        0.012, ge=0.0, le=0.05, description="the commanded centre of pressure stays this far inside the support"
    )
    preview_steps: int = pydantic.Field(3, ge=1, le=8, description="planned footsteps beyond the current swing")
    servo_lead_s: float = pydantic.Field(
        0.05, ge=0.0, le=0.3, description="the swing path runs this far ahead: position servos lag their goals"
    )
    fast_servo_lead_s: float = pydantic.Field(
        0.07, ge=0.0, le=0.3, description="servo_lead_s once the forward shape is in (pace_full_share)"
    )
    top_servo_lead_s: float = pydantic.Field(
        0.083,
        ge=0.0,
        le=0.3,
        description="and at the robot's top forward speed, blended in from pace_full_share (the leg servos' "
        "goal-to-encoder lag measures 80 ms)",
    )
    servo_lag_s: float = pydantic.Field(
        0.06, ge=0.0, le=0.3, description="the measured body follows the model this late (servo and bus lag)"
    )
    body_lead_s: float = pydantic.Field(
        0.05, ge=0.0, le=0.4, description="the pelvis goal runs this far ahead of the model (the body trails it)"
    )
    side_body_lead_s: float = pydantic.Field(
        0.009,
        ge=0.0,
        le=0.4,
        description="walking sideways, the pelvis goal's lead across the walking direction at the top of the robot's "
        "sideways speed range (blended from body_lead_s by the command's share of it): the full lead overshoots "
        "the model's sway",
    )
    slow_leg_landing_pitch_rad: float = pydantic.Field(
        0.16,
        ge=0.0,
        le=0.4,
        description="walking forward in the forward swing shape, the swing sole's goal is pitched toe down by this x "
        "the leg servos' speed shortfall for their pendulum (1 - leg speed share) through its descent: the hip and "
        "knee at their speed cap trail more than the ankle and the sole came down toe up (landing_pitch.py)",
    )
    # In metres (see width_margin_m): scaled with the hip height, this and the deadbands below made sim/tall fall at
    # 0.25 m/s (2 of 8 seeds); scaled with the leg servos' travel within their lag it slid more and ran fast.
    touchdown_depth_m: float = pydantic.Field(
        0.003, ge=0.0, le=0.02, description="the swing target ends this far below the ground so the foot lands"
    )
    ground_time_constant_omega: float = pydantic.Field(
        1.0,
        ge=0.0,
        le=50.0,
        description="the ground's slope (world up as the IMU sees it from the stance sole, taken only while both "
        "soles are down and coplanar) is followed with this time constant, in units of 1/omega; the trunk and the "
        "centre of mass are held upright over it in the world, the swing sole lands parallel to it (0: the ground "
        "is taken as level)",
    )
    ground_coplanar_rad: float = pydantic.Field(
        0.045,
        ge=0.0,
        le=0.2,
        description="the soles count as lying on one plane (the ground's) when the encoders put them this close in "
        "attitude",
    )
    min_ground_slope_rad: float = pydantic.Field(
        0.035,
        ge=0.0,
        le=0.2,
        description="a followed slope under this is taken as level ground (the walk's own rock), and blended in up "
        "to twice this",
    )
    max_ground_slope_rad: float = pydantic.Field(
        0.15, ge=0.0, le=0.5, description="a stance sole tilted more than this is not taken as the ground's slope"
    )
    step_adjust_gain: float = pydantic.Field(
        1.0,
        ge=0.0,
        le=3.0,
        description="the next foothold moves sideways by this times the measured capture point's predicted miss at "
        "touchdown",
    )
    forward_step_adjust_gain: float = pydantic.Field(
        1.0,
        ge=0.0,
        le=3.0,
        description="the same along the walking direction",
    )
    deviation_deadband_m: float = pydantic.Field(
        0.01,
        ge=0.0,
        le=0.1,
        description="measured - model capture point (forward) within this is the body's normal lag, not a disturbance",
    )
    lateral_deadband_m: float = pydantic.Field(
        0.03,
        ge=0.0,
        le=0.1,
        description="the same sideways, where the body sways less and later than the model (servo compliance)",
    )
    landing_error_gain: float = pydantic.Field(
        1.0,
        ge=0.0,
        le=1.0,
        description="the next step takes out this share of the stance foot's landing error (landed - aimed), so "
        "the pace follows the command (walking forward, as much of it as the forward swing shape is in: pace_start_share)",
    )
    landing_overshoot_gain: float = pydantic.Field(
        0.5,
        ge=0.0,
        le=1.0,
        description="walking forward on legs slow for their pendulum, each landing moves the learnt overshoot past "
        "its goal this share of the way to its own (landing_overshoot.py; 0: never learnt)",
    )
    landing_overshoot_share: float = pydantic.Field(
        0.5, ge=0.0, le=1.0, description="the swing goal ends this share of the learnt overshoot short of the foothold"
    )
    max_landing_overshoot_leg_fraction: float = pydantic.Field(
        0.15, ge=0.0, le=0.5, description="and that overshoot at most this, hip heights"
    )
    max_step_adjust_leg_fraction: float = pydantic.Field(
        0.163876,
        ge=0.0,
        le=0.8,
        description="the most a foothold moves from its plan to follow the measured state, a fraction of hip height",
    )
    slow_leg_stance_yaw_hold_gain_omega: float = pydantic.Field(
        2.5,
        ge=0.0,
        le=10.0,
        description="walking forward on leg servos slow for their pendulum, the pelvis goal's yaw turns against the "
        "stance sole's turn on the ground (its heading slip since it took the weight) at this integral gain "
        "(omega per second) x the forward swing shape's share, so the stance hip's yaw turns the robot back "
        "(stance_yaw_hold.py; 0: off)",
    )
    stance_yaw_hold_leak_omega: float = pydantic.Field(
        4.0,
        ge=0.0,
        le=100.0,
        description="and that offset relaxes back to the plan's heading over this (units of 1/omega; 0: not at all)",
    )
    max_stance_yaw_hold_rad: float = pydantic.Field(
        0.15, ge=0.0, le=0.5, description="the pelvis goal's yaw offset against the stance sole's turn, at most"
    )
    max_lift_hold_omega: float = pydantic.Field(
        2.0,
        ge=0.0,
        le=10.0,
        description="a lift-off is held back at most this long (units of 1/omega) while the measured capture point "
        "is over the sole that would lift",
    )
    lift_hold_sole_fraction: float = pydantic.Field(
        0.5,
        ge=-1.0,
        le=2.0,
        description="the lift-off waits while the measured capture point is nearer that sole's centre than this "
        "share of its width (inside; negative: only past its centre)",
    )
    load_sag_gain: float = pydantic.Field(
        1.0,
        ge=0.0,
        le=2.0,
        description="while walking, the legs' pitch servos' goals are offset by this share of the static load "
        "torque the pose needs from them over their kp (load_sag.py): soft servos under a heavy body otherwise sag "
        "and the body trails the model (0: off)",
    )
    load_sag_stiffness_off: float = pydantic.Field(
        2.6,
        gt=0.0,
        description="the load offset is off for a robot whose softest leg pitch servo is at least this stiff against "
        "its pendulum (kp / (m g z0)); sim/default is 3.5, sim/tall 2.7: walked without it, measured so",
    )
    load_sag_stiffness_full: float = pydantic.Field(
        2.2,
        gt=0.0,
        description="... and whole for one at most this stiff (in between, a share); Pip-like STS3215 robots are "
        "2.1, kid-size MX-28 ones 1.4",
    )
    catch: CatchSettings = pydantic.Field(
        default_factory=CatchSettings,
        description="a sideways push past the stance sole's outer edge while the other foot is up (walk_catch.py)",
    )
    retarget_until_fraction: float = pydantic.Field(
        0.5, ge=0.0, le=1.0, description="the landing spot follows the measured state until this share of the swing"
    )
    state_blend_gain: float = pydantic.Field(
        0.0,
        ge=0.0,
        le=1.0,
        description="at each step the model's capture point moves this share of the way to the measured one",
    )
    bias_time_constant_s: float = pydantic.Field(
        5.0, gt=0.0, le=20.0, description="slow average of measured - model capture point, taken as sensor offset"
    )
    speed_command_rate_m_s2: float = pydantic.Field(
        0.6, gt=0.0, le=10.0, description="how fast the command the gait follows may change (m/s per s)"
    )
    # The walking range: a command is clipped to these shares of the speed the step limits give at their cadence
    # (forward: the longest step at the fast period; backward, sideways, turning: at the rest period). At the
    # limits themselves the gait falls (docs/walking.md, "The walking range"): its steps adjust to the measured
    # state and need room inside each limit.
    range_forward_share: float = pydantic.Field(0.9, gt=0.0, le=1.0, description="forward")
    range_backward_share: float = pydantic.Field(0.8, gt=0.0, le=1.0, description="backward")
    range_slow_leg_power: float = pydantic.Field(
        1.5,
        ge=0.0,
        le=4.0,
        description="forward and backward, legs slow for the swing the gait keeps at its top (r = speed / (omega / "
        "its period_scale x its lift_scale^2 x lift_reference_speed_omega), under 1) scale the range by r to this "
        "power: they swing late, the more so the longer the step; sideways, a mood's r under the robot's own",
    )
    range_side_share: float = pydantic.Field(0.75, gt=0.0, le=1.0, description="sideways")
    range_turn_share: float = pydantic.Field(0.9, gt=0.0, le=1.0, description="turning")
    range_walk_power: float = pydantic.Field(
        0.7,
        gt=0.0,
        le=2.0,
        description="forward (or backward) and sideways at once: the command's shares of the two ranges combine as "
        "this power's norm (1: their sum; under 1 a diagonal takes more of the range, where the gait fell at the sum "
        "of one), and the turn's share adds to it; a command past one is scaled back along its own direction",
    )
    range_soft_servo_power: float = pydantic.Field(
        4.0,
        ge=0.0,
        le=6.0,
        description="a robot whose leg pitch servos are softer against its pendulum than load_sag_stiffness_off "
        "walks a range scaled by (stiffness ratio / load_sag_stiffness_off) to this power, with the load offset on "
        "(kid_unlimited, 1.4: walked 0.05 m/s and fell at 0.1; soft_servos, 2.1: walked 0.15, fell at 0.168 (the "
        "power 3) and at 0.3)",
    )
    speed_up_sole_share: float = pydantic.Field(
        0.15,
        gt=0.0,
        le=2.0,
        description="the forward or backward speed grows at most by this share of omega^2 x half the sole's length "
        "per second (the acceleration with the centre of pressure at the sole's edge); slowing down, sideways and "
        "turning follow speed_command_rate_m_s2 / turn_command_rate_rad_s2",
    )
    heading_hold_steps: float = pydantic.Field(
        8.0,
        ge=0.5,
        le=50.0,
        description="the gait turns back a heading the soles have slipped away from the commanded one (the IMU's "
        "heading against the encoders') over about this many steps",
    )
    heading_deadband_rad: float = pydantic.Field(
        0.03,
        ge=0.0,
        le=0.5,
        description="a heading error within this is left alone (the soles' own twist from step to step)",
    )
    turn_command_rate_rad_s2: float = pydantic.Field(
        2.0, gt=0.0, le=20.0, description="how fast the turn rate the gait follows may change (rad/s per s)"
    )
    stop_settle_s: float = pydantic.Field(
        0.3, ge=0.0, le=5.0, description="after the last step, both feet down this long before standing quietly"
    )
    together_tolerance_leg_fraction: float = pydantic.Field(
        0.0614535,
        ge=0.0,
        le=0.4,
        description="feet this close to their standing places (a fraction of hip height) count as together",
    )

    @pydantic.model_validator(mode="after")
    def _pace_blend_is_ordered(self) -> WalkSettings:
        if self.pace_full_share <= self.pace_start_share:
            raise ValueError(
                f"walk.pace_full_share ({self.pace_full_share}) must be above walk.pace_start_share "
                f"({self.pace_start_share})"
            )
        if self.pace_full_share <= self.slow_leg_lean_start_share:
            raise ValueError(
                f"walk.pace_full_share ({self.pace_full_share}) must be above walk.slow_leg_lean_start_share "
                f"({self.slow_leg_lean_start_share})"
            )
        return self


@dataclass(frozen=True)
class WalkLengths:
    """The walk's margins and bands in metres on one robot: its settings' fractions of the hip height, and the five
    the settings give in metres."""

    width_margin_m: float
    cop_margin_m: float
    touchdown_depth_m: float
    deadband_m: tuple[float, float]  # forward, sideways: measured - model capture point taken as the body's lag
    max_step_adjust_m: float
    together_tolerance_m: float

    @staticmethod
    def of(s: WalkSettings, hip_height_m: float) -> WalkLengths:
        return WalkLengths(
            width_margin_m=s.width_margin_m,
            cop_margin_m=s.cop_margin_m,
            touchdown_depth_m=s.touchdown_depth_m,
            deadband_m=(s.deviation_deadband_m, s.lateral_deadband_m),
            max_step_adjust_m=s.max_step_adjust_leg_fraction * hip_height_m,
            together_tolerance_m=s.together_tolerance_leg_fraction * hip_height_m,
        )

"""BalanceSettings: the balance controller's tuning (configs/behaviour.yaml ``balance:``), robot-free.

Every length is a fraction of the robot's own leg or sole, every time a multiple of the pendulum's
time constant 1/omega (or of the servos' lag), so the same numbers serve any robot; ``BalanceScale``
turns them into metres and seconds for one robot (robot_idle/pipeline/control/body_scale.py).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import pydantic

from robot_idle.config.loader import StrictModel
from robot_idle.pipeline.control.body_scale import BodyScale
from robot_idle.pipeline.control.recovered_stance import RecoveredStanceSettings


class StrategySettings(StrictModel):
    """What a person does against a push, in order; each can be switched off."""

    ankle: bool = pydantic.Field(True, description="capture-point feedback through the ankles (CoP inside the sole)")
    hip: bool = pydantic.Field(True, description="the VPP trunk law turns the trunk during a recovery")
    step: bool = pydantic.Field(
        True,
        description="corrective steps (robot-idle sim/run --no-step turns them off); they start only past what the "
        "ankle and hip ride out (trigger.outside_support_soles)",
    )


class StepTriggerSettings(StrictModel):
    """When standing still is no longer enough."""

    outside_support_soles: float = pydantic.Field(
        0.0,
        ge=-0.3,
        le=0.5,
        description="a step starts when the capture point (looked at ahead: predict_pendulum_times) is this far (in "
        "sole widths) outside the loaded soles",
    )
    predict_pendulum_times: float = pydantic.Field(
        1.0,
        ge=0.0,
        le=3.0,
        description="the trigger looks at the capture point this far ahead (in 1/omega) on its filtered rate: the step "
        "starts from the push's onset (waiting for the capture point itself put the foot down too late)",
    )
    settle_pendulum_times: float = pydantic.Field(
        2.0, ge=0.0, le=30.0, description="quiet double stance (in 1/omega) before the stance is called settled"
    )
    max_steps: int = pydantic.Field(4, ge=1, le=8, description="corrective steps in a row before standing it out")
    two_step: bool = pydantic.Field(
        True,
        description="a capture point heading out past the loaded sole's outer edge: the free foot first, then the "
        "loaded one once the weight is off it (off: ride it out on that sole)",
    )
    two_step_first: Literal["in", "out"] = pydantic.Field(
        "out",
        description="the sideways two-step taken where no step the legs allow captures the push in the LIPM "
        "(capturability.py; a two-step that does capture is taken in its own order): the free foot's first step in "
        "under the body, or out (held out wide and high in the stance sole's frame, a counterweight against the roll, "
        "while the capture point is past that sole's outer edge, then set down wide as the body rolls back); either "
        "way the loaded foot follows once the weight is off it",
    )
    sideways_outside_soles: float = pydantic.Field(
        0.0,
        ge=-0.3,
        le=0.5,
        description="the out-first sideways recovery starts once the capture point is this far (in sole widths) "
        "outside the loaded soles, past the stance sole's outer edge: the roll has already lifted the free foot",
    )


class WeightShiftSettings(StrictModel):
    """Taking the weight off the swing foot before it lifts (a loaded foot cannot step)."""

    max_pendulum_times: float = pydantic.Field(
        0.5,
        gt=0.0,
        le=5.0,
        description="lift the foot at the latest after this long (in 1/omega), even with the pelvis still on its way",
    )
    unloaded_margin_soles: float = pydantic.Field(
        0.0,
        ge=-0.5,
        le=0.5,
        description="the swing foot counts as unloaded once the lateral capture point is this far (in sole widths) "
        "inside the stance sole's inner edge",
    )
    move_pendulum_times: float = pydantic.Field(
        0.75, gt=0.0, le=5.0, description="the pelvis moves toward the stance sole over this long (in 1/omega)"
    )
    stop_at_body: bool = pydantic.Field(
        True,
        description="at lift-off the pelvis target comes back sideways to where the body is, if it is ahead of it "
        "(a target ahead has the legs push on through the swing foot, which then lifts loaded); not for the "
        "counterweight step of a sideways two-step",
    )
    pelvis_over_stance_fraction: float = pydantic.Field(
        0.5, ge=0.0, le=1.5, description="how far toward the stance sole the pelvis moves (1 = over its centre)"
    )


class StepSettings(StrictModel):
    """Foot placement and the swing (the paper's r_P is ``step_gain``)."""

    swing_pendulum_times: float = pydantic.Field(1.1, ge=0.5, le=6.0, description="lift-off to touchdown, in 1/omega")
    servo_lead_lags: float = pydantic.Field(
        1.0,
        ge=0.0,
        le=5.0,
        description="the swing target runs this many servo lags (plus one tick) ahead on its path: position servos "
        "lag their goal",
    )
    lift_legs: float = pydantic.Field(0.09, ge=0.0, le=0.4, description="swing clearance, in leg lengths")
    lift_lead_gain: float = pydantic.Field(
        1.0,
        ge=0.0,
        le=4.0,
        description="while the swing foot rises and travels its height goal is raised by this much of what the "
        "measured sole lacks of the clearance the swing's clock asks (at most by the clearance): the leg servos "
        "saturate in a fast swing and hold the sole on the ground (robot_idle/pipeline/control/swing_lift.py)",
    )
    ahead_lift_lead_gain: float = pydantic.Field(
        0.0,
        ge=0.0,
        le=4.0,
        description="lift_lead_gain of a step straight ahead (the same gate as ahead_step_gain): lifted, the default "
        "robot's forward envelope fell 1.26 -> 1.15 N s (docs/balance.md, Timing against the servos)",
    )
    backward_step_gain: float = pydantic.Field(
        0.9,
        ge=0.5,
        le=2.5,
        description="r_P of a step back: the foot lands nearer the capture point than step_gain puts it (0.7 landed "
        "the capture point at the new sole's heel and the body tipped on over it)",
    )
    backward_toe_down_tilts: float = pydantic.Field(
        1.5,
        ge=0.0,
        le=3.0,
        description="a step back's swing sole is asked toe down by this many times the stance sole's tilt (IMU), "
        "level again by touchdown: the body rolls back onto its heels and the swing sole, following it a servo lag "
        "late, caught its heel on the ground",
    )
    touchdown_depth_legs: float = pydantic.Field(
        0.01, ge=0.0, le=0.1, description="the swing target ends this far below the ground so the foot lands"
    )
    in_past_one_step: bool = pydantic.Field(
        True,
        description="a sagittal or diagonal step that one step cannot finish (the LIPM capture point at touchdown "
        "outside the stance sole and the sole where the step rule lands it) goes in under the body, to the step in's "
        "width, so the weight comes onto it (robot_idle/pipeline/control/diagonal_step.py)",
    )
    step_gain: float = pydantic.Field(
        0.7,
        ge=0.5,
        le=2.5,
        description="r_P: the foot lands at stance + r_P (capture point at touchdown - stance); short of it, the sole "
        "and ankle take the rest (at 0.8 and above the early steps over-caught and fell in the rebound)",
    )
    retarget_until_fraction: float = pydantic.Field(
        0.6, ge=0.0, le=1.0, description="the landing spot follows the capture point until this fraction of the swing"
    )
    max_forward_legs: float = pydantic.Field(0.45, ge=0.0, le=1.5, description="step limits from the stance sole")
    max_backward_legs: float = pydantic.Field(0.55, ge=0.0, le=1.5, description="longest step backward")
    max_outward_legs: float = pydantic.Field(
        0.26, ge=0.0, le=1.5, description="sideways: at most this much wider than the stance width"
    )
    sole_gap_soles: float = pydantic.Field(
        0.15,
        ge=0.0,
        le=2.0,
        description="a step in under the body keeps this gap (in sole widths) between the soles' inner edges",
    )
    counterweight_out_legs: float = pydantic.Field(
        0.6,
        ge=0.0,
        le=1.5,
        description="sideways, out first: while the body rolls out the free foot is held this much (in leg lengths) "
        "wider than the stance width, in the stance sole's frame (the hip roll's range bounds what the IK reaches)",
    )
    counterweight_lift_legs: float = pydantic.Field(0.2, ge=0.0, le=0.5, description="and this high, in leg lengths")
    counterweight_crouch_legs: float = pydantic.Field(
        0.2,
        ge=0.0,
        le=0.4,
        description="meanwhile the pelvis goes this much (in leg lengths) down in the stance sole's tipped frame: on "
        "the sole's edge that moves the CoM back inside it",
    )
    second_step_crouch_legs: float = pydantic.Field(
        0.25,
        ge=0.0,
        le=0.4,
        description="sideways two-step: while the second foot swings in, the pelvis goes this much (in leg lengths) "
        "down, so the body rolls back onto it from lower (0: off)",
    )
    airborne_foot: bool = pydantic.Field(
        True,
        description="a foot the encoders and IMU have off the ground (its sole centre over twice "
        "early_contact_legs) never becomes the IK's base, and a step taken with it swings from where it is, never "
        "lower than that until its descent (robot_idle/pipeline/control/airborne_foot.py)",
    )
    airborne_base_level: float = pydantic.Field(
        2.0,
        ge=0.0,
        le=4.0,
        description="while the IK's base sole is in the air (the other sole, on the ground, read over twice "
        "early_contact_legs below it by the encoders and IMU), the base leg's ankle pitch goal is turned by this many "
        "times the pitch that would level that sole, so it comes down flat rather than on its heel corner "
        "(robot_idle/pipeline/control/airborne_base.py; 0: off)",
    )
    toe_lead: float = pydantic.Field(
        0.5,
        ge=0.0,
        le=2.0,
        description="a sagittal or diagonal step's swing, the stance sole tipped toe down (IMU): the swing sole is "
        "pitched this share of that tilt further toe up than level (the lagging swing leg followed the tipping body "
        "and stubbed its toe)",
    )
    ahead_step_gain: float = pydantic.Field(
        0.8,
        ge=0.5,
        le=2.5,
        description="r_P of a step straight ahead (the capture point at lift-off ahead of the stance toe, within the "
        "sole's diagonal of the stance heading, seen from between the feet)",
    )
    ahead_toe_lead: float = pydantic.Field(
        0.7,
        ge=0.0,
        le=2.0,
        description="toe_lead of a step straight ahead (the same gate as ahead_step_gain)",
    )
    ahead_heel_raise: float = pydantic.Field(
        0.5,
        ge=0.0,
        le=1.0,
        description="a step straight ahead's swing sole is raised by this share of the heel's drop that the toe-up "
        "turn causes (half the sole's length times the turn): the heel of a long sole struck the ground mid-swing",
    )
    ahead_max_forward_legs: float = pydantic.Field(
        0.55,
        ge=0.0,
        le=1.5,
        description="a step straight ahead may land this far (in leg lengths) ahead of the stance sole instead of "
        "max_forward_legs (docs/balance.md, 'The forward edge')",
    )
    ahead_stance_lean: float = pydantic.Field(
        0.2,
        ge=0.0,
        le=1.0,
        description="during a step straight ahead the pelvis goal turns forward about the stance sole by this share "
        "of that sole's toe-down tilt (IMU), so the stance ankle gives with the body instead of rolling the sole over "
        "its toe (robot_idle/pipeline/control/ahead_step.py)",
    )
    ahead_stance_lean_from: float = pydantic.Field(
        0.15,
        ge=0.0,
        le=1.0,
        description="the stance lean starts this far (a share of the swing time) into the swing: from lift-off the "
        "lean's turn of the pelvis, which the lagging swing hip had to make up, let sim/tall's swing toe strike the "
        "ground",
    )
    ahead_stance_lean_full: float = pydantic.Field(
        0.3,
        ge=0.0,
        le=1.0,
        description="and is all there from this far into the swing (ramped in linearly between the two)",
    )
    ahead_transfer_pendulum_times: float = pydantic.Field(
        6.0,
        ge=0.3,
        le=20.0,
        description="after a step straight ahead the robot stands on the new stance this long (in 1/omega) before "
        "another step may start (transfer_pendulum_times otherwise)",
    )
    counterweight_until_rad: float = pydantic.Field(
        0.15,
        ge=0.0,
        le=1.0,
        description="and held out until the stance sole (IMU-tipped) is within this of flat again, the capture point "
        "back inside its outer edge",
    )
    counterweight_max_pendulum_times: float = pydantic.Field(
        8.0,
        ge=1.0,
        le=30.0,
        description="the free foot is down at the latest this long (in 1/omega) after it lifted; it lands when the "
        "IMU-tipped sole height says it is on the ground",
    )
    early_contact_legs: float = pydantic.Field(
        0.018,
        ge=0.0,
        le=0.2,
        description="after mid-swing, a swing sole measured this low (in leg lengths) counts as landed",
    )
    descend_within_soles: float = pydantic.Field(
        0.15,
        ge=0.0,
        le=2.0,
        description="the swing foot comes down once its measured sole is this close (in sole lengths) to its spot",
    )
    descent_pendulum_times: float = pydantic.Field(
        0.39, ge=0.05, le=3.0, description="from the clearance height to the ground, in 1/omega"
    )
    latest_descent_fraction: float = pydantic.Field(
        1.0,
        ge=0.3,
        le=3.0,
        description="the foot comes down at this fraction of the swing even if it is not over its spot",
    )
    max_swing_fraction: float = pydantic.Field(
        1.6, ge=0.5, le=4.0, description="touchdown at the latest at this fraction of the swing"
    )
    support_hold_pendulum_times: float = pydantic.Field(
        0.32,
        ge=0.0,
        le=5.0,
        description="after touchdown the IK's base stays on the old stance foot this long (in 1/omega)",
    )
    transfer_pendulum_times: float = pydantic.Field(
        2.25, ge=0.3, le=10.0, description="after touchdown the weight moves to the new stance's middle (in 1/omega)"
    )
    follow_up_shift_pendulum_times: float = pydantic.Field(
        0.25,
        ge=0.0,
        le=3.0,
        description="the second step of a sideways recovery lifts this soon (in 1/omega) after the first lands",
    )
    follow_up_wait_pendulum_times: float = pydantic.Field(
        3.0,
        ge=0.0,
        le=10.0,
        description="and only once the weight has moved onto the first; not within this long (1/omega): no second step",
    )


class AnkleSettings(StrictModel):
    """Capture-point feedback through the ankles: the pelvis leans against the capture point's offset."""

    gain: float = pydantic.Field(
        0.6, ge=0.0, le=5.0, description="pelvis offset per metre of capture-point offset from the support's middle"
    )
    max_soles: float = pydantic.Field(0.25, ge=0.0, le=1.0, description="bound of that offset, in sole lengths")
    play_encoder_steps: float = pydantic.Field(
        0.5,
        ge=0.0,
        le=5.0,
        description="the capture point's lead moves the offset only once it has moved more than this (in the lead "
        "one encoder step of CoM motion in one tick gives): the encoders' steps, differenced, are velocity noise",
    )
    tipped_rad: float = pydantic.Field(
        0.06, ge=0.0, le=0.5, description="a support sole tilted more than this (IMU) is standing on an edge"
    )
    untip_gain: float = pydantic.Field(
        0.8, ge=0.0, le=3.0, description="then the pelvis moves the CoM back over the soles' middle by this share"
    )
    untip_in_steps: bool = pydantic.Field(
        False,
        description="that also during a corrective step and its transfer (off: with steps from the push's onset, "
        "pulling the CoM back over the old soles threw the robot into the rebound; a sideways two-step keeps it "
        "either way: without it the soles slid while the robot rocked on its new stance)",
    )


class HipSettings(StrictModel):
    """The paper's VPP trunk law (eqs 3.1-3.5, physically consistent form): the ground reaction force is
    directed at a virtual pivot above the CoM; its moment about the hip is the hip torque, which a position
    servo gives as a goal offset of torque / kp."""

    vpp_above_com_legs: float = pydantic.Field(
        0.5, ge=0.0, le=3.0, description="the virtual pivot point this far above the CoM, in leg lengths"
    )
    gain: float = pydantic.Field(1.0, ge=0.0, le=5.0, description="share of the VPP hip torque that is applied")
    max_trunk_rad: float = pydantic.Field(0.35, ge=0.0, le=1.0, description="trunk pitch/roll offset bound")
    active_outside_soles: float = pydantic.Field(
        0.0,
        ge=-0.5,
        le=1.0,
        description="the law acts while the capture point is less than this (in sole widths) inside the soles, "
        "or a step is under way",
    )
    push_share: float = pydantic.Field(
        1.0,
        ge=0.0,
        le=1.0,
        description="the hip strategy, standing with the capture point past both soles: the trunk's lean is "
        "accelerated toward it at this share of the most the hip servos give (their stall torque over the trunk's "
        "inertia, and their speed within their lag); 0: the VPP posture law only",
    )
    reach_share: float = pydantic.Field(
        0.5,
        ge=0.0,
        le=1.0,
        description="the hip strategy's lean uses at most this share of the hip joints' range from the stance, each "
        "way (the rest is left to the IK for the hips' move back and the steps)",
    )


class FallSettings(StrictModel):
    """A fall detected early: stop stepping, take a protective pose."""

    tilt_reach_factor: float = pydantic.Field(
        1.3,
        ge=0.5,
        le=3.0,
        description="trunk tilt (IMU) beyond this many times the tilt that puts the CoM over the farthest "
        "reachable step (atan(reach / CoM height))",
    )
    height_fraction: float = pydantic.Field(
        0.75, ge=0.2, le=0.99, description="CoM below this fraction of its stance height"
    )
    beyond_reach_factor: float = pydantic.Field(
        1.0,
        ge=1.0,
        le=5.0,
        description="the capture point this many times farther from the nearest sole than any step can reach",
    )
    crouch_legs: float = pydantic.Field(0.2, ge=0.0, le=0.5, description="protective pose: pelvis lowered this much")


class BalanceSettings(StrictModel):
    """configs/behaviour.yaml ``balance:``."""

    # The support foot's switching rule is the stand's (the stand controller is this one's quiet stance):
    # one key for both.
    replaced_keys = {
        "support_switch_hysteresis_soles": "stand.support_switch_hysteresis_soles (one key for quiet stance and "
        "the balance controller)"
    }
    strategies: StrategySettings = StrategySettings()
    trigger: StepTriggerSettings = StepTriggerSettings()
    shift: WeightShiftSettings = WeightShiftSettings()
    step: StepSettings = StepSettings()
    ankle: AnkleSettings = AnkleSettings()
    hip: HipSettings = HipSettings()
    fall: FallSettings = FallSettings()
    recovered_stance: RecoveredStanceSettings = RecoveredStanceSettings()


@dataclass(frozen=True)
class BalanceScale:
    """BalanceSettings in one robot's metres and seconds."""

    body: BodyScale
    swing_s: float
    shift_max_s: float
    shift_move_s: float
    servo_lead_s: float
    lift_m: float
    touchdown_depth_m: float
    max_forward_m: float
    ahead_max_forward_m: float
    max_backward_m: float
    min_width_m: float
    max_width_m: float
    sole_gap_m: float
    early_contact_height_m: float
    descend_within_m: float
    descent_s: float
    support_hold_s: float
    transfer_s: float
    ahead_transfer_s: float
    follow_up_shift_s: float
    follow_up_wait_s: float
    counterweight_width_m: float
    counterweight_lift_m: float
    counterweight_max_s: float
    counterweight_crouch_m: float
    sideways_trigger_outside_m: float
    fall_tilt_rad: float
    settle_s: float
    trigger_outside_m: float
    trigger_predict_s: float
    unloaded_margin_m: float
    ankle_max_m: float
    ankle_play_m: float
    vpp_above_com_m: float
    hip_active_outside_m: float
    crouch_m: float

    @staticmethod
    def of(settings: BalanceSettings, body: BodyScale, tick_s: float = 0.01) -> BalanceScale:
        t, leg, sole_w, sole_l = body.pendulum_time_s, body.leg_m, body.sole_width_m, body.sole_length_m
        s = settings.step
        return BalanceScale(
            body=body,
            swing_s=s.swing_pendulum_times * t,
            shift_max_s=settings.shift.max_pendulum_times * t,
            shift_move_s=settings.shift.move_pendulum_times * t,
            servo_lead_s=s.servo_lead_lags * body.servo_lag_s + tick_s,
            lift_m=s.lift_legs * leg,
            touchdown_depth_m=s.touchdown_depth_legs * leg,
            max_forward_m=s.max_forward_legs * leg,
            ahead_max_forward_m=s.ahead_max_forward_legs * leg,
            max_backward_m=s.max_backward_legs * leg,
            min_width_m=body.stance_width_m,
            max_width_m=body.stance_width_m + s.max_outward_legs * leg,
            sole_gap_m=s.sole_gap_soles * sole_w,
            early_contact_height_m=s.early_contact_legs * leg,
            descend_within_m=s.descend_within_soles * sole_l,
            descent_s=s.descent_pendulum_times * t,
            support_hold_s=s.support_hold_pendulum_times * t,
            transfer_s=s.transfer_pendulum_times * t,
            ahead_transfer_s=s.ahead_transfer_pendulum_times * t,
            follow_up_shift_s=s.follow_up_shift_pendulum_times * t,
            follow_up_wait_s=s.follow_up_wait_pendulum_times * t,
            counterweight_width_m=body.stance_width_m + s.counterweight_out_legs * leg,
            counterweight_lift_m=s.counterweight_lift_legs * leg,
            counterweight_max_s=s.counterweight_max_pendulum_times * t,
            counterweight_crouch_m=s.counterweight_crouch_legs * leg,
            sideways_trigger_outside_m=settings.trigger.sideways_outside_soles * sole_w,
            fall_tilt_rad=settings.fall.tilt_reach_factor
            * math.atan(
                (0.5 * body.stance_width_m + 0.5 * sole_w + max(s.max_outward_legs, s.max_forward_legs) * leg)
                / body.com_height_m
            ),
            settle_s=settings.trigger.settle_pendulum_times * t,
            trigger_outside_m=settings.trigger.outside_support_soles * sole_w,
            trigger_predict_s=settings.trigger.predict_pendulum_times * t,
            unloaded_margin_m=settings.shift.unloaded_margin_soles * sole_w,
            ankle_max_m=settings.ankle.max_soles * sole_l,
            ankle_play_m=settings.ankle.play_encoder_steps
            * body.encoder_step_rad
            * body.com_height_m
            / (tick_s * body.omega_rad_s),
            vpp_above_com_m=settings.hip.vpp_above_com_legs * leg,
            hip_active_outside_m=settings.hip.active_outside_soles * sole_w,
            crouch_m=settings.fall.crouch_legs * leg,
        )

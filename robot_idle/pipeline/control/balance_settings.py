"""BalanceSettings: the stepping balance controller's tuning (configs/behaviour.yaml ``balance:``)."""

from __future__ import annotations

import pydantic

from robot_idle.config.loader import StrictModel


class StepTriggerSettings(StrictModel):
    """When standing still is no longer enough."""

    outside_support_m: float = pydantic.Field(
        0.0,
        ge=-0.02,
        le=0.05,
        description="a step starts when the capture point is this far outside both soles' support polygon",
    )
    settle_s: float = pydantic.Field(
        0.3, ge=0.0, le=5.0, description="quiet double stance before the stance is called settled"
    )
    max_steps: int = pydantic.Field(2, ge=1, le=6, description="corrective steps in a row before standing it out")


class WeightShiftSettings(StrictModel):
    """Taking the weight off the swing foot before it lifts (a loaded foot cannot step)."""

    max_s: float = pydantic.Field(0.12, gt=0.0, le=1.0, description="lift the foot at the latest after this long")
    unloaded_margin_m: float = pydantic.Field(
        0.0,
        ge=-0.05,
        le=0.05,
        description="the swing foot counts as unloaded once the lateral capture point is this far inside "
        "the stance sole's inner edge",
    )
    pelvis_over_stance_fraction: float = pydantic.Field(
        0.5, ge=0.0, le=1.5, description="how far toward the stance sole the pelvis moves (1 = over its centre)"
    )


class StepSettings(StrictModel):
    """Foot placement and the swing (the paper's r_P is ``step_gain``)."""

    swing_s: float = pydantic.Field(0.24, ge=0.1, le=1.0, description="lift-off to touchdown")
    servo_lead_s: float = pydantic.Field(
        0.06,
        ge=0.0,
        le=0.3,
        description="the swing target runs this far ahead on its path: position servos lag their goal",
    )
    lift_m: float = pydantic.Field(0.02, ge=0.0, le=0.1, description="swing foot clearance at mid-swing")
    touchdown_depth_m: float = pydantic.Field(
        0.002, ge=0.0, le=0.02, description="the swing target ends this far below the ground so the foot lands"
    )
    step_gain: float = pydantic.Field(
        1.15,
        ge=0.5,
        le=2.5,
        description="r_P: the foot lands at stance + r_P (capture point at touchdown - stance), sagittally",
    )
    retarget_until_fraction: float = pydantic.Field(
        0.6, ge=0.0, le=1.0, description="the landing spot follows the capture point until this fraction of the swing"
    )
    max_forward_m: float = pydantic.Field(0.08, ge=0.0, le=0.3, description="step limits relative to the stance sole")
    max_backward_m: float = pydantic.Field(0.07, ge=0.0, le=0.3, description="longest step backward")
    min_width_m: float = pydantic.Field(0.092, ge=0.0, le=0.3, description="sole centre to sole centre, sideways")
    max_width_m: float = pydantic.Field(
        0.15, ge=0.0, le=0.4, description="widest a step may land, sole centre to sole centre"
    )
    early_contact_height_m: float = pydantic.Field(
        0.004,
        ge=0.0,
        le=0.03,
        description="after mid-swing, a swing sole measured this low counts as landed (it met the ground early)",
    )
    descend_within_m: float = pydantic.Field(
        0.015,
        ge=0.0,
        le=0.1,
        description="the swing foot comes down once its measured sole is this close (horizontally) to its landing spot",
    )
    descent_s: float = pydantic.Field(0.06, ge=0.01, le=0.5, description="from the clearance height to the ground")
    latest_descent_fraction: float = pydantic.Field(
        1.0,
        ge=0.3,
        le=3.0,
        description="the foot comes down at this fraction of swing_s even if it is not over its spot",
    )
    max_swing_fraction: float = pydantic.Field(
        1.6, ge=0.5, le=4.0, description="touchdown at the latest at this fraction of swing_s"
    )
    support_hold_s: float = pydantic.Field(
        0.05,
        ge=0.0,
        le=1.0,
        description="after touchdown the IK's base stays on the old stance foot this long (the landed foot settles on "
        "its recorded pose first)",
    )
    transfer_s: float = pydantic.Field(
        0.35, ge=0.05, le=2.0, description="after touchdown: weight moves to the middle of the new stance"
    )


class BalanceSettings(StrictModel):
    """configs/behaviour.yaml ``balance:``."""

    trigger: StepTriggerSettings = StepTriggerSettings()
    shift: WeightShiftSettings = WeightShiftSettings()
    step: StepSettings = StepSettings()
    support_switch_hysteresis_m: float = pydantic.Field(
        0.004,
        ge=0.0,
        le=0.05,
        description="the support foot switches once the CoM (in a step: the capture point) is this far past the feet's midline",
    )

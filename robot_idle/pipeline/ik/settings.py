"""IKSettings: the whole-body IK's tuning, validated from YAML (units in every name).

Costs are squared weighted errors: an effector ``position_weight_per_m`` of 1000 makes a
1 mm error cost 1. The support foot is not weighted: it is the base and never moves.
Priorities come from the weights (swing foot above pelvis above head and hands): they
only matter when targets conflict or are out of reach; reachable targets are all met.
"""

from __future__ import annotations

from pathlib import Path

import pydantic

from robot_idle.config.loader import StrictModel, load_yaml_model


class PoseWeights(StrictModel):
    """One effector's weights: the cost of its error is (weight * error)^2."""

    position_weight_per_m: float = pydantic.Field(ge=0, le=1e6, description="weight on the position error")
    orientation_weight_per_rad: float = pydantic.Field(ge=0, le=1e6, description="weight on the orientation error")


class GazeWeights(StrictModel):
    """The head's weight: only the line of sight's direction is a target."""

    direction_weight_per_rad: float = pydantic.Field(
        ge=0, le=1e6, description="weight on the angle between the head's +x axis and the gaze target"
    )


class IKSettings(StrictModel):
    """The whole-body IK's tuning (docs/ik.md); applies live when the file is saved."""

    iterations_per_tick: int = pydantic.Field(
        default=4, ge=1, le=50, description="most solver iterations per tick (it stops early once within tolerance)"
    )
    # Levenberg-Marquardt term on each iteration's step: keeps steps finite near singularities
    # (a straight knee) and holds the previous solution where the targets say nothing.
    damping_weight_per_rad: float = pydantic.Field(
        default=0.05, gt=0, le=1e3, description="Levenberg-Marquardt damping on each iteration's joint step"
    )
    # Pull toward the robot's stance, for redundant joints and out-of-reach directions.
    stance_weight_per_rad: float = pydantic.Field(
        default=0.002, ge=0, le=1e3, description="pull of every joint toward the robot's stance"
    )
    position_tolerance_m: float = pydantic.Field(
        default=0.00005, gt=0, le=0.1, description="an effector this close to its target position is on target"
    )
    orientation_tolerance_rad: float = pydantic.Field(
        default=0.0005, gt=0, le=0.5, description="an effector this close to its target orientation is on target"
    )
    # Fraction of each servo's no-load speed a tick may use (the per-tick step is capped
    # at speed_cap_scale * max_speed_rad_s * dt_s). At or below the safety filter's speed scale,
    # so the filter never cuts a step the IK reported as achieved.
    speed_cap_scale: float = pydantic.Field(
        default=0.9, gt=0, le=1.0, description="fraction of each servo's no-load speed one tick's solution may use"
    )
    # Errors are clamped to these per iteration so a far target pulls, but never with a
    # linearisation that is meaningless at that distance.
    max_position_error_per_iteration_m: float = pydantic.Field(
        default=0.05, gt=0, le=1.0, description="position errors are clamped to this per iteration"
    )
    max_orientation_error_per_iteration_rad: float = pydantic.Field(
        default=0.5, gt=0, le=3.15, description="orientation errors are clamped to this per iteration"
    )
    swing_foot: PoseWeights = PoseWeights(position_weight_per_m=3000.0, orientation_weight_per_rad=1000.0)
    pelvis: PoseWeights = PoseWeights(position_weight_per_m=1000.0, orientation_weight_per_rad=300.0)
    head: GazeWeights = GazeWeights(direction_weight_per_rad=3.0)
    # Hand orientation weights apply only when a target gives a hand rotation.
    left_hand: PoseWeights = PoseWeights(position_weight_per_m=30.0, orientation_weight_per_rad=1.0)
    right_hand: PoseWeights = PoseWeights(position_weight_per_m=30.0, orientation_weight_per_rad=1.0)

    @classmethod
    def load(cls, path: Path) -> IKSettings:
        """Settings from a YAML file holding these keys at its top level."""
        return load_yaml_model(Path(path), cls)

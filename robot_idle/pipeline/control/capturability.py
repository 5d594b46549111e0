"""N-step capturability (finite-foot LIPM, Koolen et al. 2012) with the robot's own steps, and the recovery it picks.

The legs are the LIPM's massless strut, the CoP anywhere in the stance sole. Along a direction u, with r_max the sole's
reach from its centre along u, the capture point may lie up to d_N from the stance sole's centre for the robot to stop
in N steps, each landing dt after the last, the k-th one l_k along u from the sole it leaves (Koolen's recursion
folded from the last step: d_(N-1) is what the remaining steps capture from the stance the first one makes):

    D = r_max;  D = (D - r_max + l_k) exp(-omega dt) + r_max  for k = N .. 1.

So the first step counts with exp(-omega dt), the second with its square. benchmarks/push.py prints these bounds
from the same function (one source), and the controller (balance.py) chooses each recovery from them
(``choose_recovery``): in place while the loaded soles hold the capture point (the trigger's check), else the
one-step option with the largest margin that captures (the free foot on its own side, or across the stance foot
where the hip roll's range allows a crossing step), else the two-step with the largest margin that captures (the
free foot in under the body then the loaded one out, or out then in). Where none captures, the LIPM has no
recovery to offer; ``fallback`` is then the one taken (docs/balance.md, "The recovery chosen from capturability").

The steps the legs can take (``StepReach``) come from the robot: the step limits in leg lengths, the soles never
closer than a gap (the collision-free limit for steps on the swing foot's own side), a crossing step only if the
hip roll turns the leg far enough inward to carry its sole past the stance sole, and the step time the servos allow.
"""

from __future__ import annotations

import collections
import enum
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from robot_idle.geometry.pose import Pose
from robot_idle.geometry.side import Side
from robot_idle.pipeline.control.balance_settings import BalanceScale
from robot_idle.pipeline.control.nominal import NominalBody
from robot_idle.pipeline.control.placement import relative_to
from robot_idle.pipeline.control.stance_kinematics import StanceKinematics
from robot_idle.pipeline.control.support import side_sign
from robot_idle.robot.model import RobotModel


def capturable_distance_m(
    cop_reach_m: float,
    step_lengths_m: Sequence[float],
    step_time_s: float,
    omega_rad_s: float,
    stop_early: bool = True,
) -> float:
    """d_N along the push: how far from the stance sole's centre the capture point may be for the steps to stop it.

    ``step_lengths_m`` in the order taken; ``stop_early``: the robot may stop where a further step would not pay
    (each fold at least r_max), so the bound is the best prefix's; without it, all the steps are taken."""
    decay = math.exp(-omega_rad_s * step_time_s)
    d = cop_reach_m
    for length in reversed(step_lengths_m):
        d = (d - cop_reach_m + length) * decay + cop_reach_m
        if stop_early:
            d = max(cop_reach_m, d)
    return d


def sole_reach_m(direction: np.ndarray, length_m: float, width_m: float) -> float:
    """r_max: the farthest a rectangular sole's CoP goes from its centre along ``direction`` (unit, sole frame)."""
    return 0.5 * (abs(float(direction[0])) * length_m + abs(float(direction[1])) * width_m)


def crossing_roll_rad(robot: RobotModel, nominal: NominalBody, in_width_m: float) -> tuple[float, float]:
    """(needed, available) inward hip roll for a crossing step: the swing sole carried from its stance place to the
    far side of the other sole, their centres ``in_width_m`` apart sideways (the soles clear), the leg at its stance
    length, turning about the hip roll's axis.

    The hip roll is the topmost joint of a leg turning about the forward axis; inward is the way that moves the sole
    toward the other foot; available is what the joint range leaves of that way from the stance angle. The smaller of
    the two legs' (a robot without such a joint has none)."""
    model = robot.model
    stance = StanceKinematics.of(robot, nominal)
    data = stance.data
    ours = stance.joint_index
    forward = np.array([1.0, 0.0, 0.0])
    needed: list[float] = []
    available: list[float] = []
    width = float(np.linalg.norm((nominal.feet[Side.LEFT].pos_m - nominal.feet[Side.RIGHT].pos_m)[:2]))
    for side in Side:
        sole, _ = robot.feet[side].frame.pose(data)
        toward = nominal.feet[side.other].pos_m[:2] - nominal.feet[side].pos_m[:2]
        toward = toward / max(float(np.linalg.norm(toward)), 1e-9)
        roll: int | None = None
        for j in stance.leg_joints(model, side):
            if abs(float(data.xaxis[j] @ forward)) > 0.9:
                roll = j  # walking up the chain: the last one found is the topmost
        if roll is None:
            needed.append(math.pi)
            available.append(0.0)
            continue
        i = ours[roll]
        arm = sole - data.xanchor[roll]
        axis = data.xaxis[roll] / float(np.linalg.norm(data.xaxis[roll]))
        # The arm in the plane normal to the axis: its sideways part toward the other foot, and its length.
        radial = arm - float(arm @ axis) * axis
        radius = max(float(np.linalg.norm(radial)), 1e-9)
        lateral = float(radial[:2] @ toward)
        # The sole goes from ``lateral`` to past the other sole, on a circle of ``radius`` about the roll axis.
        far = (lateral + width + in_width_m) / radius
        near = max(-1.0, min(1.0, lateral / radius))
        needed.append(math.asin(far) - math.asin(near) if far <= 1.0 else math.pi)
        inward_sign = float(np.cross(axis, radial)[:2] @ toward)
        q = float(robot.stance_rad[i])
        left_in_range = float(robot.upper_rad[i]) - q if inward_sign > 0.0 else q - float(robot.lower_rad[i])
        available.append(max(0.0, left_in_range))
    return max(needed), min(available)


@dataclass(frozen=True)
class StepReach:
    """The steps the legs can take, relative to the stance sole (its heading frame), and how long one takes."""

    forward_m: float  # the swing sole's centre at most this far ahead of the stance sole's
    backward_m: float  # ... or behind it
    out_m: float  # on the swing foot's own side: sole centres at most this far apart sideways (the widest stance)
    in_m: float  # ... and at least this (the soles' inner edges a gap apart: they never touch)
    crossover_m: float | None  # a crossing step lands its centre up to this far past the stance sole's; None: the
    # hip roll cannot carry the leg across (``crossing_roll_rad``)
    step_time_s: float  # trigger to touchdown: the weight shift and the swing, or what the servos' speed needs
    crossing_roll_needed_rad: float
    crossing_roll_available_rad: float

    @staticmethod
    def of(robot: RobotModel, nominal: NominalBody, scale: BalanceScale) -> StepReach:
        body = scale.body
        in_m = body.sole_width_m + scale.sole_gap_m
        needed, available = crossing_roll_rad(robot, nominal, in_m)
        return StepReach(
            forward_m=scale.max_forward_m,
            backward_m=scale.max_backward_m,
            out_m=scale.max_width_m,
            in_m=in_m,
            crossover_m=in_m if needed <= available else None,
            step_time_s=step_time_s(scale),
            crossing_roll_needed_rad=needed,
            crossing_roll_available_rad=available,
        )


def longest_step_m(scale: BalanceScale) -> float:
    """The farthest a swing sole goes from where it stands: ahead, back, or out from the stance to the widest."""
    return max(scale.max_forward_m, scale.max_backward_m, scale.max_width_m - scale.body.stance_width_m)


def step_time_s(scale: BalanceScale) -> float:
    """Trigger to touchdown: the weight shift (at most ``shift_max_s``), then the swing, which takes at least what the
    leg servos need to turn the hip through the longest step at their no-load speed after one servo lag."""
    body = scale.body
    servo_swing_s = body.servo_lag_s + math.atan2(longest_step_m(scale), body.leg_m) / max(body.leg_speed_rad_s, 1e-6)
    return scale.shift_max_s + max(scale.swing_s, servo_swing_s)


class Recovery(enum.Enum):
    """What a recovery does: the choice ``choose_recovery`` makes, named in the run's report."""

    IN_PLACE = "in_place"  # ankle and hip: the loaded soles hold the capture point
    STEP = "step"  # one step of the free foot, on its own side (forward, back, wide)
    CROSSOVER = "crossover"  # one step of the free foot across the stance foot
    IN_THEN_OUT = "in_then_out"  # the free foot in under the body, then the loaded foot out
    OUT_THEN_IN = "out_then_in"  # the free foot out wide (a counterweight against the roll), then the loaded one in

    @property
    def steps(self) -> int:
        return {Recovery.IN_PLACE: 0, Recovery.STEP: 1, Recovery.CROSSOVER: 1}.get(self, 2)


@dataclass(frozen=True)
class RecoveryOption:
    kind: Recovery
    forward_m: tuple[
        float, ...
    ]  # each step's length ahead (toward the capture point's side, x), from the sole it leaves
    outward_m: tuple[float, ...]  # ... and sideways toward the capture point's side (y)
    margin_along_m: float  # how far inside the region these steps capture the capture point lies, along x
    margin_across_m: float  # ... and along y

    @property
    def margin_m(self) -> float:
        """The smaller axis's: >= 0 captures."""
        return min(self.margin_along_m, self.margin_across_m)

    @property
    def captures(self) -> bool:
        return self.margin_m >= 0.0


@dataclass(frozen=True)
class RecoveryChoice:
    chosen: RecoveryOption
    options: tuple[RecoveryOption, ...]
    beyond_lipm: bool  # no option captures: the chosen one is ``fallback``, not the LIPM's
    sideways: bool  # the stance sole does not hold the capture point sideways: a two-step is a sideways one

    def as_dict(self) -> dict[str, object]:
        return {
            "recovery": self.chosen.kind.value,
            "margin_mm": round(1000.0 * self.chosen.margin_m, 1),
            "captures": self.chosen.captures,
            "beyond_lipm": self.beyond_lipm,
            "margins_mm": {o.kind.value: round(1000.0 * o.margin_m, 1) for o in self.options},
        }


def recovery_options(
    capture_point_m: np.ndarray, sole_length_m: float, sole_width_m: float, reach: StepReach, omega_rad_s: float
) -> tuple[RecoveryOption, ...]:
    """Each recovery the legs allow, with its LIPM margin.

    ``capture_point_m``: (x, y) from the stance sole's centre in its heading frame, y toward the stance foot's outer
    side (away from the free foot). The LIPM is separable in x and y, and so are a rectangular sole's CoP and a box of
    landing places, so the capture region of a sequence of steps is the product of the two axes' (Koolen's d_N on
    each, the sole's half length or half width as r_max). The free foot lands on its own side of the stance foot,
    -out_m .. -in_m sideways, or across it, +in_m .. +crossover_m; a second step, of the loaded foot, lands on its own
    side of the first, +in_m .. +out_m; ahead or behind, up to the step limits. Each step goes as far toward the
    capture point as those allow. The margin is the smaller axis's d_N less the capture point's distance on it, for
    the steps up to where the recovery does best (it may stop after any of them: the last soles down hold it)."""
    x, y = float(capture_point_m[0]), float(capture_point_m[1])
    ahead = reach.forward_m if x >= 0.0 else reach.backward_m
    toward = 1.0 if y >= 0.0 else -1.0  # sideways lengths counted toward the capture point's side

    def option(kind: Recovery, outward: tuple[float, ...]) -> RecoveryOption:
        t, w = reach.step_time_s, omega_rad_s
        forward = (ahead,) * len(outward)
        best = (-math.inf, -math.inf)
        for n in range(len(outward) + 1):  # the recovery may stop after any of its steps, on both axes at once
            along = capturable_distance_m(0.5 * sole_length_m, forward[:n], t, w, stop_early=False) - abs(x)
            sideways = tuple(toward * v for v in outward[:n])
            across = capturable_distance_m(0.5 * sole_width_m, sideways, t, w, stop_early=False) - abs(y)
            if min(along, across) > min(best):
                best = (along, across)
        return RecoveryOption(kind, forward, outward, best[0], best[1])

    own = -reach.out_m if toward < 0.0 else -reach.in_m  # the free foot's own side, as far toward y as it goes
    plans: list[tuple[Recovery, tuple[float, ...]]] = [
        (Recovery.IN_PLACE, ()),
        (Recovery.STEP, (own,)),
        (Recovery.IN_THEN_OUT, (-reach.in_m, reach.out_m)),
        (Recovery.OUT_THEN_IN, (-reach.out_m, reach.in_m)),
    ]
    if reach.crossover_m is not None:
        plans.insert(2, (Recovery.CROSSOVER, (reach.crossover_m if toward > 0.0 else reach.in_m,)))
    return tuple(option(kind, outward) for kind, outward in plans)


def choose_recovery(options: Sequence[RecoveryOption], outward: bool, sideways_fallback: Recovery) -> RecoveryChoice:
    """In place if it captures; else the one-step option with the largest margin that captures; else the two-step
    with the largest margin that captures; else (none does: the push is beyond every region the LIPM gives these
    steps) the fallback: ``sideways_fallback`` where the stance sole cannot hold the capture point sideways and it
    lies on that sole's outer side (``outward``), the one step otherwise."""
    in_place = next(o for o in options if o.kind is Recovery.IN_PLACE)
    sideways = outward and in_place.margin_across_m < 0.0
    for steps in (0, 1, 2):
        capturing = [o for o in options if o.kind.steps == steps and o.captures]
        if capturing:
            return RecoveryChoice(max(capturing, key=lambda o: o.margin_m), tuple(options), False, sideways)
    fallback = sideways_fallback if sideways else Recovery.STEP
    return RecoveryChoice(next(o for o in options if o.kind is fallback), tuple(options), True, sideways)


KEPT_RECORDS = 200  # the report's recoveries: the last this many in full


class RecoveryPlanner:
    """The controller's side: the robot's reach once, a choice per recovery, and the choices kept for the report."""

    def __init__(
        self, robot: RobotModel, nominal: NominalBody, scale: BalanceScale, sideways_fallback: Recovery
    ) -> None:
        self.robot = robot
        self.reach = StepReach.of(robot, nominal, scale)
        self.omega_rad_s = scale.body.omega_rad_s
        self.sideways_fallback = sideways_fallback
        # The last choices in full and a count of every kind: a robot left running all day must not grow.
        self.records: collections.deque[dict[str, object]] = collections.deque(maxlen=KEPT_RECORDS)
        self.counts: collections.Counter[str] = collections.Counter()

    def evaluate(self, stance: Side, stance_pose: Pose, capture_point_m: np.ndarray) -> RecoveryChoice:
        """The recovery for the capture point ``capture_point_m`` (ground) with ``stance`` loaded."""
        rel = relative_to(stance_pose, capture_point_m)
        outward = float(rel[1]) * side_sign(stance)  # toward the stance foot's outer side, away from the free foot
        foot = self.robot.feet[stance]
        xi = np.array([float(rel[0]), outward])
        options = recovery_options(xi, foot.length_m, foot.width_m, self.reach, self.omega_rad_s)
        return choose_recovery(options, outward > 0.0, self.sideways_fallback)

    def crosses(self, stance: Side, stance_pose: Pose, capture_point_m: np.ndarray) -> bool:
        """``evaluate`` chooses the crossing step: never where the hip roll cannot carry the leg across (no crossing
        option), so the trigger's check past the outer edge skips the options then (it asks every tick there)."""
        if self.reach.crossover_m is None:
            return False
        return self.evaluate(stance, stance_pose, capture_point_m).chosen.kind is Recovery.CROSSOVER

    def choose(self, t_s: float, stance: Side, stance_pose: Pose, capture_point_m: np.ndarray) -> RecoveryChoice:
        """``evaluate``, kept for the report: the recovery a step starts."""
        choice = self.evaluate(stance, stance_pose, capture_point_m)
        self.records.append({"t_s": round(t_s, 3), "stance": stance.value, **choice.as_dict()})
        self.counts[choice.chosen.kind.value] += 1
        return choice

    def report(self) -> dict[str, object]:
        reach = self.reach
        return {
            "recoveries": list(self.records),
            "recovery_counts": dict(self.counts),
            "step_reach": {
                "forward_m": round(reach.forward_m, 4),
                "backward_m": round(reach.backward_m, 4),
                "out_m": round(reach.out_m, 4),
                "in_m": round(reach.in_m, 4),
                "crossover_m": None if reach.crossover_m is None else round(reach.crossover_m, 4),
                "crossing_hip_roll_rad": [
                    round(reach.crossing_roll_needed_rad, 3),
                    round(reach.crossing_roll_available_rad, 3),
                ],
                "step_time_s": round(reach.step_time_s, 3),
            },
        }

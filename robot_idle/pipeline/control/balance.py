"""Standing balance with corrective steps: the paper's base controller for a servo humanoid.

Same role as StandController (``cycle(state, dt) -> ControllerOutput``). While the capture
point stays inside both soles it stands exactly like StandController. When a push carries the
capture point outside them (by more than the ankles and friction absorb) and a step can help,
it steps:

1. the foot the capture point heads toward is loaded and stays; the other is the swing foot
   (for a straight forward or backward push: the foot that already carries less weight);
2. SHIFT: the pelvis moves over the stance foot until the lateral capture point is inside
   that sole, so the swing foot is unloaded before it lifts (a loaded foot cannot step);
3. SWING: the foot lifts and travels to where the capture point will be at touchdown,
   stance + r_P (xi(T) - stance), xi(T) from the LIPM with the centre of pressure at the
   stance sole's edge, re-aimed through the first part of the swing, inside the step limits;
4. TRANSFER: both feet down, the pelvis moves to the middle of the new stance;
5. STAND again; if the capture point is still outside the new stance, another step.

Swing targets are planned on level ground (the gravity frame) and handed to the IK in the
plan frame of the support sole, which tips when the robot rolls onto an edge; the IMU-based
state supplies that tilt.
"""

from __future__ import annotations

import numpy as np

from robot_idle.geometry.pose import Pose
from robot_idle.geometry.side import Side
from robot_idle.pipeline.control.balance_settings import BalanceSettings
from robot_idle.pipeline.control.nominal import NominalBody
from robot_idle.pipeline.control.output import ControllerOutput, Phase
from robot_idle.pipeline.control.pendulum import capture_point_after
from robot_idle.pipeline.control.placement import place_step
from robot_idle.pipeline.control.stepping import StepMachine, StepPhase
from robot_idle.pipeline.control.support import (
    convex_hull,
    distance_outside,
    lateral_axis,
    nearest_in,
    side_sign,
    sole_corners,
)
from robot_idle.pipeline.control.swing import lift_profile_rise, swing_pose
from robot_idle.pipeline.control.tipped_state import TippedBodyState
from robot_idle.pipeline.estimate import BodyState
from robot_idle.profiles import smootherstep
from robot_idle.robot.model import RobotModel


class _Blend:
    """A minimum-jerk move of a point from where it is to a goal over a duration."""

    def __init__(self, start: np.ndarray) -> None:
        self.start = start.copy()
        self.goal = start.copy()
        self.t0 = 0.0
        self.duration_s = 1.0

    def to(self, goal: np.ndarray, t_s: float, duration_s: float, now: np.ndarray) -> None:
        self.start, self.goal, self.t0, self.duration_s = now.copy(), goal.copy(), t_s, max(duration_s, 1e-3)

    def at(self, t_s: float) -> np.ndarray:
        return self.start + smootherstep((t_s - self.t0) / self.duration_s) * (self.goal - self.start)


class BalanceController:
    """``cycle(state, dt) -> ControllerOutput``: quiet stance, and corrective steps when pushed."""

    def __init__(self, robot: RobotModel, nominal: NominalBody, settings: BalanceSettings | None = None) -> None:
        self.robot = robot
        self.nominal = nominal
        self.settings = settings or BalanceSettings()
        self.feet: dict[Side, Pose] = dict(nominal.feet)
        self.support = Side.LEFT
        self.machine = StepMachine(self.settings)
        self._pelvis_over_feet = nominal.pelvis.pos_m - self._mid_feet()
        self._com_from_pelvis = nominal.com_m - nominal.pelvis.pos_m
        self._pelvis = _Blend(nominal.pelvis.pos_m)
        self._swing_start = nominal.feet[Side.RIGHT]
        self._swing_target = nominal.feet[Side.RIGHT]  # level frame
        self._descent_started_s: float | None = None
        self._descent_from = nominal.feet[Side.RIGHT].pos_m.copy()
        self._swing_now = nominal.feet[Side.RIGHT].pos_m.copy()

    # -- geometry --------------------------------------------------------------------------
    def _mid_feet(self) -> np.ndarray:
        mid = 0.5 * (self.feet[Side.LEFT].pos_m + self.feet[Side.RIGHT].pos_m)
        return np.array([mid[0], mid[1], 0.0])

    def _stance_pelvis(self) -> np.ndarray:
        return self._mid_feet() + self._pelvis_over_feet

    def _hull(self) -> np.ndarray:
        corners = [sole_corners(self.feet[s], self.robot.feet[s]) for s in Side]
        return convex_hull(np.vstack(corners))

    def _lateral_axis(self) -> np.ndarray:
        return lateral_axis(self.feet)

    def _lateral_from(self, side: Side, point: np.ndarray) -> float:
        """How far ``point`` lies from ``side``'s sole centre toward the other foot."""
        inward = -side_sign(side) * self._lateral_axis()
        return float((point[:2] - self.feet[side].pos_m[:2]) @ inward)

    # -- decisions ---------------------------------------------------------------------------
    def _update_support_by_com(self, com: np.ndarray) -> None:
        # The IK's base is the foot nearer the centre of mass (hysteresis: no flip-flopping).
        offset = float((com[:2] - self._mid_feet()[:2]) @ self._lateral_axis())
        h = self.settings.support_switch_hysteresis_m
        if self.support is Side.LEFT and offset < -h:
            self.support = Side.RIGHT
        elif self.support is Side.RIGHT and offset > h:
            self.support = Side.LEFT

    def _choose_stance(self, xi: np.ndarray) -> Side:
        offset = float((xi[:2] - self._mid_feet()[:2]) @ self._lateral_axis())
        if abs(offset) > self.settings.support_switch_hysteresis_m:
            return Side.LEFT if offset > 0 else Side.RIGHT
        return self.support

    def _step_can_help(self, stance: Side, xi: np.ndarray) -> bool:
        # The swing foot cannot cross the stance leg: a capture point out past the stance sole's
        # outer edge is beyond any step's reach.
        half_width = 0.5 * self.robot.feet[stance].width_m
        return self._lateral_from(stance, xi) >= -half_width

    def _swing_unloaded(self, stance: Side, xi: np.ndarray) -> bool:
        half_width = 0.5 * self.robot.feet[stance].width_m
        return self._lateral_from(stance, xi) <= half_width - self.settings.shift.unloaded_margin_m

    def _aim(self, stance: Side, state: BodyState, time_to_touchdown_s: float) -> Pose:
        xi = state.capture_point_m
        cop = nearest_in(xi, sole_corners(self.feet[stance], self.robot.feet[stance]))
        xi_td = capture_point_after(xi, cop, state.omega_rad_s, time_to_touchdown_s)
        return place_step(self.feet[stance], side_sign(stance.other), xi_td, self.settings.step).target

    # -- the tick ----------------------------------------------------------------------------
    def initial_support(self) -> tuple[Side, Pose]:
        return self.support, self.feet[self.support]

    @property
    def steps_taken(self) -> int:
        return self.machine.total_steps

    @property
    def phase(self) -> StepPhase:
        return self.machine.status.phase

    def cycle(self, state: BodyState | None, dt_s: float) -> ControllerOutput:
        if state is None:
            return self._output(Phase.DOUBLE_SUPPORT, self.feet[self.support.other], True, 0.0)
        s = self.settings
        t = state.t_s
        status = self.machine.status
        xi = state.capture_point_m
        if status.phase is StepPhase.STAND:
            self._update_support_by_com(state.com_m)
            outside = distance_outside(xi, self._hull())
            if outside > s.trigger.outside_support_m and self.machine.may_step(t):
                stance = self._choose_stance(xi)
                if self._step_can_help(stance, xi):
                    self.machine.start_step(t, stance)
                    self.support = stance
                    # Sideways only: the sagittal capture point is the step's business.
                    axis = self._lateral_axis()
                    over = float((self.feet[stance].pos_m - self._mid_feet())[:2] @ axis) * axis
                    goal = self._stance_pelvis() + s.shift.pelvis_over_stance_fraction * np.array(
                        [over[0], over[1], 0.0]
                    )
                    self._pelvis.to(goal, t, s.shift.max_s, self._pelvis.at(t))
            elif outside > -0.01:
                self.machine.note_disturbed(t)
        status = self.machine.status
        if status.phase is StepPhase.SHIFT:
            if self._swing_unloaded(status.stance, xi) or status.elapsed_s(t) >= s.shift.max_s:
                self.machine.lift(t)
                # The weight shift stops where it got to: the stance ankle holds the rest.
                now = self._pelvis.at(t)
                self._pelvis.to(now, t, 1e-3, now)
                self._swing_start = self.feet[status.stance.other]
                self._swing_target = self._aim(status.stance, state, s.step.swing_s)
                self._descent_started_s = None
                self._swing_now = self._swing_start.pos_m.copy()
        status = self.machine.status
        if status.phase is StepPhase.SWING:
            fraction = status.elapsed_s(t) / s.step.swing_s
            if fraction <= s.step.retarget_until_fraction:
                self._swing_target = self._aim(status.stance, state, s.step.swing_s * (1.0 - fraction))
            descent_started_s = self._descent_started_s
            descending = descent_started_s is not None
            if not descending and (self._over_target(state) or fraction >= s.step.latest_descent_fraction):
                self._descent_started_s = t
                self._descent_from = self._swing_now.copy()
            done = descent_started_s is not None and (t - descent_started_s) >= s.step.descent_s
            if done or (descending and self._sole_on_ground(state)) or fraction >= s.step.max_swing_fraction:
                swing_side = status.stance.other
                self.feet[swing_side] = self._landed(state)
                self.machine.touch_down(t)
                self._pelvis.to(self._stance_pelvis(), t, s.step.transfer_s, self._pelvis.at(t))
            else:
                ahead = min(1.0, fraction + s.step.servo_lead_s / s.step.swing_s)
                pose = swing_pose(self._swing_start, self._swing_target, ahead, s.step.lift_m, s.step.touchdown_depth_m)
                if self._descent_started_s is None:
                    # Held up until the foot is over its landing spot: it comes down, not in sideways.
                    height = self._swing_target.pos_m[2] + s.step.lift_m * lift_profile_rise(ahead)
                else:
                    k = smootherstep((t - self._descent_started_s + s.step.servo_lead_s) / s.step.descent_s)
                    height = (1 - k) * self._descent_from[2] + k * (
                        self._swing_target.pos_m[2] - s.step.touchdown_depth_m
                    )
                pose = Pose(np.array([pose.pos_m[0], pose.pos_m[1], height]), pose.rot)
                self._swing_now = pose.pos_m.copy()
                return self._output(Phase.SINGLE_SUPPORT, self._in_plan(state, pose), False, t)
        status = self.machine.status
        if status.phase is StepPhase.TRANSFER:
            # The IK re-anchors a new base foot where its last solution put it: let it first bring
            # the landed foot onto its recorded pose, or the legs push the soles apart.
            if status.elapsed_s(t) >= s.step.support_hold_s:
                self._update_support_by_com(state.com_m)
            if status.elapsed_s(t) >= s.step.transfer_s:
                self.machine.stand(t)
        return self._output(Phase.DOUBLE_SUPPORT, self.feet[self.support.other], True, t)

    def _over_target(self, state: BodyState) -> bool:
        if not isinstance(state, TippedBodyState):
            return False
        d = float(np.linalg.norm(state.other_sole_m[:2] - self._swing_target.pos_m[:2]))
        return d < self.settings.step.descend_within_m

    def _sole_on_ground(self, state: BodyState) -> bool:
        if not isinstance(state, TippedBodyState):
            return False
        return float(state.other_sole_m[2]) < self.settings.step.early_contact_height_m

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

    def _output(self, phase: Phase, swing: Pose, loaded: bool, t_s: float) -> ControllerOutput:
        pelvis_pos = self._pelvis.at(t_s)
        pelvis = Pose(pelvis_pos, self.nominal.pelvis.rot)
        return ControllerOutput(
            phase=phase,
            support=self.support,
            support_pose=self.feet[self.support],
            swing_foot=swing,
            pelvis=pelvis,
            com_desired_m=pelvis_pos + self._com_from_pelvis,
            swing_foot_loaded=loaded,
        )

    def reset_time(self, t_s: float) -> None:
        self.machine.reset(t_s)
        p = self._pelvis.at(t_s)
        self._pelvis.to(p, t_s, 1e-3, p)

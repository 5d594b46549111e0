"""The gait's CATCH and CAUGHT modes (gait_mode.py): a sideways push past the stance sole's outer edge while
the other foot is up, caught by holding the free foot out wide and setting it down (walk_catch.py's SideCatch
shapes the foot's path and decides when), then both feet down on the wide base until the body is on it.

The walk controller (walk.py) runs these for its modes; they keep its gait's clock stopped (``step_start_s``
moves on with the time) and its pendulum model held to the measured centre of mass across the walking
direction, so the pelvis goal does not drive the body further onto the edge.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from robot_idle.geometry.pose import Pose
from robot_idle.geometry.side import Side
from robot_idle.pipeline.control.footsteps import DcmPlan, clip_step, dcm_plan, yaw_matrix, yaw_of
from robot_idle.pipeline.control.gait_mode import GaitMode, GaitStatus
from robot_idle.pipeline.control.tipped_state import TippedBodyState
from robot_idle.pipeline.estimate import BodyState

if TYPE_CHECKING:
    from robot_idle.pipeline.control.walk import WalkController


def catch_begins(walk: WalkController, state: BodyState) -> bool:
    """STEP -> CATCH, once the swing foot is up and not yet down: the measured capture point past the stance
    sole's outer edge."""
    st = walk.status
    if walk.swing_landed:
        return False
    stance = st.stance
    xi = np.asarray(state.capture_point_m, dtype=float)[:2]
    if not walk.catch.starts(stance, walk.feet[stance], walk.robot.feet[stance].width_m, xi):
        return False
    walk.catch.begin(state.t_s, walk.swing_goal)
    walk.status = GaitStatus(GaitMode.CATCH, st.stance, st.step_start_s, st.steps)
    return True


def catch_tick(
    walk: WalkController, state: BodyState, dt_s: float, deviation: np.ndarray, xi_meas: np.ndarray
) -> tuple[Pose, DcmPlan] | None:
    """CATCH, one tick: the free foot's goal (plan frame) and the DCM plan of the stopped step; None once the foot
    is down (the mode is then CAUGHT, the landed foot recorded)."""
    st = walk.status
    stance = st.stance
    width = walk.robot.feet[stance].width_m
    sole = walk.feet[stance]
    heading = yaw_matrix(yaw_of(sole.rot))[:2, :2]
    across = heading[:, 1]
    along = float((heading.T @ (walk.swing_target.pos_m[:2] - sole.pos_m[:2]))[0])
    # Down where the foot really is (the encoders, through the tipped estimate: held out past the leg's reach
    # it stays where the hip's range stopped it), inside the step limits, onto the ground as gravity has it.
    held = walk.catch.held_m
    if isinstance(state, TippedBodyState):
        held = np.asarray(state.other_sole_m, dtype=float)
    spot = clip_step(sole, stance, Pose(np.array([held[0], held[1], sole.pos_m[2]]), sole.rot), walk.limits())
    ground = walk.in_plan(state, spot)
    swing = walk.catch.step(state, stance, sole, width, along, ground.pos_m, walk.swing_target.rot, dt_s)
    com = np.asarray(state.com_m, dtype=float)[:2]
    if swing is None:
        # Down on the wide base, the body still over the stance foot: the landed foot is the next stance, and
        # the capture point moves onto it with both feet down (as a walk starts) before the other lifts --
        # the standing two-step's second step (balance.py). The model goes on as held (its capture point on the
        # measured centre of mass across: started from the measured capture point, still near the stance sole's
        # edge, it ran off the support and took the pelvis with it).
        walk.touch_down(stance.other, state, state.t_s)
        if isinstance(state, TippedBodyState):
            # Recorded where it lies from the stance sole as that sole really lies (rolled on its edge): in
            # the frame of a sole taken as flat the foot stayed 1-2 cm up, carrying nothing.
            landed = walk.feet[stance.other]
            walk.feet[stance.other] = Pose(state.to_plan(np.asarray(state.other_sole_m, dtype=float)), landed.rot)
        walk.status = GaitStatus(GaitMode.CAUGHT, stance, state.t_s, st.steps)
        return None
    walk.status = GaitStatus(st.mode, st.stance, st.step_start_s + dt_s, st.steps)
    walk.model_x_m = walk.model_x_m + across * float(across @ (com - walk.model_x_m))
    walk.model_v_m_s = walk.model_v_m_s - across * float(across @ walk.model_v_m_s)
    # The step's clock stopped where the catch began: its foothold is still re-aimed while that is early in the
    # swing, and the plan is the step's.
    s, period, ds = walk.settings, walk.period_s(), walk.double_support_s()
    elapsed = state.t_s - walk.status.step_start_s
    fraction = (elapsed - 0.5 * ds) / (period - ds)
    if 0.0 <= fraction <= s.retarget_until_fraction and not walk.swing_landed:
        walk.aim(stance, period, elapsed, deviation, xi_meas)
    cops, terminal = walk.plan_cops(stance, walk.swing_target, period)
    return swing, dcm_plan(cops, terminal, period - elapsed, period, walk.omega)


def after_catch(walk: WalkController, state: BodyState, dt_s: float, xi_meas: np.ndarray) -> GaitMode:
    """CAUGHT, one tick: the mode the gait goes on in. CAUGHT while the body is still coming off the stance
    sole's edge onto the wide base (SideCatch.settling, at most CatchScale.settle_s), then START on the landed
    foot (the capture point onto it, both feet down, as from standing); STAND once at rest with no command."""
    st = walk.status
    landed = st.stance.other
    mid = walk.mid()
    xi_model = walk.model_x_m + walk.model_v_m_s / walk.omega
    waited_s = state.t_s - st.step_start_s
    settled = waited_s >= walk.settings.stop_settle_s and float(np.linalg.norm(xi_model - mid)) < 0.004
    _lower_landed(walk, landed, state, dt_s)
    if not walk.command.is_zero and not walk.catch.settling(waited_s, xi_meas, mid, walk.feet_yaw(), landed):
        walk.status = GaitStatus(GaitMode.START, landed, state.t_s, st.steps)
        walk.swing_target = walk.feet[landed.other]
        return GaitMode.START
    return GaitMode.STAND if settled else GaitMode.CAUGHT


def _lower_landed(walk: WalkController, landed: Side, state: BodyState, dt_s: float) -> None:
    """While the walk waits after a catch, the landed foot's record goes down (SideCatch.lowered)."""
    if isinstance(state, TippedBodyState) and landed is not walk.support:
        up = float(state.other_sole_m[2] - walk.feet[walk.support].pos_m[2])
        walk.feet[landed] = walk.catch.lowered(walk.feet[landed], up, dt_s)

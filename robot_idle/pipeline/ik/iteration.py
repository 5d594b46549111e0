"""One tick's Levenberg-Marquardt iterations between the QP solves, as compiled kernels.

A tick is ``begin`` (the errors at the last solution, the first Gauss-Newton model and its QP)
and then, for each QP step (box_qp.py), ``advance`` (the candidate's forward kinematics,
errors and cost, Nielsen's damping update, keep or reject, and the next QP when the tick goes
on); ``iterate`` runs them all in one kernel call. The arithmetic is the solver's (see
solver.py for the method and the reasons behind each rule).

Two slots hold a configuration each with everything computed at it (the frames, the joints'
anchors and axes, the task errors): the current solution and the candidate; keeping a
candidate swaps the slots. Scalars live in ``state`` (indices below), so that the caller keeps
no copies of them.
"""

from __future__ import annotations

import numpy as np

from robot_idle.compiled import kernel
from robot_idle.pipeline.ik.box_qp import box_qp
from robot_idle.pipeline.ik.kernels import gauss_newton, task_errors
from robot_idle.robot.tree_kinematics import _forward, relative_jacobian_rows

# params[...]: position and orientation tolerances, the per-iteration error clamps (position,
# orientation), the fixed regularisation, the stance weight squared, the iteration budget, the
# refine fraction, Marquardt's least and largest damping.
TOL_P, TOL_O, MAX_P, MAX_O, REGULARISATION, STANCE_W_SQ, BUDGET, REFINE, MARQUARDT_LO, MARQUARDT_HI = range(10)
PARAMS_SIZE = 10
# state[...]: the solution's cost, Marquardt's damping, its growth, settled (0/1), iterations
# this tick, the current slot (0/1), a model built at the current slot (0/1).
COST, MARQUARDT, GROWTH, SETTLED, ITERATIONS, CURRENT, HAVE_MODEL = range(7)
STATE_SIZE = 7


@kernel()
def _within(norms: np.ndarray, n_pos: int, n_rot: int, tol_p: float, tol_o: float) -> bool:
    for t in range(n_pos):
        if norms[t] > tol_p:
            return False
    for t in range(n_pos, n_pos + n_rot + 1):  # noqa: SIM110 (compiled: no generators) the orientations, the gaze
        if norms[t] > tol_o:
            return False
    return True


@kernel()
def _cost(
    norms: np.ndarray,
    weights_sq: np.ndarray,
    n_pos: int,
    n_rot: int,
    q: np.ndarray,
    stance: np.ndarray,
    stance_weight_sq: float,
) -> float:
    """Weighted squared task errors (the gaze first, then positions, then orientations), plus
    the stance term: what the iterations decrease."""
    g = n_pos + n_rot
    total = weights_sq[g] * norms[g] * norms[g]
    for t in range(g):
        total += weights_sq[t] * norms[t] * norms[t]
    offset = 0.0
    for j in range(q.shape[0]):
        d = q[j] - stance[j]
        offset += d * d
    return total + stance_weight_sq * offset


@kernel()
def _model_and_qp(
    tree: tuple,
    layout: tuple,
    params: np.ndarray,
    stance: np.ndarray,
    hand_curvature: np.ndarray,
    neck_curvature: np.ndarray,
    sign: np.ndarray,
    slides: np.ndarray,
    slot_q: np.ndarray,
    slot_pos: np.ndarray,
    slot_anchor: np.ndarray,
    slot_axis: np.ndarray,
    slot_rot: np.ndarray,
    slot_errors: np.ndarray,
    slot_norms: np.ndarray,
    low: np.ndarray,
    high: np.ndarray,
    state: np.ndarray,
    hessian: np.ndarray,
    gradient: np.ndarray,
    diagonal: np.ndarray,
    damped: np.ndarray,
    qp_upper: np.ndarray,
    qp_lower: np.ndarray,
) -> None:
    """The Gauss-Newton model at the current slot when it has none, then the QP (box_qp.py):
    the Hessian damped by Marquardt's term, the bounds as steps from q."""
    _, _, jacobian_rows, row_weights, _, n_pos, n_rot, gaze, left_task, right_task, head_row = layout
    c = int(state[CURRENT])
    q = slot_q[c]
    norms = slot_norms[c]
    n = q.shape[0]
    if state[HAVE_MODEL] == 0.0:
        max_p, max_o = params[MAX_P], params[MAX_O]
        # Per-joint damping on the arms and the neck standing in for the curvature Gauss-Newton
        # leaves out: its dropped second derivatives are what make a straight arm pointing at an
        # out-of-reach hand target a minimum; without them the step along the singular direction
        # is held only by the damping, and the elbow swings from one side of straight to the other
        # every tick. An arm joint gets weight^2 * |error| * limb length (a bound on the second
        # derivative of the hand's position), a neck joint weight^2 * |gaze error| (the
        # coefficients: WholeBodyIK). Legs need none: a straight knee is at its joint limit, so it
        # cannot swing through. A hand the robot lacks has no task, so no error.
        left = norms[left_task] if left_task >= 0 else 0.0
        right = norms[right_task] if right_task >= 0 else 0.0
        gaze_norm = norms[n_pos + n_rot]
        curvature = np.empty(n)
        for j in range(n):
            curvature[j] = (
                min(left, max_p) * hand_curvature[0, j]
                + min(right, max_p) * hand_curvature[1, j]
                + min(gaze_norm, max_o) * neck_curvature[j]
            )
        jac = np.empty((jacobian_rows.shape[0], n))
        relative_jacobian_rows(sign, slides, slot_pos[c], slot_anchor[c], slot_axis[c], jacobian_rows, jac)
        line_of_sight = np.empty(3)
        for i in range(3):
            line_of_sight[i] = slot_rot[c, head_row, i, 0]
        gauss_newton(
            jac,
            row_weights,
            line_of_sight,
            gaze,
            slot_errors[c],
            norms,
            n_pos,
            n_rot,
            max_p,
            max_o,
            curvature,
            params[REGULARISATION],
            params[STANCE_W_SQ],
            q,
            stance,
            hessian,
            gradient,
            diagonal,
        )
        state[HAVE_MODEL] = 1.0
    marquardt = state[MARQUARDT]
    for a in range(n):
        for b in range(n):
            damped[a, b] = hessian[a, b]
        damped[a, a] += marquardt * diagonal[a]
        qp_upper[a] = high[a] - q[a]
        qp_lower[a] = low[a] - q[a]


@kernel()
def _goes_on(state: np.ndarray, norms: np.ndarray, n_pos: int, n_rot: int, params: np.ndarray) -> bool:
    """The loop's condition: iterations left and not (settled and within tolerance), or none
    made yet and not within a tenth of the tolerance (a tick refines slowly moving targets)."""
    tol_p, tol_o, budget, refine = params[TOL_P], params[TOL_O], params[BUDGET], params[REFINE]
    iterations = state[ITERATIONS]
    if iterations < budget and not (state[SETTLED] != 0.0 and _within(norms, n_pos, n_rot, tol_p, tol_o)):
        return True
    return iterations == 0 and not _within(norms, n_pos, n_rot, refine * tol_p, refine * tol_o)


@kernel()
def begin(
    tree: tuple,
    layout: tuple,
    params: np.ndarray,
    stance: np.ndarray,
    hand_curvature: np.ndarray,
    neck_curvature: np.ndarray,
    sign: np.ndarray,
    slides: np.ndarray,
    support_row: int,
    points_and_directions: np.ndarray,
    target_rots: np.ndarray,
    slot_q: np.ndarray,
    slot_pos: np.ndarray,
    slot_rot: np.ndarray,
    slot_com: np.ndarray,
    slot_anchor: np.ndarray,
    slot_axis: np.ndarray,
    slot_errors: np.ndarray,
    slot_norms: np.ndarray,
    first_norms: np.ndarray,
    low: np.ndarray,
    high: np.ndarray,
    state: np.ndarray,
    hessian: np.ndarray,
    gradient: np.ndarray,
    diagonal: np.ndarray,
    damped: np.ndarray,
    qp_upper: np.ndarray,
    qp_lower: np.ndarray,
) -> bool:
    """The tick's errors at the last solution (the current slot; ``low`` / ``high`` already
    hold the tick's box); True with the first QP filled in when the tick iterates."""
    pos_rows, rot_rows, _, _, weights_sq, n_pos, n_rot, gaze, _, _, head_row = layout
    c = int(state[CURRENT])
    task_errors(
        slot_rot[c],
        slot_pos[c],
        points_and_directions,
        target_rots,
        support_row,
        pos_rows,
        rot_rows,
        head_row,
        gaze,
        slot_errors[c],
        slot_norms[c],
    )
    first_norms[:] = slot_norms[c]
    state[GROWTH] = 2.0
    state[SETTLED] = 1.0  # nothing says otherwise before the first step
    state[ITERATIONS] = 0.0
    state[HAVE_MODEL] = 0.0
    if not _goes_on(state, slot_norms[c], n_pos, n_rot, params):
        return False
    state[COST] = _cost(slot_norms[c], weights_sq, n_pos, n_rot, slot_q[c], stance, params[STANCE_W_SQ])
    _model_and_qp(
        tree,
        layout,
        params,
        stance,
        hand_curvature,
        neck_curvature,
        sign,
        slides,
        slot_q,
        slot_pos,
        slot_anchor,
        slot_axis,
        slot_rot,
        slot_errors,
        slot_norms,
        low,
        high,
        state,
        hessian,
        gradient,
        diagonal,
        damped,
        qp_upper,
        qp_lower,
    )
    return True


@kernel()
def advance(
    tree: tuple,
    layout: tuple,
    params: np.ndarray,
    stance: np.ndarray,
    hand_curvature: np.ndarray,
    neck_curvature: np.ndarray,
    settled_step: np.ndarray,
    sign: np.ndarray,
    slides: np.ndarray,
    support_row: int,
    points_and_directions: np.ndarray,
    target_rots: np.ndarray,
    qp_step: np.ndarray,
    slot_q: np.ndarray,
    slot_pos: np.ndarray,
    slot_rot: np.ndarray,
    slot_com: np.ndarray,
    slot_anchor: np.ndarray,
    slot_axis: np.ndarray,
    slot_errors: np.ndarray,
    slot_norms: np.ndarray,
    low: np.ndarray,
    high: np.ndarray,
    state: np.ndarray,
    hessian: np.ndarray,
    gradient: np.ndarray,
    diagonal: np.ndarray,
    damped: np.ndarray,
    qp_upper: np.ndarray,
    qp_lower: np.ndarray,
) -> bool:
    """One iteration from the QP's ``qp_step``: the candidate, kept if it lowers the cost;
    True with the next QP filled in when the tick goes on."""
    pos_rows, rot_rows, _, _, weights_sq, n_pos, n_rot, gaze, _, _, head_row = layout
    (parent, body_pos, body_quat, body_ipos, body_iquat, mass_share, joint_first, joint_kind) = tree[:8]
    (joint_pos, joint_axis, joint_q, joint_q0, robot_joint, frame_body, frame_pos, frame_quat) = tree[8:]
    c = int(state[CURRENT])
    o = 1 - c
    q, candidate = slot_q[c], slot_q[o]
    n = q.shape[0]
    step = np.empty(n)
    for j in range(n):
        # The candidate is the clipped point itself: q + (clip(...) - q) can land an ulp
        # outside the box, and the limits are hard.
        candidate[j] = min(max(q[j] + qp_step[j], low[j]), high[j])
        step[j] = candidate[j] - q[j]
    state[ITERATIONS] += 1.0
    _forward(
        parent,
        body_pos,
        body_quat,
        body_ipos,
        body_iquat,
        mass_share,
        joint_first,
        joint_kind,
        joint_pos,
        joint_axis,
        joint_q,
        joint_q0,
        robot_joint,
        frame_body,
        frame_pos,
        frame_quat,
        candidate,
        slot_pos[o],
        slot_rot[o],
        slot_anchor[o],
        slot_axis[o],
        slot_com[o],
    )
    task_errors(
        slot_rot[o],
        slot_pos[o],
        points_and_directions,
        target_rots,
        support_row,
        pos_rows,
        rot_rows,
        head_row,
        gaze,
        slot_errors[o],
        slot_norms[o],
    )
    candidate_cost = _cost(slot_norms[o], weights_sq, n_pos, n_rot, candidate, stance, params[STANCE_W_SQ])
    along = 0.0
    for j in range(n):
        along += gradient[j] * step[j]
    # step' H step: each column's sum over the rows in order, four columns at a time in registers
    # (the same sums as one column at a time), added into the total column by column.
    curve = 0.0
    b = 0
    while b + 4 <= n:
        r0 = r1 = r2 = r3 = 0.0
        for a in range(n):
            s = step[a]
            r0 += s * hessian[a, b]
            r1 += s * hessian[a, b + 1]
            r2 += s * hessian[a, b + 2]
            r3 += s * hessian[a, b + 3]
        curve += r0 * step[b]
        curve += r1 * step[b + 1]
        curve += r2 * step[b + 2]
        curve += r3 * step[b + 3]
        b += 4
    while b < n:
        r0 = 0.0
        for a in range(n):
            r0 += step[a] * hessian[a, b]
        curve += r0 * step[b]
        b += 1
    predicted = -(2.0 * along + curve)
    actual = state[COST] - candidate_cost
    gain_ratio = actual / predicted if predicted > 0.0 else 0.0
    marquardt = state[MARQUARDT]
    if gain_ratio > 0.0:
        # Nielsen: shrink the damping, by up to 3x when the step did as predicted.
        marquardt = max(marquardt * max(1.0 / 3.0, 1.0 - (2.0 * gain_ratio - 1.0) ** 3.0), params[MARQUARDT_LO])
        state[GROWTH] = 2.0
    else:
        # The step did not lower the cost: damp more, retry.
        marquardt = min(marquardt * state[GROWTH], params[MARQUARDT_HI])
        state[GROWTH] *= 2.0
    state[MARQUARDT] = marquardt
    if actual > 0.0:
        # Settled: would the next step (this one scaled by the largest ratio of an effector's
        # error after to before) be too small for any servo to resolve?
        before, after = slot_norms[c], slot_norms[o]
        floor_p, floor_o = params[REFINE] * params[TOL_P], params[REFINE] * params[TOL_O]
        ratio = 0.0
        for t in range(n_pos + n_rot + (1 if gaze else 0)):
            if before[t] > (floor_p if t < n_pos else floor_o):
                ratio = max(ratio, after[t] / before[t])
        settled = True
        for j in range(n):
            if not ratio * abs(step[j]) <= settled_step[j]:
                settled = False
        state[SETTLED] = 1.0 if settled else 0.0
        state[CURRENT] = float(o)
        state[COST] = candidate_cost
        state[HAVE_MODEL] = 0.0
    if not _goes_on(state, slot_norms[int(state[CURRENT])], n_pos, n_rot, params):
        return False
    _model_and_qp(
        tree,
        layout,
        params,
        stance,
        hand_curvature,
        neck_curvature,
        sign,
        slides,
        slot_q,
        slot_pos,
        slot_anchor,
        slot_axis,
        slot_rot,
        slot_errors,
        slot_norms,
        low,
        high,
        state,
        hessian,
        gradient,
        diagonal,
        damped,
        qp_upper,
        qp_lower,
    )
    return True


@kernel()
def iterate(
    tree: tuple,
    layout: tuple,
    params: np.ndarray,
    stance: np.ndarray,
    hand_curvature: np.ndarray,
    neck_curvature: np.ndarray,
    settled_step: np.ndarray,
    sign: np.ndarray,
    slides: np.ndarray,
    support_row: int,
    points_and_directions: np.ndarray,
    target_rots: np.ndarray,
    qp_step: np.ndarray,
    slot_q: np.ndarray,
    slot_pos: np.ndarray,
    slot_rot: np.ndarray,
    slot_com: np.ndarray,
    slot_anchor: np.ndarray,
    slot_axis: np.ndarray,
    slot_errors: np.ndarray,
    slot_norms: np.ndarray,
    first_norms: np.ndarray,
    low: np.ndarray,
    high: np.ndarray,
    state: np.ndarray,
    hessian: np.ndarray,
    gradient: np.ndarray,
    diagonal: np.ndarray,
    damped: np.ndarray,
    qp_upper: np.ndarray,
    qp_lower: np.ndarray,
) -> None:
    """A whole tick's iterations: ``begin``, then a QP solve and ``advance`` while the tick goes on."""
    goes_on = begin(
        tree,
        layout,
        params,
        stance,
        hand_curvature,
        neck_curvature,
        sign,
        slides,
        support_row,
        points_and_directions,
        target_rots,
        slot_q,
        slot_pos,
        slot_rot,
        slot_com,
        slot_anchor,
        slot_axis,
        slot_errors,
        slot_norms,
        first_norms,
        low,
        high,
        state,
        hessian,
        gradient,
        diagonal,
        damped,
        qp_upper,
        qp_lower,
    )
    while goes_on:
        # Past its pass bound (never seen; only a degenerate problem's round-off could) the QP
        # still leaves a step inside the box that lowers the model's cost, and advance keeps it
        # only if it lowers the true cost.
        box_qp(damped, gradient, qp_lower, qp_upper, qp_step)
        goes_on = advance(
            tree,
            layout,
            params,
            stance,
            hand_curvature,
            neck_curvature,
            settled_step,
            sign,
            slides,
            support_row,
            points_and_directions,
            target_rots,
            qp_step,
            slot_q,
            slot_pos,
            slot_rot,
            slot_com,
            slot_anchor,
            slot_axis,
            slot_errors,
            slot_norms,
            low,
            high,
            state,
            hessian,
            gradient,
            diagonal,
            damped,
            qp_upper,
            qp_lower,
        )

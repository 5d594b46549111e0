"""The controller stage's shortcuts give what the full computation gave: the hip strategy's tick with the depth its
caller has, the direction it skips inside the soles, the crossing-step check that skips the options where the legs
cannot cross, the nearest point of the soles in floats, and the trunk's figures as Python floats (the same values as numpy's scalars, at a float's cost)."""

from __future__ import annotations

import copy
import dataclasses
import math

import numpy as np
import pytest
from push_support import states_of_push
from rounding_support import assert_rounds_as_numpy  # beside this file

from robot_idle.app.simulate import SimOptions, run_simulation
from robot_idle.geometry.pose import Pose
from robot_idle.geometry.side import Side
from robot_idle.pipeline.control.balance import BalanceController
from robot_idle.pipeline.control.capturability import Recovery, RecoveryPlanner
from robot_idle.pipeline.control.hip_strategy import HipCommand, HipStrategy, VppPosture, outward
from robot_idle.pipeline.control.nominal import NominalBody
from robot_idle.pipeline.control.output import Phase
from robot_idle.pipeline.control.settle_shuffle import ShufflePhase
from robot_idle.pipeline.control.stepping import StepPhase
from robot_idle.pipeline.control.support import convex_hull, distance_outside, nearest_on, sole_corners
from robot_idle.pipeline.control.tipped_state import TippedBodyState
from robot_idle.pipeline.control.trunk_inertia import LeanAxis, TrunkInertia
from robot_idle.robot.model import RobotModel
from robot_idle.simulation.mujoco_backend import Push


@pytest.fixture(scope="module")
def sideways_push() -> tuple[list, BalanceController]:
    """Real states of a sideways push the hip strategy pushes against (the capture point past both soles)."""
    return states_of_push(2.5, Push(1.0, 90.0, 1.6))


def _hulls(controller: BalanceController) -> tuple[np.ndarray, np.ndarray]:
    """One sole's hull (a loaded stance in a step) and both soles' hull, of the feet at the stance (before the push)."""
    feet, soles = controller.nominal.feet, controller.robot.feet
    one = convex_hull(sole_corners(feet[Side.LEFT], soles[Side.LEFT]))
    both = convex_hull(np.vstack([sole_corners(feet[s], soles[s]) for s in Side]))
    return one, both


def _hip(controller: BalanceController) -> HipStrategy:
    """The controller's hip strategy, made as it makes it (balance.py), at rest."""
    settings, body, scale = controller.settings, controller.body, controller.scale
    posture = VppPosture.of(settings.hip, body, scale.vpp_above_com_m, scale.hip_active_outside_m)
    return HipStrategy(TrunkInertia.of(controller.robot, controller.nominal), settings.hip, posture, body.omega_rad_s)


def test_hip_tick_with_the_callers_depth_is_the_tick_without(sideways_push: tuple[list, BalanceController]) -> None:
    states, controller = sideways_push
    one, both = _hulls(controller)
    com_from_pelvis = controller.nominal.com_m - controller.nominal.pelvis.pos_m
    pushing = 0
    for loaded, legs in ((one, 1), (both, 2)):
        for standing in (True, False):
            own, given, given_both = _hip(controller), _hip(controller), _hip(controller)
            for state in states:
                args = (state, com_from_pelvis, loaded, both, 0.0, legs, standing)
                slow = own.tick(*args)
                fast = given.tick(*args, -distance_outside(state.capture_point_m, loaded))
                assert dataclasses.asdict(fast) == dataclasses.asdict(slow)
                both_given = given_both.tick(*args, None, distance_outside(state.capture_point_m, both))
                assert dataclasses.asdict(both_given) == dataclasses.asdict(slow)
                pushing += slow.pushing
    assert pushing > 0  # the push branch was compared too, not only the posture's


def test_no_direction_inside_the_soles(sideways_push: tuple[list, BalanceController]) -> None:
    """The hip's tick skips ``outward(xi, nearest_on(xi, both))`` where the capture point is not outside: it is
    (0, 0) there, on real states and on random points about the soles."""
    states, controller = sideways_push
    _, both = _hulls(controller)
    rng = np.random.default_rng(13)
    centre = both.mean(axis=0)
    points = [np.asarray(s.capture_point_m, dtype=float) for s in states]
    points += [centre + rng.normal(scale=0.06, size=2) for _ in range(3000)]
    points += [both[i % len(both)].copy() for i in range(len(both))]  # on the corners: distance 0
    inside = 0
    for xi in points:
        if distance_outside(xi, both) <= 0.0:
            inside += 1
            assert outward(xi, nearest_on(xi, both)) == (0.0, 0.0)
    assert 0 < inside < len(points)


def test_hip_command_trusted_is_the_constructor() -> None:
    args = (0.01, -0.02, 0.003, -0.004, True)
    fast, slow = HipCommand.trusted(*args), HipCommand(*args)
    assert type(fast) is HipCommand and vars(fast) == vars(slow)
    assert [type(v) for v in vars(fast).values()] == [type(v) for v in vars(slow).values()]


@pytest.mark.parametrize("robot_name", ["default", "tall"])
def test_trunk_inertia_is_python_floats(robot_name: str) -> None:
    robot = RobotModel.load(robot_name)
    trunk = TrunkInertia.of(robot, NominalBody.of(robot))
    for axis in trunk.axes:
        for field in dataclasses.fields(LeanAxis):
            value = getattr(axis, field.name)
            for v in value if isinstance(value, tuple) else (value,):
                assert type(v) is float, (field.name, type(v))  # np.float64 is a float subclass: `is`, not isinstance
        expected = min(
            axis.stall_torque_nm / max(axis.hip_inertia_kg_m2, 1e-9), axis.speed_rad_s / max(axis.lag_s, 1e-3)
        )
        assert axis.max_acceleration_rad_s2 == expected
    assert type(trunk.mass_kg) is float and type(trunk.trunk_mass_kg) is float


@pytest.mark.parametrize("robot_name", ["default", "tall"])
def test_crosses_is_the_evaluated_choice(robot_name: str) -> None:
    robot = RobotModel.load(robot_name)
    controller = BalanceController(robot, NominalBody.of(robot))
    shipped = controller.recoveries
    crossing = copy.copy(shipped)
    crossing.reach = dataclasses.replace(shipped.reach, crossover_m=shipped.reach.in_m)  # as if the hips could cross
    rng = np.random.default_rng(3)
    crossed = 0
    for planner in (shipped, crossing):
        for side in Side:
            pose: Pose = controller.feet[side]
            for _ in range(400):
                xi = pose.pos_m[:2] + rng.normal(scale=0.15, size=2)
                expected = planner.evaluate(side, pose, xi).chosen.kind is Recovery.CROSSOVER
                assert planner.crosses(side, pose, xi) is expected
                crossed += expected
    assert crossed > 0  # the crossing case was met, not only the shortcut
    assert isinstance(shipped, RecoveryPlanner)


def _nearest_on_numpy(point: np.ndarray, hull: np.ndarray) -> np.ndarray:
    """support.nearest_on as it was on arrays (the reference its float version must equal)."""
    p = np.asarray(point, dtype=float)[:2]
    if distance_outside(p, hull) <= 0:
        return p.copy()
    best, best_d = hull[0], np.inf
    for i in range(len(hull)):
        a, b = hull[i], hull[(i + 1) % len(hull)]
        edge = b - a
        t = float(np.clip((p - a) @ edge / float(edge @ edge), 0.0, 1.0))
        q = a + t * edge
        d = float(np.linalg.norm(p - q))
        if d < best_d:
            best, best_d = q, d
    return np.asarray(best, dtype=float)


def test_nearest_on_is_the_numpy_version() -> None:
    robot = RobotModel.load("default")
    rng = np.random.default_rng(11)
    corners_met = 0
    for _ in range(150):
        feet = {}
        for side, y in ((Side.LEFT, 0.05), (Side.RIGHT, -0.05)):
            yaw = rng.uniform(-0.6, 0.6)
            rot = np.array([[np.cos(yaw), -np.sin(yaw), 0.0], [np.sin(yaw), np.cos(yaw), 0.0], [0.0, 0.0, 1.0]])
            feet[side] = Pose(np.array([rng.normal(scale=0.05), y + rng.normal(scale=0.03), 0.0]), rot)
        sides = [Side.LEFT] if rng.uniform() < 0.3 else list(Side)  # one sole's hull or both soles'
        hull = convex_hull(np.vstack([sole_corners(feet[s], robot.feet[s]) for s in sides]))
        for _ in range(40):
            point = hull.mean(axis=0) + rng.normal(scale=0.1, size=2) * 10.0 ** rng.uniform(-2, 0.5)
            expected = _nearest_on_numpy(point, hull)
            got = nearest_on(point, hull)
            assert type(got) is np.ndarray and got.shape == (2,) and got.dtype == np.float64
            assert_rounds_as_numpy(got, expected, float(np.max(np.abs(hull))))
            corners_met += any(np.array_equal(expected, c) for c in hull)
    assert corners_met > 0  # nearest at a corner (the clip's bounds) as well as on edges


def _update_in_python(
    hip: HipStrategy,
    t_s: float,
    outside_m: float,
    toward: tuple[float, float],
    posture_rad: tuple[float, float],
    may_push: bool,
) -> HipCommand:
    """HipStrategy.update as it was in Python (the reference the compiled lean_tick must equal to the bit). Its
    state: ``hip._py`` (lean, rate, time), kept apart from the compiled one's."""
    table = hip._table
    lean, rate, last_t = hip._py  # type: ignore[attr-defined]
    dt = 0.0 if last_t is None else max(t_s - last_t, 0.0)
    pushing = may_push and outside_m > 0.0 and hip.share > 0.0
    target = (posture_rad[1], -posture_rad[0])
    goal = [0.0, 0.0]
    for i in range(2):
        a_max, inertia, lag, speed, _, lo, hi = table[i].tolist()
        if pushing:
            accel = hip.share * a_max * toward[i]
        else:
            depth = max(-outside_m, 0.0)
            a_back = min(hip._weight_n * depth / max(inertia, 1e-9), a_max)
            w = hip._omega
            accel = w * w * (target[i] - lean[i]) - 2.0 * w * rate[i]
            accel = min(max(accel, -a_back), a_back)
        if dt > 0.0:
            r = rate[i] + accel * dt
            up = math.sqrt(2.0 * a_max * max(hi - lean[i], 0.0))
            down = math.sqrt(2.0 * a_max * max(lean[i] + lo, 0.0))
            rate[i] = min(max(r, -down, -speed), up, speed)
            lean[i] = min(max(lean[i] + rate[i] * dt, -lo), hi)
        goal[i] = min(max(lean[i] + rate[i] * lag, -lo), hi)
    hip._py = (lean, rate, t_s)  # type: ignore[attr-defined]
    shift = table[:, 4].tolist()
    return HipCommand(-goal[1], goal[0], -shift[0] * (lean[0] - target[0]), -shift[1] * (lean[1] - target[1]), pushing)


@pytest.mark.parametrize("robot_name", ["default", "tall"])
def test_compiled_lean_is_the_python_loop(robot_name: str) -> None:
    """The hip strategy's lean tick (hip_lean.lean_tick, compiled) gives the Python loop's floats to the bit on
    every tick of a sideways push past both soles (both branches: pushing, and back to the posture), on random
    states and steps, and with a zero and a repeated time (no step)."""
    impulse = 1.6 if robot_name == "default" else 3.3
    states, controller = states_of_push(2.5, Push(1.0, 90.0, impulse), robot=robot_name)
    _, both = _hulls(controller)
    rng = np.random.default_rng(7)
    cases = []
    for state in states:
        xi = state.capture_point_m
        outside = distance_outside(xi, both)
        toward = (0.0, 0.0) if outside <= 0.0 else outward(xi, nearest_on(xi, both))
        cases.append((state.t_s, outside, toward, (0.0, 0.0), True))
    t = states[-1].t_s
    for _ in range(2000):
        t += float(rng.choice([0.0, 0.01, rng.uniform(0.0, 0.05)]))
        angle = rng.uniform(-math.pi, math.pi)
        posture = (float(rng.normal(scale=0.1)), float(rng.normal(scale=0.1)))
        cases.append(
            (t, float(rng.normal(scale=0.05)), (math.cos(angle), math.sin(angle)), posture, bool(rng.random() < 0.5))
        )
    hip = _hip(controller)
    hip._py = ([0.0, 0.0], [0.0, 0.0], None)  # type: ignore[attr-defined]
    pushed = 0
    for case in cases:
        fast = hip.update(*case)
        slow = _update_in_python(hip, *case)
        assert dataclasses.asdict(fast) == dataclasses.asdict(slow), case
        assert [math.copysign(1.0, v) for v in (fast.roll_rad, fast.pitch_rad)] == [
            math.copysign(1.0, v) for v in (slow.roll_rad, slow.pitch_rad)
        ]  # the signs of zeros too
        pushed += fast.pushing
    assert 0 < pushed < len(cases)


class _QuietChecks:
    """After every tick of a run: the settling shuffle's kept quiet shift, the stance's kept pelvis and CoM and the
    gestures' ``shuffle_due`` against what they were made from afresh."""

    def __init__(self) -> None:
        self.behaviour: object = None
        self.kept = self.fresh = self.due = self.outputs_kept = 0
        self._last_out: object = None
        self.phases: set[ShufflePhase] = set()

    def on_tick(self, record: object) -> None:
        behaviour = self.behaviour
        stand = behaviour.controller.stand  # type: ignore[attr-defined]
        shuffles, gestures = stand.shuffles, behaviour.gestures  # type: ignore[attr-defined]
        t = gestures._t_last_s
        assert gestures.shuffle_due() == gestures.shuffle_status().due
        self.due += gestures.shuffle_due()
        self.phases.add(shuffles.phase)
        shift = shuffles._pelvis_shift(t)
        assert np.array_equal(shift, shuffles._shift.at(t) + shuffles._hold_sway(t))
        again = shuffles._pelvis_shift(t)
        if shuffles.phase is ShufflePhase.QUIET and shuffles._shift.done(t):
            assert again is shift and not shift.flags.writeable  # kept, and nobody may change it
            self.kept += 1
        else:
            assert again is not shift  # made afresh while the weight moves
            self.fresh += 1
        pelvis, com = stand._shifted(shift)
        assert np.array_equal(pelvis.pos_m, stand._stance_pelvis_m + shift)
        assert np.array_equal(com, stand._stance_com_m + shift)
        assert pelvis.rot is stand.nominal.pelvis.rot
        if not shift.flags.writeable:
            assert stand._shifted(shift)[0] is pelvis  # the same Pose tick after tick
        out = stand._last  # the stance's output, kept while its parts are the same: what it was made of
        controller = behaviour.controller  # type: ignore[attr-defined]
        if controller.phase is StepPhase.STAND and controller.steps_taken == 0 and out is not None:  # made this tick
            assert out.support is stand.support and out.support_pose is stand.feet[out.support]
            assert out.phase is (Phase.DOUBLE_SUPPORT if out.swing_foot_loaded else Phase.SINGLE_SUPPORT)
            if shuffles.phase is ShufflePhase.QUIET:
                assert out.swing_foot is stand.feet[out.support.other] and out.free_foot_gain == 0.0
                assert np.array_equal(out.pelvis.pos_m, pelvis.pos_m) and np.array_equal(out.com_desired_m, com)
                targets = shuffles._quiet_targets
                if targets is not None and targets.pelvis_shift_m is shift:  # the quiet phase's own, this tick
                    assert targets.swing_foot is out.swing_foot and targets.loaded and not targets.locked
            self.outputs_kept += out is self._last_out
            self._last_out = out


@pytest.mark.parametrize("robot_name", ["default", "tall"])
def test_quiet_shuffle_targets_kept_are_the_fresh_ones(robot_name: str) -> None:
    """A nervous run with settling shuffles: in quiet stance the shuffle's shift and the stance's pelvis and CoM moved
    by it are kept tick to tick, equal to the sums made afresh; in a cycle they are made afresh; ``shuffle_due`` is
    ``shuffle_status().due`` on every tick."""
    checks = _QuietChecks()
    run_simulation(
        SimOptions(robot=robot_name, seconds=12.0, seed=1, mood="nervous"),
        extra_observers=(checks,),
        on_behaviour=lambda behaviour: setattr(checks, "behaviour", behaviour),
    )
    assert ShufflePhase.FREE in checks.phases  # a shuffle cycle ran (the fresh branch), and quiet stance around it
    assert checks.kept > 100 and checks.fresh > 10 and checks.due > 0 and checks.outputs_kept > 100


def test_tip_share_is_its_formula(sideways_push: tuple[list, BalanceController]) -> None:
    """``_tip_share`` skips the support sole's tilt where the other sole's is within the limit (both loaded): the
    share is the formula's on real states of a push, which roll the soles onto their edges."""
    states, controller = sideways_push
    limit = controller.settings.ankle.tipped_rad
    tipped = 0
    for state in states:
        if not isinstance(state, TippedBodyState):
            continue
        for legs in (1, 2):
            tilt = state.sole_tilt_rad if legs == 1 else min(state.sole_tilt_rad, state.other_sole_tilt_rad)
            expected = min(max((tilt - limit) / max(limit, 1e-6), 0.0), 1.0)
            share = controller._tip_share(state, legs)
            assert math.copysign(1.0, share) == math.copysign(1.0, expected) and share == expected
            tipped += legs == 2 and share > 0.0
    assert tipped > 0  # the full branch with both soles loaded was compared too


def test_both_soles_loaded_share_the_both_soles_hull() -> None:
    """With both soles loaded the loaded hull is the both-soles hull itself (the hip strategy then reuses the
    controller's distance to it), equal to the hull of the soles' corners."""
    robot = RobotModel.load("default")
    controller = BalanceController(robot, NominalBody.of(robot))
    legs, _, loaded = controller._loaded_soles()
    both = controller._both_soles_hull()[0]
    assert legs == 2 and loaded is both
    _, expected = _hulls(controller)
    assert np.array_equal(loaded, expected)


@pytest.mark.parametrize("robot_name", ["default", "tall"])
def test_within_outer_edges_is_past_neither_edge(robot_name: str) -> None:
    """The trigger skips ``_beyond_outer_edge`` for an offset along the feet's axis within ``_within_outer_edges``:
    there it is False for both soles, on points about the soles and right at the bounds, for feet moved and turned;
    and the bounds lie within a micrometre of where the edge check turns."""
    robot = RobotModel.load(robot_name)
    controller = BalanceController(robot, NominalBody.of(robot))
    rng = np.random.default_rng(5)
    home = dict(controller.feet)
    within = beyond = 0
    for trial in range(40):
        for side in Side:
            pos = home[side].pos_m + (np.zeros(3) if trial == 0 else np.append(rng.normal(scale=0.02, size=2), 0.0))
            yaw = 0.0 if trial == 0 else float(rng.normal(scale=0.3))
            c, s = math.cos(yaw), math.sin(yaw)
            controller.feet[side] = Pose(pos, np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]) @ home[side].rot)
        mx, my, ax, ay, _, (low, high) = controller._feet_floats()
        offsets = list(rng.uniform(low - 0.02, high + 0.02, size=200))
        offsets += [np.nextafter(low, high), np.nextafter(high, low), low, high]
        for offset in offsets:
            along = float(rng.normal(scale=0.05))
            x, y = mx + offset * ax - along * ay, my + offset * ay + along * ax
            if controller._within_outer_edges(controller._axis_offset(x, y)):
                within += 1
                assert not controller._beyond_outer_edge(Side.LEFT, x, y)
                assert not controller._beyond_outer_edge(Side.RIGHT, x, y)
            else:
                beyond += any(controller._beyond_outer_edge(side, x, y) for side in Side)
        for side, bound, out in ((Side.LEFT, high, 1.0), (Side.RIGHT, low, -1.0)):
            past = bound + out * 1e-6  # a micrometre past the bound: past that sole's outer edge
            x, y = mx + past * ax, my + past * ay
            assert controller._beyond_outer_edge(side, x, y)
    assert within > 1000 and beyond > 1000

"""The alive behaviour end to end in MuJoCo: controller + gestures + IK + feedback, standing."""

from __future__ import annotations

import numpy as np
import pytest

from robot_idle.app.alive import AliveBehaviour, alive_settings
from robot_idle.app.settings import load_settings
from robot_idle.app.simulate import SimOptions, make_safety, run_simulation
from robot_idle.geometry.side import Side
from robot_idle.pipeline.control.settle_shuffle import ShufflePhase
from robot_idle.pipeline.control.stand import StandController
from robot_idle.pipeline.estimate import BodyState
from robot_idle.robot.model import RobotModel
from robot_idle.runtime.loop import Loop, TickRecord
from robot_idle.simulation.mujoco_backend import MujocoSim, Push
from robot_idle.simulation.telemetry import RunMonitor


class _Trace:
    def __init__(self) -> None:
        self.q: list[np.ndarray] = []

    def on_tick(self, tick: TickRecord) -> None:
        self.q.append(tick.q_sent_rad.copy())


def test_alive_stands_60_s_and_moves() -> None:
    trace = _Trace()
    outcome = run_simulation(SimOptions(seconds=60.0, behaviour="alive", mood="calm", seed=3), extra_observers=(trace,))
    r = outcome.report
    assert not r.fell and r.max_stance_slip_mm < 2.0
    assert r.limit_violations == 0 and r.nan_events == 0 and r.extra["held_ticks"] == 0
    q = np.asarray(trace.q)
    robot = outcome.sim.robot
    head = [robot.joint_index("head_pan"), robot.joint_index("head_tilt")]
    arms = [robot.joint_index(n) for n in robot.joint_names if "shoulder" in n or "elbow" in n]
    # Not a statue: the head looks around and the arms move (degrees, not encoder noise).
    assert np.ptp(q[1000:, head], axis=0).max() > np.deg2rad(8)
    assert np.ptp(q[1000:, arms], axis=0).max() > np.deg2rad(3)
    # Every stage was timed.
    assert {"estimate", "control", "gestures", "ik", "feedback", "safety"} <= set(r.extra["stage_us"])


def test_same_seed_same_motion_other_seed_other_motion() -> None:
    def run(seed: int) -> np.ndarray:
        trace = _Trace()
        run_simulation(SimOptions(seconds=4.0, behaviour="alive", seed=seed), extra_observers=(trace,))
        return np.asarray(trace.q)

    a, b, c = run(5), run(5), run(6)
    assert np.array_equal(a, b)
    assert np.abs(a[-100:] - c[-100:]).max() > np.deg2rad(1)


@pytest.mark.parametrize("mood", ["nervous", "tired"])
def test_moods_stand(mood: str) -> None:
    outcome = run_simulation(SimOptions(seconds=15.0, behaviour="alive", mood=mood))
    assert not outcome.report.fell and outcome.report.limit_violations == 0
    assert outcome.report.extra["mood"] == mood


def test_support_foot_never_moves_under_gestures(default_robot: RobotModel) -> None:
    """The IK's base foot is planted: while it is the support its target never moves, the IK
    holds it there, and no loaded sole slides (settling shuffles move only a freed foot)."""
    sim = MujocoSim(default_robot)
    settings = load_settings()
    alive = AliveBehaviour(sim.robot, alive_settings(settings, mood="curious", live_tuning=False), seed=11)
    tolerance = settings.ik.position_tolerance_m

    class Anchors:
        support: Side | None = None
        anchor: np.ndarray | None = None
        periods = 0

        def on_tick(self, tick: TickRecord) -> None:
            assert alive.last is not None
            out, ik = alive.last.controller, alive.last.ik
            if out.support is not self.support:
                self.support, self.anchor, self.periods = out.support, out.support_pose.pos_m.copy(), self.periods + 1
            assert np.array_equal(out.support_pose.pos_m, self.anchor)  # fixed for the whole support period
            # The IK solved from that foot, and its sole is there (within the IK's tolerance of the
            # plan: after a base switch it anchors the new support where its last solution held it).
            assert ik.support is out.support
            key = "left_foot" if out.support is Side.LEFT else "right_foot"
            assert np.allclose(ik.achieved[key].pos_m, out.support_pose.pos_m, atol=tolerance)
            if tick.t_s > 0.3:  # placed just touching, the robot first settles onto its feet
                assert sim.truth().foot_normal_force_n[out.support] > 0.0  # the support foot is on the ground

    monitor = RunMonitor(sim)
    watch = Anchors()
    Loop(sim, alive, make_safety(sim.robot, settings), 100.0, [monitor, watch]).run(20.0)
    assert watch.periods >= 1
    assert not monitor.fell and monitor.max_stance_slip_m < 0.002


def test_settling_shuffles_move_only_a_freed_foot(default_robot: RobotModel) -> None:
    """Quiet stance shifts the weight off a foot now and then; only then do the gestures lift it and
    set it down a little elsewhere. The foot really leaves the floor (the sag correction), loaded soles
    do not slide, the robot stays up and its targets stay smooth."""
    sim = MujocoSim(default_robot)
    settings = load_settings()
    # Nervous: the mood that shuffles most since the moods were tuned apart (about six a minute; bored, which
    # this test used before, now shuffles rarely and not in this minute).
    alive = AliveBehaviour(sim.robot, alive_settings(settings, mood="nervous", live_tuning=False), seed=0)
    stand = alive.controller.stand  # quiet stance is the balance controller's StandController
    assert isinstance(stand, StandController) and stand.shuffles is not None
    weight_n = sim.robot_mass_kg * 9.81
    dt = 1.0 / settings.loop.rate_hz
    max_step = settings.safety.speed_scale * sim.robot.max_speed_rad_s * dt

    class Feet:
        def __init__(self) -> None:
            self.lift_m = {side: 0.0 for side in Side}
            self.free_ticks = 0
            self.unloaded_while_free = 0
            self.previous: np.ndarray | None = None
            self.worst_step = 0.0

        def on_tick(self, tick: TickRecord) -> None:
            assert alive.last is not None
            out, offsets = alive.last.controller, alive.last.offsets
            truth = sim.truth()
            if np.any(offsets.free_foot_pos_m != 0.0):
                # The gestures move a foot only when the controller has freed it.
                assert not out.swing_foot_loaded and out.free_foot_gain > 0.0
                self.free_ticks += 1
                self.unloaded_while_free += truth.foot_normal_force_n[out.support.other] < 0.05 * weight_n
            for side in Side:
                self.lift_m[side] = max(self.lift_m[side], float(truth.foot_pos_m[side][2]))
            q = np.asarray(tick.q_desired_rad)
            if self.previous is not None:
                self.worst_step = max(self.worst_step, float(np.max(np.abs(q - self.previous) / max_step)))
            self.previous = q

    monitor = RunMonitor(sim)
    feet = Feet()
    start = {side: sim.truth().foot_pos_m[side].copy() for side in Side}
    Loop(sim, alive, make_safety(sim.robot, settings), settings.loop.rate_hz, [monitor, feet]).run(60.0)
    end = sim.truth().foot_pos_m
    moved = {side: float(np.linalg.norm(end[side][:2] - start[side][:2])) for side in Side}
    shuffles = stand.shuffles
    assert not monitor.fell and monitor.limit_violations == 0
    assert monitor.max_stance_slip_m < 0.003
    assert shuffles.shuffles_done >= 1 and feet.free_ticks > 0
    # The feet take turns: always freeing the same one let the other, never unloaded, creep (docs/history/balance.md, Shuffle creep).
    assert min(shuffles.moved.values()) >= 1 and abs(shuffles.moved[Side.LEFT] - shuffles.moved[Side.RIGHT]) <= 1
    assert feet.unloaded_while_free > 0.8 * feet.free_ticks  # a shuffling foot carries (almost) nothing
    assert max(feet.lift_m.values()) > 0.003  # a foot really left the ground
    assert max(moved.values()) > 0.002  # and was set down elsewhere
    # Within the safety filter's speed cap. Nervous's shuffle cycles take a knee to 0.82 of it here (bored's, at
    # 9dbc082, stayed under 0.75): measured in docs/tuning.md, the moods' section.
    assert feet.worst_step < 1.0


def _plain_state(stand: StandController, t: float, com_xy: np.ndarray, vel_xy: np.ndarray) -> BodyState:
    """A body state as plain data: the CoM at 0.23 m over ``com_xy``, moving at ``vel_xy``, the other sole where the
    stand has it (omega 6.5 rad/s)."""
    return BodyState(
        t_s=t,
        support=stand.support,
        com_m=np.array([com_xy[0], com_xy[1], 0.23]),
        com_vel_m_s=np.array([*vel_xy, 0.0]),
        capture_point_m=com_xy + vel_xy / 6.5,
        omega_rad_s=6.5,
        trunk_tilt_rad=0.0,
        kinematic_tilt_rad=0.0,
        fallen=False,
        other_sole_m=stand.feet[stand.support.other].pos_m.copy(),
    )


def test_the_capture_point_guard_puts_a_free_foot_down(default_robot: RobotModel) -> None:
    """While a foot is free, a capture point leaving the support sole fades the shuffle out within
    abort_s and sets the foot down; the weight then returns. (Body states are plain data here.)"""
    settings = load_settings()
    alive = AliveBehaviour(default_robot, alive_settings(settings, mood="nervous", live_tuning=False), seed=0)
    stand = alive.controller.stand
    assert isinstance(stand, StandController) and stand.shuffles is not None
    shuffles = stand.shuffles
    feet = stand.feet

    def state(t: float, com_xy: np.ndarray, vel_xy: np.ndarray) -> BodyState:
        return _plain_state(stand, t, com_xy, vel_xy)

    t, dt = 0.0, 0.01
    over = feet[stand.support].pos_m[:2].copy()  # the centre of mass right over the support sole
    while shuffles.phase is not ShufflePhase.FREE or stand.cycle(state(t, over, np.zeros(2)), dt).free_foot_gain < 1.0:
        out = stand.cycle(state(t, over, np.zeros(2)), dt)
        alive.gestures.sample(t, free_foot=out.free_foot_gain > 0.0 and not out.swing_foot_loaded)
        t += dt
        assert t < 120.0, "no shuffle cycle reached the free phase"
    assert not stand.cycle(state(t, over, np.zeros(2)), dt).swing_foot_loaded
    toward_free = feet[stand.support.other].pos_m[:2] - over
    falling = -0.6 * toward_free  # capture point well past the support sole's outer edge
    gains = []
    t_abort = t
    while shuffles.phase is ShufflePhase.FREE:
        t += dt
        out = stand.cycle(state(t, over + falling, np.zeros(2)), dt)
        gains.append(out.free_foot_gain)
        assert t - t_abort < settings.stand.shuffles.abort_s + 4 * dt
    assert shuffles.aborted == 1 and shuffles.phase is ShufflePhase.SET_DOWN
    assert np.all(np.diff(gains) <= 1e-12) and gains[-1] < 1e-6  # faded out, never back up
    while shuffles.phase is not ShufflePhase.QUIET:
        t += dt
        out = stand.cycle(state(t, over, np.zeros(2)), dt)
        assert t - t_abort < 5.0
    assert out.swing_foot_loaded and out.free_foot_gain == 0.0


def test_a_capture_point_toward_the_free_foot_puts_it_down_at_once(default_robot: RobotModel) -> None:
    """While a foot is free, a push that carries the capture point past the support sole's inner edge (the body falling
    onto the free foot, only a few mm up) ends the cycle that tick: the foot's stance pose is where it is, on the ground, and the weight
    shift is gone (no half second more of gliding it down with the lifted support foot as the IK's base)."""
    settings = load_settings()
    alive = AliveBehaviour(default_robot, alive_settings(settings, mood="nervous", live_tuning=False), seed=0)
    stand = alive.controller.stand
    assert isinstance(stand, StandController) and stand.shuffles is not None
    shuffles, feet = stand.shuffles, stand.feet
    t, dt = 0.0, 0.01
    over = feet[stand.support].pos_m[:2].copy()

    def state(com_xy: np.ndarray, vel_xy: np.ndarray) -> BodyState:
        return _plain_state(stand, t, com_xy, vel_xy)

    while shuffles.phase is not ShufflePhase.FREE or stand.cycle(state(over, np.zeros(2)), dt).free_foot_gain < 1.0:
        out = stand.cycle(state(over, np.zeros(2)), dt)
        alive.gestures.sample(t, free_foot=out.free_foot_gain > 0.0 and not out.swing_foot_loaded)
        t += dt
        assert t < 120.0, "no shuffle cycle reached the free phase"
    free = stand.support.other
    moved = shuffles.moved[free]
    t += dt
    # The push's velocity alone carries the capture point 0.6 of the way to the free foot (the CoM still over the sole).
    out = stand.cycle(state(over, 6.5 * 0.6 * (feet[free].pos_m[:2] - over)), dt)
    assert shuffles.phase is ShufflePhase.QUIET and shuffles.aborted == 1 and shuffles.moved[free] == moved + 1
    assert out.swing_foot_loaded and out.free_foot_gain == 0.0
    assert abs(float(feet[free].pos_m[2]) - float(stand.nominal.feet[free].pos_m[2])) < 1e-9  # on the ground


# The edge of hold's push envelope (0.1 s trunk push at 1 s, benchmarks/push.py's setup, refined on a
# 0.02 N s grid): hold survives the first impulse and falls at the second. Measured at commit bc33cb4;
# alive fell at the second too (forward: seeds 1-4 of 0-4; left: all five), so alive does not widen
# the envelope; what it adds is that it rides out hold's limit while it keeps moving.
HOLD_EDGE = [(0.0, 1.02, 1.04), (90.0, 1.50, 1.52)]  # direction (deg), largest survived, first fallen (N s)


def _pushed(behaviour: str, direction_deg: float, impulse_ns: float, seed: int) -> tuple[bool, np.ndarray]:
    trace = _Trace()
    outcome = run_simulation(
        SimOptions(seconds=5.0, behaviour=behaviour, seed=seed, pushes=(Push(1.0, direction_deg, impulse_ns),)),
        extra_observers=(trace,),
    )
    return outcome.report.fell, np.asarray(trace.q)


@pytest.mark.parametrize(("direction_deg", "survived_ns", "fallen_ns"), HOLD_EDGE)
def test_alive_rides_out_the_largest_push_hold_survives_and_keeps_moving(
    default_robot: RobotModel, direction_deg: float, survived_ns: float, fallen_ns: float
) -> None:
    # The push really is at hold's limit: a little more and hold falls (re-measure if this changes).
    hold_fell, hold_q = _pushed("hold", direction_deg, survived_ns, seed=0)
    assert not hold_fell
    assert _pushed("hold", direction_deg, fallen_ns, seed=0)[0], "hold got stronger: move HOLD_EDGE out"
    names = default_robot.joint_names
    upper = [default_robot.joint_index(n) for n in names if "shoulder" in n or "elbow" in n or "head" in n]
    after = slice(250, None)  # 1.5 s after the push on (100 Hz ticks)
    for seed in range(3):
        fell, q = _pushed("alive", direction_deg, survived_ns, seed)
        assert not fell, f"alive fell at {survived_ns} N s, {direction_deg} deg (seed {seed}), which hold survives"
        # What alive adds over hold: the same push survived while head and arms go on moving
        # (5-10 deg measured in the 3.5 s after it; hold's stay exactly still).
        assert np.ptp(q[after, upper], axis=0).max() > np.deg2rad(3), seed
    assert np.ptp(hold_q[after, upper], axis=0).max() < np.deg2rad(0.5)


def test_another_robot_with_the_same_seed_moves_differently() -> None:
    from robot_idle.app.alive import gesture_seed

    assert gesture_seed(0, "default") != gesture_seed(0, "tall")
    assert gesture_seed(3, "default") == gesture_seed(3, "default")
    settings = load_settings()
    offsets = {}
    for name in ("default", "tall"):
        alive = AliveBehaviour(RobotModel.load(name), alive_settings(settings, live_tuning=False), seed=0)
        offsets[name] = np.array(
            [alive.gestures.sample(t, free_foot=False).to_vector() for t in np.arange(0, 20, 0.01)]
        )
    assert np.abs(offsets["default"][-500:, 0] - offsets["tall"][-500:, 0]).max() > 0.01  # head yaw differs

"""The alive behaviour's balance in MuJoCo. As configs/behaviour.yaml ships it (``DEFAULT``: ankle, hip and corrective
steps): a corrective step where standing still falls, none where it is not needed; pushes inside the measured envelope
survive in every direction, a push far beyond it is reported as a fall (detected early, protective pose), random
pushes with a mood do not topple it, and a push during a settling shuffle puts the free foot down and is recovered.
With ``--no-step`` (``NO_STEP``, ankle and hip only): pushes inside its own measured envelope survive, without a step.
Each test names the configuration it runs. Regression floors, not the benchmark (benchmarks/push.py)."""

from __future__ import annotations

import numpy as np
import pytest

from robot_idle.app.simulate import SimOptions, run_simulation
from robot_idle.pipeline.control.balance import BalanceController
from robot_idle.pipeline.control.output import Phase
from robot_idle.pipeline.control.stepping import StepPhase
from robot_idle.runtime.loop import TickRecord
from robot_idle.simulation.mujoco_backend import Push

# balance.strategies overrides (SimOptions.strategies, as --step / --no-step): each test says which one it runs.
DEFAULT = ()  # as configs/behaviour.yaml ships it: ankle, hip and corrective steps
NO_STEP = (("step", False),)  # ankle and hip only (--no-step)

# Measured on the tall robot (0.1 s trunk push, forward-left) at commit 845bd63: hold and --no-step fall from
# about 3.3 N s (no-step's envelope 3.23); the default survives 3.3-3.4 with one step.
STEP_ROBOT = "tall"
STEP_DEG = 45.0
BEYOND_NO_STEP_NS = 3.4
BACKWARD_DEG = 180.0
# Whole run: 6.9 mm measured at 845bd63 (it was 52 mm in backward steps, where the robot yaws on one heel corner:
# docs/balance.md, Known limits). A regression bound only; once the robot stands again its soles hold
# (AFTER_RECOVERY_SLIP_MM, from 1.5 s after the push on).
STEP_SLIP_LIMIT_MM = 60.0
AFTER_RECOVERY_SLIP_MM = 3.0


class _Phases:
    """Records the balance controller's phase and output each tick."""

    def __init__(self) -> None:
        self.sim = None
        self.behaviour = None
        self.phases: list[StepPhase] = []
        self.single_support: list[bool] = []
        self.swing_lift_m: list[float] = []
        self.times: list[float] = []
        self.feet_xy: list[dict] = []

    def on_tick(self, tick: TickRecord) -> None:
        controller = self.behaviour.controller
        assert isinstance(controller, BalanceController)
        out = self.behaviour.last.controller
        self.phases.append(controller.phase)
        self.times.append(float(self.behaviour.last.state.t_s))
        if self.sim is not None:
            self.feet_xy.append({side: p[:2].copy() for side, p in self.sim.truth().foot_pos_m.items()})
        self.single_support.append(out.phase is Phase.SINGLE_SUPPORT)
        self.swing_lift_m.append(float(out.swing_foot.pos_m[2]))


def _run(
    seconds: float,
    pushes: tuple[Push, ...],
    mood: str | None = None,
    seed: int = 1,
    robot: str = "default",
    extra: tuple = (),
    *,
    strategies: tuple[tuple[str, bool], ...],
) -> tuple:
    trace = next((o for o in extra if isinstance(o, _Phases)), None) or _Phases()
    extra = tuple(o for o in extra if o is not trace)
    for o in extra:
        if hasattr(o, "trace"):
            o.trace = trace
    outcome = run_simulation(
        SimOptions(
            robot=robot,
            seconds=seconds,
            behaviour="alive",
            seed=seed,
            mood=mood,
            pushes=pushes,
            strategies=strategies,
        ),
        extra_observers=(trace, *extra),
        on_sim_ready=lambda sim: setattr(trace, "sim", sim),
        on_behaviour=lambda behaviour: setattr(trace, "behaviour", behaviour),
    )
    return outcome, trace


def test_hold_and_no_step_fall_where_the_default_steps_and_stands() -> None:
    push = (Push(1.0, STEP_DEG, BEYOND_NO_STEP_NS),)
    out = run_simulation(SimOptions(robot=STEP_ROBOT, seconds=4.0, behaviour="hold", seed=1, pushes=push))
    assert out.report.fell, f"hold was expected to fall at {BEYOND_NO_STEP_NS} N s"
    no_step = run_simulation(
        SimOptions(robot=STEP_ROBOT, seconds=4.0, seed=1, mood="calm", pushes=push, strategies=NO_STEP)
    )
    assert no_step.report.fell and no_step.report.extra["balance"]["steps"] == 0, "--no-step stepped or stood"
    outcome, trace = _run(4.0, push, mood="calm", robot=STEP_ROBOT, strategies=DEFAULT)
    r = outcome.report
    assert not r.fell
    assert r.limit_violations == 0 and r.nan_events == 0
    controller = trace.behaviour.controller
    assert 1 <= controller.steps_taken <= 2
    # A real step: single support with the foot off the ground, then weight transfer.
    assert any(trace.single_support)
    assert max(trace.swing_lift_m) > 0.01
    assert StepPhase.TRANSFER in trace.phases
    # Back to quiet double stance: the last second is all STAND, the body at rest.
    last_s = int(1.0 / 0.01)
    assert all(p is StepPhase.STAND for p in trace.phases[-last_s:])
    truth = outcome.sim.truth()
    assert np.linalg.norm(truth.com_vel_m_s[:2]) < 0.02
    assert truth.trunk_tilt_rad < 0.1
    # The step went along the push (forward-left), more than a shuffle's few millimetres.
    u = np.array([np.cos(np.radians(STEP_DEG)), np.sin(np.radians(STEP_DEG))])
    steps = r.extra["balance"]["step_records"]
    assert max(float((np.array(s["landed_m"]) - np.array(s["start_m"])) @ u) for s in steps) > 0.015
    assert r.max_stance_slip_mm < STEP_SLIP_LIMIT_MM
    # Standing again, the soles hold. (Measured at 845bd63: the rear, unloaded foot is dragged 11 mm as the weight
    # settles 1.5-1.7 s after the push; from 2 s on, under 1 mm.)
    settled = [f for t, f in zip(trace.times, trace.feet_xy, strict=False) if t >= 3.0]
    after = max(float(np.linalg.norm(f[side] - settled[0][side])) for f in settled for side in f)
    assert 1000.0 * after < AFTER_RECOVERY_SLIP_MM


def test_no_step_in_quiet_stance_with_gestures() -> None:
    outcome, trace = _run(20.0, (), mood="nervous", seed=4, strategies=DEFAULT)
    assert not outcome.report.fell
    assert trace.behaviour.controller.steps_taken == 0
    # Nervous shuffles its feet now (about six a minute): one foot carries the robot only while a settling
    # shuffle has freed the other, never for a step.
    assert not any(trace.single_support) or trace.behaviour.controller.stand.shuffles.shuffles_done > 0
    assert outcome.report.max_stance_slip_mm < 2.0
    assert outcome.report.limit_violations == 0


def test_no_step_under_a_small_push() -> None:
    for direction in (0.0, 90.0, 180.0):
        outcome, trace = _run(3.0, (Push(1.0, direction, 0.5),), strategies=DEFAULT)
        assert not outcome.report.fell
        assert trace.behaviour.controller.steps_taken == 0, f"stepped under a small push at {direction} deg"


# The envelopes of the default robot (largest survived 0.1 s push, N s, calm mood) as measured by
# benchmarks/push.py (docs/balance.md: "default" is DEFAULT with the early steps, the sideways two-step recovery
# and the swing foot lifting unloaded, "Why the backward step fell, and the fix"; 0 deg with the swing toe lifted,
# "Forward and forward-diagonal edges", and the step straight ahead, "The step straight ahead";
# "no_step" NO_STEP at 845bd63);
# the floors are 0.9 of them.
ENVELOPE_NS = {0: 1.21, 45: 1.65, 90: 1.59, 135: 1.38, 180: 1.02, 225: 1.43, 270: 1.59, 315: 1.65}  # DEFAULT
NO_STEP_ENVELOPE_NS = {0: 1.04, 45: 1.41, 90: 1.51, 135: 1.11, 180: 0.83, 225: 1.11, 270: 1.51, 315: 1.41}
FLOOR_FRACTION = 0.9


@pytest.mark.parametrize("direction", sorted(ENVELOPE_NS))
def test_pushes_at_nine_tenths_of_the_default_envelope_survive(direction: int) -> None:
    impulse = FLOOR_FRACTION * ENVELOPE_NS[direction]
    outcome, _ = _run(4.0, (Push(1.0, float(direction), impulse),), mood="calm", strategies=DEFAULT)
    r = outcome.report
    assert not r.fell, f"fell at {impulse:.2f} N s, {direction} deg"
    assert r.extra["balance"]["fall_detected_s"] is None
    assert r.limit_violations == 0 and r.nan_events == 0


@pytest.mark.parametrize("direction", sorted(NO_STEP_ENVELOPE_NS))
def test_pushes_at_nine_tenths_of_the_no_step_envelope_survive_without_a_step(direction: int) -> None:
    impulse = FLOOR_FRACTION * NO_STEP_ENVELOPE_NS[direction]
    outcome, _ = _run(4.0, (Push(1.0, float(direction), impulse),), mood="calm", strategies=NO_STEP)
    r = outcome.report
    assert not r.fell, f"fell at {impulse:.2f} N s, {direction} deg"
    assert r.extra["balance"]["fall_detected_s"] is None and r.extra["balance"]["steps"] == 0
    assert r.limit_violations == 0 and r.nan_events == 0


# Sideways on the default robot: --no-step falls from 1.575 N s since the hip strategy (f65a657; it stands 1.55, and
# fell there at 6140b56), the default catches the push with the free foot set down wide (132 mm), up to 1.5945.
SIDEWAYS_BEYOND_NO_STEP_NS = 1.575


@pytest.mark.parametrize("direction", [90.0, 270.0])
def test_a_sideways_push_beyond_riding_it_out_is_caught_with_steps(direction: float) -> None:
    push = (Push(1.0, direction, SIDEWAYS_BEYOND_NO_STEP_NS),)
    no_step, _ = _run(4.0, push, mood="calm", strategies=NO_STEP)
    assert no_step.report.fell, (
        f"--no-step stood at {SIDEWAYS_BEYOND_NO_STEP_NS} N s, {direction} deg: the push does not test the step"
    )
    outcome, trace = _run(4.0, push, mood="calm", strategies=DEFAULT)
    r = outcome.report
    assert not r.fell and r.extra["balance"]["fall_detected_s"] is None
    assert r.limit_violations == 0 and r.nan_events == 0
    steps = r.extra["balance"]["step_records"]
    assert steps and max(s["travel_mm"] for s in steps) >= 15.0  # the "foot travel >= 15 mm"
    # The free foot (away from the push) goes first, out against the push: a counterweight, then the wide base.
    first = steps[0]
    pushed_toward = "left" if direction == 90.0 else "right"
    assert first["swing"] != pushed_toward
    u = np.array([np.cos(np.radians(direction)), np.sin(np.radians(direction))])
    assert float((np.array(first["landed_m"]) - np.array(first["start_m"])) @ u) < -0.015
    # Ground truth: the swing foot really moved (not only in the controller's record), and landed on the ground
    # (touchdown recorded while the sole was down: the record's landed spot is where the truth has the foot later).
    side = first["swing"]
    moved = [f[s] for f in trace.feet_xy for s in f if s.value == side]
    assert float(np.linalg.norm(moved[-1] - moved[0])) > 0.015
    at_touchdown = next(f for t, f in zip(trace.times, trace.feet_xy, strict=False) if t >= first["touchdown_s"])
    landed_truth = next(xy for s, xy in at_touchdown.items() if s.value == side)
    assert float(np.linalg.norm(landed_truth - np.array(first["landed_m"]))) < 0.015
    after = [f for t, f in zip(trace.times, trace.feet_xy, strict=False) if t >= 3.0]
    assert after, "no ticks after 3 s"
    # Standing again, the soles hold.
    slip = max(float(np.linalg.norm(f[s] - after[0][s])) for f in after for s in f)
    assert 1000.0 * slip < AFTER_RECOVERY_SLIP_MM


def test_a_push_far_beyond_the_envelope_is_reported_as_a_fall() -> None:
    outcome, trace = _run(3.0, (Push(1.0, BACKWARD_DEG, 3.0),), mood="calm", strategies=DEFAULT)
    r = outcome.report
    balance = r.extra["balance"]
    assert r.fell
    # Detected early (before the simulator's ground-truth fall), stepping stopped, protective pose taken.
    assert balance["fall_detected_s"] is not None and balance["protective_pose"]
    assert balance["fall_detected_s"] <= r.fall_time
    assert balance["fall_reason"]
    after = [p for t, p in zip(trace.times, trace.phases, strict=True) if t > balance["fall_detected_s"] + 0.02]
    assert after and all(p is StepPhase.STAND for p in after), "stepped after the fall was detected"


# The schedule benchmarks/random_pushes.py draws for its seed (ten pushes at 0.4-0.8 of the envelope, evenly spaced
# from 3 s to 3 s before the end with a random jitter). The old schedule here (its own draw, seed 7) met no settling
# shuffle's weak moment and passed by luck while nervous fell in 4 of 6 of the benchmark's; this one pushes during a
# shuffle (at 41.27 s, its free foot up) and fell at e6c457d. The phase-timed pushes: tests/test_shuffle_push.py.
RANDOM_PUSHES_SEED = 6


def _random_pushes(seed: int, count: int, seconds: float) -> tuple[Push, ...]:
    rng = np.random.default_rng(seed)
    spacing = (seconds - 6.0) / count
    pushes = []
    for k in range(count):
        direction = int(rng.choice(sorted(ENVELOPE_NS)))
        impulse = float(rng.uniform(0.4, 0.8)) * ENVELOPE_NS[direction]
        pushes.append(Push(3.0 + spacing * k + float(rng.uniform(0.0, 0.2 * spacing)), float(direction), impulse))
    return tuple(pushes)


def test_a_minute_with_a_mood_and_ten_random_pushes_inside_the_envelope() -> None:
    pushes = _random_pushes(RANDOM_PUSHES_SEED, 10, 60.0)
    outcome, _ = _run(60.0, pushes, mood="nervous", seed=RANDOM_PUSHES_SEED, strategies=DEFAULT)
    r = outcome.report
    assert not r.fell, f"fell at {r.fall_time} s; pushes {[(p.t_s, p.direction_deg, p.impulse_ns) for p in pushes]}"
    assert r.extra["balance"]["fall_detected_s"] is None
    assert r.limit_violations == 0


class _PushWhenShuffling:
    """Pushes the trunk toward the free foot's side once a settling shuffle has freed a foot."""

    def __init__(self, trace: _Phases, impulse_ns: float) -> None:
        self.trace = trace
        self.impulse_ns = impulse_ns
        self.pushed_at: float | None = None
        self.free_side = None

    def on_tick(self, tick: TickRecord) -> None:
        b = self.trace.behaviour
        shuffles = b.controller.stand.shuffles
        if self.pushed_at is None and shuffles.foot_free and b.last is not None:
            t = b.last.state.t_s
            if t - shuffles._phase_t0_s > 0.3:  # the foot is up
                self.free_side = b.last.controller.support.other
                direction = 90.0 if self.free_side.value == "left" else 270.0
                self.trace.sim.schedule_push(Push(t + 0.02, direction, self.impulse_ns))
                self.pushed_at = t


def test_a_push_during_a_settling_shuffle_puts_the_foot_down_and_recovers() -> None:
    trace = _Phases()
    pusher = _PushWhenShuffling(trace, 0.6)
    # Nervous: the mood that shuffles most since the moods were tuned apart (bored shuffles rarely now).
    outcome, trace = _run(30.0, (), mood="nervous", seed=0, extra=(pusher,), strategies=DEFAULT)
    assert pusher.pushed_at is not None, "no settling shuffle freed a foot within 30 s"
    r = outcome.report
    assert not r.fell
    assert r.extra["balance"]["fall_detected_s"] is None
    # The free foot was taken over by the balance controller (a step), or set down by the shuffle's guard.
    shuffles = trace.behaviour.controller.stand.shuffles
    steps = r.extra["balance"]["step_records"]
    assert shuffles.aborted >= 1 or any(s["lift_s"] >= pusher.pushed_at for s in steps)
    # Back to quiet double stance at the end.
    truth = outcome.sim.truth()
    assert np.linalg.norm(truth.com_vel_m_s[:2]) < 0.05 and truth.trunk_tilt_rad < 0.15


def test_nervous_weight_shifts_do_not_roll_the_robot_over_under_a_side_push() -> None:
    """The issue's case: nervous gestures' weight shifts plus a 0.73 N s push from the right rolled the robot onto
    its sole's outer edge. The gestures' pelvis sway now fades as the IMU-tipped capture point nears the edge."""
    for t in (2.0, 3.3, 4.7):
        outcome, _ = _run(t + 3.0, (Push(t, 90.0, 0.73),), mood="nervous", seed=0, strategies=DEFAULT)
        assert not outcome.report.fell, f"fell with the push at {t} s"

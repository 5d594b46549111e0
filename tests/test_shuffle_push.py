"""A push in each phase of a settling shuffle is caught (MuJoCo, sim/default, nervous, as configs/behaviour.yaml ships).

The issue's claim, "quiet stance never topples a robot ... a push during a shuffle puts the foot down and recovers",
with the push timed from the shuffle's own phases instead of a clock: the 60 s random-push test
(test_balance_stepping) passed at e6c457d only because none of its pushes met a shuffle (benchmarks/random_pushes.py,
60 s, ten pushes at 0.4-0.8 of the envelope: nervous fell in 4 of 6 schedules there, most after a push during a
shuffle). Each case waits for the first shuffle to reach its phase, pushes a fraction of the calm envelope part way
into it, and must stand: no fall, none detected, and quiet double stance at the end. The last test times its push
from the shuffle guard's fade instead (on sim/tall, whose nervous shuffles drift into the guard within seconds).
"""

from __future__ import annotations

import numpy as np
import pytest

from robot_idle.app.simulate import SimOptions, SimOutcome, run_simulation
from robot_idle.geometry.side import Side
from robot_idle.pipeline.control.capturability import Recovery
from robot_idle.pipeline.control.settle_shuffle import ShufflePhase
from robot_idle.runtime.loop import TickRecord
from robot_idle.simulation.mujoco_backend import Push

# The default robot's calm stepping envelope, N s, as test_balance_stepping.ENVELOPE_NS (benchmarks/push.py).
ENVELOPE_NS = {0: 1.21, 45: 1.65, 90: 1.59, 135: 1.38, 180: 1.02, 225: 1.43, 270: 1.59, 315: 1.65}
AFTER_PUSH_S = 3.0  # the run goes on this long after the push
LATEST_S = 30.0  # a nervous robot's first shuffles come well before this (the run ends AFTER_PUSH_S after the push)


def _assert_stood_still(outcome: SimOutcome, push: Push | None) -> None:
    """The run did not fall after ``push`` (ground truth, and the controller saw no fall) and ended at rest."""
    assert push is not None
    r = outcome.report
    assert not r.fell, (
        f"fell at {r.fall_time} s after {push.impulse_ns:.2f} N s at {push.direction_deg:g} deg, {push.t_s:.2f} s"
    )
    assert r.extra["balance"]["fall_detected_s"] is None
    truth = outcome.sim.truth()
    assert np.linalg.norm(truth.com_vel_m_s[:2]) < 0.05 and truth.trunk_tilt_rad < 0.15


class _PushInPhase:
    """Pushes once, ``into`` (a fraction) through ``phase`` of the first shuffle that reaches it; the phase's length
    is the shuffle's own (``ShufflePhase``: the shift and the return take ``shift_s``, the free foot ``unweight_s``
    to rise, the set down ``set_down_s``). The direction is named from the shuffle's feet: ``toward_free`` (the free
    foot's side), ``outward`` (away from it, over the support sole's outer edge) or degrees from forward."""

    def __init__(
        self,
        phase: ShufflePhase,
        into: float,
        direction: str | float,
        fraction: float,
        envelope_ns: dict[int, float] = ENVELOPE_NS,
    ) -> None:
        self.phase, self.into, self.direction, self.fraction = phase, into, direction, fraction
        self.envelope_ns = envelope_ns
        self.sim = None
        self.behaviour = None
        self.entered_s: float | None = None
        self.push: Push | None = None
        self.t_s = 0.0

    def done(self) -> bool:
        """``AFTER_PUSH_S`` after the push: the run can end."""
        return self.push is not None and self.t_s >= self.push.t_s + AFTER_PUSH_S

    def _length_s(self) -> float:
        s = self.behaviour.controller.stand.shuffles.settings
        return {
            ShufflePhase.SHIFT: s.shift_s,
            ShufflePhase.FREE: s.unweight_s,
            ShufflePhase.SET_DOWN: s.set_down_s,
            ShufflePhase.RETURN: s.shift_s,
        }[self.phase]

    def _degrees(self, support: Side) -> float:
        toward_free = 90.0 if support is Side.RIGHT else 270.0  # the free foot is the support's other
        if self.direction == "toward_free":
            return toward_free
        if self.direction == "outward":
            return (toward_free + 180.0) % 360.0
        return float(self.direction)

    def on_tick(self, tick: TickRecord) -> None:
        b = self.behaviour
        if b is None or b.last is None or self.sim is None:
            return
        if self.push is not None:
            self.t_s = float(b.last.state.t_s)
            return
        t = self.t_s = float(b.last.state.t_s)
        if b.controller.stand.shuffles.phase is not self.phase:
            self.entered_s = None
            return
        if self.entered_s is None:
            self.entered_s = t
        if t - self.entered_s >= self.into * self._length_s():
            degrees = self._degrees(b.last.controller.support)
            impulse = self.fraction * self.envelope_ns[int(degrees)]
            self.push = Push(t + 0.002, degrees, impulse)
            self.sim.schedule_push(self.push)


# (phase, how far into it in its own length, direction, fraction of the envelope). The free foot's case, pushed toward
# it, fell at e6c457d (the body lands on that foot, a few mm up, while the shuffle glided it down and kept the lifted
# support foot as the IK's base); the others stood there too and guard the shuffle's answer to a push while both feet
# are down. Pushed out over the support sole's outer edge while the weight is over it, the robot falls from about
# 0.7 of the calm envelope with the free foot up (the sole's width less the CoM's depth past its inner edge is all the
# margin there is: docs/balance.md, "The outward margin a shift leaves"): the free foot's and the return's outward
# cases are at 0.55; the two after the first push's case, in the set down and as the return begins, at 0.6-0.65.
# The last case first steps the feet apart, as benchmarks/random_pushes.py's seed-1 schedule does (its first push:
# 135 deg, 1.116 N s, 0.78 of the push table's 1.4306, at 3.16 s; its second, 0.798 N s from behind): a step leaves the right foot about 21 mm behind the left, and the next shuffle stands on
# it. Pushed from behind late in its set down (0.78 of the envelope), the body pitches back over the right heel: the
# return's let-go glided the weight sideways onto the left foot within abort_s, the left foot lifting, and the stance
# then went over to it, the right foot stepping back too short (fell at 9.82 s at 10e2bb8; the weight glides back over
# shift_s for a push not onto the other foot since).
FIRST_PUSH = Push(3.156, 135.0, 1.116)
CASES = [
    (ShufflePhase.SHIFT, 0.5, "outward", 0.7, None),
    (ShufflePhase.FREE, 1.5, "toward_free", 0.75, None),
    (ShufflePhase.FREE, 0.8, "outward", 0.55, None),
    (ShufflePhase.SET_DOWN, 0.5, 180.0, 0.75, None),
    (ShufflePhase.RETURN, 0.3, "outward", 0.55, None),
    (ShufflePhase.SET_DOWN, 0.7, 180.0, 0.798 / ENVELOPE_NS[180], FIRST_PUSH),
    # Out over the support sole as the set-down foot takes weight back and as the return begins: the support leg's sag
    # went and carried the CoM out past the shift (31-32 mm from the middle at these pushes), and both fell at
    # 10e2bb8; the shift now glides to where the CoM stands over the set down (27-29 mm).
    (ShufflePhase.SET_DOWN, 0.7, "outward", 0.6, None),
    (ShufflePhase.RETURN, 0.1, "outward", 0.65, None),
]


@pytest.mark.parametrize(
    ("phase", "into", "direction", "fraction", "first"),
    CASES,
    ids=lambda v: "after_a_step" if isinstance(v, Push) else getattr(v, "name", str(v)),
)
def test_a_push_in_a_shuffle_phase_is_caught(
    phase: ShufflePhase, into: float, direction: str, fraction: float, first: Push | None
) -> None:
    pusher = _PushInPhase(phase, into, direction, fraction)
    # The first push comes before the first shuffle (nervous seed 1: its shift starts at about 6.5 s).
    pushes = () if first is None else (first,)

    outcome = run_simulation(
        SimOptions(robot="default", seconds=LATEST_S, seed=1, mood="nervous", pushes=pushes),
        extra_observers=(pusher,),
        stop_requested=pusher.done,
        on_sim_ready=lambda sim: setattr(pusher, "sim", sim),
        on_behaviour=lambda behaviour: setattr(pusher, "behaviour", behaviour),
    )
    assert pusher.push is not None, f"no shuffle reached {phase.name} within {LATEST_S} s"
    _assert_stood_still(outcome, pusher.push)


# sim/tall's calm stepping envelope sideways, N s (benchmarks/push.py on aa50dc0, as benchmarks/random_pushes.py's).
TALL_SIDEWAYS_ENVELOPE_NS = 3.3985


class _PushInFade:
    """Pushes once, toward the free foot, ``into`` (a fraction of ``abort_s``) through the first fade of the shuffle's
    guard (``SettleShuffle.fading``: the capture point neared the support sole's edge and the free foot is coming
    down), with ``fraction`` of the sideways envelope."""

    def __init__(self, into: float, fraction: float) -> None:
        self.into, self.fraction = into, fraction
        self.sim = None
        self.behaviour = None
        self.fade_s: float | None = None
        self.push: Push | None = None
        self.t_s = 0.0

    def done(self) -> bool:
        return self.push is not None and self.t_s >= self.push.t_s + AFTER_PUSH_S

    def on_tick(self, tick: TickRecord) -> None:
        b = self.behaviour
        if b is None or b.last is None or self.sim is None:
            return
        self.t_s = t = float(b.last.state.t_s)
        shuffles = b.controller.stand.shuffles
        if self.push is not None or not shuffles.fading:
            return
        if self.fade_s is None:
            self.fade_s = t
        if t - self.fade_s >= self.into * shuffles.settings.abort_s:
            toward_free = 90.0 if b.last.controller.support is Side.RIGHT else 270.0
            self.push = Push(t + 0.002, toward_free, self.fraction * TALL_SIDEWAYS_ENVELOPE_NS)
            self.sim.schedule_push(self.push)


def test_a_push_toward_the_free_foot_during_the_guards_fade_is_caught() -> None:
    """The guard's fade is under way (sim/tall, nervous seed 2: a drift took the capture point past the support sole's
    inner edge at about 8.0 s, no push) when a push toward the free foot comes, 0.4 of ``abort_s`` into it, at 0.75 of
    the sideways envelope. The push is told from a drift only as the fade begins, so it was not put down at once: the
    body landed on the free foot while the fade held the lifted support foot as the IK's base and threw the body back
    out over it (fell at 9.1 s at 7995c5a; random_pushes sim/default nervous seed 2 fell so at 52.82 s, its own push
    starting the fade a tick before the estimate's lead passed the push's bar). Now the capture point past the feet's
    midline puts the foot down at once in the fade too."""
    pusher = _PushInFade(0.4, 0.75)
    outcome = run_simulation(
        SimOptions(robot="tall", seconds=LATEST_S, seed=2, mood="nervous"),
        extra_observers=(pusher,),
        stop_requested=pusher.done,
        on_sim_ready=lambda sim: setattr(pusher, "sim", sim),
        on_behaviour=lambda behaviour: setattr(pusher, "behaviour", behaviour),
    )
    assert pusher.push is not None, f"no guard's fade within {LATEST_S} s"
    _assert_stood_still(outcome, pusher.push)


def test_a_push_the_put_down_foot_rides_out_takes_no_second_step() -> None:
    """Pushed out over the support sole while the shuffle's foot is free (sim/tall, nervous seed 1, 0.9 into the free
    phase, 0.6 of the sideways envelope): the recovery chosen from the push's look-ahead is the out-first two-step,
    whose first step here is the free foot put down where it is. Its touchdown leaves the capture point inside the
    support sole, which then holds it: no second step. A second step there shifted the weight onto the put-down foot
    and lifted the loaded one: at e0f4175 for 0.01 s here, the body still moving at 54 mm/s 3 s after the push; in
    benchmarks/random_pushes.py's 30-min nervous run, seed 2 at 1139.7 s, that shift threw the body over the put-down
    foot and the robot fell (docs/balance.md, "A second step only where the stance cannot hold")."""
    pusher = _PushInPhase(
        ShufflePhase.FREE, 0.9, "outward", 0.6, {90: TALL_SIDEWAYS_ENVELOPE_NS, 270: TALL_SIDEWAYS_ENVELOPE_NS}
    )
    outcome = run_simulation(
        SimOptions(robot="tall", seconds=LATEST_S, seed=1, mood="nervous"),
        extra_observers=(pusher,),
        stop_requested=pusher.done,
        on_sim_ready=lambda sim: setattr(pusher, "sim", sim),
        on_behaviour=lambda behaviour: setattr(pusher, "behaviour", behaviour),
    )
    assert pusher.push is not None, f"no shuffle reached its free phase within {LATEST_S} s"
    _assert_stood_still(outcome, pusher.push)
    steps = [s for s in pusher.behaviour.controller.steps if s.lift_s >= pusher.push.t_s]
    assert [s.recovery for s in steps] == [Recovery.OUT_THEN_IN], steps
    assert steps[0].step_in  # the first of a two-step ...
    assert np.linalg.norm(steps[0].landed_m[:2] - steps[0].start_m[:2]) < 0.02  # ... the free foot put down

"""The gestures' common tick as one compiled call: the mood blend, the sway's octave noise, the event-driven
parts' moves, the mixing into end-effector offsets and their shaping.

Most ticks nothing happens but time passing: no glance, breath, weight shift, arm pose or shuffle starts,
the foot's load does not change and no mood change is pending. Such a tick reads the parts' state and
writes nothing back but the event streams' clocks and the speed cap's last output. Its arithmetic
(Gestures.sample_reference, in plain Python and numpy) runs here in the same operations in the same
order, so the offsets are the same to the bit: numpy's element-wise arithmetic and Python's are both
IEEE-754 rounded per operation, as numba's is without fastmath, and the profiles use no powers (numpy's
array power is its own SIMD code on some processors, not libm's ``pow``).

The state lives in one float64 array: each part packs its own (``pack``: the layouts are documented
there) after every tick that ran the reference, which is the only place it changes. A tick that finds
anything about to happen returns False having changed nothing, and the reference runs it instead.

The kernel reads the layout's positions from an integer array, not from globals of other modules: numba's
disk cache is refreshed when this file changes, not when the mood schema or a part's layout does.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Protocol

import numpy as np

from robot_idle.compiled import kernel, view_as
from robot_idle.pipeline.gestures.arm_poses import ArmPoses
from robot_idle.pipeline.gestures.blending import ParamBlend
from robot_idle.pipeline.gestures.breathing import Breathing
from robot_idle.pipeline.gestures.events import EventStream
from robot_idle.pipeline.gestures.glances import Glances
from robot_idle.pipeline.gestures.limits import GestureShaping, shape_into
from robot_idle.pipeline.gestures.noise import octaves_gathered
from robot_idle.pipeline.gestures.offsets import CHANNEL_NAMES
from robot_idle.pipeline.gestures.shuffle import Shuffle
from robot_idle.pipeline.gestures.sway import Sway
from robot_idle.pipeline.gestures.weight_shift import WeightShift
from robot_idle.profiles import bump, quintic_fade, quintic_fade_integral

# Positions in the plan (an int64 array made by TickPlan): sizes, then where each part's state starts in
# the packed state, then where the index lists start in the plan itself, then the constants' layout, then
# where in the posture list the breathing's three amplitudes and the head pitch are.
(
    _SLOTS,
    _BLEND,
    _GLANCE_EVENTS,
    _GLANCE_EARLIEST,
    _GAZE,
    _GLANCE_TRUNK,
    _BREATH,
    _WEIGHT_EVENTS,
    _WEIGHT_MOVE,
    _ARM_EVENTS,
    _ARM_MOVE,
    _SHUFFLE_EVENTS,
    _SHUFFLE_FREE,
    _SHUFFLE_EXCURSION,
    _SHUFFLE_EARLIEST,
    _POSTURE,
    _SWAY_CHANNELS,
    _SWAY_FREQUENCY,
    _SWAY_AMPLITUDE,
    _SWAY_OCTAVES,
    _N_OCTAVES,
    _C_LEFT_ARM,
    _C_RIGHT_ARM,
    _C_CHANNELS,
    _C_KNEE,
    _C_ROOM,
    _C_SPEEDS,
    _C_FADE_IN,
    _C_EXHALE_SHARE,
    _C_S_PER_MIN,
    _P_BREATH_LIFT,
    _P_BREATH_PITCH,
    _P_BREATH_HANDS,
    _P_HEAD_PITCH,
    _HEADER,
) = range(35)
# The first float of the state: the time of the first sample (the fade-in's start).
T_FIRST = 0
# profiles.py's polynomials, compiled into the tick (numba's cache follows this file: a change there
# shows as a difference from the reference in tests/test_gestures_compiled.py until this file changes too).
_fade: Callable[[float], float] = kernel(inline="always")(quintic_fade)
_bump: Callable[[float], float] = kernel(inline="always")(bump)
_fade_integral: Callable[[float], float] = kernel(inline="always")(quintic_fade_integral)


@kernel(inline="always")
def _clip01_like_numpy(u: float) -> float:
    """np.clip(u, 0.0, 1.0) of one element: NaN passes, -0.0 becomes 0.0."""
    if u != u:
        return u
    if u > 1.0:
        return 1.0
    return u if u > 0.0 else 0.0


@kernel(inline="always")
def _smootherstep(u: float) -> float:
    """profiles.smootherstep: quintic_fade(min(max(u, 0.0), 1.0)) with Python's min and max."""
    if u < 0.0:
        u = 0.0
    if u > 1.0:
        u = 1.0
    return _fade(u)


@kernel(inline="always")
def _integral_of(s: np.ndarray, blend: int, n: int, i: int, t: float) -> float:
    """ParamBlend.integral_of(i, t): one slot's integral, by the scalar path (never the settled shortcut)."""
    elapsed = t - s[blend]
    if elapsed < 0.0:
        elapsed = 0.0
    duration = s[blend + 2 + 2 * n + i]
    u = elapsed / duration
    if u >= 1.0:
        fraction = 0.5 + (u - 1.0)
    else:
        if u < 0.0:
            u = 0.0
        fraction = _fade_integral(u)
    gliding = duration * fraction
    a = s[blend + 2 + i]
    return s[blend + 2 + 3 * n + i] + a * elapsed + (s[blend + 2 + n + i] - a) * gliding


@kernel(inline="always")
def _blend_value_into(s: np.ndarray, blend: int, n: int, t: float, out: np.ndarray) -> None:
    """ParamBlend.value(t), element by element."""
    t0, end = s[blend], s[blend + 1]
    for i in range(n):
        to = s[blend + 2 + n + i]
        if t >= end:
            out[i] = to
        else:
            c = _clip01_like_numpy((t - t0) / s[blend + 2 + 2 * n + i])
            a = s[blend + 2 + i]
            out[i] = a + (to - a) * _fade(c)


@kernel(inline="always")
def _blend_integral_into(s: np.ndarray, blend: int, n: int, t: float, out: np.ndarray) -> None:
    """ParamBlend.integral(t), element by element (the array path: settled shortcut, clip, then maximum)."""
    t0, end = s[blend], s[blend + 1]
    if t >= end:
        for i in range(n):
            out[i] = s[blend + 2 + 4 * n + i] + s[blend + 2 + n + i] * (t - end)
        return
    elapsed = t - t0
    if elapsed < 0.0:
        elapsed = 0.0
    for i in range(n):
        duration = s[blend + 2 + 2 * n + i]
        u = elapsed / duration
        c = _clip01_like_numpy(u)
        beyond = u - 1.0
        if not beyond > 0.0 and beyond == beyond:  # np.maximum(u - 1.0, 0.0), NaN passing
            beyond = 0.0
        gliding = duration * (_fade_integral(c) + beyond)
        a = s[blend + 2 + i]
        out[i] = s[blend + 2 + 3 * n + i] + a * elapsed + (s[blend + 2 + n + i] - a) * gliding


@kernel(inline="always")
def _quintic_at(s: np.ndarray, move: int, component: int, t: float) -> float:
    """Quintic.position_values(t)[component] of a packed move (t0, duration, then c0..c5 per component)."""
    t0, duration = s[move], s[move + 1]
    c = move + 2 + 6 * component
    if t <= t0:
        return s[c]
    tau = duration if t >= t0 + duration else t - t0
    return s[c] + tau * (s[c + 1] + tau * (s[c + 2] + tau * (s[c + 3] + tau * (s[c + 4] + tau * s[c + 5]))))


@kernel(inline="always")
def _quiet(s: np.ndarray, events: int, earliest: float, blend: int, n: int, t: float, s_per_min: float) -> bool:
    """EventStream.pop_due(t, blend, earliest) finds nothing: the event time is short of the threshold, or an
    event is due but held back past ``t`` (running streams only: events packs running, threshold, rate slot)."""
    if s[events] == 0.0:
        return False
    level = _integral_of(s, blend, n, int(s[events + 2]), t) / s_per_min
    # due_time finds a time at or before t, so held back means earliest > t whatever the bisection gives.
    return level < s[events + 1] or earliest > t


@kernel()
def common_tick(
    s: np.ndarray,
    plan: np.ndarray,
    consts: np.ndarray,
    scales: np.ndarray,
    offsets: np.ndarray,
    keys: np.ndarray,
    last: np.ndarray,
    t: float,
    free_foot: bool,
    last_t: float,
    out: np.ndarray,
) -> bool:
    """Gestures.sample_reference(t, free_foot) into ``out`` (``last``: the speed cap's last output, then a copy
    of ``out``), if nothing happens at ``t`` but time passing; else False, with nothing changed."""
    n, blend = plan[_SLOTS], plan[_BLEND]
    # -- is this a quiet tick? ---------------------------------------------------------------------------
    breath_at = plan[_BREATH]
    cycle_start, cycle_s = s[breath_at + 1], s[breath_at + 2]
    if s[breath_at] == 0.0 or t >= cycle_start + cycle_s:
        return False
    s_per_min = consts[plan[_C_S_PER_MIN]]
    if not _quiet(s, plan[_GLANCE_EVENTS], s[plan[_GLANCE_EARLIEST]], blend, n, t, s_per_min):
        return False
    if not _quiet(s, plan[_WEIGHT_EVENTS], -np.inf, blend, n, t, s_per_min):
        return False
    if not _quiet(s, plan[_ARM_EVENTS], -np.inf, blend, n, t, s_per_min):
        return False
    shuffle_free = plan[_SHUFFLE_FREE]
    if s[plan[_SHUFFLE_EVENTS]] == 0.0 or (s[shuffle_free] != 0.0) != free_foot:
        return False
    if free_foot and not _quiet(s, plan[_SHUFFLE_EVENTS], s[plan[_SHUFFLE_EARLIEST]], blend, n, t, s_per_min):
        return False
    # -- the parts ---------------------------------------------------------------------------------------
    p = np.empty(n)
    _blend_value_into(s, blend, n, t, p)
    gaze = plan[_GAZE]
    gaze_yaw, gaze_pitch = _quintic_at(s, gaze, 0, t), _quintic_at(s, gaze, 1, t)
    glance_trunk = _quintic_at(s, plan[_GLANCE_TRUNK], 0, t)
    phase = (t - cycle_start) / cycle_s
    inhale = s[breath_at + 4]
    if phase < inhale:
        shape = _smootherstep(phase / inhale)
    else:
        shape = 1.0 - _smootherstep((phase - inhale) / ((1.0 - inhale) * consts[plan[_C_EXHALE_SHARE]]))
    breath = s[breath_at + 3] * shape
    weight = plan[_WEIGHT_MOVE]
    stance_y = _quintic_at(s, weight, 0, t)
    stance_x, stance_p, stance_z = (
        _quintic_at(s, weight, 1, t),
        _quintic_at(s, weight, 2, t),
        _quintic_at(s, weight, 3, t),
    )
    arm = plan[_ARM_MOVE]
    lx, ly, lz = _quintic_at(s, arm, 0, t), _quintic_at(s, arm, 1, t), _quintic_at(s, arm, 2, t)
    rx, ry, rz = _quintic_at(s, arm, 3, t), _quintic_at(s, arm, 4, t), _quintic_at(s, arm, 5, t)
    foot_x = foot_y = foot_z = 0.0
    if free_foot:
        excursion = plan[_SHUFFLE_EXCURSION]
        up = _bump((t - s[shuffle_free + 1]) / s[shuffle_free + 2])
        foot_x, foot_y, foot_z = s[excursion] * up, s[excursion + 1] * up, s[excursion + 2] * up
    integral = np.empty(n)
    _blend_integral_into(s, blend, n, t, integral)
    channels, octaves = plan[_SWAY_CHANNELS], plan[_N_OCTAVES]
    frequency, amplitude = plan[_SWAY_FREQUENCY], plan[_SWAY_AMPLITUDE]
    weights = view_as(plan[plan[_SWAY_OCTAVES] : plan[_SWAY_OCTAVES] + channels * octaves], (channels, octaves))
    sway = octaves_gathered(
        integral,
        plan[frequency : frequency + channels],
        p,
        weights,
        plan[amplitude : amplitude + channels],
        scales,
        offsets,
        keys,
    )
    # -- the mix, as Gestures.sample_reference sums it ----------------------------------------------------
    q = plan[_POSTURE]  # pelvis xyz, trunk rpy, hands xyz, then the four slots at _P_*
    trunk_0 = p[plan[q + 3]] + sway[3] + stance_x
    trunk_1 = p[plan[q + 4]] + sway[4] + stance_p + breath * p[plan[q + plan[_P_BREATH_PITCH]]]
    trunk_2 = p[plan[q + 5]] + sway[5] + stance_z + glance_trunk
    look_yaw = gaze_yaw + sway[12]
    look_pitch = p[plan[q + plan[_P_HEAD_PITCH]]] + gaze_pitch + sway[13]
    hx, hy, hz = p[plan[q + 6]], p[plan[q + 7]], p[plan[q + 8]]
    lift = breath * p[plan[q + plan[_P_BREATH_HANDS]]]
    out[0] = look_yaw - trunk_2
    out[1] = look_pitch - trunk_1
    out[2] = p[plan[q]] + sway[0]
    out[3] = p[plan[q + 1]] + sway[1] + stance_y
    out[4] = p[plan[q + 2]] + sway[2] + breath * p[plan[q + plan[_P_BREATH_LIFT]]]
    out[5], out[6], out[7] = trunk_0, trunk_1, trunk_2
    out[8], out[9], out[10] = hx + lx + sway[6] + 0.0, hy + ly + sway[7] + 0.0, hz + lz + sway[8] + lift
    out[11], out[12], out[13] = hx + rx + sway[9] + 0.0, -(hy + ry + sway[10] + 0.0), hz + rz + sway[11] + lift
    out[14], out[15], out[16] = foot_x, foot_y, foot_z
    presence = _smootherstep((t - s[T_FIRST]) / consts[plan[_C_FADE_IN]])
    # -- the shaping, as GestureShaping.apply does it ------------------------------------------------------
    ch = plan[_C_CHANNELS]
    left_arm, right_arm = plan[_C_LEFT_ARM], plan[_C_RIGHT_ARM]
    knee, room, speeds = plan[_C_KNEE], plan[_C_ROOM], plan[_C_SPEEDS]
    size = out.size
    zero_from, zero_to = (0, 0) if free_foot else (int(consts[ch + 2]), int(consts[ch + 3]))
    dt = t - last_t
    if dt < 0.0:
        dt = 0.0
    shape_into(
        out,
        int(consts[ch]),
        consts[left_arm : left_arm + 3],
        consts[left_arm + 3],
        int(consts[ch + 1]),
        consts[right_arm : right_arm + 3],
        consts[right_arm + 3],
        presence,
        consts[knee : knee + size],
        consts[room : room + size],
        zero_from,
        zero_to,
        consts[speeds : speeds + size],
        last,
        True,
        dt,
    )
    last[:] = out  # the cap's last output from now on (SpeedCap.advance)
    return True


class _Packs(Protocol):
    def pack(self, out: np.ndarray) -> None: ...


class CompiledTick:
    """The packed state, the plan and the constants of one Gestures' compiled tick.

    ``posture_slots``: the mood slots of the posture's pelvis xyz, trunk rpy and hands xyz, then any others;
    ``posture_reads``: the positions in it of the breathing's pelvis lift, trunk pitch and hand lift, and
    of the head pitch (Gestures' layout, read from there)."""

    def __init__(
        self,
        slots: int,
        posture_slots: np.ndarray,
        posture_reads: tuple[int, int, int, int],
        glances: Glances,
        breathing: Breathing,
        weight_shift: WeightShift,
        arm_poses: ArmPoses,
        shuffle: Shuffle,
        sway: Sway,
        shaping: GestureShaping,
        fade_in_s: float,
    ) -> None:
        self._parts: tuple[_Packs, ...] = (glances, breathing, weight_shift, arm_poses, shuffle)
        blend_size = ParamBlend.packed_size(slots)
        starts = np.cumsum(
            [1, blend_size, glances.PACKED_SIZE, breathing.PACKED_SIZE, weight_shift.PACKED_SIZE, arm_poses.PACKED_SIZE]
        )
        blend, glance_at, breath_at, weight_at, arm_at, shuffle_at = (int(x) for x in starts)
        self._blocks = (blend, blend + blend_size, glance_at, breath_at, weight_at, arm_at, shuffle_at)
        self.state = np.zeros(shuffle_at + shuffle.PACKED_SIZE)
        frequency, octaves, amplitude = sway.FREQUENCY_SLOTS, sway.OCTAVE_SLOTS, sway.AMPLITUDE_SLOTS
        channels, n_octaves = octaves.shape
        lists = (posture_slots, frequency, amplitude, octaves.reshape(-1))
        list_starts = _HEADER + np.cumsum([0] + [len(x) for x in lists[:-1]])
        fade_in_at, exhale_share_at, s_per_min_at = (shaping.PACKED_SIZE + k for k in range(3))
        header = np.zeros(_HEADER, dtype=np.int64)
        header[_SLOTS], header[_BLEND] = slots, blend
        header[_GLANCE_EVENTS], header[_GLANCE_EARLIEST] = glance_at, glance_at + glances.PACKED_EARLIEST
        header[_GAZE], header[_GLANCE_TRUNK] = glance_at + glances.PACKED_GAZE, glance_at + glances.PACKED_TRUNK
        header[_BREATH] = breath_at
        header[_WEIGHT_EVENTS], header[_WEIGHT_MOVE] = weight_at, weight_at + weight_shift.PACKED_MOVE
        header[_ARM_EVENTS], header[_ARM_MOVE] = arm_at, arm_at + arm_poses.PACKED_MOVE
        header[_SHUFFLE_EVENTS], header[_SHUFFLE_FREE] = shuffle_at, shuffle_at + shuffle.PACKED_FREE
        header[_SHUFFLE_EXCURSION] = shuffle_at + shuffle.PACKED_EXCURSION
        header[_SHUFFLE_EARLIEST] = shuffle_at + shuffle.PACKED_EARLIEST
        header[_POSTURE], header[_SWAY_FREQUENCY], header[_SWAY_AMPLITUDE], header[_SWAY_OCTAVES] = list_starts
        header[_SWAY_CHANNELS], header[_N_OCTAVES] = channels, n_octaves
        header[_C_LEFT_ARM], header[_C_RIGHT_ARM] = shaping.PACKED_LEFT_ARM, shaping.PACKED_RIGHT_ARM
        header[_C_CHANNELS], header[_C_KNEE] = shaping.PACKED_CHANNELS, shaping.PACKED_KNEE
        header[_C_ROOM], header[_C_SPEEDS] = shaping.PACKED_ROOM, shaping.PACKED_SPEEDS
        header[_C_FADE_IN], header[_C_EXHALE_SHARE], header[_C_S_PER_MIN] = fade_in_at, exhale_share_at, s_per_min_at
        header[_P_BREATH_LIFT], header[_P_BREATH_PITCH], header[_P_BREATH_HANDS], header[_P_HEAD_PITCH] = posture_reads
        self.plan = np.concatenate([header, *(np.asarray(x, dtype=np.int64) for x in lists)])
        self.consts = np.concatenate(
            (shaping.packed_constants(), [fade_in_s, breathing.EXHALE_SHARE, EventStream.S_PER_MIN])
        )
        self._scales, self._offsets, self._keys = sway.noise.tables()
        self._cap = shaping.speed_cap
        self._streams = (glances.events, weight_shift.events, arm_poses.events)
        self._shuffle_events = shuffle.events
        self.ticks = 0  # ticks run here (the others ran the reference)
        # Compiled (or loaded from numba's cache) now, while the behaviour is built, not at its second tick:
        # on real servos that tick comes after torque on. Nothing is packed yet (breathing has not
        # started), so the call returns at its first test and changes nothing.
        channels_out = len(CHANNEL_NAMES)
        common_tick(
            self.state,
            self.plan,
            self.consts,
            self._scales,
            self._offsets,
            self._keys,
            np.zeros(channels_out),
            0.0,
            False,
            0.0,
            np.empty(channels_out),
        )

    def capture(self, t_first_s: float, blend: ParamBlend) -> None:
        """Pack the parts' state: after every tick the reference ran (the only ticks that change it)."""
        s = self.state
        s[T_FIRST] = t_first_s
        blocks = self._blocks
        blend.pack(s[blocks[0] : blocks[1]])
        for part, start, stop in zip(self._parts, blocks[2:], (*blocks[3:], s.size), strict=True):
            part.pack(s[start:stop])

    def sample(self, t_s: float, free_foot: bool) -> np.ndarray | None:
        """The shaped offsets at ``t_s`` (a new array), or None if something happens at ``t_s`` (the
        reference then runs the tick). The event streams' clocks and the speed cap move on as the
        reference's would."""
        cap = self._cap
        last = cap.last
        if last is None:
            return None
        out = np.empty(last.size)
        # The kernel called here, not through a method of its own: one Python call less every tick.
        if not common_tick(
            self.state,
            self.plan,
            self.consts,
            self._scales,
            self._offsets,
            self._keys,
            last,
            t_s,
            free_foot,
            cap.last_t_s,
            out,
        ):
            return None
        cap.advance(t_s)
        self.ticks += 1
        for stream in self._streams:
            stream.passed(t_s)
        if free_foot:
            self._shuffle_events.passed(t_s)
        return out

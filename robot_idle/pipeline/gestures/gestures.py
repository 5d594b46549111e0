"""The gesture mixer: one object the behaviour pipeline samples each tick.

It keeps the mood's parameters as a blended vector (mood changes and live edits glide
in over ``blend_s``), runs the parts (glances, breathing, weight shifts, arm poses,
shuffles, sway noise) on it, and sums their offsets per end effector:

  gaze        = glance + fixation drift (+ the posture's head pitch)
  trunk rpy   = posture + sway + weight-shift posture + breathing pitch + the trunk's share of a glance
  head        = gaze - trunk (the head turns back as the trunk turns, so the gaze holds)
  pelvis      = posture + sway + weight shift (y) + breathing (z)
  hands       = posture + arm pose + sway + breathing (z), mirrored in y for the right hand,
                and kept within the stance's reach from the shoulder (a swinging arm)
  free foot   = settling shuffles, only while the foot carries no weight

then fades the whole in at start-up and keeps it inside GestureLimits. Output depends
only on the seed, the sample times and the history of set_mood/reload calls.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from types import MappingProxyType

import numpy as np

from robot_idle.errors import ConfigError, TargetError
from robot_idle.pipeline.gestures.arm_poses import ArmPoses, HandPoses
from robot_idle.pipeline.gestures.blending import ParamBlend
from robot_idle.pipeline.gestures.breathing import Breathing
from robot_idle.pipeline.gestures.compiled_tick import CompiledTick
from robot_idle.pipeline.gestures.glances import Glance, Glances
from robot_idle.pipeline.gestures.limits import GestureLimits, GestureShaping
from robot_idle.pipeline.gestures.mood_vector import BODY_PARTS, LAYOUT
from robot_idle.pipeline.gestures.moods import BlendSpeeds, MoodLibrary, Walk
from robot_idle.pipeline.gestures.offsets import CHANNEL_NAMES, GestureOffsets
from robot_idle.pipeline.gestures.shuffle import Shuffle, ShuffleStatus
from robot_idle.pipeline.gestures.sway import Sway
from robot_idle.pipeline.gestures.weight_shift import Stance, WeightShift
from robot_idle.profiles import smootherstep

# Shortest blend set_mood accepts: anything shorter would look like a jump.
MIN_BLEND_S = 0.25

_MASK64 = (1 << 64) - 1


def _channels(prefix: str) -> slice:
    """The CHANNEL_NAMES span of one end effector's channels (they are consecutive)."""
    indices = [i for i, name in enumerate(CHANNEL_NAMES) if name.startswith(prefix)]
    return slice(indices[0], indices[-1] + 1)


# The mood slots a sample reads, taken at once: pelvis xyz, trunk rpy, hands xyz, then the
# breathing amplitudes and the head pitch (their positions in this list: _P_*).
_I_POSTURE = LAYOUT.indices(
    *(f"posture.pelvis_xyz_m[{i}]" for i in range(3)),
    *(f"posture.trunk_rpy_rad[{i}]" for i in range(3)),
    *(f"posture.hands_xyz_m[{i}]" for i in range(3)),
    "breathing.pelvis_lift_m",
    "breathing.trunk_pitch_rad",
    "breathing.hand_lift_m",
    "posture.head_pitch_rad",
)
_P_BREATH_LIFT, _P_BREATH_PITCH, _P_BREATH_HANDS, _P_HEAD_PITCH = 9, 10, 11, 12
_WALK_SLOTS = tuple((name, LAYOUT.index(f"walk.{name}")) for name in Walk.model_fields)
_PART_SLOTS = {part: LAYOUT.part_slots(part) for part in BODY_PARTS}


def blend_durations_s(present: np.ndarray, target: np.ndarray, blend_s: float, speeds: BlendSpeeds) -> np.ndarray:
    """Per-slot blend times: ``blend_s``, or longer where a body part would move faster than its blend speed."""
    speed_of = {
        "head": speeds.head_rad_s,
        "trunk": speeds.trunk_rad_s,
        "pelvis": speeds.pelvis_m_s,
        "hands": speeds.hands_m_s,
    }
    durations = np.full(present.shape, blend_s)
    for part, (slots, gains) in _PART_SLOTS.items():
        # A smootherstep glide peaks at 1.875 times its mean speed.
        needed_s = 1.875 * np.abs(target[slots] - present[slots]) * gains / speed_of[part]
        durations[slots] = np.maximum(blend_s, needed_s)
    return durations


class Gestures:
    """Coherent, seeded, mood-driven offsets on the five end-effector targets."""

    def __init__(self, moods: MoodLibrary, mood: str, seed: int, limits: GestureLimits) -> None:
        moods.require(mood)  # the mood shown must load; another broken file is only left out of switching
        self._library = moods
        self._mood = mood
        self._limits = limits
        self._shaping = GestureShaping(limits, _channels("left_hand"), _channels("right_hand"), _channels("free_foot"))
        self._fade_in_s = moods.settings.fade_in_s

        def stream(label: int) -> np.random.Generator:
            return np.random.default_rng(np.random.SeedSequence(seed & _MASK64, spawn_key=(label,)))

        self._glances = Glances(stream(1), limits.head_max_speed_rad_s)
        self._breathing = Breathing(stream(2), seed & _MASK64)
        self._weight_shift = WeightShift(stream(3))
        self._arm_poses = ArmPoses(stream(4))
        self._shuffle = Shuffle(stream(5))
        self._shuffle_events = self._shuffle.events  # asked every quiet tick (shuffle_due): one call less
        self._sway = Sway(seed & _MASK64)
        self._blend: ParamBlend | None = None
        self._t_first_s = 0.0
        self._t_last_s = 0.0
        self._last_pelvis_m = np.zeros(3)
        self._pending_blend_s: float | None = None
        # Bumped by whatever changes the mood vector other than the time: a mood set or reloaded, a blend started or
        # retargeted (the key of walk_parameters' cache, with the blend's time).
        self._generation = 0
        self._walk_cache: tuple[tuple[int, float], Mapping[str, float]] | None = None
        self._compiled = CompiledTick(
            LAYOUT.size,
            _I_POSTURE,
            (_P_BREATH_LIFT, _P_BREATH_PITCH, _P_BREATH_HANDS, _P_HEAD_PITCH),
            self._glances,
            self._breathing,
            self._weight_shift,
            self._arm_poses,
            self._shuffle,
            self._sway,
            self._shaping,
            self._fade_in_s,
        )

    @property
    def mood(self) -> str:
        """The mood being shown (or being blended toward)."""
        return self._mood

    @property
    def library(self) -> MoodLibrary:
        return self._library

    @property
    def limits(self) -> GestureLimits:
        return self._limits

    def mood_parameters(self) -> np.ndarray:
        """The blended mood vector at the last sample (slots named by mood_vector.LAYOUT.names), for telemetry."""
        if self._blend is None:
            return self._target_vector()
        return self._blend.value(self._t_last_s)

    def walk_parameters(self) -> Mapping[str, float]:
        """The blended mood's walking factors (moods.Walk's fields), blended like every other parameter: the same
        mapping until they change (the walking controller asks many times a tick; past a blend's end they hold)."""
        blend = self._blend
        key = (self._generation, 0.0 if blend is None else min(self._t_last_s, blend.blend_end_s))
        cache = self._walk_cache
        if cache is not None and cache[0] == key:
            return cache[1]
        vector = self.mood_parameters()
        factors = MappingProxyType({name: float(vector[index]) for name, index in _WALK_SLOTS})
        self._walk_cache = (key, factors)
        return factors

    def _target_vector(self) -> np.ndarray:
        return LAYOUT.vector(self._library.get(self._mood))

    def set_mood(self, name: str, blend_s: float | None = None) -> None:
        """Blend to mood ``name`` over ``blend_s`` (default: the settings' blend_s), starting at the next sample."""
        self._library.get(name, where="set_mood")
        blend = self._library.settings.blend_s if blend_s is None else float(blend_s)
        if not math.isfinite(blend) or blend < MIN_BLEND_S:
            raise ConfigError(
                "set_mood", "blend_s", f"must be at least {MIN_BLEND_S} s (a blend, not a jump), got {blend_s!r}"
            )
        self._mood = name
        self._pending_blend_s = blend
        self._generation += 1

    def reload(self, moods: MoodLibrary) -> None:
        """Take new mood parameters (a live edit); from the next sample they blend in over the new blend_s.

        If the settings' ``mood`` changed, switch to it; otherwise keep the present mood,
        which must still exist and load (else a ConfigError and nothing changes).
        """
        if moods.settings.mood != self._library.settings.mood:
            mood = moods.settings.mood
            moods.get(mood, where="reloaded moods")  # a switch to a broken file says it could not be loaded, and why
        else:
            mood = self._mood
            moods.require(mood, where="reloaded moods")  # the running mood's own file broken: its own error
        self._library, self._mood = moods, mood
        self._pending_blend_s = moods.settings.blend_s
        self._generation += 1

    def _blend_to_target(self, t_s: float, blend: ParamBlend, blend_s: float) -> None:
        target = self._target_vector()
        durations = blend_durations_s(blend.value(t_s), target, blend_s, self._library.settings.blend_speed)
        blend.retarget(target, t_s, durations)
        self._generation += 1
        # Resettle: the next glance, weight shift and arm pose come now, drawn from the new mood.
        for part in (self._glances, self._weight_shift, self._arm_poses):
            part.expedite(t_s, blend)

    def _advance_parts(
        self, t_s: float, blend: ParamBlend, free_foot: bool
    ) -> tuple[Glance, float, Stance, HandPoses, np.ndarray]:
        """Run the event-driven parts up to ``t_s`` (idempotent for the same ``t_s``)."""
        return (
            self._glances.sample(t_s, blend),
            self._breathing.sample(t_s, blend),
            self._weight_shift.sample(t_s, blend),
            self._arm_poses.sample(t_s, blend),
            self._shuffle.sample(t_s, blend, free_foot),
        )

    def _start(self, t_s: float) -> ParamBlend:
        blend = ParamBlend(self._target_vector(), t_s)
        self._blend, self._t_first_s, self._t_last_s = blend, t_s, t_s
        self._generation += 1
        self._pending_blend_s = None  # a mood set before the start is simply the starting mood
        for part in (self._glances, self._weight_shift, self._arm_poses):
            part.start(t_s, blend)
        return blend

    @property
    def compiled_ticks(self) -> int:
        """Samples taken by the compiled tick so far (the others ran ``sample_reference``)."""
        return self._compiled.ticks

    def pelvis_offset_m(self) -> np.ndarray:
        """The pelvis offset of the last sample (heading frame): sway and weight shift."""
        return self._last_pelvis_m.copy()

    def shuffle_due(self) -> bool:
        """``shuffle_status().due``, without making the status: the settling shuffles ask every quiet tick."""
        return self._blend is not None and self._shuffle_events.is_due(self._t_last_s, self._blend)

    def shuffle_status(self) -> ShuffleStatus:
        """At the last sample: is a settling shuffle waiting for a free foot, and the latest one."""
        if self._blend is None:
            return ShuffleStatus(due=False)
        return self._shuffle.status(self._t_last_s, self._blend)

    def sample(self, t_s: float, free_foot: bool) -> GestureOffsets:
        """Offsets at loop time ``t_s`` (non-decreasing); ``free_foot``: a foot carries no weight now.

        A tick at which nothing starts (no glance, breath, shift, pose or shuffle, no change of mood or of
        the foot's load: most ticks) is one compiled call, the same to the bit as ``sample_reference``."""
        if self._blend is not None and self._pending_blend_s is None and t_s >= self._t_last_s:
            values = self._compiled.sample(t_s, free_foot)
            if values is not None:
                self._t_last_s = t_s
                offsets = GestureOffsets.owning(values)
                self._last_pelvis_m = offsets.pelvis_pos_m
                return offsets
        return self.sample_reference(t_s, free_foot)

    def sample_reference(self, t_s: float, free_foot: bool) -> GestureOffsets:
        """``sample`` in plain Python and numpy, every tick: the definition the compiled tick follows."""
        if not math.isfinite(t_s):
            raise TargetError(f"gestures: sample time must be finite, got {t_s!r}")
        blend = self._blend if self._blend is not None else self._start(t_s)
        if t_s < self._t_last_s:
            raise TargetError(
                f"gestures: sample time {t_s} s is before the previous one ({self._t_last_s} s); loop time must not go back"
            )
        self._t_last_s = t_s
        if self._pending_blend_s is not None:
            # A mood change starts at this sample: first let everything due before now happen
            # under the old parameters, so the result does not depend on the tick rate.
            self._advance_parts(t_s, blend, free_foot)
            self._blend_to_target(t_s, blend, self._pending_blend_s)
            self._pending_blend_s = None
        p = blend.value(t_s)
        glance, breath, stance, hands, foot = self._advance_parts(t_s, blend, free_foot)
        # The few channels in plain floats, each summed in the same order as the array version
        # did (the same results; numpy's per-call cost dominates at three elements).
        sway = self._sway.sample_values(t_s, blend, p).tolist()  # pelvis 3, trunk 3, hands 3 + 3, gaze drift 2
        posture = p.take(_I_POSTURE).tolist()
        trunk_x, trunk_y, trunk_z = posture[3:6]
        stance_x, stance_y, stance_z = stance.trunk_rpy_rad
        trunk = [
            trunk_x + sway[3] + stance_x,
            trunk_y + sway[4] + stance_y + breath * posture[_P_BREATH_PITCH],
            trunk_z + sway[5] + stance_z + glance.trunk_yaw_rad,
        ]
        pelvis = [
            posture[0] + sway[0],
            posture[1] + sway[1] + stance.pelvis_y_m,
            posture[2] + sway[2] + breath * posture[_P_BREATH_LIFT],
        ]
        gaze_yaw = glance.gaze_yaw_rad + sway[12]
        gaze_pitch = posture[_P_HEAD_PITCH] + glance.gaze_pitch_rad + sway[13]
        hx, hy, hz = posture[6:9]
        lift = breath * posture[_P_BREATH_HANDS]
        (lx, ly, lz), (rx, ry, rz) = hands.left_m, hands.right_m
        # "+ 0.0": the breathing lift's zero x and y, added as before (it turns -0.0 into 0.0).
        left_raw = [hx + lx + sway[6] + 0.0, hy + ly + sway[7] + 0.0, hz + lz + sway[8] + lift]
        right_raw = [hx + rx + sway[9] + 0.0, -(hy + ry + sway[10] + 0.0), hz + rz + sway[11] + lift]
        raw = np.array(
            [gaze_yaw - trunk[2], gaze_pitch - trunk[1], *pelvis, *trunk, *left_raw, *right_raw, *foot.tolist()]
        )
        presence = smootherstep((t_s - self._t_first_s) / self._fade_in_s)
        # Hands within reach, fade-in, saturation, the foot held at zero without a free sole, speed cap.
        values = self._shaping.apply(t_s, raw, presence, free_foot)
        offsets = GestureOffsets.from_vector(values)
        self._last_pelvis_m = offsets.pelvis_pos_m.copy()
        self._compiled.capture(self._t_first_s, blend)
        return offsets

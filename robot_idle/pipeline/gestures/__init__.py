"""Coherent random motion that makes the robot look alive: offsets on end-effector targets.

Gestures(moods, mood, seed, limits).sample(t_s, free_foot) -> GestureOffsets, each tick.
Moods are data (configs/moods/*.yaml, see docs/moods.md); MoodWatcher reloads them live.
"""

from robot_idle.pipeline.gestures.gestures import Gestures
from robot_idle.pipeline.gestures.limits import GestureLimits
from robot_idle.pipeline.gestures.moods import Mood, MoodLibrary, load_mood_library
from robot_idle.pipeline.gestures.offsets import CHANNEL_NAMES, GestureOffsets
from robot_idle.pipeline.gestures.watch import MoodWatcher

__all__ = [
    "CHANNEL_NAMES",
    "GestureLimits",
    "GestureOffsets",
    "Gestures",
    "Mood",
    "MoodLibrary",
    "MoodWatcher",
    "load_mood_library",
]

"""The alive behaviour: the paper's loop for a standing robot.

estimate -> controller -> gestures -> compose -> whole-body IK -> feedback, every tick.
The stance foot is the IK's base and never moves; gestures only offset end-effector
targets; the IK's achieved centre of mass is fed back to the pelvis target.
"""

from __future__ import annotations

import time
import zlib
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Protocol

import numpy as np

from robot_idle.app.livetune import SettingsWatcher
from robot_idle.app.settings import BehaviourSettings
from robot_idle.errors import ConfigError
from robot_idle.geometry.pose import Pose
from robot_idle.geometry.side import Side
from robot_idle.pipeline.compose import compose_targets
from robot_idle.pipeline.control.airborne_base import AirborneBase
from robot_idle.pipeline.control.balance import BalanceController
from robot_idle.pipeline.control.body_scale import BodyScale
from robot_idle.pipeline.control.load_sag import LoadSag
from robot_idle.pipeline.control.nominal import NominalBody
from robot_idle.pipeline.control.output import ControllerOutput
from robot_idle.pipeline.control.tipped_state import TippingEstimator
from robot_idle.pipeline.estimate import BodyState, Estimator
from robot_idle.pipeline.feedback import CoMFeedback, FeedbackSettings
from robot_idle.pipeline.gestures.arm_geometry import neck_joints, shoulder_to_hand_at_stance
from robot_idle.pipeline.gestures.gestures import Gestures
from robot_idle.pipeline.gestures.limits import GestureLimits
from robot_idle.pipeline.gestures.moods import (
    MoodLibrary,
    default_moods_dir,
    default_settings_file,
    load_available_moods,
)
from robot_idle.pipeline.gestures.offsets import GestureOffsets
from robot_idle.pipeline.gestures.watch import MoodWatcher
from robot_idle.pipeline.ik.result import IKResult
from robot_idle.pipeline.ik.settings import IKSettings
from robot_idle.pipeline.ik.solver import WholeBodyIK
from robot_idle.robot.model import RobotModel
from robot_idle.runtime.behaviour import Behaviour
from robot_idle.runtime.measured import Measured
from robot_idle.runtime.tell import tell
from robot_idle.runtime.timing import StageTimer, StreamingPercentiles


@dataclass(frozen=True)
class AliveSettings:
    ik: IKSettings
    feedback: FeedbackSettings
    moods_dir: Path
    gestures_file: Path
    mood: str | None = None  # overrides the gestures file's start-up mood
    live_tuning: bool = True  # watch the mood files (and the behaviour file, if given) while running
    behaviour: BehaviourSettings | None = None
    behaviour_file: Path | None = None


@dataclass(frozen=True)
class TickTrace:
    """What one tick decided, for recording and tests."""

    state: BodyState
    controller: ControllerOutput
    offsets: GestureOffsets
    ik: IKResult

    @classmethod
    def trusted(
        cls, state: BodyState, controller: ControllerOutput, offsets: GestureOffsets, ik: IKResult
    ) -> TickTrace:
        """The constructor's trace (it converts nothing) without a frozen dataclass's per-field setattr."""
        trace = object.__new__(cls)
        fields = trace.__dict__  # item by item: less than an update() with keywords
        fields["state"] = state
        fields["controller"] = controller
        fields["offsets"] = offsets
        fields["ik"] = ik
        return trace


def gesture_limits_for(robot: RobotModel, nominal: NominalBody) -> GestureLimits:
    head = list(neck_joints(robot))
    speed = float(np.min(robot.max_speed_rad_s[head])) if head else float(np.min(robot.max_speed_rad_s))
    # Stay well under the servos' no-load speed: a glance is quick, not a slam.
    left_arm, right_arm = shoulder_to_hand_at_stance(robot)  # hand gestures never stretch an arm past its stance
    return GestureLimits.for_robot_height(float(nominal.head_pos_m[2]), 0.6 * speed, left_arm, right_arm)


def gesture_seed(seed: int, robot_name: str) -> int:
    """Same seed, same motion; another robot with the same seed moves differently too."""
    return (seed * 0x9E3779B1 + zlib.crc32(robot_name.encode("utf-8"))) & 0xFFFFFFFFFFFFFFFF


class Controller(Protocol):
    """The base controller's interface (BalanceController; StandController for quiet stance alone)."""

    @property
    def detects_falls(self) -> bool:
        """Whether the controller sees a fall coming itself (the hardware run's early safe stop rests on it)."""

    @property
    def walking(self) -> bool:
        """Whether the robot is walking (the legs' load offset, load_sag.py, is for walking only)."""

    def initial_support(self) -> tuple[Side, Pose]: ...

    def cycle(self, state: BodyState | None, dt_s: float) -> ControllerOutput: ...

    def fall_detected(self) -> tuple[float, str] | None:
        """When and why the controller saw a fall (it then holds its protective pose), if it did."""
        ...


# The stages AliveBehaviour.cycle times, in its order (load_sag, only where servos sag, is timed apart).
_STAGES = ("estimate", "control", "gestures", "ik", "feedback")


class AliveBehaviour(Behaviour):
    def __init__(
        self,
        robot: RobotModel,
        settings: AliveSettings,
        seed: int,
        controller: Controller | None = None,
        estimator: Estimator | None = None,
        controller_for: Callable[[Gestures], Controller] | None = None,
    ) -> None:
        self.robot = robot
        self.settings = settings
        self.nominal = NominalBody.of(robot)
        # The IMU-tipped state: a push that rolls the robot onto a sole's edge shows in the capture point.
        self.estimator = estimator or TippingEstimator(robot)
        # Every mood is read for live switching, but only the one shown must load: another broken file is named
        # at the first tick (a dry tick's throwaway copy never polls, so it is said once) and left out.
        library = load_available_moods(settings.moods_dir, settings.gestures_file)
        self.gestures = Gestures(
            library,
            settings.mood or library.settings.mood,
            gesture_seed(seed, robot.name),
            gesture_limits_for(robot, self.nominal),
        )
        # Quiet stance (settling shuffles now and then), and ankle, hip and (when switched on) stepping strategies
        # against pushes; a caller may hand in another controller, or one built on the gestures (walking).
        behaviour = settings.behaviour or BehaviourSettings()
        if controller is None and controller_for is not None:
            controller = controller_for(self.gestures)  # a controller that reads the gestures (shuffles, mood)
        self.controller: Controller = controller or BalanceController(
            robot,
            self.nominal,
            behaviour.balance,
            behaviour.stand,
            shuffle_source=self.gestures,
            tick_s=1.0 / behaviour.loop.rate_hz,
        )
        self.ik = WholeBodyIK(robot, settings.ik)
        # The base sole levelled while a recovery's rocking holds it in the air (airborne_base.py; None: off).
        step = behaviour.balance.step
        body = BodyScale.of(robot, self.nominal)
        self.airborne_base = AirborneBase.of(
            robot, self.nominal, step.airborne_base_level, 2.0 * step.early_contact_legs * body.leg_m
        )
        # The leg servos' sag under the body's weight, taken out of their goals while the robot walks.
        self.load_sag = LoadSag.needed(robot, behaviour.walk)  # None: stiff servos
        self.feedback = CoMFeedback(body.sole_width_m, settings.feedback)
        self.last: TickTrace | None = None
        self._timed: tuple[StageTimer, tuple[StreamingPercentiles, ...]] | None = None  # cycle's stage histograms
        self._support: tuple[Side, Pose] = self.controller.initial_support()
        self._requested_mood: str | None = None
        self._start_warnings = library.warnings()
        self._watchers: list[MoodWatcher | SettingsWatcher] = []
        if settings.live_tuning:
            self._watchers.append(MoodWatcher(self.gestures, settings.moods_dir, settings.gestures_file))
            if settings.behaviour_file is not None and settings.behaviour is not None:
                self._watchers.append(
                    SettingsWatcher(settings.behaviour_file, settings.behaviour, self.apply_settings, LIVE_SECTIONS)
                )

    def poll_config(self) -> None:
        if self._start_warnings:  # told once, at the first tick
            warnings, self._start_warnings = self._start_warnings, []
            for warning in warnings:
                tell(warning)
        if self._requested_mood is not None:
            requested, self._requested_mood = self._requested_mood, None
            try:
                self.gestures.set_mood(requested)
                tell(f"mood {requested!r} blends in")
            except ConfigError as error:
                tell(str(error))
        for watcher in self._watchers:
            watcher.poll()

    @property
    def mood_names(self) -> tuple[str, ...]:
        return self.gestures.library.names

    def request_mood(self, name: str) -> None:
        """Ask for a mood from another thread (the viewer's keys); the loop applies it next tick."""
        self._requested_mood = name

    def apply_settings(self, old: BehaviourSettings, new: BehaviourSettings) -> list[str]:
        """Take an edited behaviour file's ``LIVE_SECTIONS`` (IK and feedback) now; the watcher names the rest
        as waiting for the next start."""
        notes = []
        for name, apply_section in _LIVE_APPLIERS.items():
            if getattr(new, name) != getattr(old, name):
                apply_section(self, new)
                notes.append(f"{name}: applied")
        return notes

    def _apply_feedback(self, new: BehaviourSettings) -> None:
        self.feedback.settings = new.feedback

    def _apply_ik(self, new: BehaviourSettings) -> None:
        # A new solver for the new weights and limits, started where the old one stands so the joints do not jump.
        ik = WholeBodyIK(self.robot, new.ik)
        ik.reset(self.ik.q_rad, self._support[0], self.ik.support_anchor)
        self.ik = ik

    def reset(self, measured: Measured) -> None:
        support, pose = self.controller.initial_support()
        self._support = (support, pose)
        self.estimator.reset()
        self.feedback.reset()
        self.ik.reset(measured.q_rad, support, pose)

    def balance_report(self) -> dict[str, object] | None:
        """Steps taken (aimed against landed), fall detected and protective pose, when the controller keeps them."""
        report = getattr(self.controller, "report", None)
        return report() if callable(report) else None

    def fall_detected(self) -> tuple[float, str] | None:
        """When and why the controller saw a fall (it then holds its protective pose), if it did."""
        return self.controller.fall_detected()

    @property
    def detects_falls(self) -> bool:
        return self.controller.detects_falls

    @property
    def mood(self) -> str:
        return self.gestures.mood

    def set_mood(self, name: str, blend_s: float | None = None) -> None:
        self.gestures.set_mood(name, blend_s)

    def reload_moods(self, library: MoodLibrary) -> None:
        self.gestures.reload(library)

    def _stage_histograms(self, timer: StageTimer) -> tuple[StreamingPercentiles, ...]:
        """The histograms of the stages ``cycle`` times, of ``timer`` (fetched again only for another timer)."""
        if self._timed is None or self._timed[0] is not timer:
            self._timed = (timer, timer.histograms_of(*_STAGES))
        return self._timed[1]

    def cycle(self, measured: Measured, dt_s: float, timer: StageTimer) -> np.ndarray:
        # The stages timed inline, each from where the last one ended (a `with timer.stage(...)` is three more
        # calls each, every tick); a stage that raises is not counted.
        estimate_us, control_us, gestures_us, ik_us, feedback_us = self._stage_histograms(timer)
        clock = time.perf_counter_ns
        began = clock()
        # The support sole is where the controller last put it (a stepping controller moves it).
        state = self.estimator.update(measured, *self._support)
        estimated = clock()
        estimate_us.add((estimated - began) / 1000.0)
        out = self.controller.cycle(state, dt_s)
        self._support = (out.support, out.support_pose)
        controlled = clock()
        control_us.add((controlled - estimated) / 1000.0)
        # A foot the controller freed for them (never one that carries weight, nor a step's swing).
        free_foot = out.free_foot_gain > 0.0 and not out.swing_foot_loaded
        offsets = self.gestures.sample(measured.t_s, free_foot=free_foot)
        gestured = clock()
        gestures_us.add((gestured - controlled) / 1000.0)
        targets = compose_targets(out, offsets, self.nominal, self.feedback.pelvis_correction_m, free_foot=free_foot)
        result = self.ik.solve(targets, dt_s)
        solved = clock()
        ik_us.add((solved - gestured) / 1000.0)
        self.feedback.update(out, offsets.pelvis_pos_m, result, dt_s)
        feedback_us.add((clock() - solved) / 1000.0)
        self.last = TickTrace.trusted(state, out, offsets, result)
        q = result.q_rad
        if self.airborne_base is not None and not self.controller.walking:
            q = self.airborne_base.offset(q, state, out.support, out.support_pose)
        if self.load_sag is None:  # stiff servos: the targets as the IK solved them
            return q
        with timer.stage("load_sag"):
            sag = self.load_sag.offset(result.q_rad, measured.q_rad, out, self.controller.walking, dt_s)
            return q + sag


def alive_settings(
    behaviour: BehaviourSettings | None = None,
    behaviour_file: Path | None = None,
    mood: str | None = None,
    live_tuning: bool = True,
    moods_dir: Path | None = None,
) -> AliveSettings:
    """Settings with the shipped moods (configs/moods/, or ``moods_dir``: a tuning trial's) and
    gesture settings (configs/gestures.yaml)."""
    b = behaviour or BehaviourSettings()
    return AliveSettings(
        ik=b.ik,
        feedback=b.feedback,
        moods_dir=moods_dir or default_moods_dir(),
        gestures_file=default_settings_file(),
        mood=mood,
        live_tuning=live_tuning,
        behaviour=b,
        behaviour_file=behaviour_file,
    )


# The behaviour file's sections an edit changes while the robot runs, each with what applies it; the watcher
# names every other section as waiting for the next start.
_LIVE_APPLIERS: dict[str, Callable[[AliveBehaviour, BehaviourSettings], None]] = {
    "feedback": AliveBehaviour._apply_feedback,
    "ik": AliveBehaviour._apply_ik,
}
LIVE_SECTIONS = tuple(_LIVE_APPLIERS)

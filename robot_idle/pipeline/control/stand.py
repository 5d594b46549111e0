"""Standing: both feet planted, the pelvis held over them, weight carried by the nearer foot.

This controller does not step. It keeps the nominal stance, takes the weight shift the
gestures ask for, and names the support foot (the IK's base) as the foot nearer the
centre of mass, with hysteresis so the base does not flip back and forth.

Given a shuffle source (the gestures), it also frees the other foot now and then for a
settling shuffle (SettleShuffle): weight onto the support foot first, the foot reported
unloaded only then, set down at its new place, weight back. The support foot stays put; the
feet take turns (the cycle names its support foot, the IK's base while it runs).
"""

from __future__ import annotations

import numpy as np
import pydantic

from robot_idle.config.loader import StrictModel
from robot_idle.geometry.pose import Pose
from robot_idle.geometry.side import LEFT, RIGHT, Side
from robot_idle.pipeline.control.body_scale import BodyScale
from robot_idle.pipeline.control.nominal import NominalBody
from robot_idle.pipeline.control.output import ControllerOutput, Phase
from robot_idle.pipeline.control.settle_shuffle import (
    SettleShuffle,
    SettleShuffleSettings,
    ShuffleSource,
)
from robot_idle.pipeline.estimate import BodyState
from robot_idle.robot.model import FootGeometry


class StandSettings(StrictModel):
    """configs/behaviour.yaml ``stand:``."""

    replaced_keys = {"support_switch_hysteresis_m": "support_switch_hysteresis_soles (sole widths)"}
    support_switch_hysteresis_soles: float = pydantic.Field(
        0.0625,
        ge=0.0,
        le=1.0,
        description="the support foot (the IK's base) switches once the CoM (in a balance step: the capture point) "
        "is this far (in sole widths: the room the weight has sideways) past the feet's midline; quiet stance, "
        "walking and the balance controller all read it",
    )
    shuffles: SettleShuffleSettings = SettleShuffleSettings()


class StandController:
    """``cycle(state, dt) -> ControllerOutput`` for quiet stance."""

    detects_falls = False  # the balance controller around it does
    walking = False

    def fall_detected(self) -> tuple[float, str] | None:
        return None

    def __init__(
        self,
        nominal: NominalBody,
        body: BodyScale,
        settings: StandSettings | None = None,
        soles: dict[Side, FootGeometry] | None = None,
        shuffle_source: ShuffleSource | None = None,
    ) -> None:
        self.nominal = nominal
        self.settings = settings or StandSettings()
        # The one support-switch margin, in this robot's metres (the balance controller reads it here too).
        self.hysteresis_m = self.settings.support_switch_hysteresis_soles * body.sole_width_m
        self.feet: dict[Side, Pose] = dict(nominal.feet)
        self.support = LEFT
        self.shuffles: SettleShuffle | None = None
        # Where the stance pelvis stands relative to the nominal one (corrective steps move the feet).
        self.pelvis_shift_m = np.zeros(3)
        self._stance_pelvis_m, self._stance_com_m = self._stance(self.pelvis_shift_m)
        self._stance_pose = Pose.taking(self._stance_pelvis_m, self.nominal.pelvis.rot)
        self._last: ControllerOutput | None = None  # the last output: the next is it again if made of the same parts
        self._shifted_kept: tuple[np.ndarray, np.ndarray, np.ndarray, Pose, np.ndarray] | None = None
        self._mid_y_kept: tuple[Pose, Pose, float] | None = None
        if soles is not None and shuffle_source is not None:
            self.shuffles = SettleShuffle(nominal.feet, soles, shuffle_source, body, self.settings.shuffles)

    def rebase(self, pelvis_shift_m: np.ndarray) -> None:
        """The feet stand somewhere new (after steps): the pelvis stands over them, shuffles start from there."""
        self.pelvis_shift_m = np.asarray(pelvis_shift_m, dtype=float).copy()
        self._stance_pelvis_m, self._stance_com_m = self._stance(self.pelvis_shift_m)
        self._stance_pose = Pose.taking(self._stance_pelvis_m, self.nominal.pelvis.rot)
        if self.shuffles is not None:
            self.shuffles.rehome(self.feet)

    def _stance(self, pelvis_shift_m: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The stance pelvis position and desired CoM (read-only), made once per rebase rather than every tick."""
        pelvis, com = self.nominal.pelvis.pos_m + pelvis_shift_m, self.nominal.com_m + pelvis_shift_m
        pelvis.setflags(write=False)
        com.setflags(write=False)
        return pelvis, com

    def _shifted(self, shift_m: np.ndarray) -> tuple[Pose, np.ndarray]:
        """The stance pelvis (as a Pose) and desired CoM moved by a shuffle's ``shift_m``. A shift the shuffles keep
        from tick to tick (read-only: quiet stance) gives the same ones, kept; any other is added afresh."""
        kept = self._shifted_kept
        stance = (self._stance_pelvis_m, self._stance_com_m)
        if kept is not None and kept[0] is shift_m and kept[1] is stance[0] and kept[2] is stance[1]:
            return kept[3], kept[4]
        pelvis = Pose.taking(stance[0] + shift_m, self.nominal.pelvis.rot)
        com = stance[1] + shift_m
        if not shift_m.flags.writeable:
            com.setflags(write=False)
            self._shifted_kept = (shift_m, stance[0], stance[1], pelvis, com)
        return pelvis, com

    def initial_support(self) -> tuple[Side, Pose]:
        return self.support, self.feet[self.support]

    def _mid_y(self) -> float:
        """The feet's midline (y), made again only when a foot's plan pose changes (Poses are immutable)."""
        left, right = self.feet[LEFT], self.feet[RIGHT]
        kept = self._mid_y_kept
        if kept is None or kept[0] is not left or kept[1] is not right:
            kept = self._mid_y_kept = (left, right, 0.5 * (float(left.pos_m[1]) + float(right.pos_m[1])))
        return kept[2]

    def _update_support(self, state: BodyState) -> None:
        offset = float(state.com_m[1]) - self._mid_y()
        h = self.hysteresis_m
        if self.support is LEFT and offset < -h:
            self.support = RIGHT
        elif self.support is RIGHT and offset > h:
            self.support = LEFT

    def cycle(self, state: BodyState | None, dt_s: float) -> ControllerOutput:
        pelvis: Pose | None = None  # the stance pelvis unless a shuffle moves it
        com = self._stance_com_m
        swing, loaded, gain = self.feet[self.support.other], True, 0.0
        locked = False
        if state is not None and self.shuffles is not None:
            targets, landed = self.shuffles.step(state, self.support, self.feet)
            self.support = targets.support  # a cycle under way names its own support foot
            if landed is not None:
                self.feet[self.support.other] = landed
            locked = targets.locked
            swing, loaded, gain = targets.swing_foot, targets.loaded, targets.free_foot_gain
            pelvis, com = self._shifted(targets.pelvis_shift_m)
        if state is not None and not locked:
            self._update_support(state)
            swing = self.feet[self.support.other]
        support = self.support
        support_pose = self.feet[support]
        if pelvis is None:
            pelvis = self._stance_pose
        last = self._last
        # The same parts (immutable, by identity; the gain too: a float made anew is never taken for the last one)
        # make the same output: quiet stance's, tick after tick.
        if (
            last is not None
            and last.support is support
            and last.support_pose is support_pose
            and last.swing_foot is swing
            and last.pelvis is pelvis
            and last.com_desired_m is com
            and last.swing_foot_loaded is loaded
            and last.free_foot_gain is gain
        ):
            return last
        self._last = out = ControllerOutput.trusted(
            phase=Phase.DOUBLE_SUPPORT if loaded else Phase.SINGLE_SUPPORT,
            support=support,
            support_pose=support_pose,
            swing_foot=swing,
            pelvis=pelvis,
            com_desired_m=com,
            swing_foot_loaded=loaded,
            free_foot_gain=gain,
        )
        return out

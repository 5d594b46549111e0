"""The hip strategy: the trunk's angular momentum moves the CMP beyond the CoP, past what the ankles hold.

Once the capture point xi has left the loaded soles, the CoP sits at their edge and more ankle torque only
tips the foot. What is left before a step is the trunk: turned toward the fall (hip flexion when falling
forward) while the hips move the other way so the CoM stays (trunk_inertia.py), it moves the centroidal
moment pivot beyond the CoP by delta = I_eff alpha / (m g). Against a push the capture point gains, from the
moment the lean starts (the CoP held at the edge, integrating by parts),

    omega * integral(delta e^(-omega t)) dt = (I_eff omega^2 / (m g)) * integral(lean rate * e^(-omega t)) dt,

so the lean should reach its rate as early as it can: past both soles it is accelerated toward xi at the most
the hip servos give (``push_share`` of trunk_inertia.LeanAxis.max_acceleration_rad_s2), at no more than their
speed, and braked in time to stop within the share of the hip joints' range it may use. A gain on how far xi
is out (alpha = k m g e / I_eff) did not do it: with the foot rolled onto its edge the estimated capture point
stays within a millimetre or two of the soles, and the lean hardly started (docs/balance.md, "The hip strategy").

Once the capture point is back inside (or the step has landed) the trunk goes back to the VPP posture law's
target (trunk_vpp.py), accelerated at no more than what keeps the CMP it costs within the capture point's depth
inside the soles, so the ankles hold it. In quiet stance the capture point never leaves the soles: the lean is
the VPP law's, which is none there.

The lean is a 2-vector in the plan frame (forward, left); pitch = lean forward, roll = -lean left. The servos
lag their goals by about damping / kp, so the goal runs that far ahead on the lean's rate.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from robot_idle.pipeline.control.balance_settings import HipSettings
from robot_idle.pipeline.control.body_scale import BodyScale
from robot_idle.pipeline.control.hip_lean import axis_table, lean_tick
from robot_idle.pipeline.control.pendulum import GRAVITY_M_S2
from robot_idle.pipeline.control.support import distance_outside, nearest_on
from robot_idle.pipeline.control.trunk_inertia import TrunkInertia
from robot_idle.pipeline.control.trunk_vpp import vpp_trunk_offset
from robot_idle.pipeline.estimate import BodyState


@dataclass(frozen=True)
class HipCommand:
    """The trunk's goal offsets (rad) and the pelvis shift (plan x, y; m) that holds the CoM under them."""

    roll_rad: float
    pitch_rad: float
    shift_x_m: float
    shift_y_m: float
    pushing: bool  # the capture point is outside the soles and the trunk is turning against it

    @classmethod
    def trusted(
        cls, roll_rad: float, pitch_rad: float, shift_x_m: float, shift_y_m: float, pushing: bool
    ) -> HipCommand:
        """The constructor's command without a frozen dataclass's per-field setattr: the hip strategy makes one a tick."""
        command = object.__new__(cls)
        fields = command.__dict__  # item by item: less than an update() with keywords
        fields["roll_rad"] = roll_rad
        fields["pitch_rad"] = pitch_rad
        fields["shift_x_m"] = shift_x_m
        fields["shift_y_m"] = shift_y_m
        fields["pushing"] = pushing
        return command


UPRIGHT = HipCommand(0.0, 0.0, 0.0, 0.0, False)  # the hip strategy off


@dataclass(frozen=True)
class VppPosture:
    """The VPP law (trunk_vpp.py) for one robot: its pivot, mass, hip stiffness, gain and bounds."""

    vpp_above_com_m: float
    mass_kg: float
    stiffness_nm_rad: tuple[float, float]  # the hip servos' kp about roll and pitch
    gain: float
    max_rad: float
    active_outside_m: float  # it acts while the capture point is less than this inside the loaded soles

    @staticmethod
    def of(settings: HipSettings, body: BodyScale, vpp_above_com_m: float, active_outside_m: float) -> VppPosture:
        stiffness = (body.hip_roll_kp_nm_rad, body.hip_pitch_kp_nm_rad)
        return VppPosture(
            vpp_above_com_m, body.mass_kg, stiffness, settings.gain, settings.max_trunk_rad, active_outside_m
        )

    def target(
        self, state: BodyState, com_from_pelvis_m: np.ndarray, loaded_hull: np.ndarray, ground_z_m: float, legs: int
    ) -> tuple[float, float]:
        """(roll, pitch): the CoP is the capture point held in the loaded soles, the hip below the CoM by the
        stance's pelvis-to-CoM offset."""
        com = np.asarray(state.com_m, dtype=float)
        cop = nearest_on(state.capture_point_m, loaded_hull)
        roll, pitch = vpp_trunk_offset(
            com_m=com,
            cop_xy_m=cop,
            ground_z_m=ground_z_m,
            hip_m=com - com_from_pelvis_m,
            vpp_above_com_m=self.vpp_above_com_m,
            mass_kg=self.mass_kg,
            stiffness_nm_rad=self.stiffness_nm_rad,
            legs=legs,
            gain=self.gain,
            max_rad=self.max_rad,
        ).tolist()
        return roll, pitch


class HipStrategy:
    def __init__(self, trunk: TrunkInertia, settings: HipSettings, posture: VppPosture, omega_rad_s: float) -> None:
        self.trunk = trunk
        self.share = settings.push_share
        self.posture = posture
        self._omega = omega_rad_s
        self._weight_n = trunk.mass_kg * GRAVITY_M_S2
        # The lean each way (negative, positive) per axis: a share of the hip joints' range from the stance, and
        # no more than the trunk's offset bound.
        share, bound = settings.reach_share, settings.max_trunk_rad
        reach = [(min(share * a.reach_rad[0], bound), min(share * a.reach_rad[1], bound)) for a in trunk.axes]
        self._table = axis_table(trunk.axes, reach)  # the compiled tick's fixed figures (hip_lean.py)
        self._lean = np.zeros((2, 2))  # rows: the lean (forward, left) and its rate
        self._t: float | None = None

    def tick(
        self,
        state: BodyState,
        com_from_pelvis_m: np.ndarray,
        loaded_hull: np.ndarray,
        both_hull: np.ndarray,
        ground_z_m: float,
        legs: int,
        standing: bool,
        loaded_depth_m: float | None = None,
        both_outside_m: float | None = None,
    ) -> HipCommand:
        """The controller's tick: the VPP posture while recovering or near the loaded soles' edge; the push
        against the capture point past *both* soles (a step's swing has it outside the stance sole by design, on
        the swing side), and only while no step is under way (``standing``): during a step the swing hip needs its
        speed and range for the swing (a lean back shortened a step back from 94 to 68 mm, docs/balance.md).
        ``loaded_depth_m``: ``-distance_outside(xi, loaded_hull)`` if the caller has it already (the same float), and
        ``both_outside_m`` ``distance_outside(xi, both_hull)``."""
        xi = state.capture_point_m
        depth = -distance_outside(xi, loaded_hull) if loaded_depth_m is None else loaded_depth_m
        posture = (0.0, 0.0)
        if not standing or depth < self.posture.active_outside_m:
            posture = self.posture.target(state, com_from_pelvis_m, loaded_hull, ground_z_m, legs)
        outside = distance_outside(xi, both_hull) if both_outside_m is None else both_outside_m
        # Inside both soles the nearest point is the capture point itself, so the direction is none (outward's zero).
        toward = (0.0, 0.0) if outside <= 0.0 else outward(xi, nearest_on(xi, both_hull))
        return self.update(state.t_s, outside, toward, posture, standing)

    def update(
        self,
        t_s: float,
        outside_m: float,
        toward: tuple[float, float],
        posture_rad: tuple[float, float],
        may_push: bool,
    ) -> HipCommand:
        """One tick. ``outside_m``: the capture point's signed distance from both soles (> 0 outside);
        ``toward``: the unit direction from the soles to it; ``posture_rad``: the VPP law's (roll, pitch);
        ``may_push``: False once the step has landed (the new soles hold it)."""
        dt = 0.0 if self._t is None else max(t_s - self._t, 0.0)
        self._t = t_s
        pushing = may_push and outside_m > 0.0 and self.share > 0.0
        # The VPP target in lean coordinates: forward = pitch, left = -roll. The pelvis holds the CoM under the
        # lean beyond the VPP target only: that target is a hip torque through the servos' compliance
        # (trunk_vpp.py), not a turn of the trunk that moves the CoM, and it had no pelvis shift before the hip
        # strategy (with one, up to 0.8 mm sideways in the tall robot's second step).
        roll, pitch, shift_x, shift_y = lean_tick(
            self._table,
            self._lean,
            dt,
            pushing,
            self.share,
            self._weight_n,
            self._omega,
            outside_m,
            toward[0],
            toward[1],
            posture_rad[1],
            -posture_rad[0],
        )
        return HipCommand.trusted(roll, pitch, shift_x, shift_y, pushing)


def roll_pitch(roll_rad: float, pitch_rad: float) -> np.ndarray:
    """The trunk's offset as a rotation of the pelvis: roll about x, then pitch about y."""
    cr, sr, cp, sp = math.cos(roll_rad), math.sin(roll_rad), math.cos(pitch_rad), math.sin(pitch_rad)
    rx = np.array([[1.0, 0.0, 0.0], [0.0, cr, -sr], [0.0, sr, cr]])
    ry = np.array([[cp, 0.0, sp], [0.0, 1.0, 0.0], [-sp, 0.0, cp]])
    return ry @ rx


def outward(point_xy: np.ndarray, nearest_xy: np.ndarray) -> tuple[float, float]:
    """The unit direction from the soles' nearest point to the capture point (zero when it is inside)."""
    d = np.asarray(point_xy, dtype=float)[:2] - np.asarray(nearest_xy, dtype=float)[:2]
    n = float(np.hypot(d[0], d[1]))
    return (float(d[0] / n), float(d[1] / n)) if n > 1e-9 else (0.0, 0.0)

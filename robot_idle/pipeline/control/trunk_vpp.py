"""The paper's virtual-pivot-point trunk law (Kenwright, eqs 3.1-3.5), in a physically consistent form.

The paper: V_C = (VPP - CoP)/|.|, |GRF| = F_LEG . V_C, GRF = |GRF| V_C, tau_hip = GRF x V_TRUNK. The
last has units of force; the consistent form (Maus et al. 2010, the Seyfarth group's VPP walkers)
directs the ground reaction force from the CoP at the VPP and takes its moment about the hip:

    F = m g (VPP - CoP) / (VPP - CoP)_z          (vertical part carries the weight)
    tau_trunk = (CoP - p_hip) x F                (what the legs apply to the trunk)

A position servo gives a torque only through its goal error, so the torque becomes a trunk
orientation offset tau / (n kp) (n stance legs, kp of the hip servos about that axis). With the
CoP under the CoM the force is vertical through the hip and the offset is zero; as the capture
point leaves the sole and the CoP sits at its edge, the trunk turns to keep the GRF on the VPP.
"""

from __future__ import annotations

import numpy as np

from robot_idle.pipeline.control.pendulum import GRAVITY_M_S2


def vpp_force(com_m: np.ndarray, cop_m: np.ndarray, vpp_above_com_m: float, mass_kg: float) -> np.ndarray:
    """The ground reaction force directed from the CoP at the VPP, its vertical part m g."""
    vpp = np.asarray(com_m, dtype=float) + np.array([0.0, 0.0, vpp_above_com_m])
    d = vpp - np.asarray(cop_m, dtype=float)
    return mass_kg * GRAVITY_M_S2 * d / max(float(d[2]), 1e-6)


def vpp_trunk_torque(
    com_m: np.ndarray, cop_m: np.ndarray, hip_m: np.ndarray, vpp_above_com_m: float, mass_kg: float
) -> np.ndarray:
    """tau = (CoP - p_hip) x F: the legs' torque on the trunk (N m, level frame)."""
    force = vpp_force(com_m, cop_m, vpp_above_com_m, mass_kg)
    return np.cross(np.asarray(cop_m, dtype=float) - np.asarray(hip_m, dtype=float), force)


def vpp_trunk_offset(
    com_m: np.ndarray,
    cop_xy_m: np.ndarray,
    ground_z_m: float,
    hip_m: np.ndarray,
    vpp_above_com_m: float,
    mass_kg: float,
    stiffness_nm_rad: tuple[float, float],
    legs: int,
    gain: float,
    max_rad: float,
) -> np.ndarray:
    """(roll, pitch) trunk offset in rad for position servos: gain * tau / (legs * kp), bounded."""
    cop = np.array([float(cop_xy_m[0]), float(cop_xy_m[1]), ground_z_m])
    tau = vpp_trunk_torque(com_m, cop, hip_m, vpp_above_com_m, mass_kg)
    n = max(legs, 1)
    offset = gain * np.array([tau[0] / (n * stiffness_nm_rad[0]), tau[1] / (n * stiffness_nm_rad[1])])
    norm = float(np.linalg.norm(offset))
    if norm > max_rad:
        offset *= max_rad / norm
    return offset

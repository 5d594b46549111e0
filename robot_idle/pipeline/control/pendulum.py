"""The base controller's model: the linear inverted pendulum and its capture point.

The legs are a massless telescopic strut from the centre of pressure to the centre of mass
(LIPM, omega = sqrt(g / z0)); the capture point xi = x + v / omega diverges from the centre
of pressure as xi' = omega (xi - p). A corrective step must land where xi will be when the
foot touches down; the same law bounds how far a push can be caught with 0, 1, N steps
(Koolen et al. 2012, finite-foot LIPM: capturability.py).
"""

from __future__ import annotations

import math

import numpy as np

GRAVITY_M_S2 = 9.81


def natural_frequency(com_height_m: float) -> float:
    """omega = sqrt(g / z0) (rad/s)."""
    return math.sqrt(GRAVITY_M_S2 / max(com_height_m, 1e-3))


def capture_point_after(xi_m: np.ndarray, cop_m: np.ndarray, omega_rad_s: float, t_s: float) -> np.ndarray:
    """Where the capture point is ``t_s`` from now with the centre of pressure held at ``cop_m``."""
    return cop_m + (xi_m - cop_m) * math.exp(omega_rad_s * max(t_s, 0.0))

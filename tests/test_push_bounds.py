"""benchmarks/push.py's LIPM N-step bounds against the pendulum itself, stepped in the order the steps are taken.

The bound is each direction's bar where 1.2 x hold is out of reach, so it must be the bound of the steps the robot
takes, in that order: sideways, the free foot in under the body first, then the loaded foot out."""

from __future__ import annotations

import math

import numpy as np
import pytest
from push import lipm_bounds_ns, step_model  # benchmarks/ is on the tests' path

from robot_idle.geometry.side import Side
from robot_idle.pipeline.control.body_scale import BodyScale
from robot_idle.pipeline.control.nominal import NominalBody
from robot_idle.robot.model import RobotModel


def _stepped_pendulum_ns(model: RobotModel, direction_deg: float, lengths: tuple[float, ...], dt_s: float) -> float:
    """The largest impulse whose capture point some prefix of the steps brings onto the last stance sole.

    xi' = omega (xi - p), CoM at the feet's middle, the CoP at the current stance sole's edge toward the push until the
    next foot lands dt_s later, l_k along the push from the current stance; bisection on the initial capture point."""
    nominal = NominalBody.of(model)
    body = BodyScale.of(model, nominal)
    a = math.radians(direction_deg)
    u = np.array([math.cos(a), math.sin(a)])
    stance = Side.LEFT if u[1] > 1e-9 else Side.RIGHT
    sole = model.feet[stance]
    reach = 0.5 * (abs(u[0]) * sole.length_m + abs(u[1]) * sole.width_m)
    start = float((nominal.feet[stance].pos_m[:2] - nominal.com_m[:2]) @ u)
    grow = math.exp(body.omega_rad_s * dt_s)

    def captured(xi0: float) -> bool:
        for n in range(len(lengths) + 1):
            xi, foot = xi0, start
            for length in lengths[:n]:
                edge = foot + reach
                xi = edge + (xi - edge) * grow
                foot += length
            if xi <= foot + reach:
                return True
        return False

    low, high = 0.0, 2.0
    for _ in range(60):
        mid = 0.5 * (low + high)
        low, high = (mid, high) if captured(mid) else (low, mid)
    return body.mass_kg * body.omega_rad_s * low


@pytest.mark.parametrize("robot", ["default", "tall"])
@pytest.mark.parametrize("direction_deg", [90.0, 45.0, 135.0])
def test_two_step_bound_is_the_pendulum_stepped_in_order(robot: str, direction_deg: float) -> None:
    model = RobotModel.load(robot)
    lengths, dt_s = step_model(model, direction_deg)
    j0, j1, j2 = lipm_bounds_ns(model, direction_deg, lengths, dt_s)
    assert j0 == pytest.approx(_stepped_pendulum_ns(model, direction_deg, (), dt_s), rel=1e-6)
    assert j1 == pytest.approx(_stepped_pendulum_ns(model, direction_deg, lengths[:1], dt_s), rel=1e-6)
    assert j2 == pytest.approx(_stepped_pendulum_ns(model, direction_deg, lengths, dt_s), rel=1e-6)


@pytest.mark.parametrize("robot", ["default", "tall"])
def test_a_step_out_counts_more_first_than_second(robot: str) -> None:
    """The same two steps, the outward one first (a crossing step) or second (the two-step the soles allow)."""
    model = RobotModel.load(robot)
    (step_in, step_out), dt_s = step_model(model, 90.0)
    crossing = lipm_bounds_ns(model, 90.0, (step_out, step_in), dt_s)[2]
    two_step = lipm_bounds_ns(model, 90.0, (step_in, step_out), dt_s)[2]
    assert crossing == pytest.approx(_stepped_pendulum_ns(model, 90.0, (step_out, step_in), dt_s), rel=1e-6)
    assert two_step < crossing

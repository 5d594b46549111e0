"""Push recovery: the largest trunk impulse (0.1 s) the robot survives, 8 directions.

For each behaviour (``hold``: position hold of the stance, the baseline every controller
is measured against; ``alive``: the full stack) and each direction, bisects the impulse
between survived and fell (no fall within 3 s of the push, back to quiet stance). Prints
those beside the linear-inverted-pendulum capturability bound of the same robot for
standing still (0-step: the capture point must stay inside the support polygon), from
its CoM height, mass and sole geometry: J0 = m * omega * d0.

``balance`` is the full stack with corrective steps. The 1-step column is the finite-foot
LIPM bound for one step of the balance controller's limits (step length toward the push,
shift + swing time as the step time), from the foot the capture point heads toward.

    python benchmarks/push.py [--behaviours hold,alive,balance] [--iterations 7] [--json]
"""

from __future__ import annotations

import argparse
import json
import math

import numpy as np

from robot_idle.app.settings import load_settings
from robot_idle.app.simulate import SimOptions, run_simulation
from robot_idle.geometry.side import Side
from robot_idle.pipeline.control.nominal import NominalBody
from robot_idle.pipeline.control.pendulum import capturable_distance_m
from robot_idle.robot.model import RobotModel
from robot_idle.simulation.mujoco_backend import Push

DIRECTIONS_DEG = (0, 45, 90, 135, 180, 225, 270, 315)
PUSH_AT_S = 1.0
SETTLE_S = 3.0


def survives(behaviour: str, direction_deg: float, impulse_ns: float) -> bool:
    outcome = run_simulation(
        SimOptions(
            seconds=PUSH_AT_S + SETTLE_S,
            behaviour=behaviour,
            seed=1,
            pushes=(Push(PUSH_AT_S, direction_deg, impulse_ns),),
        )
    )
    return not outcome.report.fell


def largest_impulse(behaviour: str, direction_deg: float, iterations: int, high_ns: float = 6.0) -> float:
    low, high = 0.0, high_ns
    for _ in range(iterations):
        mid = 0.5 * (low + high)
        if survives(behaviour, direction_deg, mid):
            low = mid
        else:
            high = mid
    return low


def support_polygon(robot: RobotModel, nominal: NominalBody) -> np.ndarray:
    corners = []
    for side in Side:
        foot = robot.feet[side]
        pose = nominal.feet[side]
        for sx in (-0.5, 0.5):
            for sy in (-0.5, 0.5):
                corners.append((pose.pos_m + pose.rot @ np.array([sx * foot.length_m, sy * foot.width_m, 0.0]))[:2])
    return np.asarray(corners)


def zero_step_bound_ns(robot: RobotModel, direction_deg: float) -> float:
    """m * omega * (distance from the CoM's ground point to the support polygon's edge along the push)."""
    nominal = NominalBody.of(robot)
    com = nominal.com_m
    omega = math.sqrt(9.81 / float(com[2]))
    corners = support_polygon(robot, nominal)
    u = np.array([math.cos(math.radians(direction_deg)), math.sin(math.radians(direction_deg))])
    # The polygon is convex (two rectangles' hull); its support function along u bounds the reach.
    reach = float(np.max((corners - com[:2]) @ u))
    return robot.total_mass_kg * omega * reach


def one_step_bound_ns(robot: RobotModel, direction_deg: float) -> float:
    """J_1 = m omega d_1 along the push, d_1 = (l_max) exp(-omega dt_s) + r_max (Koolen et al.).

    r_max: the stance sole's reach from its centre along the push (the foot the capture
    point heads toward); l_max: the balance controller's step limit along the push, zero
    where the swing foot would have to cross the stance leg; dt_s: weight shift + swing.
    """
    nominal = NominalBody.of(robot)
    step = load_settings().balance
    omega = math.sqrt(9.81 / float(nominal.com_m[2]))
    u = np.array([math.cos(math.radians(direction_deg)), math.sin(math.radians(direction_deg))])
    stance = Side.LEFT if u[1] > 1e-9 else Side.RIGHT
    foot = robot.feet[stance]
    r_max = 0.5 * (abs(u[0]) * foot.length_m + abs(u[1]) * foot.width_m)
    # The swing foot steps on its own side: along the push only its sagittal reach counts.
    sagittal = step.step.max_forward_m if u[0] >= 0 else step.step.max_backward_m
    l_max = abs(float(u[0])) * sagittal
    d1 = capturable_distance_m(1, r_max, l_max, step.shift.max_s + step.step.swing_s, omega)
    stance_offset = float((nominal.feet[stance].pos_m[:2] - nominal.com_m[:2]) @ u)
    return robot.total_mass_kg * omega * (stance_offset + d1)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--behaviours", default="hold,alive,balance")
    parser.add_argument("--iterations", type=int, default=7, help="bisection steps per direction")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    robot = RobotModel.load("default")
    behaviours = [b for b in args.behaviours.split(",") if b]
    table: dict[str, dict[str, float]] = {}
    for direction in DIRECTIONS_DEG:
        row = {
            "lipm_0_step_ns": zero_step_bound_ns(robot, direction),
            "lipm_1_step_ns": one_step_bound_ns(robot, direction),
        }
        for b in behaviours:
            row[b] = largest_impulse(b, direction, args.iterations)
        table[str(direction)] = row
    if args.json:
        print(
            json.dumps(
                {"robot": "default", "mass_kg": robot.total_mass_kg, "push_duration_s": 0.1, "table": table}, indent=2
            )
        )
        return
    print(
        f"largest survived trunk impulse (N s, 0.1 s push), default robot {robot.total_mass_kg:.2f} kg; "
        f"0 deg = forward, 90 = left"
    )
    header = f"{'dir':>5}{'LIPM 0-step':>13}{'1-step':>8}" + "".join(f"{b:>10}" for b in behaviours)
    print(header)
    for direction, row in table.items():
        print(
            f"{direction:>5}{row['lipm_0_step_ns']:>13.2f}{row['lipm_1_step_ns']:>8.2f}"
            + "".join(f"{row[b]:>10.2f}" for b in behaviours)
        )


if __name__ == "__main__":
    main()

"""N-step capturability (robot_idle/pipeline/control/capturability.py) against the pendulum itself, stepped in order.

xi' = omega (xi - p): between landings the capture point runs away from the CoP, held at the stance sole's edge
toward it (the most the sole can brake it); a step moves the stance. The closed form (Koolen's recursion folded from the last step) must say
"captured" exactly where stepping the pendulum does, on each axis and, the LIPM and a rectangular sole being
separable, in the plane."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from robot_variants import widened_hip_roll  # beside the tests

from robot_idle.app.settings import load_settings
from robot_idle.pipeline.control.balance_settings import BalanceScale
from robot_idle.pipeline.control.body_scale import BodyScale
from robot_idle.pipeline.control.capturability import (
    Recovery,
    RecoveryOption,
    StepReach,
    capturable_distance_m,
    choose_recovery,
    recovery_options,
)
from robot_idle.pipeline.control.nominal import NominalBody
from robot_idle.robot.model import RobotModel

OMEGA = 6.5
DT = 0.25


def _stepped_1d(xi0: float, reach: float, lengths: tuple[float, ...], stop_early: bool) -> bool:
    """Some prefix of the steps (all of them unless ``stop_early``) brings the capture point onto its last sole (not
    past its far edge)."""
    grow = math.exp(OMEGA * DT)
    prefixes = range(len(lengths) + 1) if stop_early else (len(lengths),)
    for n in prefixes:
        xi, foot = xi0, 0.0
        for length in lengths[:n]:
            edge = foot + reach
            xi = edge + (xi - edge) * grow
            foot += length
        if xi <= foot + reach:
            return True
    return False


@pytest.mark.parametrize(
    "lengths",
    [(), (0.1,), (0.1, 0.1), (-0.074, 0.15), (0.15, -0.074), (-0.15, 0.074), (0.05, 0.2, 0.1)],
)
@pytest.mark.parametrize("stop_early", [True, False])
def test_distance_is_the_pendulum_stepped_in_order(lengths: tuple[float, ...], stop_early: bool) -> None:
    reach = 0.032
    d = capturable_distance_m(reach, lengths, DT, OMEGA, stop_early=stop_early)
    # Just inside d the stepped pendulum is caught, just outside it is not.
    assert _stepped_1d(d - 1e-6, reach, lengths, stop_early)
    assert not _stepped_1d(d + 1e-6, reach, lengths, stop_early)


def test_the_first_step_counts_most() -> None:
    """The same two steps, the outward one first (a crossing step) or second (the two-step the soles allow)."""
    assert capturable_distance_m(0.03, (0.15, -0.07), DT, OMEGA) > capturable_distance_m(0.03, (-0.07, 0.15), DT, OMEGA)


def _reach(crossover_m: float | None = None) -> StepReach:
    return StepReach(0.10, 0.12, 0.15, 0.074, crossover_m, DT, 1.0, 0.35)


def _stepped_plane(xi0: np.ndarray, option: RecoveryOption, length: float, width: float) -> bool:
    """The pendulum in the plane, the CoP in the current (rectangular) sole; the steps of ``option`` land where it
    puts them, the recovery may stop after any of them. Captured: the capture point on the last sole down."""
    grow = math.exp(OMEGA * DT)
    toward = np.where(xi0 >= 0.0, 1.0, -1.0)  # the capture point's side of the stance sole, per axis
    half = np.array([0.5 * length, 0.5 * width])
    for n in range(len(option.forward_m) + 1):
        xi, foot = xi0.astype(float).copy(), np.zeros(2)
        for k in range(n):
            cop = foot + toward * half  # the sole's corner toward the capture point
            xi = cop + (xi - cop) * grow
            # Ahead counts toward the capture point's side; sideways the option's lengths are in the frame given.
            foot = foot + np.array([toward[0] * option.forward_m[k], option.outward_m[k]])
        if np.all(toward * (xi - foot) <= half):
            return True
    return False


@pytest.mark.parametrize("crossover", [None, 0.074])
def test_option_margins_are_the_plane_pendulum(crossover: float | None) -> None:
    """Each option's margin is >= 0 exactly where the pendulum stepped in the plane with its steps is caught."""
    length, width = 0.10, 0.064
    rng = np.random.default_rng(3)
    checked = 0
    for xi in rng.uniform([-0.12, -0.01], [0.14, 0.07], size=(400, 2)):
        for option in recovery_options(xi, length, width, _reach(crossover), OMEGA):
            if abs(option.margin_m) < 1e-6:
                continue
            assert option.captures == _stepped_plane(xi, option, length, width), (xi, option)
            checked += 1
    assert checked > 1000


def test_sideways_past_the_outer_edge_no_step_on_its_own_side_captures() -> None:
    """The free foot only lands on its own side of the stance foot: past that sole's outer edge none of its steps,
    nor the two-steps these step times allow, captures; a crossing step does, just beyond the edge."""
    xi = np.array([0.0, 0.032 + 0.005])
    plain = recovery_options(xi, 0.10, 0.064, _reach(), OMEGA)
    choice = choose_recovery(plain, outward=True, sideways_fallback=Recovery.OUT_THEN_IN)
    assert choice.beyond_lipm and choice.sideways
    assert choice.chosen.kind is Recovery.OUT_THEN_IN
    crossing = choose_recovery(recovery_options(xi, 0.10, 0.064, _reach(0.074), OMEGA), True, Recovery.OUT_THEN_IN)
    assert crossing.chosen.kind is Recovery.CROSSOVER and crossing.chosen.captures
    # Beyond the crossing step's region (r_max + l exp(-omega dt)) nothing captures: the two-step fallback.
    far = np.array([0.0, 0.032 + 0.074 * math.exp(-OMEGA * DT) + 0.002])
    beyond = choose_recovery(recovery_options(far, 0.10, 0.064, _reach(0.074), OMEGA), True, Recovery.OUT_THEN_IN)
    assert beyond.chosen.kind is Recovery.OUT_THEN_IN and beyond.beyond_lipm


def test_fewer_steps_first_then_the_largest_margin() -> None:
    # Ahead of the sole, inside it sideways: one step forward captures (two would too, with a larger margin).
    ahead = choose_recovery(
        recovery_options(np.array([0.06, 0.005]), 0.10, 0.064, _reach(), OMEGA), False, Recovery.OUT_THEN_IN
    )
    assert ahead.chosen.kind is Recovery.STEP and not ahead.sideways
    # Farther ahead one step does not, two do.
    far = choose_recovery(
        recovery_options(np.array([0.072, 0.0]), 0.10, 0.064, _reach(), OMEGA), False, Recovery.OUT_THEN_IN
    )
    assert far.chosen.kind.steps == 2 and far.chosen.captures
    # Inside the sole: in place.
    still = choose_recovery(
        recovery_options(np.array([0.02, 0.01]), 0.10, 0.064, _reach(), OMEGA), False, Recovery.OUT_THEN_IN
    )
    assert still.chosen.kind is Recovery.IN_PLACE


def _reach_of(model: RobotModel) -> StepReach:
    nominal = NominalBody.of(model)
    body = BodyScale.of(model, nominal)
    return StepReach.of(model, nominal, BalanceScale.of(load_settings(None).balance, body))


@pytest.mark.parametrize("robot", ["default", "tall"])
def test_the_shipped_robots_hip_roll_rules_out_a_crossing_step(robot: str) -> None:
    model = RobotModel.load(robot)
    reach = _reach_of(model)
    assert reach.crossover_m is None
    # The hip rolls' room inward from the stance, read from their joint ranges (inward: the left leg's negative roll).
    left, right = (model.joint_names.index(name) for name in ("l_hip_roll", "r_hip_roll"))
    inward = min(model.stance_rad[left] - model.lower_rad[left], model.upper_rad[right] - model.stance_rad[right])
    assert reach.crossing_roll_available_rad == pytest.approx(inward)
    assert reach.crossing_roll_needed_rad > reach.crossing_roll_available_rad


def test_a_hip_roll_that_reaches_far_enough_allows_it(tmp_path: Path) -> None:
    needed = _reach_of(RobotModel.load("default")).crossing_roll_needed_rad
    assert _reach_of(RobotModel.load(widened_hip_roll(tmp_path, needed + 0.05))).crossover_m is not None
    narrow = tmp_path / "narrow"
    narrow.mkdir()
    assert _reach_of(RobotModel.load(widened_hip_roll(narrow, needed - 0.05))).crossover_m is None


def test_the_step_time_is_what_the_servos_need_on_slow_legs() -> None:
    # sim/tall by hand: the weight shift 0.093 s (shift.max_pendulum_times 0.5 / omega 5.39), then the swing. Its
    # longest step (back, 0.55 leg) turns the hip atan(0.55) = 0.503 rad: 0.162 s at the leg servos' 3.1 rad/s, after a
    # 50 ms servo lag 0.212 s, longer than the pendulum's 0.204 s swing (step.swing_pendulum_times 1.1 / omega).
    # 0.093 + 0.212 = 0.305 s.
    assert _reach_of(RobotModel.load("tall")).step_time_s == pytest.approx(0.305, abs=0.002)

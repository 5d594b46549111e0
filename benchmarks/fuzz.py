"""Fuzz the last line of defence: random, extreme and non-finite joint targets through the safety
filter and the servo-bus encoder, checked on the wire.

Every tick a target vector is drawn (episodes of a few to a few hundred ticks, each of one
kind: a slow wander, uniform over and past the limits, bang-bang between the limits, values
hugging the limits, extremes up to 1.8e308 and denormals, NaN / +-inf in some or all joints,
a vector of the wrong length), passed through ``SafetyFilter.filter`` (as the loop does) and
``ServoBusBackend.write`` (radians -> ticks, the vendor's byte encoding, the sync write).
The check reads what the servos got, not the filter: per servo, every goal position must lie
inside the joint's limits (in whole encoder ticks, ``JointUnits.allowed_ticks``) and differ
from the previous goal by no more than the servo can travel in one tick at its catalogue
no-load speed (plus one tick of rounding).

On the wire: the emulator (pure Python, in this process) takes about 1.7 ms per 20-servo sync
write, so 10^6 ticks all on the pty would take about half an hour. Ticks therefore go in
chunks of 500: a chunk goes on the wire with probability ``--wire-fraction`` (the real SDK over
the pseudo-terminal to the protocol-true emulator, checked from the emulator's log of every
register write as the servo received it); the other chunks stop one step short of the SDK: the
sync write's payload (the goal bytes per servo, exactly what the SDK is handed) is captured
and checked the same way. The goal sequence per servo is continuous across both, so the speed
check spans the switches.

    python benchmarks/fuzz.py [--ticks 1000000] [--wire-fraction 0.3] [--hardware FILE] [--seed 0]
    python benchmarks/fuzz.py --quick          # 20,000 ticks, all on the wire
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import tempfile
import time
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from hardware_for import hardware_for_robot, robot_reference

from robot_idle.app.hardware_factory import load_robot_for, make_backend
from robot_idle.app.settings import load_settings
from robot_idle.app.simulate import make_safety
from robot_idle.bus.hardware_file import HardwareConfig, load_hardware
from robot_idle.bus.servo_bus import ServoBusBackend, build_channels
from robot_idle.emulator import BusEmulator, EmulatedServo
from robot_idle.emulator.records import RegisterWrite
from robot_idle.imu.sources import NoImu
from robot_idle.robot.model import RobotModel

REPO = Path(__file__).resolve().parents[1]
KINDS = ("wander", "uniform", "bang_bang", "hug_limits", "extreme", "non_finite", "all_non_finite", "wrong_length")
EXTREMES = np.array([1.8e308, -1.8e308, 1e300, -1e300, 1e30, -1e30, 1e6, -1e6, 5e-324, -5e-324, 0.0, -0.0, 3.15, -3.15])
CHUNK_TICKS = 500  # writes between two drains of the emulator's log (its log keeps the newest 200,000)


@dataclass
class Tally:
    ticks: int = 0
    ticks_on_wire: int = 0
    kinds: Counter = field(default_factory=Counter)
    rejected_non_finite: int = 0
    limit_clamps: int = 0
    speed_caps: int = 0
    goals_checked: int = 0
    outside_limits: int = 0
    too_fast: int = 0
    worst_step_fraction: float = 0.0  # largest |goal step| / allowed step seen on the wire
    closest_to_limit_ticks: float = math.inf
    examples: list[str] = field(default_factory=list)


class TargetSource:
    """Episodes of one kind of target each; the draws are seeded."""

    def __init__(self, rng: np.random.Generator, lower: np.ndarray, upper: np.ndarray) -> None:
        self.rng, self.lower, self.upper = rng, lower, upper
        self.n = len(lower)
        self.kind = "wander"
        self.left = 0
        self.q = 0.5 * (lower + upper)

    def next(self) -> tuple[str, np.ndarray]:
        rng, lo, hi, n = self.rng, self.lower, self.upper, self.n
        if self.left <= 0:
            self.kind = KINDS[int(rng.integers(len(KINDS)))]
            self.left = int(rng.integers(1, 300))
        self.left -= 1
        span = hi - lo
        kind = self.kind
        if kind == "wander":
            self.q = np.clip(self.q + rng.normal(0.0, 0.05, n) * span, lo - 0.2, hi + 0.2)
            q = self.q.copy()
        elif kind == "uniform":
            q = rng.uniform(lo - span, hi + span)
        elif kind == "bang_bang":
            q = np.where(rng.random(n) < 0.5, lo - 1.0, hi + 1.0)
        elif kind == "hug_limits":
            q = np.where(rng.random(n) < 0.5, lo, hi) + rng.choice([-1e-9, 0.0, 1e-9, -1e-3, 1e-3], n)
        elif kind == "extreme":
            q = rng.choice(EXTREMES, n)
        elif kind == "non_finite":
            q = rng.uniform(lo, hi)
            bad = rng.random(n) < rng.uniform(0.02, 0.5)
            bad[int(rng.integers(n))] = True
            q[bad] = rng.choice([np.nan, np.inf, -np.inf], int(bad.sum()))
        elif kind == "all_non_finite":
            q = np.full(n, rng.choice([np.nan, np.inf, -np.inf]))
        else:  # wrong_length: what a stage with a bug in its joint order might hand over
            q = rng.uniform(-1.0, 1.0, n + int(rng.choice([-1, 1])))
        return kind, q


class PayloadCapture:
    """Stands in for the backend's SDK link for off-wire chunks: the encoding is the real one,
    the sync write's payload is kept instead of being sent."""

    def __init__(self, link: object) -> None:
        self._link = link
        self.writes: list[RegisterWrite] = []

    def encode(self, register: object, value: int) -> bytes:
        return self._link.encode(register, value)  # type: ignore[attr-defined]

    def sync_write(self, address: int, length: int, payload: dict[int, bytes]) -> None:
        for servo_id, data in payload.items():
            self.writes.append(RegisterWrite(0.0, servo_id, address, bytes(data), True, "captured"))

    def __getattr__(self, name: str) -> object:
        return getattr(self._link, name)


def emulated_bus(hardware: HardwareConfig, hardware_file: Path, robot: RobotModel, q_rad: np.ndarray) -> BusEmulator:
    """The file's servos on an emulated bus, shafts at ``q_rad`` (as tests/bus_support.py builds it)."""
    channels = build_channels(hardware, str(hardware_file), robot.joint_names, robot.lower_rad, robot.upper_rad)
    servos = [
        EmulatedServo(
            ch.model,
            ch.servo_id,
            baud_bps=hardware.bus.baud_bps,
            position_tick=ch.units.rad_to_ticks_exact(float(q_rad[ch.index])),
        )
        for ch in channels
    ]
    return BusEmulator(servos)


def goal_writes(bus: BusEmulator, backend: ServoBusBackend) -> int:
    goal = backend.channels[0].model.register("goal_position")
    return sum(1 for entry in bus.write_log() if entry.covers(goal.address, goal.size_bytes))


def wait_for_goals(bus: BusEmulator, backend: ServoBusBackend, expected: int, timeout_s: float = 30.0) -> None:
    """The host's writes are in flight through the pty: wait until the emulator has logged the
    goal writes of the chunk (other writes, such as the watchdog's, may be among them)."""
    deadline = time.monotonic() + timeout_s
    while (seen := goal_writes(bus, backend)) < expected:
        bus.raise_if_failed()
        if time.monotonic() > deadline:
            raise SystemExit(f"fuzz: the emulator logged {seen} of {expected} goal writes in {timeout_s} s")
        time.sleep(0.001)


@dataclass(frozen=True)
class GoalRule:
    """Per servo, resolved once: the goal register, the allowed ticks, the largest step per tick."""

    label: str
    register: object
    address: int
    size_bytes: int
    byteorder: str
    low: int
    high: int
    max_step: float

    @staticmethod
    def of(backend: ServoBusBackend, dt_s: float) -> dict[int, GoalRule]:
        rules = {}
        for ch in backend.channels:
            register = ch.model.register("goal_position")
            low, high = ch.units.allowed_ticks()
            rules[ch.servo_id] = GoalRule(
                ch.label(),
                register,
                register.address,
                register.size_bytes,
                "big" if ch.model.big_endian else "little",
                low,
                high,
                # The catalogue's no-load speed for one tick, plus one tick for rounding both ends.
                ch.model.no_load_speed_rad_s * dt_s * ch.units.encoder.ticks_per_rad + 1.0,
            )
        return rules


def check_goals(
    writes: tuple[RegisterWrite, ...] | list[RegisterWrite],
    rules: dict[int, GoalRule],
    last_goal: dict[int, int],
    tally: Tally,
) -> None:
    """Every goal-position write: inside the limits, no faster than the servo."""
    for entry in writes:
        rule = rules.get(entry.servo_id)
        if rule is None or not entry.covers(rule.address, rule.size_bytes):
            continue
        start = rule.address - entry.address
        raw = int.from_bytes(entry.data[start : start + rule.size_bytes], rule.byteorder)  # type: ignore[arg-type]
        goal = rule.register.from_raw(raw)  # type: ignore[attr-defined]
        tally.goals_checked += 1
        tally.closest_to_limit_ticks = min(tally.closest_to_limit_ticks, goal - rule.low, rule.high - goal)
        if not rule.low <= goal <= rule.high:
            tally.outside_limits += 1
            if len(tally.examples) < 10:
                tally.examples.append(f"{rule.label}: goal {goal} outside [{rule.low}, {rule.high}]")
        previous = last_goal.get(entry.servo_id)
        if previous is not None:
            step = abs(goal - previous)
            tally.worst_step_fraction = max(tally.worst_step_fraction, step / rule.max_step)
            if step > rule.max_step:
                tally.too_fast += 1
                if len(tally.examples) < 10:
                    tally.examples.append(
                        f"{rule.label}: goal {previous} -> {goal}, over {rule.max_step:.1f} ticks per tick"
                    )
        last_goal[entry.servo_id] = goal


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--ticks", type=int, default=1_000_000)
    parser.add_argument("--hardware", type=Path, default=REPO / "hardware" / "default_dynamixel.yaml")
    parser.add_argument(
        "--robot", default=None, help="rebuild the hardware file's joints for this robot (name or robot YAML)"
    )
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--wire-fraction", type=float, default=0.3, help="share of chunks sent over the pty")
    parser.add_argument("--quick", action="store_true", help="20,000 ticks, all on the wire")
    parser.add_argument("--json", type=Path, default=None)
    args = parser.parse_args()
    n_ticks = 20_000 if args.quick else args.ticks
    wire_fraction = 1.0 if args.quick else args.wire_fraction
    # A generous status timeout, as the bus tests use: the emulator shares this process and a
    # loaded host's two cores, and a late thread switch must not pass for a missing servo.
    if args.robot is not None:
        args.hardware = hardware_for_robot(
            args.hardware, robot_reference(args.robot), Path(tempfile.mkdtemp()) / "hardware.yaml"
        )
    data = load_hardware(args.hardware).model_dump()
    data["bus"]["status_timeout_ms"] = 50.0
    hardware = HardwareConfig.model_validate(data)
    robot = load_robot_for(hardware, args.hardware)  # the file's servos fitted: their speeds cap the goals
    settings = load_settings()
    dt_s = 1.0 / settings.loop.rate_hz
    safety = make_safety(robot, settings)  # as run_hardware builds it (robot from load_robot_for)
    rng = np.random.default_rng(args.seed)
    source = TargetSource(rng, robot.lower_rad, robot.upper_rad)
    tally = Tally()
    start_q = np.asarray(robot.stance_rad, dtype=float)
    wall0 = time.perf_counter()
    with emulated_bus(hardware, args.hardware, robot, start_q) as bus:
        backend = make_backend(hardware, args.hardware, robot, port=bus.port, imu=NoImu(), say=lambda _m: None)
        try:
            backend.connect()
            present = backend.read().q_rad
            safety.reset(present)
            # The servos' present positions are where the goals start from.
            last_goal = {ch.servo_id: ch.units.rad_to_ticks(float(present[ch.index])) for ch in backend.channels}
            time.sleep(0.2)  # anything connect() sent without a reply has arrived
            bus.clear_write_log()
            n_servos = len(backend.channels)
            rules = GoalRule.of(backend, dt_s)
            wire_link = backend.link
            capture = PayloadCapture(wire_link)
            in_chunk = 0
            on_wire = True
            for k in range(n_ticks):
                if in_chunk == 0:
                    on_wire = bool(rng.random() < wire_fraction)
                    backend.link = wire_link if on_wire else capture
                kind, q = source.next()
                tally.kinds[kind] += 1
                result = safety.filter(q, dt_s)
                tally.rejected_non_finite += result.rejected_non_finite
                tally.limit_clamps += result.n_limit_clamped
                tally.speed_caps += result.n_speed_capped
                backend.write(result.q_rad)
                tally.ticks += 1
                tally.ticks_on_wire += on_wire
                in_chunk += 1
                if in_chunk == CHUNK_TICKS or k == n_ticks - 1:
                    if on_wire:
                        wait_for_goals(bus, backend, in_chunk * n_servos)
                        check_goals(bus.write_log(), rules, last_goal, tally)
                        bus.clear_write_log()
                    else:
                        check_goals(capture.writes, rules, last_goal, tally)
                        capture.writes.clear()
                    in_chunk = 0
                if (k + 1) % 100_000 == 0:
                    rate = (k + 1) / (time.perf_counter() - wall0)
                    print(
                        f"{k + 1} ticks, {rate:.0f}/s, violations {tally.outside_limits + tally.too_fast}", flush=True
                    )
        finally:
            backend.link = wire_link if "wire_link" in locals() else backend.link
            backend.close()
    wall = time.perf_counter() - wall0
    summary = {
        "hardware": str(args.hardware.relative_to(REPO) if args.hardware.is_relative_to(REPO) else args.hardware),
        "ticks": tally.ticks,
        "ticks_on_wire": tally.ticks_on_wire,
        "ticks_on_wire_fraction": round(tally.ticks_on_wire / max(tally.ticks, 1), 4),
        "goals_checked": tally.goals_checked,
        "goals_outside_limits": tally.outside_limits,
        "goals_faster_than_servo": tally.too_fast,
        "worst_step_fraction_of_servo_speed": round(tally.worst_step_fraction, 4),
        "closest_goal_to_a_limit_ticks": tally.closest_to_limit_ticks,
        "filter_rejected_non_finite": tally.rejected_non_finite,
        "filter_limit_clamps": tally.limit_clamps,
        "filter_speed_caps": tally.speed_caps,
        "kinds": dict(sorted(tally.kinds.items())),
        "wall_s": round(wall, 1),
        "ticks_per_s": round(tally.ticks / wall, 0),
        "examples": tally.examples,
    }
    for key, value in summary.items():
        print(f"{key}: {value}")
    if args.json is not None:
        args.json.write_text(json.dumps(summary, indent=2) + "\n", encoding="utf-8")
    if tally.outside_limits or tally.too_fast or tally.goals_checked != tally.ticks * len(robot.joint_names):
        sys.exit(1)


if __name__ == "__main__":
    main()

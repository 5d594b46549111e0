"""A simulated run, end to end: robot + scene + behaviour + loop + monitors + outputs.

Used by ``robot-idle sim``, the benchmarks and the tests, so all three run the same code.
"""

from __future__ import annotations

import math
import re
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Protocol

from robot_idle.app.alive import AliveBehaviour, alive_settings
from robot_idle.app.settings import BehaviourSettings, default_settings_path, load_settings
from robot_idle.app.walk_command import stand_still, walking_behaviour
from robot_idle.errors import ConfigError
from robot_idle.pipeline.control.balance import BalanceController
from robot_idle.pipeline.control.balance_then_walk import BalanceThenWalk
from robot_idle.pipeline.control.walk import CommandSource, WalkController
from robot_idle.robot.model import RobotModel
from robot_idle.runtime.behaviour import Behaviour, HoldStance
from robot_idle.runtime.dry_tick import compile_note, dry_tick
from robot_idle.runtime.loop import Loop, LoopStats, TickObserver
from robot_idle.runtime.safety import SafetyFilter
from robot_idle.simulation.mujoco_backend import MujocoSim, Push, SimSettings
from robot_idle.simulation.render import VideoSettings
from robot_idle.simulation.scene import make_terrain
from robot_idle.simulation.telemetry import Recorder, RunMonitor, RunReport, VideoObserver, build_report

# (robot, settings, the file they came from (watched for live tuning), seed, mood, moods dir) -> behaviour
BehaviourFactory = Callable[[RobotModel, BehaviourSettings, Path, int, "str | None", "Path | None"], Behaviour]


def _alive(
    robot: RobotModel, settings: BehaviourSettings, path: Path, seed: int, mood: str | None, moods_dir: Path | None
) -> Behaviour:
    return AliveBehaviour(robot, alive_settings(settings, path, mood, moods_dir=moods_dir), seed)


BEHAVIOURS: dict[str, BehaviourFactory] = {
    # the paper's loop: balance controller (ankle, hip; steps when switched on) + gestures + whole-body IK + feedback
    "alive": _alive,
    "hold": lambda robot, settings, path, seed, mood, moods_dir: HoldStance(robot),  # position-hold baseline
}


@dataclass(frozen=True)
class SimOptions:
    robot: str = "default"
    seconds: float = 5.0
    seed: int = 0
    terrain: str | None = None  # None: the MJCF's own floor if it has one, else flat
    behaviour: str = "alive"
    mood: str | None = None
    settings_path: Path | None = None
    pushes: tuple[Push, ...] = ()
    video: Path | None = None
    video_settings: VideoSettings = field(default_factory=VideoSettings)
    record: Path | None = None
    report: Path | None = None
    # The walking command (a CommandSource: t -> WalkCommand); given, the robot walks on it.
    walk: CommandSource | None = None
    moods_dir: Path | None = None  # mood files to use instead of the shipped configs/moods (tuning trials)
    # balance.strategies overrides, e.g. (("step", True),) for --step, (("step", False),) for --no-step
    strategies: tuple[tuple[str, bool], ...] = ()


@dataclass
class SimOutcome:
    report: RunReport
    stats: LoopStats
    sim: MujocoSim
    monitor: RunMonitor
    recorder: Recorder | None
    wall_s: float
    outputs: dict[str, Path] = field(default_factory=dict)


_PUSH_KEYS = {"t": "t_s", "dir": "direction_deg", "impulse": "impulse_ns", "duration": "duration_s"}


def parse_push(text: str) -> Push:
    """``t=T,dir=DEG,impulse=NS[,duration=S]`` -> Push. Errors name the bad part."""
    values: dict[str, float] = {}
    for part in filter(None, (p.strip() for p in text.split(","))):
        m = re.fullmatch(r"(\w+)=([-+0-9.eE]+)", part)
        if not m or m.group(1) not in _PUSH_KEYS:
            raise ConfigError(
                "--push",
                text,
                f"bad part {part!r}; expected t=SECONDS,dir=DEGREES,impulse=NEWTON_SECONDS[,duration=SECONDS]",
            )
        try:
            values[_PUSH_KEYS[m.group(1)]] = float(m.group(2))
        except ValueError:
            raise ConfigError("--push", text, f"{part!r} is not a number") from None
    missing = [k for k, v in _PUSH_KEYS.items() if v not in values and k != "duration"]
    if missing:
        raise ConfigError(
            "--push", text, f"missing {', '.join(missing)}; expected t=SECONDS,dir=DEGREES,impulse=NEWTON_SECONDS"
        )
    if values.get("duration_s", 0.1) <= 0 or values["impulse_ns"] < 0 or values["t_s"] < 0:
        raise ConfigError("--push", text, "t and impulse must be >= 0 and duration > 0")
    return Push(**values)


def check_pushes_come(pushes: tuple[Push, ...], seconds: float) -> None:
    """A push timed at or after the run's end would never come: said, rather than a run reported without it."""
    for push in pushes:
        if push.t_s >= seconds:
            raise ConfigError(
                "--push", f"t={push.t_s:g}", f"at or after the run's end ({seconds:g} s): it would never come"
            )


def with_strategies(settings: BehaviourSettings, overrides: tuple[tuple[str, bool], ...]) -> BehaviourSettings:
    """``settings`` with ``balance.strategies`` switched as given (``step``, ``hip``, ``ankle``)."""
    if not overrides:
        return settings
    strategies = settings.balance.strategies
    known = set(type(strategies).model_fields)
    for name, _ in overrides:
        if name not in known:
            raise ConfigError("balance.strategies", name, f"unknown strategy; choose from: {', '.join(sorted(known))}")
    strategies = strategies.model_copy(update=dict(overrides))
    balance = settings.balance.model_copy(update={"strategies": strategies})
    return settings.model_copy(update={"balance": balance})


def behaviour_ran(behaviour: str, walk: object | None) -> str:
    """The behaviour a run's report names: a walking command makes it a walk (``check_walk_behaviour``)."""
    return "walk" if walk is not None else behaviour


def check_walk_behaviour(behaviour: str, walks: bool) -> None:
    """A walking command walks with the walking controller; asked of the position-hold baseline, which cannot
    walk, it is refused rather than walked anyway."""
    if walks and behaviour == "hold":
        raise ConfigError("--behaviour", "hold", "the position-hold baseline does not walk; leave it out to walk")


def check_hold_options(behaviour: str, mood: str | None, step: bool | None, moods_dir: Path | None = None) -> None:
    """The position-hold baseline has no gestures to take a mood and no balance strategy to switch: a mood, a
    moods folder or --step/--no-step asked of it is refused, as a walk is, rather than dropped from the run unsaid."""
    if behaviour != "hold":
        return
    if mood is not None:
        raise ConfigError(
            "--mood", mood, "the position-hold baseline has no gestures to take a mood; leave it out with hold"
        )
    if moods_dir is not None:
        raise ConfigError(
            "--moods",
            str(moods_dir),
            "the position-hold baseline has no gestures to take moods; leave it out with hold",
        )
    if step is not None:
        raise ConfigError(
            "--step" if step else "--no-step",
            "",
            "the position-hold baseline takes no corrective steps (nor any balance strategy); leave it out with hold",
        )


def balance_report(behaviour: Behaviour) -> dict[str, object] | None:
    """The ``balance`` entry of a run's report (sim and hardware alike), if the behaviour keeps one."""
    report = getattr(behaviour, "balance_report", None)
    return report() if callable(report) else None


def balance_strategies(behaviour: Behaviour) -> dict[str, bool] | None:
    """The ``strategies`` entry of a run's report (sim and hardware alike): the switches of the balance strategies
    the behaviour's controller uses, or None for one that uses none (the position-hold baseline), whose config
    switches would otherwise read as strategies in force."""
    controller = getattr(behaviour, "controller", None)
    controller = getattr(controller, "balance", controller)  # a walk's: the balance controller it stands on
    return controller.settings.strategies.model_dump() if isinstance(controller, BalanceController) else None


def walking_controller(behaviour: Behaviour) -> WalkController | None:
    """The walking controller of a walking behaviour (None for any other)."""
    controller = behaviour.controller if isinstance(behaviour, AliveBehaviour) else None
    return controller.walk if isinstance(controller, BalanceThenWalk) else None


def walking_range_report(behaviour: Behaviour) -> dict[str, object] | None:
    """The ``walking_range`` entry of a walking run's report (sim and hardware alike): the range its commands are
    clipped to, and whether the robot's description has a measured ``walk_range`` in it; None standing."""
    walk = walking_controller(behaviour)
    if walk is None:
        return None
    forward, backward, sideways, turn = walk.walking_range()
    return {
        "forward_m_s": round(forward, 4),
        "backward_m_s": round(backward, 4),
        "sideways_m_s": round(sideways, 4),
        "turn_rad_s": round(turn, 4),
        "measured": walk.robot.description.walk_range is not None,
    }


def walking_range_line(entry: dict[str, object]) -> str:
    """The ``walking_range`` entry in one line for the CLI."""
    source = (
        "the lesser of the gait's own and the robot's measured walk_range"
        if entry["measured"]
        else "the gait's own, from the robot's dimensions and servos; `robot-idle walk-range --write` measures the robot's"
    )
    return (
        f"walking range: forward {entry['forward_m_s']}, backward {entry['backward_m_s']}, sideways "
        f"{entry['sideways_m_s']} m/s, turning {entry['turn_rad_s']} rad/s ({source})"
    )


def balance_line(balance: dict[str, object]) -> str:
    """The ``balance`` entry in one line for the CLI: the steps' feet, travel and recovery (the one chosen from
    capturability, robot_idle/pipeline/control/capturability.py), and a detected fall."""
    steps = balance.get("step_records")
    records = steps if isinstance(steps, list) else []
    line = f"corrective steps: {len(records)}"
    if records:
        line += " (" + ", ".join(f"{s['swing']} {s['travel_mm']:.0f} mm, {s['recovery']}" for s in records) + ")"
    fall_s = balance.get("fall_detected_s")
    if isinstance(fall_s, float):
        line += f"; the controller saw the fall at {fall_s:.2f} s ({balance.get('fall_reason')}): protective pose"
    return line


class BehaviourAsked(Protocol):
    """What a run's options say of its behaviour (SimOptions, HardwareOptions)."""

    @property
    def behaviour(self) -> str: ...
    @property
    def seed(self) -> int: ...
    @property
    def mood(self) -> str | None: ...
    @property
    def settings_path(self) -> Path | None: ...
    @property
    def moods_dir(self) -> Path | None: ...


def behaviour_for(
    asked: BehaviourAsked, robot: RobotModel, settings: BehaviourSettings, walk: CommandSource | None
) -> Behaviour:
    """The behaviour a run asks for (sim and hardware alike): a walk on its command (walking_behaviour), else the
    named behaviour (``--behaviour``)."""
    if walk is not None:
        path = asked.settings_path or default_settings_path()
        return walking_behaviour(robot, settings, path, asked.seed, asked.mood, walk, moods_dir=asked.moods_dir)
    return make_behaviour(
        asked.behaviour, robot, settings, asked.seed, asked.mood, asked.settings_path, asked.moods_dir
    )


def make_behaviour(
    name: str,
    robot: RobotModel,
    settings: BehaviourSettings,
    seed: int,
    mood: str | None = None,
    settings_path: Path | None = None,
    moods_dir: Path | None = None,
) -> Behaviour:
    try:
        factory = BEHAVIOURS[name]
    except KeyError:
        raise ConfigError("--behaviour", name, f"unknown behaviour; choose one of: {', '.join(BEHAVIOURS)}") from None
    return factory(robot, settings, settings_path or default_settings_path(), seed, mood, moods_dir)


def sim_settings(settings: BehaviourSettings, seed: int) -> SimSettings:
    s = settings.sim
    return SimSettings(
        command_latency_ticks=s.command_latency_ticks,
        velocity_step_rad_s=s.velocity_step_rad_s,
        imu_gyro_noise_rad_s=s.imu_gyro_noise_rad_s,
        imu_acc_noise_m_s2=s.imu_acc_noise_m_s2,
        imu_quat_noise_rad=s.imu_quat_noise_rad,
        seed=seed,
    )


def make_safety(robot: RobotModel, settings: BehaviourSettings) -> SafetyFilter:
    """The safety filter, capped by the speed of the servos on ``robot`` (on real servos: the
    hardware file's, see ``load_robot_for``)."""
    return SafetyFilter(
        robot.lower_rad,
        robot.upper_rad,
        robot.max_speed_rad_s,
        margin_rad=settings.safety.limit_margin_rad,
        speed_scale=settings.safety.speed_scale,
        joint_names=robot.joint_names,
    )


def run_simulation(
    options: SimOptions,
    extra_observers: tuple[TickObserver, ...] = (),
    stop_requested: Callable[[], bool] = lambda: False,
    on_sim_ready: Callable[[MujocoSim], None] | None = None,
    on_behaviour: Callable[[Behaviour], None] | None = None,
) -> SimOutcome:
    settings = with_strategies(load_settings(options.settings_path), options.strategies)
    robot = RobotModel.load(options.robot)
    sim = MujocoSim(robot, make_terrain(options.terrain, options.seed), sim_settings(settings, options.seed))
    for push in options.pushes:
        sim.schedule_push(push)

    behaviour = behaviour_for(options, sim.robot, settings, options.walk)
    # The kernels compile (or load from numba's cache) on a copy of the behaviour, not in the first
    # tick of the run (the same start as on real servos; the tick timings then count ticks only).
    # The copy stands on a command of its own: a walk script counts its time from its first query.
    compile_s = dry_tick(
        behaviour_for(options, sim.robot, settings, None if options.walk is None else stand_still),
        sim.robot,
        1.0 / settings.loop.rate_hz,
        with_imu=True,
    )
    note = compile_note(compile_s, "the simulation starts")
    if note is not None:
        print(note, file=sys.stderr, flush=True)
    monitor = RunMonitor(sim)
    observers: list[TickObserver] = [monitor]
    recorder = Recorder(sim) if options.record is not None else None
    if recorder is not None:
        observers.append(recorder)
    video = (
        VideoObserver(sim, options.video, options.seconds, options.video_settings)
        if options.video is not None
        else None
    )
    if video is not None:
        observers.append(video)
    observers.extend(extra_observers)
    if on_sim_ready is not None:
        on_sim_ready(sim)
    if on_behaviour is not None:
        on_behaviour(behaviour)
    loop = Loop(sim, behaviour, make_safety(sim.robot, settings), settings.loop.rate_hz, observers)
    com_start_m = sim.truth().com_pos_m[:2].copy()
    start = time.perf_counter()
    try:
        stats = loop.run(options.seconds, stop_requested)
    finally:
        if video is not None:
            video.close()
    wall = time.perf_counter() - start
    outputs: dict[str, Path] = {}
    model_path = str(robot.mjcf_path)
    if recorder is not None and options.record is not None:
        outputs["record"] = recorder.save(options.record)
        model_path = str(outputs["record"].with_suffix(".xml"))
    if options.video is not None:
        outputs["video"] = Path(options.video)
    simulated = stats.ticks * loop.dt_s
    if monitor.fell:
        travel_end_xy, travel_end_s = list(monitor.upright_com_xy), monitor.upright_time_s
    else:
        travel_end_xy, travel_end_s = sim.truth().com_pos_m[:2].tolist(), simulated
    extra = {
        "behaviour": behaviour_ran(options.behaviour, options.walk),
        "mood": getattr(behaviour, "mood", None),
        "terrain": sim.scene.ground,  # what was simulated, not what was asked
        "seed": options.seed,
        "real_time_factor": round(simulated / wall, 2) if wall > 0 else None,
        "stage_us": {name: p.as_dict() for name, p in stats.stage_us.items()},
        "held_ticks": stats.held_ticks,
        "skipped_slots": stats.skipped_slots,
        "pushes": [p.__dict__ for p in options.pushes],
        "strategies": balance_strategies(behaviour),
        # Where the CoM went on the ground (simulator's truth): how far a walk got, in com_travel_s. A run that fell
        # counts up to the last tick its trunk stood upright: the fall's own travel (0.1-0.2 m) is no walking.
        "com_travel_m": round(math.dist(travel_end_xy, com_start_m.tolist()), 4),
        "com_travel_s": round(travel_end_s, 6),
    }
    if video is not None:
        extra["video"] = video.summary()
    balance = balance_report(behaviour)
    if balance is not None:
        extra["balance"] = balance
    walking_range = walking_range_report(behaviour)
    if walking_range is not None:
        extra["walking_range"] = walking_range
    report = build_report(robot.name, model_path, round(simulated, 6), stats, monitor, extra)
    if options.report is not None:
        report.save(options.report)
        outputs["report"] = Path(options.report)
    return SimOutcome(report, stats, sim, monitor, recorder, wall, outputs)

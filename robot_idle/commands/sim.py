"""``robot-idle sim``: run the robot in MuJoCo, live in the viewer or headless."""

from __future__ import annotations

import argparse
import dataclasses
import os
import sys
from pathlib import Path

from robot_idle.app.alive import AliveBehaviour
from robot_idle.app.rerun_view import VIEWER, SimRerun
from robot_idle.app.simulate import (
    BEHAVIOURS,
    SimOptions,
    balance_line,
    check_hold_options,
    check_pushes_come,
    check_walk_behaviour,
    parse_push,
    run_simulation,
    walking_range_line,
)
from robot_idle.app.walk_command import ConstantCommand, KeyCommand, ScriptCommand, command_from
from robot_idle.commands._arg_types import add_moods_argument, output_file, positive_seconds, seed_number
from robot_idle.pipeline.gestures.moods import shipped_mood_names
from robot_idle.robot.description import shipped_robot_names
from robot_idle.runtime.behaviour import Behaviour
from robot_idle.runtime.loop import TickRecord
from robot_idle.simulation.mujoco_backend import MujocoSim
from robot_idle.simulation.render import TRACKING_CAMERA, VideoSettings
from robot_idle.simulation.scene import TERRAINS
from robot_idle.simulation.telemetry import RealTimePacing


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser(
        "sim",
        help="run the robot in MuJoCo (viewer, or --headless)",
        description="Run the robot in MuJoCo. With a display it opens the viewer "
        "(drag the robot with Ctrl+right mouse to push it); --headless runs offscreen.",
    )
    p.add_argument(
        "--robot",
        default="default",
        help=f"shipped robot name ({', '.join(shipped_robot_names())}) or path to a robot YAML (default: default)",
    )
    p.add_argument(
        "--seconds",
        type=positive_seconds,
        default=None,
        help="simulated seconds (default: 10 headless, until closed in the viewer)",
    )
    p.add_argument("--headless", action="store_true", help="no viewer window")
    p.add_argument("--seed", type=seed_number, default=0, help="seed of everything random (terrain, gestures, noise)")
    p.add_argument(
        "--terrain",
        default=None,
        choices=sorted(TERRAINS),
        help="ground to stand on, replacing any floor the MJCF has (default: the MJCF's own floor, else flat)",
    )
    p.add_argument(
        "--behaviour",
        default=_default_behaviour(),
        choices=sorted(BEHAVIOURS),
        help=f"what the robot does (default: {_default_behaviour()}: balances, steps and looks alive)",
    )
    p.add_argument(
        "--mood",
        default=None,
        help=f"mood of the gestures: {', '.join(shipped_mood_names())} (configs/moods/NAME.yaml; default: configs/gestures.yaml's)",
    )
    add_moods_argument(p)
    p.add_argument(
        "--config", type=Path, default=None, help="behaviour settings YAML (default: shipped configs/behaviour.yaml)"
    )
    p.add_argument(
        "--step",
        action=argparse.BooleanOptionalAction,
        default=None,
        help="corrective steps on or off (default: the config's balance.strategies.step, on in the shipped "
        "configs/behaviour.yaml: docs/balance.md); the ankle and hip strategies stay on",
    )
    p.add_argument(
        "--push",
        action="append",
        default=[],
        metavar="t=T,dir=DEG,impulse=NS",
        help="push the trunk: at T s, direction DEG (0 = forward, 90 = left), impulse NS newton-seconds over 0.1 s (repeatable)",
    )
    p.add_argument(
        "--realtime",
        action="store_true",
        help="pace a headless run to the wall clock (for live tuning without a viewer)",
    )
    p.add_argument(
        "--walk",
        default=None,
        metavar="VX[,VY[,WZ]]",
        help="walk at this velocity (forward m/s, left m/s, turn rad/s) from 1 s on; in the viewer, keys "
        "change it: arrows or W/A/S/D faster/slower/turn, Q/E side steps, space or Backspace stops",
    )
    p.add_argument("--walk-script", type=Path, default=None, help="walk a YAML list of {t, vx, vy, wz} (s, m/s, rad/s)")
    p.add_argument("--video", type=output_file, default=None, help="write an MP4 (offscreen rendering)")
    p.add_argument("--resolution", default="640x480", metavar="WxH", help="video frame size (default 640x480)")
    p.add_argument("--fps", type=int, default=30, help="video frames per second of simulated time (default 30)")
    p.add_argument(
        "--camera",
        default=TRACKING_CAMERA,
        help=f"video camera: {TRACKING_CAMERA!r} follows the trunk (default), or the name of a camera in the MJCF",
    )
    p.add_argument(
        "--record", type=output_file, default=None, help="write an .npz of t, qpos, ctrl (model saved beside it)"
    )
    p.add_argument("--report", type=output_file, default=None, help="write a JSON report")
    p.add_argument(
        "--rerun",
        nargs="?",
        const=VIEWER,
        default=None,
        metavar="FILE.rrd",
        help="stream bodies, CoM, capture point, feet, targets and timings to the Rerun viewer, or to FILE.rrd",
    )
    p.set_defaults(func=run)


def _default_behaviour() -> str:
    return "alive" if "alive" in BEHAVIOURS else "hold"


class _ViewerSync:
    """Keeps the viewer in step with simulated time (real-time pacing)."""

    def __init__(self, viewer, sim: MujocoSim) -> None:  # type: ignore[no-untyped-def]
        self.viewer = viewer
        self.sim = sim
        self._pacing = RealTimePacing()

    def on_tick(self, tick: TickRecord) -> None:
        self._pacing.on_tick(tick)
        self.viewer.sync()


def run(args: argparse.Namespace) -> int:
    pushes = tuple(parse_push(text) for text in args.push)
    headless = args.headless
    if not headless and not os.environ.get("DISPLAY") and sys.platform.startswith("linux"):
        print("robot-idle: no display found; running headless (pass --headless to say so)", file=sys.stderr)
        headless = True
    seconds = args.seconds if args.seconds is not None else (10.0 if headless else None)
    if seconds is not None:
        check_pushes_come(pushes, seconds)
    walk = command_from(args.walk, args.walk_script)
    if isinstance(walk, ScriptCommand) and seconds is not None:
        walk.check_comes(seconds)
    check_walk_behaviour(args.behaviour, walk is not None)
    check_hold_options(args.behaviour, args.mood, args.step, args.moods)
    options = SimOptions(
        robot=args.robot,
        seconds=seconds if seconds is not None else 1e9,
        seed=args.seed,
        terrain=args.terrain,
        behaviour=args.behaviour,
        mood=args.mood,
        settings_path=args.config,
        moods_dir=args.moods,
        pushes=pushes,
        video=args.video,
        video_settings=VideoSettings(*VideoSettings.parse_resolution(args.resolution), args.fps, args.camera),
        record=args.record,
        report=args.report,
        walk=walk,
        strategies=(("step", args.step),) if args.step is not None else (),
    )
    rerun = SimRerun(args.rerun) if args.rerun is not None else None
    try:
        if headless:
            observers = ((RealTimePacing(),) if args.realtime else ()) + ((rerun,) if rerun else ())
            outcome = run_simulation(options, extra_observers=observers, on_sim_ready=rerun.attach if rerun else None)
        else:
            outcome = _run_with_viewer(options, rerun)
    finally:
        if rerun is not None:
            rerun.close()
    r = outcome.report
    state = f"FELL at {r.fall_time:.2f} s (simulator's truth)" if r.fell else "stayed up"
    print(
        f"{r.robot}: {r.seconds:.1f} s simulated in {outcome.wall_s:.1f} s ({r.extra.get('real_time_factor')}x real time), "
        f"{state}; min trunk height {r.min_trunk_height_m:.3f} m, max stance slip {r.max_stance_slip_mm:.2f} mm, "
        f"limit violations {r.limit_violations}, NaN events {r.nan_events}, tick p50 {r.tick_us['p50']:.0f} us"
    )
    print(f"  ground: {r.extra.get('terrain')}")
    # What was asked, beside what happened: a run is repeated from these (and --config's file).
    asked = [f"behaviour {r.extra.get('behaviour')}", f"mood {r.extra.get('mood') or 'none'}", f"seed {args.seed}"]
    asked += [f"moods from {args.moods}"] if args.moods else []
    asked += [f"push at {p.t_s:g} s, {p.direction_deg:g} deg, {p.impulse_ns:g} N s" for p in pushes]
    asked += [f"walk {args.walk}"] if args.walk else []
    asked += [f"walk script {args.walk_script}"] if args.walk_script else []
    print(f"  asked: {'; '.join(asked)}")
    if r.extra.get("behaviour") == "walk":
        travel_m, travel_s = float(r.extra["com_travel_m"]), float(r.extra["com_travel_s"])
        speed = f"{travel_m / max(travel_s, 1e-9):.3f} m/s"
        if r.fell:  # the report's travel stops where the trunk last stood upright: the fall is not walked
            print(
                f"  walked: {travel_m:.2f} m in {travel_s:.2f} s, {speed}, before it fell (CoM, start to its last upright tick)"
            )
        else:
            print(f"  walked: {travel_m:.2f} m, {speed} over the run (CoM, start to end)")
        walking_range = r.extra.get("walking_range")
        if isinstance(walking_range, dict):
            print(f"  {walking_range_line(walking_range)}")
    balance = r.extra.get("balance")
    if isinstance(balance, dict):
        print(f"  {balance_line(balance)}")
    for kind, path in outcome.outputs.items():
        print(f"  {kind}: {path}")
    video = r.extra.get("video")
    if video:
        print(
            f"  video: {video['frames']} frames at {video['resolution']}, camera {video['camera']}, "
            f"{video['quality']}, rendered in {video['render_s']:.1f} s ({video['frames_per_s']} frames/s)"
        )
    return 1 if r.fell or r.limit_violations else 0


def _run_with_viewer(options: SimOptions, rerun: SimRerun | None = None):  # type: ignore[no-untyped-def]
    import mujoco.viewer

    state: dict[str, object] = {}
    keys: dict[int, str] = {}
    # Walking keys (GLFW codes): they steer a KeyCommand that starts from the --walk/--walk-script command.
    walk_keys = {
        265: "up",
        264: "down",
        263: "left",
        262: "right",
        87: "w",
        83: "s",
        65: "a",
        68: "d",
        81: "q",
        69: "e",
        259: "space",
    }
    key_command = KeyCommand()
    if isinstance(options.walk, ConstantCommand) or (options.walk is None and options.behaviour == "alive"):
        if isinstance(options.walk, ConstantCommand):
            key_command.set(options.walk.command)  # start from the command line's velocity
        options = dataclasses.replace(options, walk=key_command)  # a --walk-script runs as written

    def moods(behaviour: Behaviour) -> None:
        # Keys 1..9 pick a mood while the viewer runs (the loop applies it on its next tick).
        if isinstance(behaviour, AliveBehaviour):
            keys.update({ord(str(i + 1)): name for i, name in enumerate(behaviour.mood_names[:9])})
            state["behaviour"] = behaviour
            print("viewer keys: " + ", ".join(f"{chr(k)} = {n}" for k, n in keys.items()), file=sys.stderr)

    def on_key(keycode: int) -> None:
        behaviour = state.get("behaviour")
        if keycode in walk_keys:
            cmd = key_command.press(walk_keys[keycode])
            if cmd is not None:
                print(f"walk: vx {cmd.vx_m_s:+.2f} vy {cmd.vy_m_s:+.2f} wz {cmd.wz_rad_s:+.2f}", file=sys.stderr)
        elif keycode in keys and isinstance(behaviour, AliveBehaviour):
            behaviour.request_mood(keys[keycode])

    def attach(sim: MujocoSim) -> None:
        viewer = mujoco.viewer.launch_passive(sim.model, sim.data, key_callback=on_key)
        viewer.cam.lookat[:] = sim.data.xpos[sim.robot.trunk_body_id]
        viewer.cam.distance = 1.2
        state["viewer"] = viewer
        sync.append(_ViewerSync(viewer, sim))
        if rerun is not None:
            rerun.attach(sim)

    sync: list[_ViewerSync] = []

    class _Forward:
        def on_tick(self, tick: TickRecord) -> None:
            if sync:
                sync[0].on_tick(tick)
            if rerun is not None:
                rerun.on_tick(tick)

    def closed() -> bool:
        viewer = state.get("viewer")
        return viewer is not None and not viewer.is_running()  # type: ignore[attr-defined]

    try:
        return run_simulation(
            options, extra_observers=(_Forward(),), stop_requested=closed, on_sim_ready=attach, on_behaviour=moods
        )
    finally:
        viewer = state.get("viewer")
        if viewer is not None:
            viewer.close()  # type: ignore[attr-defined]

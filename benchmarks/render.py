"""Render speed: how fast `robot-idle sim --video` films a robot, and what a frame costs.

Two tables, measured side by side in one run:

  frames   one 640x480 frame of the robot in its stance (the tracking camera), rendered
           offscreen with each quality: shadows and the model's 4x multisampling (what every
           video had before), without multisampling, without either, and what the renderer
           now picks for this model (``headless_quality``: both dropped above
           HEAVY_MESH_TRIANGLES drawn mesh triangles). Wall and CPU milliseconds per frame
           (CPU: every thread of the process, Mesa's llvmpipe workers included) and the real
           time factor at 30 fps if rendering were all a run did.
  run      `robot-idle sim --robot R --headless --seconds S --video V` as a user runs it
           (default resolution and fps), in a child process: simulated seconds over its wall
           time and over its CPU time (the child and its ffmpeg encoder). On a busy machine
           the wall figure is the share of the cores it got; the CPU figure is the time the
           run needs by itself, so simulated seconds / CPU seconds is what two free cores
           reach at least (wall <= CPU once the run has a core to itself).

The default robot is the mesh-heavy one tests/data/robots/make_meshy.py writes (a 20-servo
humanoid, 25 parts of about 30k triangles each), built in a temporary folder and drafted with
`robot-idle init`.

    python benchmarks/render.py [--robot ROBOT.yaml] [--seconds 12] [--triangles 30000] [--quick]
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from commit_id import git_commit  # beside this script

import robot_idle  # noqa: F401  (sets MUJOCO_GL before MuJoCo is imported)
from robot_idle.robot.model import RobotModel
from robot_idle.simulation.mujoco_backend import MujocoSim
from robot_idle.simulation.render import FrameRenderer, RenderQuality, VideoSettings, shadow_map_size

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "tests" / "data" / "robots"))
from make_meshy import build  # noqa: E402


def meshy_robot(folder: Path, triangles: int) -> Path:
    mjcf = build(folder / "meshy", triangles)
    subprocess.run([sys.executable, "-m", "robot_idle.cli", "init", str(mjcf)], check=True, stdout=subprocess.DEVNULL)
    return mjcf.parent / "robot.yaml"


def frame_costs(robot_ref: str, frames: int) -> list[tuple[str, float, float]]:
    """(quality, wall ms, CPU ms) per 640x480 frame, for each quality."""
    sim = MujocoSim(RobotModel.load(robot_ref))
    s = VideoSettings()
    sim.model.vis.quality.shadowsize = shadow_map_size(s.width, s.height)  # as a video sets it
    samples = int(sim.model.vis.quality.offsamples)
    probe = FrameRenderer(sim.model, s.width, s.height, sim.robot.trunk_body_id)
    chosen = probe.quality
    probe.close()
    triangles = chosen.drawn_triangles
    qualities = [
        ("before: shadows, model's multisampling", RenderQuality(True, samples, triangles)),
        ("shadows, no multisampling", RenderQuality(True, 0, triangles)),
        ("no shadows, no multisampling", RenderQuality(False, 0, triangles)),
        (f"now: headless_quality ({chosen.describe()})", chosen),
    ]
    rows = []
    for label, quality in qualities:
        renderer = FrameRenderer(sim.model, s.width, s.height, sim.robot.trunk_body_id, quality=quality)
        renderer.render(sim.data)  # the first frame uploads the meshes
        wall, cpu = time.perf_counter(), time.process_time()
        for _ in range(frames):
            renderer.render(sim.data)
        rows.append((label, 1000 * (time.perf_counter() - wall) / frames, 1000 * (time.process_time() - cpu) / frames))
        renderer.close()
    return rows


def sim_run(robot_ref: str, seconds: float, out: Path) -> dict[str, float]:
    """One `robot-idle sim --video` in a child process: its wall and CPU seconds and its report."""
    report = out / "report.json"
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    wall = time.perf_counter()
    subprocess.run(
        [
            sys.executable,
            "-m",
            "robot_idle.cli",
            "sim",
            "--robot",
            robot_ref,
            "--headless",
            "--seconds",
            str(seconds),
            "--video",
            str(out / "run.mp4"),
            "--report",
            str(report),
        ],
        check=True,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        env={**os.environ},
    )
    wall = time.perf_counter() - wall
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    video = json.loads(report.read_text())["video"]
    return {"wall_s": wall, "cpu_s": cpu, "render_s": float(video["render_s"]), "frames": float(video["frames"])}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robot", default=None, help="robot YAML (default: the generated mesh-heavy robot)")
    parser.add_argument("--seconds", type=float, default=12.0, help="simulated seconds of the sim run (default 12)")
    parser.add_argument("--triangles", type=int, default=30_000, help="triangles per part of the generated robot")
    parser.add_argument("--frames", type=int, default=10, help="frames timed per quality")
    parser.add_argument("--quick", action="store_true", help="2 s run, 3 frames, 3k triangles per part")
    args = parser.parse_args()
    if args.quick:
        args.seconds, args.frames, args.triangles = 2.0, 3, 3_000
    fps = VideoSettings().fps
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        robot_ref = args.robot or str(meshy_robot(folder, args.triangles))
        rows = frame_costs(robot_ref, args.frames)
        run = sim_run(robot_ref, args.seconds, folder)
    name = Path(robot_ref).parent.name if args.robot is None else args.robot
    print(f"render speed, robot {name}, commit {git_commit()}, {os.cpu_count()} CPUs, 640x480 at {fps} fps")
    print()
    print("| quality | wall ms/frame | CPU ms/frame | x real time (render only, by CPU) |")
    print("|---|---|---|---|")
    for label, wall_ms, cpu_ms in rows:
        print(f"| {label} | {wall_ms:.0f} | {cpu_ms:.0f} | {1000 / (cpu_ms * fps):.2f}x |")
    print()
    print(
        "| `robot-idle sim --video` | frames | render s | wall s | CPU s | x real time (wall) | x real time (by CPU) |"
    )
    print("|---|---|---|---|---|---|---|")
    print(
        f"| {args.seconds:g} s simulated | {run['frames']:.0f} | {run['render_s']:.1f} | {run['wall_s']:.1f} | "
        f"{run['cpu_s']:.1f} | {args.seconds / run['wall_s']:.2f}x | {args.seconds / run['cpu_s']:.2f}x |"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""Alive: does the robot's idle motion repeat, is it smooth, can its moods be told apart?

For each mood, runs the alive behaviour (controller + gestures + whole-body IK +
feedback) in MuJoCo for a stretch of quiet stance (300 s by default) and measures the
joint targets sent to the servos:

  repetition  the largest normalized autocorrelation of the joint-target trajectory
              (all joints pooled: summed autocovariances over summed variances; mean
              removed, drifts slower than 0.05 Hz removed by a 20 s moving mean) over
              lags of 10-150 s; beside the same measure for a 10 s clip of the same
              motion looped (what an animation clip does) and for a sum-of-sines idle
              (each joint: sines at 0.07, 0.1 and 0.25 Hz with random phases, scaled to
              the same per-joint RMS; what hobby stacks ship today). Goal < 0.5.
  smoothness  p99 and max joint jerk of the targets (third difference), and the largest
              per-tick step of any joint over what its servo can move in one tick at its
              no-load speed (goal <= 1).
  distinct    a plain nearest-centroid classifier on 10 s windows (per joint: spread, mean
              speed and mean of the target; each feature standardised over the training
              windows), trained on one seed's runs and tested on another seed's, both ways
              round: the share of each mood's windows told apart (goal >= 90 %); and the
              same without the means (motion only, no posture; goal >= 80 %).
  slip        the stance feet's largest slip (goal < 3 mm).

Every figure but jerk and the two baselines is robot_idle.app.alive_measure's, the code the
tune objective (robot-idle tune --objective alive) scores with.

    python benchmarks/alive.py [--robot default] [--seconds 300] [--moods calm,tired] [--seed 0] [--test-seed 1]
                               [--json] [--quick]
    python benchmarks/alive.py --clips docs/clips     # per mood: a contact sheet (PNG) and a short MP4
"""

from __future__ import annotations

import argparse
import dataclasses
import json
from pathlib import Path

import numpy as np

from robot_idle.app.alive_measure import (
    LAGS_S,
    SETTLE_S,
    WINDOW_S,
    MoodRun,
    high_pass,
    measure,
    repetition,
    run_mood,
    step_over_limit,
)
from robot_idle.app.simulate import SimOptions, run_simulation
from robot_idle.pipeline.gestures.moods import load_mood_library
from robot_idle.runtime.loop import TickRecord
from robot_idle.simulation.mujoco_backend import MujocoSim
from robot_idle.simulation.render import CameraView, FrameRenderer, VideoWriter, save_png

CLIP_S = 10.0  # the looped baseline's clip
SINES_HZ = (0.07, 0.1, 0.25)


def looped_clip(x: np.ndarray, dt_s: float) -> np.ndarray:
    clip = x[: round(CLIP_S / dt_s)]
    return np.tile(clip, (len(x) // len(clip) + 1, 1))[: len(x)]


def sum_of_sines(x: np.ndarray, dt_s: float, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    t = np.arange(len(x))[:, None] * dt_s
    rms = high_pass(x, dt_s).std(0)
    phases = rng.uniform(0, 2 * np.pi, (len(SINES_HZ), x.shape[1]))
    wave = sum(np.sin(2 * np.pi * f * t + phases[k]) for k, f in enumerate(SINES_HZ))
    return x.mean(0) + wave * rms / np.sqrt(len(SINES_HZ) / 2.0)


def jerk_and_sent(run: MoodRun) -> dict[str, float]:
    jerk = np.abs(np.diff(run.q_rad, 3, axis=0)) / run.dt_s**3
    return {
        "jerk_p99_rad_s3": float(np.percentile(jerk, 99)),
        "jerk_max_rad_s3": float(jerk.max()),
        "sent_step_over_limit_max": step_over_limit(run.q_sent_rad, run.max_speed_rad_s, run.dt_s),
    }


RENDER_S = 20.0
SHEET_FRAMES = (2, 4)  # rows, columns
SHEET_FRAME_PX = 240
VIDEO_PX = (320, 240)
VIDEO_FPS = 15
# A three-quarter front view of the upper body, close enough to see the head and hands.
CLIP_VIEW = CameraView(azimuth_deg=200.0, elevation_deg=-6.0, distance_m=0.72, height_offset_m=0.0)


class ClipRecorder:
    """Frames of a run after SETTLE_S: a few for the contact sheet, all at VIDEO_FPS for the MP4."""

    def __init__(self, video_path: Path) -> None:
        self.sim: MujocoSim | None = None
        self.sheet: list[np.ndarray] = []
        self._video_path = video_path
        self._writer: VideoWriter | None = None
        self._renderers: tuple[FrameRenderer, FrameRenderer] | None = None
        self._next_video_s = SETTLE_S
        rows, cols = SHEET_FRAMES
        self._sheet_times = list(SETTLE_S + np.arange(rows * cols) * RENDER_S / (rows * cols))

    def attach(self, sim: MujocoSim) -> None:
        self.sim = sim

    def on_tick(self, tick: TickRecord) -> None:
        sim = self.sim
        if sim is None or sim.data.time < SETTLE_S - 1e-9:
            return
        if self._renderers is None:
            track = sim.robot.trunk_body_id
            self._renderers = (
                FrameRenderer(sim.model, SHEET_FRAME_PX, SHEET_FRAME_PX, track, CLIP_VIEW),
                FrameRenderer(sim.model, VIDEO_PX[0], VIDEO_PX[1], track, CLIP_VIEW),
            )
            self._writer = VideoWriter(self._video_path, VIDEO_FPS)
        t = sim.data.time
        if self._sheet_times and t + 1e-9 >= self._sheet_times[0]:
            self._sheet_times.pop(0)
            self.sheet.append(self._renderers[0].render(sim.data))
        if self._writer is not None and t + 1e-9 >= self._next_video_s:
            self._writer.add(self._renderers[1].render(sim.data))
            self._next_video_s += 1.0 / VIDEO_FPS

    def close(self) -> None:
        if self._writer is not None:
            self._writer.close()
        if self._renderers is not None:
            for renderer in self._renderers:
                renderer.close()


def render_clips(
    moods: list[str], directory: Path, seed: int, robot: str = "default", moods_dir: Path | None = None
) -> list[Path]:
    """Per mood: ``NAME.png`` (frames every 2.5 s, left to right, top to bottom) and ``NAME.mp4``."""
    written = []
    for mood in moods:
        clip = ClipRecorder(directory / f"{mood}.mp4")
        try:
            run_simulation(
                SimOptions(
                    robot=robot,
                    seconds=SETTLE_S + RENDER_S,
                    behaviour="alive",
                    mood=mood,
                    seed=seed,
                    moods_dir=moods_dir,
                ),
                extra_observers=(clip,),
                on_sim_ready=clip.attach,
            )
        finally:
            clip.close()
        rows, cols = SHEET_FRAMES
        frames = clip.sheet[: rows * cols]
        sheet = np.concatenate([np.concatenate(frames[r * cols : (r + 1) * cols], axis=1) for r in range(rows)], axis=0)
        save_png(directory / f"{mood}.png", sheet)
        written += [directory / f"{mood}.png", directory / f"{mood}.mp4"]
    return written


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--robot", default="default", help="shipped robot name or path to a robot YAML")
    parser.add_argument(
        "--seconds", type=float, default=300.0, help="simulated stance per mood and seed (after 5 s settling)"
    )
    parser.add_argument(
        "--quick", action="store_true", help="a smoke run for CI: two moods, 20 s each (figures not comparable)"
    )
    parser.add_argument("--moods", default=None, help="comma-separated (default: every shipped mood)")
    parser.add_argument("--seed", type=int, default=0, help="the first seed (repetition, jerk: its runs)")
    parser.add_argument("--test-seed", type=int, default=None, help="the second seed (default: --seed + 1)")
    parser.add_argument(
        "--moods-dir", type=Path, default=None, help="mood files to measure (default: the shipped configs/moods)"
    )
    parser.add_argument("--json", action="store_true")
    parser.add_argument(
        "--clips", type=Path, default=None, help="render clips of every mood into this directory instead"
    )
    args = parser.parse_args()
    moods = args.moods.split(",") if args.moods else list(load_mood_library(args.moods_dir).names)
    if args.quick:
        # Two 10 s windows per mood and seed: enough to run every measure, not to trust it.
        args.seconds, moods = 20.0, moods[:2]
    if args.clips is not None:
        for path in render_clips(moods, args.clips, args.seed, args.robot, args.moods_dir):
            print(f"{path}  {path.stat().st_size // 1024} KB")
        return
    if len(moods) < 2:
        parser.error("--moods: telling moods apart needs at least two")
    seeds = (args.seed, args.seed + 1 if args.test_seed is None else args.test_seed)
    if seeds[0] == seeds[1]:
        parser.error("--test-seed: must differ from --seed")
    runs = [run_mood(m, args.seconds, s, args.robot, moods_dir=args.moods_dir) for s in seeds for m in moods]
    result = measure(runs)
    first = {r.mood: r for r in runs if r.seed == seeds[0]}
    table = []
    for fig in result.moods:
        run = first[fig.mood]
        table.append(
            {
                **dataclasses.asdict(fig),
                "looped_10s_clip": repetition(looped_clip(run.q_rad, run.dt_s), run.dt_s)[0],
                "sum_of_sines": repetition(sum_of_sines(run.q_rad, run.dt_s, args.seed), run.dt_s)[0],
                **jerk_and_sent(run),
            }
        )
    if args.json:
        print(
            json.dumps(
                {
                    "robot": args.robot,
                    "seconds_per_mood": args.seconds,
                    "seeds": seeds,
                    "lags_s": LAGS_S,
                    "window_s": WINDOW_S,
                    "told_apart_mean": result.told_apart.mean,
                    "told_apart_motion_mean": result.told_apart_motion.mean,
                    "table": table,
                },
                indent=2,
            )
        )
        return
    print(
        f"alive: {args.robot}, {args.seconds:.0f} s of simulated stance per mood on seeds {seeds[0]} and {seeds[1]};"
        " joint targets as computed (sent: after the safety filter, in encoder steps); repetition, jerk and the"
        " baselines on the first seed, the rest the worse seed's; apart: trained on one seed, tested on the other"
    )
    print(
        f"{'mood':<9}{'fell':>5}{'slip mm':>8}{'repeat':>7}{'@lag s':>7}{'loop10s':>8}{'sines':>6}"
        f"{'jerk p99':>9}{'jerk max':>9}{'step/lim':>9}{'sent':>6}{'apart':>6}{'motion':>7}  taken for"
    )
    for r in table:
        taken = ", ".join(f"{k} {n}" for k, n in r["taken_for"].items())
        print(
            f"{r['mood']:<9}{'yes' if r['fell'] else 'no':>5}{r['slip_mm']:>8.2f}{r['repetition']:>7.2f}"
            f"{r['repetition_lag_s']:>7.0f}{r['looped_10s_clip']:>8.2f}{r['sum_of_sines']:>6.2f}"
            f"{r['jerk_p99_rad_s3']:>9.1f}{r['jerk_max_rad_s3']:>9.0f}{r['step_over_limit']:>9.2f}"
            f"{r['sent_step_over_limit_max']:>6.2f}{100 * r['told_apart']:>5.0f}%{100 * r['told_apart_motion']:>6.0f}%"
            f"  {taken}"
        )
    print(f"{'mean':<9}{'':>74}{100 * result.told_apart.mean:>5.0f}%{100 * result.told_apart_motion.mean:>6.0f}%")
    print(
        "goals: repeat < 0.5 (a looped clip scores about 1), step/lim <= 1, slip < 3 mm, apart >= 90 %,"
        " motion >= 80 %; jerk in rad/s^3"
    )


if __name__ == "__main__":
    main()

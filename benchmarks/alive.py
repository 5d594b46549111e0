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
  distinct    a nearest-centroid classifier on 10 s windows (per joint: mean, RMS and
              mean speed, which with the RMS stands for the dominant frequency; each
              scaled by its pooled within-mood spread), trained on the first half of
              every mood's run and tested on the second half: the share of each mood's
              test windows told apart correctly (goal >= 90 %); and the same without
              the per-joint means (motion only, no posture).

    python benchmarks/alive.py [--robot default] [--seconds 300] [--moods calm,tired] [--seed 0] [--json] [--quick]
    python benchmarks/alive.py --clips docs/clips     # per mood: a contact sheet (PNG) and a short MP4
"""

from __future__ import annotations

import argparse
import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from robot_idle.app.simulate import SimOptions, run_simulation
from robot_idle.pipeline.gestures.moods import load_mood_library
from robot_idle.runtime.loop import TickRecord
from robot_idle.simulation.mujoco_backend import MujocoSim
from robot_idle.simulation.render import CameraView, FrameRenderer, VideoWriter, save_png

LAGS_S = (10.0, 150.0)
HIGH_PASS_WINDOW_S = 20.0  # moving mean removed: drifts slower than 0.05 Hz
CLIP_S = 10.0
SINES_HZ = (0.07, 0.1, 0.25)
WINDOW_S = 10.0
SETTLE_S = 5.0  # start-up and fade-in, left out of every measure


class TargetRecorder:
    """Keeps the joint targets of each tick: as the stack computed them (before the safety
    filter) and as sent (after it, quantized to the encoder's steps)."""

    def __init__(self) -> None:
        self.q_desired: list[np.ndarray] = []
        self.q_sent: list[np.ndarray] = []

    def on_tick(self, tick: TickRecord) -> None:
        self.q_desired.append(np.array(tick.q_desired_rad, dtype=np.float64))
        self.q_sent.append(np.array(tick.q_sent_rad, dtype=np.float64))


@dataclass(frozen=True)
class MoodRun:
    mood: str
    fell: bool
    q_rad: np.ndarray  # (ticks, joints) as computed, after SETTLE_S
    q_sent_rad: np.ndarray  # (ticks, joints) as sent
    dt_s: float
    max_speed_rad_s: np.ndarray


def run_mood(mood: str, seconds: float, seed: int, robot: str = "default") -> MoodRun:
    recorder = TargetRecorder()
    outcome = run_simulation(
        SimOptions(robot=robot, seconds=seconds + SETTLE_S, behaviour="alive", mood=mood, seed=seed),
        extra_observers=(recorder,),
    )
    dt_s = outcome.report.seconds / max(outcome.report.ticks, 1)
    skip = round(SETTLE_S / dt_s)
    return MoodRun(
        mood,
        outcome.report.fell,
        np.asarray(recorder.q_desired)[skip:],
        np.asarray(recorder.q_sent)[skip:],
        dt_s,
        np.asarray(outcome.sim.robot.max_speed_rad_s),
    )


def high_pass(x: np.ndarray, dt_s: float) -> np.ndarray:
    window = max(round(HIGH_PASS_WINDOW_S / dt_s), 1)
    kernel = np.ones(window) / window
    padded = np.pad(x, ((window // 2, window - 1 - window // 2), (0, 0)), mode="edge")
    trend = np.stack([np.convolve(padded[:, j], kernel, mode="valid") for j in range(x.shape[1])], axis=1)
    y = x - trend
    return y - y.mean(0)


def repetition(x: np.ndarray, dt_s: float) -> tuple[float, float]:
    """Largest pooled normalized autocorrelation over LAGS_S, and the lag (s) where it is."""
    y = high_pass(x, dt_s)
    n = len(y)
    spectrum = np.fft.rfft(y, 2 * n, axis=0)
    acf = np.fft.irfft(spectrum * np.conj(spectrum), axis=0)[:n].sum(1)
    lags = np.arange(int(LAGS_S[0] / dt_s), min(int(LAGS_S[1] / dt_s), n - 1))
    score = acf[lags] * (n / (n - lags)) / acf[0]
    best = int(np.argmax(score))
    return float(score[best]), float(lags[best] * dt_s)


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


def smoothness(run: MoodRun) -> dict[str, float]:
    jerk = np.abs(np.diff(run.q_rad, 3, axis=0)) / run.dt_s**3
    step = np.abs(np.diff(run.q_rad, axis=0)) / (run.max_speed_rad_s * run.dt_s)
    sent = np.abs(np.diff(run.q_sent_rad, axis=0)) / (run.max_speed_rad_s * run.dt_s)
    return {
        "jerk_p99_rad_s3": float(np.percentile(jerk, 99)),
        "jerk_max_rad_s3": float(jerk.max()),
        "step_over_limit_max": float(step.max()),
        "sent_step_over_limit_max": float(sent.max()),
    }


def window_features(x: np.ndarray, dt_s: float, with_means: bool) -> np.ndarray:
    """Per 10 s window and joint: log RMS about the window's mean, log mean speed (a robust
    stand-in for the dominant frequency: speed / RMS grows with it), and the mean."""
    w = round(WINDOW_S / dt_s)
    rows = []
    for start in range(0, len(x) - w + 1, w):
        seg = x[start : start + w]
        mean = seg.mean(0)
        rms = (seg - mean).std(0)
        speed = np.abs(np.diff(seg, axis=0)).mean(0) / dt_s
        parts = [np.log(rms + 1e-6), np.log(speed + 1e-6)] + ([mean] if with_means else [])
        rows.append(np.concatenate(parts))
    return np.array(rows)


def distinctness(runs: list[MoodRun], with_means: bool) -> dict[str, dict]:
    """Nearest centroid, each feature scaled by its pooled within-mood spread."""
    features = {r.mood: window_features(r.q_rad, r.dt_s, with_means) for r in runs}
    train = {m: f[: len(f) // 2] for m, f in features.items()}
    test = {m: f[len(f) // 2 :] for m, f in features.items()}
    names = list(features)
    centroids = np.stack([train[m].mean(0) for m in names])
    spread = np.concatenate([train[m] - c for m, c in zip(names, centroids)]).std(0) + 1e-9
    result = {}
    for m in names:
        distance = (((test[m][:, None, :] - centroids[None]) / spread) ** 2).sum(-1)
        guessed = np.array(names)[np.argmin(distance, axis=1)]
        result[m] = {
            "share": float(np.mean(guessed == m)),
            "taken_for": {k: int(np.sum(guessed == k)) for k in names if k != m and np.any(guessed == k)},
        }
    return result


CLIP_S = 20.0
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
        self._sheet_times = list(SETTLE_S + np.arange(rows * cols) * CLIP_S / (rows * cols))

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


def render_clips(moods: list[str], directory: Path, seed: int, robot: str = "default") -> list[Path]:
    """Per mood: ``NAME.png`` (frames every 2.5 s, left to right, top to bottom) and ``NAME.mp4``."""
    written = []
    for mood in moods:
        clip = ClipRecorder(directory / f"{mood}.mp4")
        try:
            run_simulation(
                SimOptions(robot=robot, seconds=SETTLE_S + CLIP_S, behaviour="alive", mood=mood, seed=seed),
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
    parser.add_argument("--seconds", type=float, default=300.0, help="simulated stance per mood (after 5 s settling)")
    parser.add_argument(
        "--quick", action="store_true", help="a smoke run for CI: two moods, 25 s each (figures not comparable)"
    )
    parser.add_argument("--moods", default=None, help="comma-separated (default: every shipped mood)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--json", action="store_true")
    parser.add_argument(
        "--clips", type=Path, default=None, help="render clips of every mood into this directory instead"
    )
    args = parser.parse_args()
    moods = args.moods.split(",") if args.moods else list(load_mood_library().names)
    if args.quick:
        # Long enough for the 10-150 s lags to exist (and 20 s windows to classify), short enough for CI.
        args.seconds, moods = 25.0, moods[:2]
    if args.clips is not None:
        for path in render_clips(moods, args.clips, args.seed, args.robot):
            print(f"{path}  {path.stat().st_size // 1024} KB")
        return
    runs = [run_mood(m, args.seconds, args.seed, args.robot) for m in moods]
    told = distinctness(runs, with_means=True) if len(runs) > 1 else {}
    told_motion = distinctness(runs, with_means=False) if len(runs) > 1 else {}
    table = []
    for run in runs:
        score, lag = repetition(run.q_rad, run.dt_s)
        row = {
            "mood": run.mood,
            "fell": run.fell,
            "repetition": score,
            "repetition_lag_s": lag,
            "looped_10s_clip": repetition(looped_clip(run.q_rad, run.dt_s), run.dt_s)[0],
            "sum_of_sines": repetition(sum_of_sines(run.q_rad, run.dt_s, args.seed), run.dt_s)[0],
            **smoothness(run),
            "told_apart": told[run.mood]["share"] if told else None,
            "told_apart_motion_only": told_motion[run.mood]["share"] if told_motion else None,
            "taken_for": told[run.mood]["taken_for"] if told else {},
        }
        table.append(row)
    if args.json:
        print(
            json.dumps(
                {
                    "robot": args.robot,
                    "seconds_per_mood": args.seconds,
                    "seed": args.seed,
                    "lags_s": LAGS_S,
                    "window_s": WINDOW_S,
                    "table": table,
                },
                indent=2,
            )
        )
        return
    print(
        f"alive: {args.seconds:.0f} s of simulated stance per mood, seed {args.seed}; joint targets as computed"
        " (step/lim also as sent: after the safety filter, in encoder steps)"
    )
    print(
        f"{'mood':<9}{'fell':>5}{'repeat':>8}{'@lag s':>7}{'loop10s':>8}{'sines':>7}"
        f"{'jerk p99':>10}{'jerk max':>10}{'step/lim':>9}{'sent':>6}{'apart':>7}{'motion':>7}"
    )
    for r in table:
        apart = "-" if r["told_apart"] is None else f"{100 * r['told_apart']:.0f}%"
        motion = "-" if r["told_apart_motion_only"] is None else f"{100 * r['told_apart_motion_only']:.0f}%"
        print(
            f"{r['mood']:<9}{'yes' if r['fell'] else 'no':>5}{r['repetition']:>8.2f}{r['repetition_lag_s']:>7.0f}"
            f"{r['looped_10s_clip']:>8.2f}{r['sum_of_sines']:>7.2f}{r['jerk_p99_rad_s3']:>10.1f}"
            f"{r['jerk_max_rad_s3']:>10.1f}{r['step_over_limit_max']:>9.2f}{r['sent_step_over_limit_max']:>6.2f}"
            f"{apart:>7}{motion:>7}"
        )
    print("goals: repeat < 0.5 (a looped clip scores about 1), step/lim <= 1, apart >= 90 %; jerk in rad/s^3")


if __name__ == "__main__":
    main()

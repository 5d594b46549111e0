"""How alive the moods look, measured on the joint targets of simulated quiet stance.

One measurement for ``benchmarks/alive.py`` (its table) and ``robot-idle tune --objective alive``
(its score and constraints), so the benchmark's figures and a study's are the same numbers:

- **told apart across seeds**: what a new user would try first. Per 10 s window and joint the
  spread (standard deviation), the mean speed and the mean of the target; each feature
  standardised by its spread over all training windows; one centroid per mood; a window is
  taken for the mood whose centroid is nearest (Euclidean). Trained on one seed's windows and
  tested on another seed's, then the other way round, pooled: the share of each mood's windows
  taken for itself. *Motion only* drops the means (no posture to go by).
- **repetition**: the largest pooled normalised autocorrelation of the targets over lags of
  10-150 s (up to half the run), drifts below 0.05 Hz removed; a looped clip scores about 1.
- **step over limit**: the largest per-tick target step of any joint over what its servo moves
  in one tick at its no-load speed (> 1 asks for more than the servo can do).
- fall, joint-limit violations and the stance feet's slip, from the run's own report.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from robot_idle.app.simulate import SimOptions, run_simulation
from robot_idle.runtime.loop import TickRecord

SETTLE_S = 5.0  # start-up and the gestures' fade-in, left out of every measure
WINDOW_S = 10.0
LAGS_S = (10.0, 150.0)
HIGH_PASS_S = 20.0  # a moving mean this long removed: drifts slower than 0.05 Hz


class TargetRecorder:
    """Each tick's joint targets: as the stack computed them (before the safety filter) and as sent."""

    def __init__(self) -> None:
        self.q_desired: list[np.ndarray] = []
        self.q_sent: list[np.ndarray] = []

    def on_tick(self, tick: TickRecord) -> None:
        self.q_desired.append(np.array(tick.q_desired_rad, dtype=np.float64))
        self.q_sent.append(np.array(tick.q_sent_rad, dtype=np.float64))


@dataclass(frozen=True)
class MoodRun:
    """One mood's quiet stance on one seed, after SETTLE_S."""

    mood: str
    seed: int
    fell: bool
    limit_violations: int
    slip_mm: float
    q_rad: np.ndarray  # (ticks, joints), as computed
    q_sent_rad: np.ndarray  # (ticks, joints), as sent (safety filter, encoder steps)
    dt_s: float
    max_speed_rad_s: np.ndarray  # per joint, the servo's no-load speed


def run_mood(
    mood: str,
    seconds: float,
    seed: int,
    robot: str = "default",
    settings_path: Path | None = None,
    moods_dir: Path | None = None,
) -> MoodRun:
    """``seconds`` of the alive behaviour's quiet stance in ``mood`` (after SETTLE_S), with the default controller."""
    recorder = TargetRecorder()
    outcome = run_simulation(
        SimOptions(
            robot=robot,
            seconds=seconds + SETTLE_S,
            seed=seed,
            behaviour="alive",
            mood=mood,
            settings_path=settings_path,
            moods_dir=moods_dir,
        ),
        extra_observers=(recorder,),
    )
    dt_s = outcome.report.seconds / max(outcome.report.ticks, 1)
    skip = round(SETTLE_S / dt_s)
    return MoodRun(
        mood,
        seed,
        outcome.report.fell,
        outcome.report.limit_violations,
        outcome.report.max_stance_slip_mm,
        np.asarray(recorder.q_desired)[skip:],
        np.asarray(recorder.q_sent)[skip:],
        dt_s,
        np.asarray(outcome.sim.robot.max_speed_rad_s, dtype=np.float64),
    )


# -- repetition and speed ---------------------------------------------------------------------


def high_pass(x: np.ndarray, dt_s: float) -> np.ndarray:
    """``x`` less its HIGH_PASS_S moving mean, and centred."""
    w = max(round(HIGH_PASS_S / dt_s), 1)
    padded = np.pad(x, ((w // 2, w - 1 - w // 2), (0, 0)), mode="edge")
    kernel = np.ones(w) / w
    trend = np.stack([np.convolve(padded[:, j], kernel, mode="valid") for j in range(x.shape[1])], axis=1)
    y = x - trend
    return np.asarray(y - y.mean(0))


def repetition(x: np.ndarray, dt_s: float) -> tuple[float, float]:
    """The largest pooled normalised autocorrelation over LAGS_S (up to half the run: longer lags rest on
    too few samples), and the lag (s) where it is; (0, 0) for a run too short or too still to tell."""
    y = high_pass(x, dt_s)
    n = len(y)
    spectrum = np.fft.rfft(y, 2 * n, axis=0)
    acf = np.fft.irfft(spectrum * np.conj(spectrum), axis=0)[:n].sum(1)
    lags = np.arange(int(LAGS_S[0] / dt_s), min(int(LAGS_S[1] / dt_s), n // 2))
    if len(lags) == 0 or acf[0] <= 0:
        return 0.0, 0.0
    score = acf[lags] * (n / (n - lags)) / acf[0]
    best = int(np.argmax(score))
    return float(score[best]), float(lags[best] * dt_s)


def step_over_limit(q: np.ndarray, max_speed_rad_s: np.ndarray, dt_s: float) -> float:
    """The largest per-tick step of any joint over what its servo moves in one tick at no-load speed."""
    return float((np.abs(np.diff(q, axis=0)) / (max_speed_rad_s * dt_s)).max())


# -- told apart ---------------------------------------------------------------------------------


def window_features(q: np.ndarray, dt_s: float, with_means: bool) -> np.ndarray:
    """Per WINDOW_S window (rows): per joint the spread, the mean speed and (``with_means``) the mean."""
    w = round(WINDOW_S / dt_s)
    rows = []
    for start in range(0, len(q) - w + 1, w):
        seg = q[start : start + w]
        mean = seg.mean(0)
        parts = [seg.std(0), np.abs(np.diff(seg, axis=0)).mean(0) / dt_s] + ([mean] if with_means else [])
        rows.append(np.concatenate(parts))
    return np.array(rows).reshape(-1, q.shape[1] * (3 if with_means else 2))


@dataclass(frozen=True)
class Distinctness:
    """Per mood: the share of its test windows taken for itself, and what the others were taken for."""

    share: dict[str, float]
    taken_for: dict[str, dict[str, int]]

    @property
    def mean(self) -> float:
        return float(np.mean(list(self.share.values())))

    @property
    def worst(self) -> float:
        return min(self.share.values())


def nearest_centroid(train: dict[str, np.ndarray], test: dict[str, np.ndarray]) -> Distinctness:
    """Features standardised by their spread over all training windows, one centroid per mood, nearest wins."""
    names = sorted(train)
    if len(names) < 2:
        raise ValueError(f"telling moods apart needs at least two, got {names}")
    centroids = np.stack([train[m].mean(0) for m in names])
    scale = np.concatenate([train[m] for m in names]).std(0)
    scale = np.where(scale > 0, scale, 1.0)  # a feature that never varies says nothing, and divides by nothing
    hits: dict[str, list[int]] = {m: [] for m in names}
    for m in names:
        distance = (((test[m][:, None, :] - centroids[None]) / scale) ** 2).sum(-1)
        hits[m] = [int(k) for k in np.argmin(distance, axis=1)]
    return Distinctness(
        {m: float(np.mean([k == i for k in hits[m]])) for i, m in enumerate(names)},
        {m: {names[k]: hits[m].count(k) for k in sorted(set(hits[m])) if k != i} for i, m in enumerate(names)},
    )


def told_apart_across_seeds(runs: Sequence[MoodRun], with_means: bool) -> Distinctness:
    """Trained on one seed's windows, tested on the other's, both ways round, pooled (runs of exactly two seeds)."""
    seeds = sorted({r.seed for r in runs})
    if len(seeds) != 2:
        raise ValueError(f"telling moods apart across seeds needs runs of two seeds, got {seeds}")
    by_seed = [{r.mood: window_features(r.q_rad, r.dt_s, with_means) for r in runs if r.seed == s} for s in seeds]
    one_way = nearest_centroid(by_seed[0], by_seed[1])
    other_way = nearest_centroid(by_seed[1], by_seed[0])
    counts = {m: (len(by_seed[1][m]), len(by_seed[0][m])) for m in one_way.share}
    share = {m: (one_way.share[m] * n1 + other_way.share[m] * n0) / max(n1 + n0, 1) for m, (n1, n0) in counts.items()}
    taken_for = {
        m: {k: one_way.taken_for[m].get(k, 0) + other_way.taken_for[m].get(k, 0) for k in share if k != m}
        for m in share
    }
    return Distinctness(share, {m: {k: n for k, n in t.items() if n} for m, t in taken_for.items()})


# -- the whole measure ----------------------------------------------------------------------------


@dataclass(frozen=True)
class MoodFigures:
    """One mood's figures over both seeds (the worse seed's where a seed has its own)."""

    mood: str
    fell: bool
    limit_violations: int
    slip_mm: float
    repetition: float
    repetition_lag_s: float
    step_over_limit: float
    told_apart: float
    told_apart_motion: float
    taken_for: dict[str, int]


@dataclass(frozen=True)
class AliveMeasure:
    moods: tuple[MoodFigures, ...]
    told_apart: Distinctness
    told_apart_motion: Distinctness

    @property
    def fell(self) -> bool:
        return any(m.fell for m in self.moods)

    @property
    def worst_repetition(self) -> float:
        return max(m.repetition for m in self.moods)

    @property
    def worst_step_over_limit(self) -> float:
        return max(m.step_over_limit for m in self.moods)

    @property
    def worst_slip_mm(self) -> float:
        return max(m.slip_mm for m in self.moods)

    @property
    def limit_violations(self) -> int:
        return sum(m.limit_violations for m in self.moods)


def measure(runs: Sequence[MoodRun]) -> AliveMeasure:
    """Every figure of the module's docstring from each mood's runs on two seeds."""
    told = told_apart_across_seeds(runs, with_means=True)
    motion = told_apart_across_seeds(runs, with_means=False)
    figures = []
    for mood in sorted({r.mood for r in runs}):
        own = [r for r in runs if r.mood == mood]
        rep = max((repetition(r.q_rad, r.dt_s) for r in own), key=lambda x: x[0])
        figures.append(
            MoodFigures(
                mood=mood,
                fell=any(r.fell for r in own),
                limit_violations=sum(r.limit_violations for r in own),
                slip_mm=max(r.slip_mm for r in own),
                repetition=rep[0],
                repetition_lag_s=rep[1],
                step_over_limit=max(step_over_limit(r.q_rad, r.max_speed_rad_s, r.dt_s) for r in own),
                told_apart=told.share[mood],
                told_apart_motion=motion.share[mood],
                taken_for=told.taken_for[mood],
            )
        )
    return AliveMeasure(tuple(figures), told, motion)

# Tunable for `robot-idle tune --objective alive`: the shipped moods told apart across seeds.
# Score: (1 - motion_weight) * share told apart (posture and motion) + motion_weight * share on motion
# alone: benchmarks/alive.py's measure (robot_idle/app/alive_measure.py), a plain nearest-centroid
# classifier on 10 s windows (per joint: spread, mean speed, mean), trained on one seed, tested on the
# other, both ways round.
# Constraints: repetition < 0.5 in every mood, every tick's step under the servo's speed, no fall, no
# joint-limit violation, stance slip < max_slip_mm.
# The parameters: what the measure found to separate the moods (docs/tuning.md, the moods' section):
# how often a foot shuffles (a shuffle fills a 10 s window's leg statistics, so a mood either shuffles in
# most windows or in few), the tempo of weight shifts and arm poses, and the breaths' regularity (a steady
# breath is what repeats at 10-20 s lags in the stillest moods).
description: the six shipped moods, their shuffles, shift and pose tempo, breathing regularity
objective: alive
alive:
  seconds: 60                  # per mood and seed, after 5 s settling (benchmarks/alive.py: 300)
  train_seed: 0
  test_seed: 1
  motion_weight: 0.5
  max_slip_mm: 3.0
parameters:
  - {file: moods/bored, key: shuffle.shuffles_per_min, low: 2.0, high: 8.0}
  - {file: moods/nervous, key: shuffle.shuffles_per_min, low: 2.0, high: 10.0}
  - {file: moods/calm, key: shuffle.shuffles_per_min, low: 0.0, high: 1.0}
  - {file: moods/bored, key: arm_poses.poses_per_min, low: 3.0, high: 10.0}
  - {file: moods/nervous, key: arm_poses.poses_per_min, low: 6.0, high: 16.0}
  - {file: moods/nervous, key: weight_shift.shifts_per_min, low: 6.0, high: 20.0}
  - {file: moods/calm, key: pelvis_sway.frequency_hz, low: 0.2, high: 0.5}
  - {file: moods/curious, key: gaze.trunk_join_fraction, low: 0.3, high: 0.7}
  - {file: moods/alert, key: breathing.cycle_jitter_fraction, low: 0.08, high: 0.3}
  - {file: moods/tired, key: breathing.cycle_jitter_fraction, low: 0.08, high: 0.3}

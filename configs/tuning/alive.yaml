# Tunable for `robot-idle tune --objective alive`: the shipped moods told apart across seeds.
# Score: (1 - motion_weight) * share told apart (posture and motion) + motion_weight * share on motion
# alone, a nearest-centroid classifier on 10 s windows trained on one seed and tested on another.
# Constraints: repetition < 0.5 in every mood, every tick's step under the servo's speed, no fall.
# The parameters: the tempo of each mood's sway and glances, where neighbouring moods overlap.
description: the six shipped moods, their sway and glance tempo
objective: alive
alive:
  seconds: 40                  # per mood and seed, after 5 s settling (benchmarks/alive.py: 300)
  train_seed: 0
  test_seed: 1
  motion_weight: 0.5
parameters:
  - {file: moods/calm, key: pelvis_sway.frequency_hz, low: 0.2, high: 0.5}
  - {file: moods/calm, key: hand_sway.frequency_hz, low: 0.2, high: 0.5}
  - {file: moods/bored, key: pelvis_sway.frequency_hz, low: 0.1, high: 0.3}
  - {file: moods/bored, key: gaze_drift.amplitude_rad, low: 0.02, high: 0.06}
  - {file: moods/curious, key: gaze.glances_per_min, low: 15.0, high: 35.0}
  - {file: moods/curious, key: hand_sway.frequency_hz, low: 0.25, high: 0.6}
  - {file: moods/alert, key: gaze.glances_per_min, low: 12.0, high: 30.0}
  - {file: moods/alert, key: trunk_sway.frequency_hz, low: 0.3, high: 0.7}
  - {file: moods/tired, key: pelvis_sway.frequency_hz, low: 0.1, high: 0.3}
  - {file: moods/nervous, key: pelvis_sway.frequency_hz, low: 0.6, high: 1.2}
